//! What `hybrid`'s cost model ([`crate::hybrid`]) knows of each ground tile: what its
//! `mesh` chunk costs a frame (its triangles, those that face the eye and reach a
//! pixel, and the fragments its faces make on screen, overdraw included) and how many
//! steps the exact walk is expected to take a pixel in it.
//!
//! A tile's box on screen says little about the mesh's fragments: a district of tall
//! walls seen from across the scene shades each pixel several times (every wall the
//! depth test only rejects after rasterising it), and a tile of open ground once. So
//! each chunk's faces are gathered, once, into a grid of patches of the tile
//! ([`PATCHES_PER_SIDE`] a side), per patch by the way they face (±x, ±y, up, down):
//! their area and its centre. A frame then prices each patch's faces by the solid
//! angle they subtend from the eye (area times the cosine to the eye over the
//! distance squared; none for faces turned away, which back-face culling drops),
//! capped at the pixels the patch's box covers, and scaled by the share of that box on
//! screen.
//!
//! The walk descends its tile's maximum pyramid through the cells that are not flat
//! and meets a column (or a flat block of them) at the first flat one: a tile of open
//! ground or wide flat roofs is met near the top, a tile of small buildings near the
//! texels. So a tile's expected steps a pixel are two (down and on) per level at which
//! its cells are not flat, counted as the share of its cells that are not
//! ([`TileShape::walk_steps`]).

use crate::culling::{rect_pixels, screen_rect, Aabb};
use crate::tiles::TileGrid;
use glam::{DVec3, Mat4, Vec2};
use protrude::mesh::{ColumnMesh, Facing, FACE_CLASS_BITS};
use protrude::{BaseQuad, Camera, Heightfield, ImageSize};

/// Patches across (and down) one tile: 64 a tile, so a tile under the eye is priced
/// by patches an eighth of its side across, near enough for the solid angle.
pub const PATCHES_PER_SIDE: u32 = 8;

/// The faces of one patch looking one way: their triangles, their area in grid units
/// (texels squared for tops, texels times heightmap units for walls) and its centre,
/// in grid coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Faces {
    triangles: u32,
    area: f64,
    centre: [f64; 3],
}

/// What one chunk is expected to cost the rasteriser in a frame, besides its
/// triangles' vertex work.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChunkLoad {
    /// The fragments its faces make (overdraw included).
    pub fragments: f64,
    /// Its triangles that reach a pixel: a rasteriser shades a block of pixels (a 2x2
    /// quad on a GPU, larger on a software one) for each, however small the triangle,
    /// so a far district of tiny triangles costs a block each.
    pub drawn_triangles: f64,
    /// Its triangles on screen that face the eye: those the rasteriser sets up, however
    /// few pixels they reach (the rest are culled or clipped before set-up).
    pub facing_triangles: f64,
}

/// One patch of a chunk: the box of its faces (grid coordinates) and its faces by
/// facing (in the order of [`Facing::ALL`]: the face code's).
#[derive(Clone, Debug, PartialEq)]
struct Patch {
    lo: [f32; 3],
    hi: [f32; 3],
    faces: [Faces; 6],
}

/// One ground tile, as the cost model sees it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileShape {
    /// Its mesh chunk's triangles.
    pub triangles: u64,
    /// The exact walk's expected steps a pixel in it: two, plus two for each level of
    /// its pyramid weighted by the share of that level's cells that are not flat.
    pub walk_steps: f64,
    patches: Vec<Patch>,
}

/// A scene's ground tiles as the cost model sees them: shape `i` is ground tile `i`'s.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileShapes {
    chunks: Vec<TileShape>,
}

