//! Sunlight: the sun's direction, whether a frame is lit, and the one shading rule
//! every renderer applies (issue 11).
//!
//! A lit pixel's colour is its albedo times the light it receives: the sun's, by
//! Lambert's cosine law from the face normal (roofs and ground up, walls along x or
//! y), where the point sees the sun (its shadow ray toward the sun leaves the volume
//! without meeting a column); and an ambient term, the sky's light (more on faces
//! that look up) plus a little warm light bounced off the ground (more on walls).
//! Pixels that show nothing show the sky: a gradient from a pale horizon to a deeper
//! blue zenith, with a warm glow around the sun.
//!
//! [`shade`] and [`sky`] are the CPU definitions; the GPU's twins are `shade` and
//! `sky` in `protrude-gpu`'s `shaders/shared/common.wgsl` (keep the constants here
//! and there in sync). Both work on the stored 8-bit values as numbers in `0..=1`,
//! as the unlit colours do.

use crate::error::{Error, Result};
use glam::Vec3;

/// The sun's colour times its strength: a warm afternoon sun.
pub const SUN_COLOR: [f32; 3] = [0.95, 0.86, 0.7];
/// The sky's ambient light on a face looking straight up.
pub const SKY_AMBIENT: [f32; 3] = [0.4, 0.46, 0.56];
/// The light bounced off the ground onto a wall (half of it on a face looking up).
pub const BOUNCE_AMBIENT: [f32; 3] = [0.12, 0.1, 0.08];
/// The sky's colour at the horizon.
pub const SKY_HORIZON: [f32; 3] = [0.78, 0.85, 0.93];
/// The sky's colour at the zenith.
pub const SKY_ZENITH: [f32; 3] = [0.25, 0.45, 0.80];
/// The colour of the haze far below the horizon (rays that miss the scene downward).
pub const SKY_BELOW: [f32; 3] = [0.7, 0.78, 0.86];
/// The warm glow around the sun's disc in the sky.
pub const SUN_GLOW: [f32; 3] = [0.45, 0.35, 0.15];

/// How far off the surface a shadow ray starts across a wall (into the street), in
/// texels of the heightmap. Keep in sync with `shaders/shared/shadow.wgsl`.
pub const SHADOW_OFFSET_TEXELS: f32 = 2e-3;
/// How far up off the surface a shadow ray starts, in heightmap units (a top's, and a
/// wall's, so one at a wall's foot clears the ground). Keep in sync with
/// `shaders/shared/shadow.wgsl`.
pub const SHADOW_OFFSET_HEIGHT: f32 = 1e-4;

/// The sun's position in the sky, in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Clockwise from north (+y): 90 is east (+x), 180 south, 270 west.
    pub azimuth: f32,
    /// Above the horizon, in `(0, 90]`.
    pub elevation: f32,
}

impl Sun {
    /// A mid-afternoon sun in the south-west, 35 degrees up: long enough shadows to
    /// read the streets, walls facing south and west lit, the others in shade.
    pub const AFTERNOON: Sun = Sun { azimuth: 225.0, elevation: 35.0 };

    /// A sun at `azimuth` and `elevation` degrees. Fails unless both are finite and
    /// the sun stands above the horizon (`0 < elevation <= 90`).
    pub fn new(azimuth: f32, elevation: f32) -> Result<Self> {
        let value = format!("{azimuth},{elevation}");
        if !(azimuth.is_finite() && elevation.is_finite()) {
            return Err(Error::invalid("sun", value, "azimuth and elevation must be finite numbers of degrees"));
        }
        if elevation <= 0.0 || elevation > 90.0 {
            return Err(Error::invalid(
                "sun",
                value,
                "the elevation must be above the horizon: more than 0 and at most 90 degrees",
            ));
        }
        Ok(Sun { azimuth: azimuth.rem_euclid(360.0), elevation })
    }

    /// Parses `AZIMUTH,ELEVATION` in degrees, e.g. `225,35`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || Error::invalid("sun", text, "expected AZIMUTH,ELEVATION in degrees, e.g. 225,35");
        let (a, e) = text.split_once(',').ok_or_else(bad)?;
        let a = a.trim().parse::<f32>().map_err(|_| bad())?;
        let e = e.trim().parse::<f32>().map_err(|_| bad())?;
        // Out of range: the reason, with the value as the user wrote it.
        Self::new(a, e).map_err(|err| match err {
            Error::InvalidValue { reason, .. } => Error::invalid("sun", text, reason),
            other => other,
        })
    }

    /// The unit world direction toward the sun (z up, y north).
    pub fn direction(&self) -> Vec3 {
        let (a, e) = (self.azimuth.to_radians(), self.elevation.to_radians());
        Vec3::new(a.sin() * e.cos(), a.cos() * e.cos(), e.sin()).normalize()
    }
}

