//! Displacement overflow (paper §3.2): which border edges a view overflows, and how
//! far the polygon must grow to catch every overflowing ray.
//!
//! A protrusion near a border edge that the view looks toward can rise above the line
//! from the eye to that edge: no polygon pixel is left whose ray would reach it
//! (Fig. 7, 8). Both remedies need the same per-frame decision, made here on the CPU
//! (it is per-view, not per-pixel work).

use crate::camera::Camera;
use crate::scene::BaseQuad;
use glam::{Vec2, Vec3};

/// A border edge of the base quad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Edge {
    /// The edge at `x = min.x` (the `-x` side).
    MinX = 0,
    /// The edge at `x = max.x`.
    MaxX = 1,
    /// The edge at `y = min.y`.
    MinY = 2,
    /// The edge at `y = max.y`.
    MaxY = 3,
}

impl Edge {
    /// All four, in bit order.
    pub const ALL: [Edge; 4] = [Edge::MinX, Edge::MaxX, Edge::MinY, Edge::MaxY];

    /// The edge's bit in an edge mask (bit `self as u32`).
    pub fn bit(self) -> u32 {
        1 << self as u32
    }
}

/// The border edges that get an auxiliary face for this view (§3.2.2, Fig. 12), as a
/// bit mask of [`Edge::bit`].
///
/// The paper picks the (at most two) edges the view direction's horizontal component
/// points toward. We pick every edge whose plane has the eye on its inner side: a ray
/// can only leave the volume through a face it reaches from inside. For an eye outside
/// the polygon's footprint, the paper's views, that is exactly the paper's two edges
/// (one across x, one across y, those the view points toward). An eye above the
/// polygon itself gets faces on every side, since a wide field of view can then see
/// overflow on opposite borders at once.
pub fn aux_face_edges(base: &BaseQuad, camera: &Camera) -> u32 {
    let e = camera.eye;
    let mut mask = 0;
    if e.x > base.min.x {
        mask |= Edge::MinX.bit();
    }
    if e.x < base.max.x {
        mask |= Edge::MaxX.bit();
    }
    if e.y > base.min.y {
        mask |= Edge::MinY.bit();
    }
    if e.y < base.max.y {
        mask |= Edge::MaxY.bit();
    }
    mask
}

/// The largest enlargement accepted for the extended surface, in multiples of the
/// quad's larger side. Grazing views want more (the extension grows without bound as
/// the view flattens, which is why the paper rejects this remedy); past this the
/// texture is so stretched that nothing would be gained.
pub const MAX_EXTENSION: f32 = 16.0;

/// The polygon of the extended-surface remedy (§3.2.1, Fig. 9): the base quad grown
/// toward each edge the view overflows, until the ray through that edge's top corners
/// lands on it, `top` being the volume's world height. Returns the base quad
/// unchanged when nothing overflows.
pub fn extended_quad(base: BaseQuad, top: f32, camera: &Camera) -> BaseQuad {
    let limit = MAX_EXTENSION * base.size().max_element();
    let eye = camera.eye;
    // How far past the border the ray from the eye through the point `p` (on the
    // border, at the top of the volume) lands on z = 0.
    let reach = |p: Vec3| -> Vec2 {
        let d = p - eye;
        if d.z >= -1e-6 {
            return Vec2::splat(limit);
        }
        let t = -p.z / d.z;
        (d.truncate() * t).abs().min(Vec2::splat(limit))
    };
    let mask = aux_face_edges(&base, camera);
    let (mut min, mut max) = (base.min, base.max);
    let corners = [
        Vec3::new(base.min.x, base.min.y, top),
        Vec3::new(base.max.x, base.min.y, top),
        Vec3::new(base.min.x, base.max.y, top),
        Vec3::new(base.max.x, base.max.y, top),
    ];
    for c in corners {
        let r = reach(c);
        if mask & Edge::MinX.bit() != 0 && c.x == base.min.x {
            min.x = min.x.min(base.min.x - r.x);
        }
        if mask & Edge::MaxX.bit() != 0 && c.x == base.max.x {
            max.x = max.x.max(base.max.x + r.x);
        }
        if mask & Edge::MinY.bit() != 0 && c.y == base.min.y {
            min.y = min.y.min(base.min.y - r.y);
        }
        if mask & Edge::MaxY.bit() != 0 && c.y == base.max.y {
            max.y = max.y.max(base.max.y + r.y);
        }
    }
    BaseQuad { min, max }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(eye: Vec3) -> Camera {
        Camera::new(eye, Vec3::ZERO, 45.0).unwrap()
    }

    #[test]
    fn each_view_quadrant_gets_the_two_edges_it_looks_toward() {
        let q = BaseQuad::UNIT;
        // Eye in the (-x, -y) quadrant looks toward +x, +y.
        assert_eq!(aux_face_edges(&q, &cam(Vec3::new(-3.0, -3.0, 2.0))), Edge::MaxX.bit() | Edge::MaxY.bit());
        assert_eq!(aux_face_edges(&q, &cam(Vec3::new(3.0, -3.0, 2.0))), Edge::MinX.bit() | Edge::MaxY.bit());
        assert_eq!(aux_face_edges(&q, &cam(Vec3::new(3.0, 3.0, 2.0))), Edge::MinX.bit() | Edge::MinY.bit());
        assert_eq!(aux_face_edges(&q, &cam(Vec3::new(-3.0, 3.0, 2.0))), Edge::MaxX.bit() | Edge::MinY.bit());
    }

    #[test]
    fn an_eye_over_the_polygon_faces_every_side_and_along_an_axis_three() {
        let q = BaseQuad::UNIT;
        assert_eq!(aux_face_edges(&q, &cam(Vec3::new(0.2, 0.1, 3.0))), 0b1111);
        // Looking along +y from in front of the polygon, centred in x.
        assert_eq!(
            aux_face_edges(&q, &cam(Vec3::new(0.0, -3.0, 1.0))),
            Edge::MinX.bit() | Edge::MaxX.bit() | Edge::MaxY.bit()
        );
    }

    #[test]
    fn the_extension_grows_as_the_view_grazes() {
        let scene = crate::builtin::box_scene(0.5).unwrap();
        let top = scene.bounds().1.z;
        let steep = extended_quad(scene.base, top, &cam(Vec3::new(0.0, -3.0, 3.0)));
        let grazing = extended_quad(scene.base, top, &cam(Vec3::new(0.0, -3.0, 0.8)));
        assert_eq!(steep.min.y, -1.0, "no growth toward the near edge");
        assert!(steep.max.y > 1.0 && grazing.max.y > steep.max.y + 0.5, "{steep:?} {grazing:?}");
        // An eye below the top of the volume: the extension hits its cap.
        let low = extended_quad(scene.base, top, &cam(Vec3::new(0.0, -3.0, 0.3)));
        assert_eq!(low.max.y, 1.0 + MAX_EXTENSION * 2.0);
    }
}
