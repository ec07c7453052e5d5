//! `hybrid`: each ground tile in view drawn the cheaper way this frame, as its chunk of
//! the mesh ([`crate::mesh`]) or by `protruded-exact`'s walk (`shaders/hybrid.wgsl`).
//!
//! The choice ([`tile_ways`]) is [`protrude::HybridCosts`]'s, per tile: a tile near the
//! eye covers many pixels, each of which the walk pays a step per level for, while its
//! mesh costs its triangles once; a far tile covers few. The frame is then two passes
//! into the same targets: the mesh chunks of the tiles given to the mesh (and the
//! scene's models), whose depth test runs before shading; then, after a copy of the
//! hit target that pass left, one walk per pixel that passes over the mesh's tiles and
//! stops where the mesh met its ray. Both halves are exact, so the image is.

pub use crate::culling::covered_pixels;
use crate::gpu_scene::GpuScene;
use crate::shaders::Geometry;
use crate::tile_shapes::{FrameView, TileShapes};
use crate::uniforms::{FrameUniforms, MESH_TILE_BITS};
use crate::visible_tiles::visible_tiles;
use protrude::{Camera, HybridCosts, ImageSize, Method};

/// `hybrid`'s choice for one frame: which ground tiles are in view, and which of them
/// the mesh draws (the rest in view are walked), by layer.
#[derive(Clone, Debug, PartialEq)]
pub struct TileWays {
    /// In view (their volume meets the view frustum).
    pub visible: Vec<bool>,
    /// Drawn as mesh.
    pub mesh: Vec<bool>,
}

impl TileWays {
    /// Whether some tile in view is drawn each way: the frame needs both passes.
    pub fn is_mixed(&self) -> bool {
        let walked = self.visible.iter().zip(&self.mesh).any(|(&v, &m)| v && !m);
        walked && self.mesh.iter().any(|&m| m)
    }

    /// Whether every tile in view is drawn as mesh (and some is in view).
    pub fn all_mesh(&self) -> bool {
        self.visible.iter().any(|&v| v) && self.visible.iter().zip(&self.mesh).all(|(&v, &m)| !v || m)
    }

    /// The texels `[x0, y0, x1, y1)` of the tiles in view the walk is given, and their
    /// tallest column (`None` if there are none).
    pub fn walk_box(&self, gpu_scene: &GpuScene) -> Option<([u32; 4], f32)> {
        let ground = &gpu_scene.plan().ground;
        let walked = ground.iter().filter(|t| self.visible[t.layer as usize] && !self.mesh[t.layer as usize]);
        walked.fold(None, |acc, t| {
            let (b, top) = acc.unwrap_or(([u32::MAX, u32::MAX, 0, 0], 0.0f32));
            Some(([b[0].min(t.start[0]), b[1].min(t.start[1]), b[2].max(t.end[0]), b[3].max(t.end[1])], top.max(t.top)))
        })
    }
}

/// `hybrid`'s choice: the tiles in view whose mesh chunk (in `shape`: its triangles
/// and the fragments its faces make from `camera`) costs less than walking the pixels
/// they cover, by `costs`, go to the mesh, where that mixed frame, both passes' frame
/// costs counted, is predicted to beat both one-way frames by
/// [`HybridCosts::mixed_saving`]; otherwise every tile in view goes the cheaper way of
/// the two.
/// Tiles out of view are drawn neither way (no ray reaches them), and tiles past
/// [`MESH_TILE_BITS`] are always walked (the frame has no bit for them).
pub fn tile_ways(
    gpu_scene: &GpuScene,
    camera: &Camera,
    size: ImageSize,
    shape: &TileShapes,
    costs: &HybridCosts,
) -> TileWays {
    let count = gpu_scene.ground_tiles().tile_count() as usize;
    let mut ways = TileWays { visible: vec![false; count], mesh: vec![false; count] };
    // What the frame costs all mesh, all walked, and each tile its cheaper way.
    let mut totals = [0.0f64; 3];
    for (layer, x) in tile_predictors(gpu_scene, camera, size, shape) {
        let i = layer as usize;
        ways.visible[i] = true;
        if i >= MESH_TILE_BITS {
            continue;
        }
        let (mesh, walk) = tile_ns(costs, &x);
        ways.mesh[i] = mesh < walk;
        totals = [totals[0] + mesh, totals[1] + walk, totals[2] + mesh.min(walk)];
    }
    // Each pass costs its frame too: a mixed frame is both passes.
    let [all_mesh, all_walk, mixed] =
        [totals[0] + costs.mesh_frame, totals[1] + costs.walk_frame, totals[2] + costs.mesh_frame + costs.walk_frame];
    if mixed > (1.0 - costs.mixed_saving) * all_mesh.min(all_walk) {
        let to_mesh = all_mesh < all_walk;
        for i in 0..count.min(MESH_TILE_BITS) {
            ways.mesh[i] = ways.visible[i] && to_mesh;
        }
    }
    ways
}

