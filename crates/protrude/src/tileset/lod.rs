//! Level of detail: which tiles of a tileset a frame draws, and at which level.
//!
//! The rule ([`select`]) walks the quadtree from the root and keeps a tile at the
//! coarsest level whose texels project to at most `max_error` pixels anywhere in its box
//! as seen from the eye, never finer than level 0; a tile whose box lies wholly outside
//! the view frustum is not drawn, nor is anything under it. One rule for every reader:
//! the renderer and the out-of-core truth take it from here; the web page's twin,
//! `crates/protrude-web/web/lod.js`, is held against [`select`] tile for tile on seeded
//! random cameras by its browser test (`tests/streamed_page.rs`), so that they cannot
//! drift apart: keep the two in sync.
//!
//! ## The projected texel size
//! A texel of level `L` spans `2^L` level-0 texels, `s_L` world units (the larger of its
//! two sides). Seen at view depth `z` (the distance along the view direction, not to the
//! eye) it covers at most `s_L · f / z` pixels across, where `f` is the focal length in
//! pixels, `image height / (2 tan(fov_y / 2))`. Over a box, the largest is at the box's
//! smallest depth, which a linear function over a box reaches at a corner. A box that
//! reaches the near plane (or behind the eye) has no bound, and is refined down to
//! level 0, so what is near a street-level eye is always exact.
//!
//! Using the depth rather than the distance to the eye (Cesium's screen-space error uses
//! the distance) makes the bound hold off the view axis too, where a texel at the same
//! distance is nearer in depth and so larger on screen.
//!
//! ## The box of a tile
//! Its ground rectangle, from height 0 to its tallest column. A tile whose tallest is not
//! known yet (its header not read) takes its parent's bound, and the root the tileset's
//! tallest ([`TilesetMeta::height_range`]), so every box holds what lies under it.

use super::meta::TilesetMeta;
use crate::camera::Camera;
use crate::frame::ImageSize;
use crate::region::height_value;
use glam::{Mat4, Vec3, Vec4};

/// A tile of a tileset: its level (0 is full resolution) and its column and row at that
/// level (row 0 along the north edge).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TileKey {
    /// The level.
    pub level: u8,
    /// Column, from the west edge.
    pub x: u32,
    /// Row, from the north edge.
    pub y: u32,
}

impl TileKey {
    /// The root tile of a tileset of `levels` levels.
    pub fn root(levels: u8) -> TileKey {
        TileKey { level: levels - 1, x: 0, y: 0 }
    }

    /// The tile one level up that holds this one, if this is not at the top.
    pub fn parent(self, levels: u8) -> Option<TileKey> {
        (self.level + 1 < levels).then_some(TileKey { level: self.level + 1, x: self.x / 2, y: self.y / 2 })
    }

    /// The four tiles one level down (some may lie outside the area; see
    /// [`TilesetMeta::has_tile`]); none at level 0.
    pub fn children(self) -> Option<[TileKey; 4]> {
        let (l, x, y) = (self.level.checked_sub(1)?, 2 * self.x, 2 * self.y);
        Some([
            TileKey { level: l, x, y },
            TileKey { level: l, x: x + 1, y },
            TileKey { level: l, x, y: y + 1 },
            TileKey { level: l, x: x + 1, y: y + 1 },
        ])
    }

    /// Whether `self` is `other` or lies under it.
    pub fn is_within(self, other: TileKey) -> bool {
        self.level <= other.level && {
            let d = other.level - self.level;
            (self.x >> d) == other.x && (self.y >> d) == other.y
        }
    }
}

/// The world rectangle of a tile's ground, `(min, max)` in x and y: the level-0 texels
/// under it, clipped to the area.
pub fn tile_ground(meta: &TilesetMeta, key: TileKey) -> ([f32; 2], [f32; 2]) {
    let span = meta.tile_side as u64 * (1u64 << key.level);
    let u0 = (key.x as u64 * span).min(meta.width as u64);
    let u1 = ((key.x as u64 + 1) * span).min(meta.width as u64);
    let v0 = (key.y as u64 * span).min(meta.height as u64);
    let v1 = ((key.y as u64 + 1) * span).min(meta.height as u64);
    let [tx, ty] = meta.texel_size;
    let x = |u: u64| (meta.base_min[0] as f64 + u as f64 * tx) as f32;
    // Rows run north to south: row 0 is the base's north edge.
    let y = |v: u64| (meta.base_max[1] as f64 - v as f64 * ty) as f32;
    ([x(u0), y(v1)], [x(u1), y(v0)])
}

/// The world size of one texel of `level`: the larger of its two sides.
pub fn texel_world_size(meta: &TilesetMeta, level: u8) -> f32 {
    (meta.texel_size[0].max(meta.texel_size[1]) * (1u64 << level) as f64) as f32
}