impl TileShapes {
    /// The shapes of the tiles of `ground`: of heightfield `heights`, meshed as `mesh`.
    pub fn of(heights: &Heightfield, mesh: &ColumnMesh, ground: &TileGrid) -> Self {
        let chunks = mesh.chunks.iter().enumerate().map(|(layer, chunk)| {
            let (start, end) = ground.texel_range(layer as u32);
            let span = [end[0] - start[0], end[1] - start[1]].map(|s| f64::from(s.max(1)));
            let n = PATCHES_PER_SIDE as usize;
            let mut sums = vec![[Faces::default(); 6]; n * n];
            let mut boxes = vec![([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]); n * n];
            for tri in chunk.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| DVec3::from(chunk.vertices[tri[k] as usize].grid.map(f64::from)));
                let area = 0.5 * (b - a).cross(c - a).length();
                // The way it looks, from its face code; and the patch its centroid lies in.
                let code = chunk.vertices[tri[0] as usize].face >> FACE_CLASS_BITS;
                let Some(facing) = Facing::ALL.get(code as usize).map(|&f| f as usize) else { continue };
                if area <= 0.0 {
                    continue;
                }
                let centroid = (a + b + c) / 3.0;
                let cell = |k: usize| {
                    let f = (centroid[k] - f64::from(start[k])) / span[k] * f64::from(PATCHES_PER_SIDE);
                    (f.floor().max(0.0) as usize).min(n - 1)
                };
                let p = cell(1) * n + cell(0);
                let faces = &mut sums[p][facing];
                faces.triangles += 1;
                faces.area += area;
                for k in 0..3 {
                    faces.centre[k] += area * centroid[k];
                }
                let (lo, hi) = &mut boxes[p];
                for v in [a, b, c] {
                    for k in 0..3 {
                        lo[k] = lo[k].min(v[k] as f32);
                        hi[k] = hi[k].max(v[k] as f32);
                    }
                }
            }
            let patches = sums
                .into_iter()
                .zip(boxes)
                .filter(|(faces, _)| faces.iter().any(|f| f.area > 0.0))
                .map(|(mut faces, (lo, hi))| {
                    for f in faces.iter_mut().filter(|f| f.area > 0.0) {
                        f.centre = f.centre.map(|c| c / f.area);
                    }
                    Patch { lo, hi, faces }
                })
                .collect();
            let walk_steps = walk_steps(heights, ground, layer as u32);
            TileShape { triangles: chunk.triangles(), walk_steps, patches }
        });
        TileShapes { chunks: chunks.collect() }
    }

    /// Its tiles' shapes, by ground tile.
    pub fn chunks(&self) -> &[TileShape] {
        &self.chunks
    }

    /// The triangles of ground tile `layer`'s chunk (0 for a tile it has no chunk of).
    pub fn triangles(&self, layer: u32) -> u64 {
        self.chunks.get(layer as usize).map_or(0, |c| c.triangles)
    }

    /// The exact walk's expected steps a pixel in ground tile `layer`
    /// ([`TileShape::walk_steps`]; 0 for a tile it does not hold).
    pub fn walk_steps(&self, layer: u32) -> f64 {
        self.chunks.get(layer as usize).map_or(0.0, |c| c.walk_steps)
    }

    /// What ground tile `layer`'s chunk is expected to cost in the frame `view`. Its
    /// fragments: those of each patch's faces that look toward the eye, by the solid
    /// angle they subtend there, capped at the pixels of the patch's box and scaled by
    /// the share of that box on screen. Its triangles that reach a pixel: in each
    /// patch, of the faces looking one way, as many as the pixels they cover, at most
    /// all of them (those on screen).
    pub fn load(&self, layer: u32, view: &FrameView) -> ChunkLoad {
        let Some(chunk) = self.chunks.get(layer as usize) else { return ChunkLoad::default() };
        chunk.patches.iter().map(|p| view.patch_load(p)).fold(ChunkLoad::default(), |a, b| ChunkLoad {
            fragments: a.fragments + b.fragments,
            drawn_triangles: a.drawn_triangles + b.drawn_triangles,
            facing_triangles: a.facing_triangles + b.facing_triangles,
        })
    }
}

/// The expected steps a pixel of the exact walk in ground tile `layer` of `ground`
/// (heights `heights`): two, plus two for each level of its maximum pyramid
/// ([`crate::pyramid::tile_levels`]) weighted by the share of the level's cells that are
/// not flat, the walk's own tile-to-tile level included.
fn walk_steps(heights: &Heightfield, ground: &TileGrid, layer: u32) -> f64 {
    let levels = crate::pyramid::tile_levels(ground, heights.values(), layer);
    let rough: f64 = levels
        .iter()
        .map(|cells| cells.iter().filter(|c| !c.is_flat()).count() as f64 / cells.len().max(1) as f64)
        .sum();
    2.0 * (1.0 + rough)
}