/// What a frame's cost model reads, summed over the tiles in view: the mesh's
/// triangles and the fragments they make (`protrude_gpu::tile_shapes`), the pixels
/// the tiles' boxes cover, and those pixels times the walk's expected steps.
/// [`fit_costs`] fits [`HybridCosts`] to frames timed with these.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Predictors {
    /// Triangles of the mesh chunks in view.
    pub triangles: f64,
    /// The fragments those chunks are expected to make ([`TileShapes::load`]).
    pub fragments: f64,
    /// Their triangles expected to reach a pixel ([`TileShapes::load`]).
    pub drawn_triangles: f64,
    /// Their triangles on screen that face the eye ([`TileShapes::load`]).
    pub facing_triangles: f64,
    /// Pixels covered, tile by tile ([`covered_pixels`]).
    pub pixels: f64,
    /// Pixels covered times the walk's expected steps per pixel in each tile.
    pub walk_steps: f64,
}

/// The [`Predictors`] of one frame of `gpu_scene` from `camera`, its mesh being `shape`.
pub fn predictors(gpu_scene: &GpuScene, camera: &Camera, size: ImageSize, shape: &TileShapes) -> Predictors {
    tile_predictors(gpu_scene, camera, size, shape).into_iter().fold(Predictors::default(), |a, (_, b)| Predictors {
        triangles: a.triangles + b.triangles,
        fragments: a.fragments + b.fragments,
        drawn_triangles: a.drawn_triangles + b.drawn_triangles,
        facing_triangles: a.facing_triangles + b.facing_triangles,
        pixels: a.pixels + b.pixels,
        walk_steps: a.walk_steps + b.walk_steps,
    })
}

/// The [`Predictors`] of each ground tile in view (by layer) in a `size` frame of
/// `gpu_scene` from `camera`, its mesh being `shape`.
fn tile_predictors(
    gpu_scene: &GpuScene,
    camera: &Camera,
    size: ImageSize,
    shape: &TileShapes,
) -> Vec<(u32, Predictors)> {
    let view_proj = camera.view_proj(size);
    let view = FrameView::new(gpu_scene.base(), gpu_scene.plan().height.size, gpu_scene.height_scale(), camera, size);
    let layers = visible_tiles(gpu_scene, camera, size, Method::Mesh, Geometry::Mesh).into_iter().flatten();
    layers
        .map(|layer| {
            let pixels = covered_pixels(&gpu_scene.tile_volume(layer), view_proj, size);
            let load = shape.load(layer, &view);
            let x = Predictors {
                triangles: shape.triangles(layer) as f64,
                fragments: load.fragments,
                drawn_triangles: load.drawn_triangles,
                facing_triangles: load.facing_triangles,
                pixels,
                walk_steps: pixels * shape.walk_steps(layer),
            };
            (layer, x)
        })
        .collect()
}

/// What `costs` say the mesh and the walk of what predictors `x` count cost, frame
/// costs aside: `(mesh, walk)`, nanoseconds.
fn tile_ns(costs: &HybridCosts, x: &Predictors) -> (f64, f64) {
    let mesh = x.triangles * costs.per_triangle
        + x.facing_triangles * costs.per_facing_triangle
        + x.drawn_triangles * costs.per_drawn_triangle
        + x.fragments * costs.per_mesh_fragment;
    (mesh, x.pixels * costs.per_walk_pixel + x.walk_steps * costs.per_walk_step)
}

/// What `costs` predict a frame with predictors `x` takes drawn all as mesh and all
/// walked, each pass's frame cost included: `(mesh, walk)`, milliseconds.
pub fn predicted_ms(costs: &HybridCosts, x: &Predictors) -> (f64, f64) {
    let (mesh, walk) = tile_ns(costs, x);
    ((mesh + costs.mesh_frame) * 1e-6, (walk + costs.walk_frame) * 1e-6)
}