/// What the selection needs of the eye: where it is, which way it looks, its frustum and
/// its focal length in pixels.
#[derive(Clone, Copy, Debug)]
pub struct LodView {
    /// The eye.
    pub eye: Vec3,
    /// The unit view direction.
    pub forward: Vec3,
    /// The near plane's distance along `forward`.
    pub near: f32,
    /// Pixels per world unit at view depth 1: `height / (2 tan(fov_y / 2))`.
    pub focal_px: f32,
    /// The frustum's planes (left, right, bottom, top, near), each `(n, d)` with the
    /// inside where `n · p + d >= 0`. There is no far plane.
    pub planes: [Vec4; 5],
}

impl LodView {
    /// The view of `camera` on an image of `size`.
    pub fn new(camera: &Camera, size: ImageSize) -> LodView {
        let vp: Mat4 = camera.view_proj(size);
        let (r0, r1, r2, r3) = (vp.row(0), vp.row(1), vp.row(2), vp.row(3));
        // Clip space of a reverse, infinite projection: -w <= x, y <= w and 0 <= z <= w,
        // with z = w on the near plane (z = 0 is the plane at infinity, left out).
        let planes = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 - r2];
        let focal_px = size.height as f32 / (2.0 * (camera.fov_y_deg.to_radians() * 0.5).tan());
        LodView {
            eye: camera.eye,
            forward: (camera.target - camera.eye).normalize(),
            near: camera.near,
            focal_px,
            planes,
        }
    }

    /// Whether any of the box `[min, max]` may lie in the frustum (false only when all of
    /// it is outside one plane).
    pub fn sees(&self, min: Vec3, max: Vec3) -> bool {
        self.planes.iter().all(|p| {
            // The box corner farthest along the plane's normal.
            let c = Vec3::new(
                if p.x >= 0.0 { max.x } else { min.x },
                if p.y >= 0.0 { max.y } else { min.y },
                if p.z >= 0.0 { max.z } else { min.z },
            );
            p.truncate().dot(c) + p.w >= 0.0
        })
    }

    /// The smallest view depth over the box `[min, max]`.
    pub fn min_depth(&self, min: Vec3, max: Vec3) -> f32 {
        let f = self.forward;
        let c = Vec3::new(
            if f.x >= 0.0 { min.x } else { max.x },
            if f.y >= 0.0 { min.y } else { max.y },
            if f.z >= 0.0 { min.z } else { max.z },
        );
        f.dot(c - self.eye)
    }

    /// The most pixels a world length `size` covers anywhere in the box (infinite for a
    /// box reaching the near plane).
    pub fn projected_size(&self, size: f32, min: Vec3, max: Vec3) -> f32 {
        let depth = self.min_depth(min, max);
        if depth <= self.near {
            f32::INFINITY
        } else {
            size * self.focal_px / depth
        }
    }
}

/// One tile a frame draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectedTile {
    /// The tile.
    pub key: TileKey,
    /// The most pixels one of its texels covers in its box (infinite where its box
    /// reaches the near plane; then the tile is at level 0).
    pub error_px: f32,
    /// The smallest view depth of its box, for drawing and loading nearest first.
    pub depth: f32,
}

/// The tiles a frame draws: disjoint, covering every level-0 tile the frustum may see.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// The tiles, in the quadtree's depth-first order (north-west child first).
    pub tiles: Vec<SelectedTile>,
    /// Tiles drawn per level (index 0: level 0).
    pub per_level: Vec<u32>,
}

/// Selects the tiles to draw from `view` (see the module docs): each at the coarsest
/// level whose texels cover at most `max_error_px` pixels in its box, or at level 0.
/// `tallest(key)` is the tallest quantised height of a tile where it is known.
pub fn select(
    meta: &TilesetMeta,
    view: &LodView,
    max_error_px: f32,
    tallest: &dyn Fn(TileKey) -> Option<u16>,
) -> Selection {
    let mut selection = Selection { tiles: Vec::new(), per_level: vec![0; meta.levels as usize] };
    let root = TileKey::root(meta.levels);
    visit(meta, view, max_error_px, tallest, root, meta.height_range[1], &mut selection);
    selection
}

