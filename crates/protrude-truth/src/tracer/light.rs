//! Light on the exact surface: a hit's face normal and its shadow ray toward the sun,
//! through the same walk ([`protrude::light`] has the shading rule).

use super::{Grid, Heights, Hit};
use glam::{DVec2, DVec3};
use protrude::PixelClass;

impl<H: Heights + ?Sized> Grid<'_, H> {
    /// The unit world face normal at a hit of the ray along `dir`: a wall's faces back
    /// along the axis it was crossed in (`across_x`: a boundary of constant x), the
    /// base polygon's underside (seen from below) down, every top up.
    pub(super) fn normal(&self, h: &Hit, dir: DVec3, across_x: bool) -> DVec3 {
        match h.class {
            PixelClass::Wall if across_x => DVec3::new(-dir.x.signum(), 0.0, 0.0),
            PixelClass::Wall => DVec3::new(0.0, -dir.y.signum(), 0.0),
            _ if h.point.z == 0.0 && dir.z > 0.0 => DVec3::NEG_Z,
            _ => DVec3::Z,
        }
    }

    /// Whether the shadow ray of hit `h` of the ray along `dir` (face normal `normal`)
    /// toward the unit sun direction `sun` meets a column. It starts a small offset off
    /// the surface, as the GPU's does ([`protrude::light::SHADOW_OFFSET_TEXELS`] across,
    /// [`protrude::light::SHADOW_OFFSET_HEIGHT`] up): out of a wall and up; from a top,
    /// up, inside the column hit (the texel the ray moves into), from the column's top
    /// where the point is on the side of a step too low to be a wall (roof roughness
    /// counts as the roof). One that leaves the volume reaches the sun.
    pub(super) fn shadowed(&self, h: &Hit, dir: DVec3, normal: DVec3, sun: DVec3) -> bool {
        let across = protrude::light::SHADOW_OFFSET_TEXELS as f64 / self.k;
        let up = protrude::light::SHADOW_OFFSET_HEIGHT as f64 * self.scale;
        let mut start = h.point + DVec3::new(normal.x * across.x, normal.y * across.y, up);
        if h.class != PixelClass::Wall && normal.z > 0.0 {
            // The texel the point belongs to, in grid coordinates, and its column.
            let g = DVec2::new((h.point.x - self.x0) * self.k.x, (self.y1 - h.point.y) * self.k.y);
            let inside = g + DVec2::new(dir.x * self.k.x, -dir.y * self.k.y).normalize_or_zero() * 1e-7;
            let (i, j) = (inside.x.floor() as i64, inside.y.floor() as i64);
            let hc = self.height(i, j);
            if hc.is_finite() {
                let off = protrude::light::SHADOW_OFFSET_TEXELS as f64;
                let gx = g.x.clamp(i as f64 + off, (i + 1) as f64 - off);
                let gy = g.y.clamp(j as f64 + off, (j + 1) as f64 - off);
                start = DVec3::new(self.x0 + gx / self.k.x, self.y1 - gy / self.k.y, h.point.z.max(hc) + up);
            }
        }
        self.trace(start, sun).is_some()
    }

    /// Whether the ray from `point` (anywhere: on a model, beyond the base polygon)
    /// toward the unit sun direction `sun` meets a column, starting
    /// [`protrude::light::SHADOW_OFFSET_HEIGHT`] up, as the GPU's model shadows do.
    pub(super) fn shadowed_from(&self, point: DVec3, sun: DVec3) -> bool {
        let up = protrude::light::SHADOW_OFFSET_HEIGHT as f64 * self.scale;
        self.trace(point + DVec3::new(0.0, 0.0, up), sun).is_some()
    }
}