/// The cost model that best explains frames timed whole both ways: `mesh` as
/// `(predictors, ms)` and `protruded-exact` likewise. Least squares of the relative
/// error (each frame weighed by its own time, so that a scene of few triangles counts
/// as much as one of millions), no cost below 0: the mesh's time as `mesh_frame +
/// per_triangle * triangles + per_facing_triangle * facing_triangles +
/// per_drawn_triangle * drawn_triangles + per_mesh_fragment * fragments`, the walk's as
/// `walk_frame + per_walk_pixel * pixels + per_walk_step * walk_steps` (costs in
/// nanoseconds). `None` where the frames cannot tell the costs apart (fewer than three
/// mesh frames or no walked one, or all alike).
pub fn fit_costs(mesh: &[(Predictors, f64)], walk: &[(Predictors, f64)]) -> Option<HybridCosts> {
    const NS_PER_MS: f64 = 1e6;
    if mesh.len() < 3 || walk.is_empty() {
        return None;
    }
    let rows: Vec<([f64; 5], f64)> = mesh
        .iter()
        .filter(|(_, ms)| *ms > 0.0)
        .map(|(x, ms)| {
            ([1.0, x.triangles, x.facing_triangles, x.drawn_triangles, x.fragments].map(|v| v / ms), NS_PER_MS)
        })
        .collect();
    let [mesh_frame, per_triangle, per_facing_triangle, per_drawn_triangle, per_mesh_fragment] =
        non_negative_least_squares(&rows)?;
    let rows: Vec<([f64; 3], f64)> = walk
        .iter()
        .filter(|(_, ms)| *ms > 0.0)
        .map(|(x, ms)| ([1.0, x.pixels, x.walk_steps].map(|v| v / ms), NS_PER_MS))
        .collect();
    let [walk_frame, per_walk_pixel, per_walk_step] = non_negative_least_squares(&rows)?;
    let costs = HybridCosts {
        per_triangle,
        per_facing_triangle,
        per_drawn_triangle,
        per_mesh_fragment,
        per_walk_step,
        per_walk_pixel,
        mesh_frame,
        walk_frame,
        ..HybridCosts::default()
    };
    costs.validate().ok().map(|()| costs)
}

/// The coefficients `c`, none below 0, that make `c . x` nearest `y` over `rows` of
/// `(x, y)` in the least-squares sense: of every set of the `N` predictors, the
/// unconstrained fit on that set whose coefficients are all 0 or more and whose
/// residual is least (the others 0). `None` where no set has such a fit (all
/// predictors 0, or the system singular on every set).
fn non_negative_least_squares<const N: usize>(rows: &[([f64; N], f64)]) -> Option<[f64; N]> {
    let mut best: Option<([f64; N], f64)> = None;
    for set in 1u32..(1 << N) {
        let used: Vec<usize> = (0..N).filter(|k| set & (1 << k) != 0).collect();
        let n = used.len();
        // Normal equations over the predictors used, solved by Gaussian elimination.
        let mut m = vec![vec![0.0f64; n + 1]; n];
        for (x, y) in rows {
            for (r, &i) in used.iter().enumerate() {
                for (c, &j) in used.iter().enumerate() {
                    m[r][c] += x[i] * x[j];
                }
                m[r][n] += x[i] * y;
            }
        }
        let Some(solved) = solve(m) else { continue };
        if solved.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            continue;
        }
        let mut c = [0.0; N];
        for (&i, v) in used.iter().zip(&solved) {
            c[i] = *v;
        }
        let residual: f64 =
            rows.iter().map(|(x, y)| (x.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>() - y).powi(2)).sum();
        if best.is_none_or(|(_, r)| residual < r) {
            best = Some((c, residual));
        }
    }
    best.map(|(c, _)| c)
}

/// The solution of the square system whose augmented rows are `m`; `None` where it is
/// singular (a pivot below 1e-12 of the largest entry of its column).
fn solve(mut m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let n = m.len();
    for col in 0..n {
        let scale = m.iter().map(|row| row[col].abs()).fold(0.0, f64::max);
        let pivot = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if scale == 0.0 || m[pivot][col].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(col, pivot);
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (v, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *v -= f * p;
                }
            }
        }
    }
    Some((0..n).map(|r| m[r][n] / m[r][r]).collect())
}