fn visit(
    meta: &TilesetMeta,
    view: &LodView,
    max_error_px: f32,
    tallest: &dyn Fn(TileKey) -> Option<u16>,
    key: TileKey,
    bound: u16,
    out: &mut Selection,
) {
    // A known tallest never exceeds its parent's (maxima of maxima), but a damaged
    // header must not make a box smaller than what its parent promises.
    let top = tallest(key).map_or(bound, |t| t.min(bound));
    let (g0, g1) = tile_ground(meta, key);
    let min = Vec3::new(g0[0], g0[1], 0.0);
    let max = Vec3::new(g1[0], g1[1], height_value(top) * meta.height_scale);
    if !view.sees(min, max) {
        return;
    }
    let error_px = view.projected_size(texel_world_size(meta, key.level), min, max);
    let children = key.children().filter(|_| error_px > max_error_px);
    match children {
        Some(children) => {
            for child in children.into_iter().filter(|c| meta.has_tile(c.level, c.x, c.y)) {
                visit(meta, view, max_error_px, tallest, child, top, out);
            }
        }
        None => {
            out.per_level[key.level as usize] += 1;
            out.tiles.push(SelectedTile { key, error_px, depth: view.min_depth(min, max) });
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::random::Rng;
    use crate::region::RegionInfo;
    use crate::scene::BaseQuad;
    use glam::Vec2;

    /// A flat `side x side` tileset of 1 m texels in 512-texel tiles, centred on the
    /// origin, `tallest` metres at most (height scale 100).
    pub(crate) fn meta(side: u32, tallest_m: f32) -> TilesetMeta {
        let half = side as f32 / 2.0;
        let info = RegionInfo {
            name: "t".into(),
            width: side,
            height: side,
            colour_ratio: 1,
            base: BaseQuad::new(Vec2::splat(-half), Vec2::splat(half)).unwrap(),
            height_scale: 100.0,
            has_facade: false,
            attribution: None,
            geo: None,
            crs: None,
            sources: vec![],
        };
        let mut m = TilesetMeta::for_region(&info, 512, None);
        m.height_range = [0, crate::region::quantise_height(tallest_m / 100.0)];
        m
    }

    fn looking(eye: Vec3, target: Vec3, fov: f32) -> LodView {
        let up = if (target - eye).normalize().z.abs() > 0.99 { Vec3::Y } else { Vec3::Z };
        let camera = Camera { eye, target, up, fov_y_deg: fov, near: 0.01 };
        camera.validate().unwrap();
        LodView::new(&camera, ImageSize { width: 1000, height: 1000 })
    }

    #[test]
    fn from_straight_above_every_tile_is_at_the_level_its_depth_allows() {
        // 4096 texels: levels 0-3, the root a 512-texel tile of 8 m texels. A 90° view of
        // 1000 px has a focal length of 500 px, so a texel of 2^L m at depth z covers
        // 500 · 2^L / z px.
        let m = meta(4096, 0.0);
        assert_eq!(m.levels, 4);
        let none = |_| None;
        // At 10 km the root's 8 m texels cover 0.4 px: the root alone.
        let s = select(&m, &looking(Vec3::new(0.0, 0.0, 10_000.0), Vec3::ZERO, 90.0), 1.0, &none);
        assert_eq!(s.per_level, [0, 0, 0, 1]);
        assert!((s.tiles[0].error_px - 0.4).abs() < 1e-4, "{:?}", s.tiles[0]);
        // At 2 km, 8 m texels cover 2 px and 4 m ones exactly 1: all four level-2 tiles
        // (2048 m each; the view spans ±2 km, so each meets the frustum).
        let s = select(&m, &looking(Vec3::new(0.0, 0.0, 2_000.0), Vec3::ZERO, 90.0), 1.0, &none);
        assert_eq!(s.per_level, [0, 0, 4, 0]);
        // At 1.5 km with a 2 px error: 500 · 4 / 1500 = 1.33 px, still level 2.
        let s = select(&m, &looking(Vec3::new(0.0, 0.0, 1_500.0), Vec3::ZERO, 90.0), 2.0, &none);
        assert_eq!(s.per_level, [0, 0, 4, 0]);
        // At 1 km, 2 m texels cover 1 px: the sixteen level-1 tiles the ±1 km view meets
        // (1024 m each, four a side).
        let s = select(&m, &looking(Vec3::new(0.0, 0.0, 1_000.0), Vec3::ZERO, 90.0), 1.0, &none);
        assert_eq!(s.per_level, [0, 4, 0, 0]);
        // At 400 m, 1 m texels cover 1.25 px: level 0, but only where the ±400 m view
        // reaches: the 2x2 level-0 tiles around the centre.
        let s = select(&m, &looking(Vec3::new(0.0, 0.0, 400.0), Vec3::ZERO, 90.0), 1.0, &none);
        assert_eq!(s.per_level, [4, 0, 0, 0]);
    }

    #[test]
    fn a_taller_box_is_nearer_and_so_finer() {
        let m = meta(4096, 1000.0);
        // The boxes reach 1 km up; the eye at 4 km sees them at depth 3 km, where the
        // root's 8 m texels cover 1.33 px: level 2.
        let view = looking(Vec3::new(0.0, 0.0, 4_000.0), Vec3::ZERO, 90.0);
        let s = select(&m, &view, 1.0, &|_| None);
        assert_eq!(s.per_level, [0, 0, 4, 0]);
        // Known flat tiles are seen at their real depth, 4 km: the root (1 px).
        let s = select(&m, &view, 1.0, &|_| Some(0));
        assert_eq!(s.per_level, [0, 0, 0, 1]);
    }

    #[test]
    fn what_is_behind_the_eye_is_not_drawn_and_what_is_at_it_is_exact() {
        let m = meta(16384, 20.0);
        let away = looking(Vec3::new(0.0, 9_000.0, 100.0), Vec3::new(0.0, 12_000.0, 100.0), 60.0);
        assert!(select(&m, &away, 1.0, &|_| None).tiles.is_empty());
        // At street level: the tile under the eye is at level 0, and so is every tile
        // whose box reaches the near plane.
        let street = looking(Vec3::new(10.0, 10.0, 1.7), Vec3::new(500.0, 10.0, 1.7), 60.0);
        let s = select(&m, &street, 1.0, &|_| None);
        let under = s.tiles.iter().find(|t| t.key.level == 0 && t.key.x == 16 && t.key.y == 15);
        assert!(under.is_some_and(|t| t.error_px.is_infinite()), "{:?}", s.tiles);
        assert!(s.tiles.iter().all(|t| t.error_px <= 1.0 || t.key.level == 0));
        assert!(s.per_level[1..].iter().any(|&n| n > 0), "far tiles coarser: {:?}", s.per_level);
    }

    /// Every level-0 tile the frustum may see lies under exactly one selected tile, none
    /// under two; every selected tile meets the error or is at level 0, and its parent
    /// (where it has one) did not: on random views of random tilesets.
    #[test]
    fn random_views_select_a_cover_at_the_coarsest_levels_allowed() {
        let mut rng = Rng::new(23);
        for _ in 0..60 {
            let side = rng.int(300, 9000) as u32;
            let m = meta(side, rng.range(0.0, 300.0));
            let half = side as f32 / 2.0;
            let eye =
                Vec3::new(rng.range(-1.5, 1.5) * half, rng.range(-1.5, 1.5) * half, rng.range(1.0, 3.0 * side as f32));
            let target = Vec3::new(rng.range(-half, half), rng.range(-half, half), 0.0);
            if (target - eye).length() < 1.0 {
                continue;
            }
            let view = looking(eye, target, rng.range(20.0, 100.0));
            let max_error = rng.range(0.5, 4.0);
            let s = select(&m, &view, max_error, &|_| None);
            let (tx, ty) = m.level_tiles(0);
            for y in 0..ty {
                for x in 0..tx {
                    let key = TileKey { level: 0, x, y };
                    let holders = s.tiles.iter().filter(|t| key.is_within(t.key)).count();
                    // Level-0 boxes as tall as the tileset: the same as the walk's bound.
                    let (g0, g1) = tile_ground(&m, key);
                    let top = height_value(m.height_range[1]) * m.height_scale;
                    let seen = view.sees(Vec3::new(g0[0], g0[1], 0.0), Vec3::new(g1[0], g1[1], top));
                    if seen {
                        assert_eq!(holders, 1, "{key:?} from {eye} to {target}: {:?}", s.per_level);
                    } else {
                        assert!(holders <= 1, "{key:?}");
                    }
                }
            }
            for t in &s.tiles {
                assert!(t.key.level == 0 || t.error_px <= max_error, "{t:?}");
                if let Some(parent) = t.key.parent(m.levels) {
                    let (g0, g1) = tile_ground(&m, parent);
                    let top = height_value(m.height_range[1]) * m.height_scale;
                    let e = view.projected_size(
                        texel_world_size(&m, parent.level),
                        Vec3::new(g0[0], g0[1], 0.0),
                        Vec3::new(g1[0], g1[1], top),
                    );
                    assert!(e > max_error, "{t:?}: its parent {parent:?} would do ({e} px)");
                }
            }
        }
    }

    #[test]
    fn keys_know_their_family() {
        let k = TileKey { level: 2, x: 3, y: 1 };
        assert_eq!(k.parent(4), Some(TileKey { level: 3, x: 1, y: 0 }));
        assert_eq!(TileKey::root(4).parent(4), None);
        assert!(k.children().unwrap().iter().all(|c| c.is_within(k) && c.parent(4) == Some(k)));
        assert!(TileKey { level: 0, x: 1, y: 0 }.children().is_none());
        assert!(!TileKey { level: 2, x: 2, y: 1 }.is_within(TileKey { level: 3, x: 0, y: 0 }));
    }
}