impl Default for Sun {
    fn default() -> Self {
        Sun::AFTERNOON
    }
}

/// How a frame is lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Lit (sun, ambient, shadows, sky) or unlit (the texture's colour on black, the
    /// geometry measurements' image, unchanged bit for bit).
    pub lit: bool,
    /// The sun, when lit.
    pub sun: Sun,
    /// Cast shadows, when lit (off: every face toward the sun is in sunlight).
    pub shadows: bool,
}

impl Lighting {
    /// Unlit, as every frame was before lighting: the default.
    pub const UNLIT: Lighting = Lighting { lit: false, sun: Sun::AFTERNOON, shadows: true };

    /// Lit by `sun`, with shadows.
    pub fn lit(sun: Sun) -> Self {
        Lighting { lit: true, sun, shadows: true }
    }
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting::UNLIT
    }
}

fn v(c: [f32; 3]) -> Vec3 {
    Vec3::from_array(c)
}

/// The lit colour of a surface point of colour `albedo` (in `0..=1`) with unit face
/// normal `normal`, `in_sun` when its shadow ray reaches the sun. Keep in sync with
/// `shade` in `shaders/shared/common.wgsl`.
pub fn shade(albedo: Vec3, normal: Vec3, in_sun: bool, sun: Vec3) -> Vec3 {
    let cosine = if in_sun { normal.dot(sun).max(0.0) } else { 0.0 };
    let up = 0.5 + 0.5 * normal.z;
    let light = v(SUN_COLOR) * cosine + v(SKY_AMBIENT) * up + v(BOUNCE_AMBIENT) * (1.5 - up);
    (albedo * light).clamp(Vec3::ZERO, Vec3::ONE)
}

/// Whether a point with face normal `normal` can receive the sun at all (its face
/// turns toward it); a face turned away is in its own shadow, without a shadow ray.
pub fn faces_sun(normal: Vec3, sun: Vec3) -> bool {
    normal.dot(sun) > 0.0
}

/// The sky's colour seen along the unit direction `dir`. Keep in sync with `sky` in
/// `shaders/shared/common.wgsl`.
pub fn sky(dir: Vec3, sun: Vec3) -> Vec3 {
    let base = if dir.z >= 0.0 {
        v(SKY_HORIZON).lerp(v(SKY_ZENITH), dir.z.min(1.0).sqrt())
    } else {
        v(SKY_HORIZON).lerp(v(SKY_BELOW), (-dir.z * 3.0).min(1.0))
    };
    let glow = (0..5).fold(dir.dot(sun).max(0.0), |g, _| g * g);
    (base + v(SUN_GLOW) * glow).clamp(Vec3::ZERO, Vec3::ONE)
}

/// A colour in `0..=1` as RGBA8, alpha 255, rounded as the GPU's unorm targets do.
pub fn to_rgba8(c: Vec3) -> [u8; 4] {
    let q = |x: f32| (x * 255.0).round().clamp(0.0, 255.0) as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_follow_the_compass() {
        let north = Sun::new(0.0, 45.0).unwrap().direction();
        assert!(north.y > 0.7 && north.x.abs() < 1e-6 && (north.z - north.y).abs() < 1e-6);
        let east = Sun::new(90.0, 10.0).unwrap().direction();
        assert!(east.x > 0.9 && east.y.abs() < 1e-6);
        let zenith = Sun::new(0.0, 90.0).unwrap().direction();
        assert!((zenith.z - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_suns_are_refused() {
        for text in ["225", "a,30", "225,0", "225,-5", "225,91", "nan,30", "225,inf", ""] {
            assert!(Sun::parse(text).is_err(), "{text}");
        }
        assert_eq!(Sun::parse(" 225 , 35 ").unwrap(), Sun::AFTERNOON);
        assert_eq!(Sun::parse("-90,20").unwrap().azimuth, 270.0);
    }

    #[test]
    fn shade_orders_sun_shade_and_turned_away() {
        let sun = Sun::AFTERNOON.direction();
        let white = Vec3::splat(0.8);
        let roof_sun = shade(white, Vec3::Z, true, sun);
        let roof_shade = shade(white, Vec3::Z, false, sun);
        let wall_away = shade(white, Vec3::Y, true, sun);
        assert!(roof_sun.x > roof_shade.x && roof_shade.x > 0.2);
        assert!(!faces_sun(Vec3::Y, sun) && faces_sun(-Vec3::Y, sun));
        assert!(wall_away.x > 0.15 && wall_away.x < roof_shade.x + 0.05);
    }
}