/// A frame as the mesh's fragments are estimated for it: the grid-to-world map, the
/// eye and its view, and pixels per steradian.
pub struct FrameView {
    /// World x, y, z per grid unit (y runs the other way: v grows toward -y).
    scale: DVec3,
    origin: DVec3,
    eye: DVec3,
    forward: DVec3,
    view_proj: Mat4,
    size: ImageSize,
    /// Pixels per radian at the centre of the image, squared: pixels per steradian.
    pixels_per_sr: f64,
}

impl FrameView {
    /// A `size` frame from `camera` of a heightmap of `grid` texels on `base`, heights
    /// scaled by `height_scale`.
    pub fn new(base: BaseQuad, grid: [u32; 2], height_scale: f32, camera: &Camera, size: ImageSize) -> Self {
        let [w, h] = grid.map(f64::from);
        let scale = DVec3::new(
            f64::from(base.max.x - base.min.x) / w,
            -f64::from(base.max.y - base.min.y) / h,
            f64::from(height_scale),
        );
        let origin = DVec3::new(f64::from(base.min.x), f64::from(base.max.y), 0.0);
        let focal = 0.5 * f64::from(size.height) / (0.5 * f64::from(camera.fov_y_deg).to_radians()).tan();
        FrameView {
            scale,
            origin,
            eye: camera.eye.as_dvec3(),
            forward: (camera.target - camera.eye).normalize_or_zero().as_dvec3(),
            view_proj: camera.view_proj(size),
            size,
            pixels_per_sr: focal * focal,
        }
    }

    fn world(&self, grid: [f64; 3]) -> DVec3 {
        self.origin + DVec3::from(grid) * self.scale
    }

