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

use crate::culling::Aabb;
use crate::gpu_scene::GpuScene;
use crate::shaders::Geometry;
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

/// `hybrid`'s choice: the tiles in view whose mesh chunk (`chunk_triangles[layer]`
/// triangles) costs less than walking the pixels they cover, by `costs`, go to the
/// mesh, where that mixed frame is predicted to beat both one-way frames by
/// [`HybridCosts::mixed_saving`]; otherwise every tile in view goes the cheaper way of the two.
/// Tiles out of view are drawn neither way (no ray reaches them), and tiles past
/// [`MESH_TILE_BITS`] are always walked (the frame has no bit for them).
pub fn tile_ways(
    gpu_scene: &GpuScene,
    camera: &Camera,
    size: ImageSize,
    chunk_triangles: &[u64],
    costs: &HybridCosts,
) -> TileWays {
    let count = gpu_scene.ground_tiles().tile_count() as usize;
    let mut ways = TileWays { visible: vec![false; count], mesh: vec![false; count] };
    let view_proj = camera.view_proj(size);
    // Down to the column and back up, a step per level.
    let walk_steps = 2.0 * f64::from(gpu_scene.scene_tiles().height_levels);
    // What the frame costs all mesh, all walked, and each tile its cheaper way.
    let mut totals = [0.0f64; 3];
    for run in visible_tiles(gpu_scene, camera, size, Method::Mesh, Geometry::Mesh) {
        for layer in run {
            let i = layer as usize;
            ways.visible[i] = true;
            if i >= MESH_TILE_BITS {
                continue;
            }
            let pixels = covered_pixels(&gpu_scene.tile_volume(layer), view_proj, size);
            let triangles = chunk_triangles.get(i).copied().unwrap_or(0);
            let (mesh, walk) = costs.tile_costs(triangles, pixels, walk_steps);
            ways.mesh[i] = mesh < walk;
            totals = [totals[0] + mesh, totals[1] + walk, totals[2] + mesh.min(walk)];
        }
    }
    let [all_mesh, all_walk, mixed] = totals;
    if mixed > (1.0 - costs.mixed_saving) * all_mesh.min(all_walk) {
        let to_mesh = all_mesh < all_walk;
        for i in 0..count.min(MESH_TILE_BITS) {
            ways.mesh[i] = ways.visible[i] && to_mesh;
        }
    }
    ways
}

/// What a frame's cost model reads, summed over the tiles in view: the mesh's
/// triangles, the pixels the tiles' boxes cover, and those pixels times the walk's
/// expected steps. [`fit_costs`] fits [`HybridCosts`] to frames timed with these.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Predictors {
    /// Triangles of the mesh chunks in view.
    pub triangles: f64,
    /// Pixels covered, tile by tile ([`covered_pixels`]).
    pub pixels: f64,
    /// Pixels covered times the walk's expected steps per pixel in each tile.
    pub walk_steps: f64,
}

/// The [`Predictors`] of one frame of `gpu_scene` from `camera`, the mesh's chunks
/// holding `chunk_triangles`.
pub fn predictors(gpu_scene: &GpuScene, camera: &Camera, size: ImageSize, chunk_triangles: &[u64]) -> Predictors {
    let view_proj = camera.view_proj(size);
    let steps = 2.0 * f64::from(gpu_scene.scene_tiles().height_levels);
    let mut p = Predictors::default();
    for run in visible_tiles(gpu_scene, camera, size, Method::Mesh, Geometry::Mesh) {
        for layer in run {
            let pixels = covered_pixels(&gpu_scene.tile_volume(layer), view_proj, size);
            p.triangles += chunk_triangles.get(layer as usize).copied().unwrap_or(0) as f64;
            p.pixels += pixels;
            p.walk_steps += pixels * steps;
        }
    }
    p
}