/// The runs of consecutive layers set in `mesh`.
pub fn runs(mesh: &[bool]) -> Vec<std::ops::Range<u32>> {
    let mut out: Vec<std::ops::Range<u32>> = Vec::new();
    for (i, _) in mesh.iter().enumerate().filter(|(_, &m)| m) {
        let i = i as u32;
        match out.last_mut() {
            Some(run) if run.end == i => run.end = i + 1,
            _ => out.push(i..i + 1),
        }
    }
    out
}

impl FrameUniforms {
    /// Marks the tiles set in `mesh` as drawn by the mesh: the walk passes over them.
    pub fn set_mesh_tiles(&mut self, mesh: &[bool]) {
        self.mesh_tiles = [[0; 4]; crate::uniforms::MESH_TILE_WORDS / 4];
        for (i, _) in mesh.iter().enumerate().take(MESH_TILE_BITS).filter(|(_, &m)| m) {
            self.mesh_tiles[i / 128][(i / 32) % 4] |= 1 << (i % 32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_join_consecutive_tiles() {
        assert_eq!(runs(&[true, true, false, true, false, false, true]), vec![0..2, 3..4, 6..7]);
        assert!(runs(&[false, false]).is_empty());
    }

    #[test]
    fn the_fit_recovers_the_costs_that_made_the_times() {
        let truth = HybridCosts {
            per_triangle: 150.0,
            per_facing_triangle: 0.0,
            per_drawn_triangle: 400.0,
            per_mesh_fragment: 35.0,
            per_walk_step: 18.0,
            per_walk_pixel: 60.0,
            mesh_frame: 2e6,
            walk_frame: 0.0,
            mixed_saving: 0.15,
        };
        // Fragments are not the pixels (overdraw differs from frame to frame), nor the
        // steps a fixed number a pixel.
        let frame = |t: f64, p: f64, f: f64, d: f64, steps: f64| Predictors {
            triangles: t,
            facing_triangles: 0.3 * t + 0.1 * d,
            drawn_triangles: d,
            fragments: f,
            pixels: p,
            walk_steps: steps * p,
        };
        let frames = [
            frame(1e5, 2e5, 5e5, 2e4, 20.0),
            frame(3e6, 4e5, 4e5, 1e5, 12.0),
            frame(5e4, 4.8e5, 1.2e6, 3e4, 16.0),
            frame(8e5, 1e5, 3e5, 6e4, 9.0),
            frame(2e6, 3e5, 9e5, 2e5, 14.0),
            frame(4e5, 2.5e5, 6e5, 9e4, 18.0),
        ];
        let ms = |x: &Predictors, mesh: bool| {
            let (m, w) = predicted_ms(&truth, x);
            if mesh {
                m
            } else {
                w
            }
        };
        let mesh: Vec<_> = frames.iter().map(|x| (*x, ms(x, true))).collect();
        let walk: Vec<_> = frames.iter().map(|x| (*x, ms(x, false))).collect();
        let fit = fit_costs(&mesh, &walk).unwrap();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        assert!(near(fit.per_triangle, 150.0) && near(fit.mesh_frame, 2e6), "{fit:?}");
        assert!(near(fit.per_mesh_fragment, 35.0), "{fit:?}");
        assert!(near(fit.per_walk_pixel, 60.0) && fit.walk_frame.abs() < 1e-3, "{fit:?}");
        assert!((fit.per_drawn_triangle - 400.0).abs() < 1e-3, "{fit:?}");
        assert!(fit.per_facing_triangle.abs() < 1e-3, "{fit:?}");
        assert!(near(fit.per_walk_step, 18.0), "{fit:?}");
        // Two frames cannot tell the costs apart.
        assert_eq!(fit_costs(&mesh[..2], &walk), None);
    }

    #[test]
    fn mesh_tile_bits_are_set_where_asked() {
        let mut u: FrameUniforms = bytemuck::Zeroable::zeroed();
        let mut mesh = vec![false; 300];
        mesh[0] = true;
        mesh[33] = true;
        mesh[129] = true;
        u.set_mesh_tiles(&mesh);
        assert_eq!(u.mesh_tiles[0], [1, 2, 0, 0]);
        assert_eq!(u.mesh_tiles[1], [2, 0, 0, 0]);
    }
}