    fn patch_load(&self, p: &Patch) -> ChunkLoad {
        let corners = [self.world(p.lo.map(f64::from)), self.world(p.hi.map(f64::from))];
        let b = Aabb { min: corners[0].min(corners[1]).as_vec3(), max: corners[0].max(corners[1]).as_vec3() };
        // The pixels the patch's box covers, and the share of its screen rectangle that
        // lies on the image (1 where the box reaches behind the eye: the whole image).
        let (covered, share) = match screen_rect(&b, self.view_proj) {
            Some((lo, hi)) => {
                let all = rect_pixels(lo, hi, self.size);
                let on = rect_pixels(lo.clamp(Vec2::NEG_ONE, Vec2::ONE), hi.clamp(Vec2::NEG_ONE, Vec2::ONE), self.size);
                (on, if all > 0.0 { (on / all).min(1.0) } else { 1.0 })
            }
            None => (self.size.pixels() as f64, 1.0),
        };
        if covered <= 0.0 {
            return ChunkLoad::default();
        }
        let s = self.scale.abs();
        let mut sum = ChunkLoad::default();
        for (faces, facing) in p.faces.iter().zip(Facing::ALL) {
            if faces.area <= 0.0 {
                continue;
            }
            // World area per grid area: a top spans grid x and y, a wall across x grid
            // y and height, one across y grid x and height.
            let area_scale = match facing {
                Facing::Up | Facing::Down => s.x * s.y,
                Facing::MinusX | Facing::PlusX => s.y * s.z,
                Facing::MinusY | Facing::PlusY => s.x * s.z,
            };
            let normal = facing.world_normal().as_dvec3();
            let to_eye = self.eye - self.world(faces.centre);
            let d2 = to_eye.length_squared();
            let cos = normal.dot(to_eye) / d2.sqrt().max(1e-12);
            if cos <= 0.0 || self.forward.dot(-to_eye) <= 0.0 {
                continue;
            }
            let solid_angle = faces.area * area_scale * cos / d2.max(1e-12);
            let fragments = (solid_angle * self.pixels_per_sr * share).min(covered);
            sum.fragments += fragments;
            sum.drawn_triangles += fragments.min(f64::from(faces.triangles) * share);
            sum.facing_triangles += f64::from(faces.triangles) * share;
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};
    use protrude::mesh::MeshLimits;
    use protrude::Heightfield;

    /// A 16x16 heightfield with one 4x6-texel column 0.5 high, meshed in one tile.
    fn one_column() -> (Heightfield, ColumnMesh, TileGrid) {
        let hf =
            Heightfield::from_fn(16, 16, |x, y| if (6..10).contains(&x) && (5..11).contains(&y) { 0.5 } else { 0.0 })
                .unwrap();
        let mesh = ColumnMesh::build(&hf, [16, 16], MeshLimits::default()).unwrap();
        (hf, mesh, TileGrid { size: [16, 16], tile: [16, 16], apron: 0 })
    }

    #[test]
    fn the_patches_hold_every_face_by_the_way_it_looks() {
        let (hf, mesh, grid) = one_column();
        let shape = TileShapes::of(&hf, &mesh, &grid);
        assert_eq!(shape.triangles(0), mesh.chunks[0].triangles());
        let mut area = [0.0; 6];
        let mut triangles = 0;
        for p in &shape.chunks()[0].patches {
            for (k, f) in p.faces.iter().enumerate() {
                area[k] += f.area;
                triangles += f.triangles;
            }
        }
        assert_eq!(u64::from(triangles), shape.triangles(0));
        // The tops (ground and roof) and the underside each cover the whole heightmap;
        // walls across x are 6 texels long, across y 4, all 0.5 high (Facing::ALL's order).
        let expected = [256.0, 256.0, 3.0, 3.0, 2.0, 2.0];
        for k in 0..6 {
            assert!((area[k] - expected[k]).abs() < 1e-9, "facing {k}: {} not {}", area[k], expected[k]);
        }
    }

    #[test]
    fn fragments_follow_the_solid_angle_and_faces_turned_away_make_none() {
        let (hf, mesh, grid) = one_column();
        let shape = TileShapes::of(&hf, &mesh, &grid);
        let size = ImageSize::new(400, 400).unwrap();
        let base = BaseQuad { min: Vec2::splat(-1.0), max: Vec2::splat(1.0) };
        // Straight down from high above, with a narrow field of view: the tops are the
        // scene's square (2 x 2 world units) seen face on, the walls edge on, the
        // underside turned away.
        let fov = 10.0f32;
        let height = 20.0f32;
        let cam =
            Camera { eye: Vec3::new(0.0, 0.0, height), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: fov, near: 0.01 };
        let view = FrameView::new(base, grid.size, 1.0, &cam, size);
        let load = shape.load(0, &view);
        let focal = 200.0 / (0.5 * f64::from(fov)).to_radians().tan();
        let expected = 4.0 / f64::from(height * height) * focal * focal;
        // The roof stands a little nearer than the ground: a few per cent more.
        let ratio = load.fragments / expected;
        assert!((0.98..1.1).contains(&ratio), "{} fragments, {expected} expected", load.fragments);
        // Seen from below, only the underside faces the eye, and it is the same square,
        // in fewer triangles than the tops (the roof, and the ground around it).
        let below = Camera { eye: Vec3::new(0.0, 0.0, -height), ..cam };
        let under = shape.load(0, &FrameView::new(base, grid.size, 1.0, &below, size));
        assert!((under.fragments / expected - 1.0).abs() < 0.02, "{under:?}");
        assert!(under.facing_triangles < load.facing_triangles, "{under:?} {load:?}");
        // From the +x side, low: the walls that look toward +x face the eye, not those
        // that look away.
        let east = Camera { eye: Vec3::new(30.0, 0.0, 0.25), target: Vec3::new(0.0, 0.0, 0.25), up: Vec3::Z, ..cam };
        let side = shape.load(0, &FrameView::new(base, grid.size, 1.0, &east, size));
        let focal_area = 0.75 * 0.5 / (30.0f64 - 0.25).powi(2) * focal * focal;
        assert!((side.fragments / focal_area - 1.0).abs() < 0.1, "{side:?}: {focal_area} expected");
        // Behind the eye: nothing.
        let away = Camera { target: Vec3::new(0.0, 0.0, 2.0 * height), ..cam };
        let none = shape.load(0, &FrameView::new(base, grid.size, 1.0, &away, size));
        assert_eq!(none, ChunkLoad::default());
        // No more triangles reach pixels than face the eye, nor more than the fragments.
        assert!(load.drawn_triangles <= load.facing_triangles + 1e-9 && load.drawn_triangles <= load.fragments);
        assert!(load.facing_triangles < shape.triangles(0) as f64);
    }
}