/// The cost model that best explains frames timed whole both ways: `mesh` as
/// `(predictors, ms)` and `protruded-exact` likewise. Least squares: the mesh's time
/// as `per_triangle * triangles + per_mesh_pixel * pixels`, the walk's as
/// `per_walk_step * walk_steps` (costs in nanoseconds, none below 0). `None` where the
/// frames cannot tell the costs apart (fewer than two of each, or all alike).
pub fn fit_costs(mesh: &[(Predictors, f64)], walk: &[(Predictors, f64)]) -> Option<HybridCosts> {
    const NS_PER_MS: f64 = 1e6;
    if mesh.len() < 2 || walk.is_empty() {
        return None;
    }
    // Normal equations of y = a t + b p.
    let (mut tt, mut tp, mut pp, mut ty, mut py) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, ms) in mesh {
        let y = ms * NS_PER_MS;
        tt += x.triangles * x.triangles;
        tp += x.triangles * x.pixels;
        pp += x.pixels * x.pixels;
        ty += x.triangles * y;
        py += x.pixels * y;
    }
    let det = tt * pp - tp * tp;
    let (mut a, mut b) = if det.abs() > 1e-9 * tt * pp && det != 0.0 {
        ((ty * pp - tp * py) / det, (tt * py - tp * ty) / det)
    } else {
        return None;
    };
    // A negative cost is noise: refit the other alone.
    if a < 0.0 {
        a = 0.0;
        b = py / pp;
    }
    if b < 0.0 {
        b = 0.0;
        a = ty / tt;
    }
    let (ss, sy) = walk
        .iter()
        .fold((0.0, 0.0), |(ss, sy), (x, ms)| (ss + x.walk_steps * x.walk_steps, sy + x.walk_steps * ms * NS_PER_MS));
    if ss <= 0.0 {
        return None;
    }
    let costs = HybridCosts { per_triangle: a, per_mesh_pixel: b, per_walk_step: sy / ss, ..HybridCosts::default() };
    costs.validate().ok().map(|()| costs)
}

/// The pixels of a `size` image that box `b` may cover under `view_proj`: its
/// corners' bounding rectangle on screen, clamped to the image; the whole image where
/// the box reaches behind the eye.
pub fn covered_pixels(b: &Aabb, view_proj: glam::Mat4, size: ImageSize) -> f64 {
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
    for corner in 0..8 {
        let p = glam::Vec3::new(
            if corner & 1 == 0 { b.min.x } else { b.max.x },
            if corner & 2 == 0 { b.min.y } else { b.max.y },
            if corner & 4 == 0 { b.min.z } else { b.max.z },
        );
        let clip = view_proj * p.extend(1.0);
        if clip.w <= 1e-6 {
            return size.pixels() as f64;
        }
        let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
        lo = lo.min(ndc);
        hi = hi.max(ndc);
    }
    let lo = lo.clamp(glam::Vec2::NEG_ONE, glam::Vec2::ONE);
    let hi = hi.clamp(glam::Vec2::NEG_ONE, glam::Vec2::ONE);
    let extent = (hi - lo).max(glam::Vec2::ZERO) * 0.5;
    f64::from(extent.x) * f64::from(size.width) * f64::from(extent.y) * f64::from(size.height)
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
    fn a_box_in_front_covers_its_rectangle_and_one_behind_the_eye_everything() {
        let size = ImageSize::new(200, 100).unwrap();
        // An orthographic-like projection: x, y straight to clip space, w = 1.
        let b = Aabb { min: glam::Vec3::new(-0.5, -0.5, 0.0), max: glam::Vec3::new(0.5, 0.5, 0.0) };
        let px = covered_pixels(&b, glam::Mat4::IDENTITY, size);
        assert!((px - 0.25 * 200.0 * 100.0).abs() < 1e-6, "{px}");
        let big = Aabb { min: glam::Vec3::splat(-5.0), max: glam::Vec3::splat(5.0) };
        assert_eq!(covered_pixels(&big, glam::Mat4::IDENTITY, size), 20_000.0);
        let mut behind = glam::Mat4::IDENTITY;
        behind.w_axis.w = -1.0;
        assert_eq!(covered_pixels(&b, behind, size), 20_000.0);
    }

    #[test]
    fn the_fit_recovers_the_costs_that_made_the_times() {
        let truth = HybridCosts { per_triangle: 150.0, per_mesh_pixel: 35.0, per_walk_step: 18.0, mixed_saving: 0.15 };
        let frame = |t: f64, p: f64| Predictors { triangles: t, pixels: p, walk_steps: 20.0 * p };
        let frames = [frame(1e5, 2e5), frame(3e6, 4e5), frame(5e4, 4.8e5), frame(8e5, 1e5)];
        let ms = |x: &Predictors, mesh: bool| {
            if mesh {
                (x.triangles * truth.per_triangle + x.pixels * truth.per_mesh_pixel) * 1e-6
            } else {
                x.walk_steps * truth.per_walk_step * 1e-6
            }
        };
        let mesh: Vec<_> = frames.iter().map(|x| (*x, ms(x, true))).collect();
        let walk: Vec<_> = frames.iter().map(|x| (*x, ms(x, false))).collect();
        let fit = fit_costs(&mesh, &walk).unwrap();
        assert!((fit.per_triangle - 150.0).abs() < 1e-3, "{fit:?}");
        assert!((fit.per_mesh_pixel - 35.0).abs() < 1e-3, "{fit:?}");
        assert!((fit.per_walk_step - 18.0).abs() < 1e-3, "{fit:?}");
        // One frame cannot tell two costs apart.
        assert_eq!(fit_costs(&mesh[..1], &walk), None);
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
