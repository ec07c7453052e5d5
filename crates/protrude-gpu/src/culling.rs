//! View-frustum culling of the ground tiles: which instances a frame draws.
//!
//! Every method draws one instance per ground tile ([`crate::tiles`]): its base
//! polygon, or its box for `protruded-exact`. A tile whose whole volume (its extent,
//! from height 0 to its tallest column) lies outside the view frustum can give no
//! pixel, so it is not drawn. Clipping would drop its triangles anyway; culling
//! spares their vertex work (the box's reads of the tile's top among it), and matters
//! as scenes grow to thousands of tiles. The tiles a frame draws are passed as runs of
//! consecutive instances, so the shaders' `instance_index` is still the tile's layer.

use glam::{Mat4, Vec2, Vec3, Vec4};
use protrude::ImageSize;
use std::ops::Range;

/// An axis-aligned box in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vec3,
    /// The largest corner.
    pub max: Vec3,
}

/// The planes of a view frustum, each `(n, d)` with `n . p + d >= 0` inside.
#[derive(Clone, Copy, Debug)]
pub struct Frustum {
    planes: [Vec4; 5],
}

impl Frustum {
    /// The frustum of a view-projection matrix with clip space `-w <= x, y <= w` and
    /// `z <= w` (the near plane of reverse depth; its far plane is at infinity, so
    /// there is none): the left, right, bottom, top and near planes.
    pub fn from_view_proj(m: Mat4) -> Self {
        let (x, y, z, w) = (m.row(0), m.row(1), m.row(2), m.row(3));
        Frustum { planes: [w + x, w - x, w + y, w - y, w - z] }
    }

    /// Whether any part of `b` may lie inside: false only when the whole box is on the
    /// outer side of one plane (conservative: a box near a corner of the frustum may be
    /// kept though outside).
    pub fn may_see(&self, b: &Aabb) -> bool {
        self.planes.iter().all(|p| {
            // The box's corner farthest along the plane's normal.
            let corner = Vec3::select(p.truncate().cmpge(Vec3::ZERO), b.max, b.min);
            p.truncate().dot(corner) + p.w >= 0.0
        })
    }
}

/// The runs of consecutive instances `0..boxes.len()` whose box the frustum may see.
pub fn visible_runs(frustum: &Frustum, boxes: &[Aabb]) -> Vec<Range<u32>> {
    let mut runs: Vec<Range<u32>> = Vec::new();
    for (i, b) in boxes.iter().enumerate() {
        if !frustum.may_see(b) {
            continue;
        }
        let i = i as u32;
        match runs.last_mut() {
            Some(run) if run.end == i => run.end = i + 1,
            _ => runs.push(i..i + 1),
        }
    }
    runs
}

/// The pixels of a `size` image that box `b` may cover under `view_proj`: its
/// corners' bounding rectangle on screen, clamped to the image; the whole image where
/// the box reaches behind the eye.
pub fn covered_pixels(b: &Aabb, view_proj: Mat4, size: ImageSize) -> f64 {
    let Some((lo, hi)) = screen_rect(b, view_proj) else { return size.pixels() as f64 };
    rect_pixels(lo.clamp(Vec2::NEG_ONE, Vec2::ONE), hi.clamp(Vec2::NEG_ONE, Vec2::ONE), size)
}

/// The pixels of a `size` image the rectangle from `lo` to `hi` (normalised device
/// coordinates, not clamped) spans; none where it is empty.
pub fn rect_pixels(lo: Vec2, hi: Vec2, size: ImageSize) -> f64 {
    let extent = (hi - lo).max(Vec2::ZERO) * 0.5;
    f64::from(extent.x) * f64::from(size.width) * f64::from(extent.y) * f64::from(size.height)
}

/// The rectangle, in normalised device coordinates (lowest and highest corner), that
/// box `b`'s corners span under `view_proj`; `None` where the box reaches behind the
/// eye.
pub fn screen_rect(b: &Aabb, view_proj: Mat4) -> Option<(Vec2, Vec2)> {
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    for corner in 0..8 {
        let p = Vec3::new(
            if corner & 1 == 0 { b.min.x } else { b.max.x },
            if corner & 2 == 0 { b.min.y } else { b.max.y },
            if corner & 4 == 0 { b.min.z } else { b.max.z },
        );
        let clip = view_proj * p.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = Vec2::new(clip.x, clip.y) / clip.w;
        lo = lo.min(ndc);
        hi = hi.max(ndc);
    }
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::{Camera, ImageSize};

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

    fn unit_box(x: f32, y: f32) -> Aabb {
        Aabb { min: Vec3::new(x, y, 0.0), max: Vec3::new(x + 1.0, y + 1.0, 1.0) }
    }

    #[test]
    fn boxes_in_front_are_kept_and_behind_or_beside_are_culled() {
        let mut cam = Camera::new(Vec3::new(0.0, -10.0, 2.0), Vec3::new(0.0, 0.0, 0.0), 40.0).unwrap();
        cam.fit_near_plane(Vec3::splat(-100.0), Vec3::splat(100.0));
        let f = Frustum::from_view_proj(cam.view_proj(ImageSize::new(100, 100).unwrap()));
        assert!(f.may_see(&unit_box(-0.5, -0.5)), "looked at");
        assert!(f.may_see(&unit_box(-0.5, 500.0)), "far ahead: no far plane");
        assert!(!f.may_see(&unit_box(-0.5, -20.0)), "behind the eye");
        assert!(!f.may_see(&unit_box(30.0, -5.0)), "off to the side");
        let boxes = [unit_box(-0.5, -0.5), unit_box(-0.5, -20.0), unit_box(-0.5, 2.0), unit_box(-0.5, 3.0)];
        assert_eq!(visible_runs(&f, &boxes), vec![0..1, 2..4]);
    }

    #[test]
    fn a_box_around_the_eye_is_kept() {
        let mut cam = Camera::new(Vec3::new(0.5, 0.5, 0.5), Vec3::new(3.0, 0.5, 0.5), 60.0).unwrap();
        cam.fit_near_plane(Vec3::splat(-10.0), Vec3::splat(10.0));
        let f = Frustum::from_view_proj(cam.view_proj(ImageSize::new(64, 48).unwrap()));
        assert!(f.may_see(&unit_box(0.0, 0.0)));
    }
}
