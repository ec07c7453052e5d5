//! The hillshade texture: the terrain coloured by height and slope, lit from the
//! north-west, for scenes without an ortho image.
//!
//! Colour: a hypsometric ramp over the height above the ground (green lowland, tan,
//! brown, grey rock, white summits), taken at the square root of the height fraction
//! so a city's low roofs and a valley's floor do not share one colour. Steep texels
//! (the slope past [`ROCK_SLOPE_DEG`]) blend towards rock grey: walls, cliffs, roof
//! edges. Light: Lambert shading of the surface normal (central differences in metres,
//! so non-square texels shade right) from the cartographic convention's sun, azimuth
//! 315° and 45° up, with an ambient floor so shadowed slopes keep their colour.

use crate::progress::{Progress, Stage};
use protrude::{ColorTexture, Heightfield};

/// The sun's azimuth, degrees clockwise from north.
pub const SUN_AZIMUTH_DEG: f64 = 315.0;
/// The sun's altitude above the horizon, degrees.
pub const SUN_ALTITUDE_DEG: f64 = 45.0;
/// Slopes steeper than this blend fully to rock grey, degrees.
pub const ROCK_SLOPE_DEG: f64 = 50.0;

/// The hypsometric ramp: (height fraction, colour).
const RAMP: [(f64, [f64; 3]); 5] = [
    (0.0, [118.0, 146.0, 96.0]),
    (0.25, [176.0, 170.0, 118.0]),
    (0.5, [160.0, 128.0, 96.0]),
    (0.78, [150.0, 146.0, 142.0]),
    (1.0, [246.0, 246.0, 246.0]),
];
const ROCK: [f64; 3] = [138.0, 134.0, 130.0];

fn ramp(t: f64) -> [f64; 3] {
    let t = t.clamp(0.0, 1.0);
    for pair in RAMP.windows(2) {
        let ((t0, c0), (t1, c1)) = (pair[0], pair[1]);
        if t <= t1 {
            let s = (t - t0) / (t1 - t0);
            return [0, 1, 2].map(|k| c0[k] + (c1[k] - c0[k]) * s);
        }
    }
    RAMP[RAMP.len() - 1].1
}

/// The shading of one texel from its neighbours: the sun and the scale, set up once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shader {
    height_scale_m: f64,
    texel_m: [f64; 2],
    sun: [f64; 3],
    flat_light: f64,
    rock_tan: f64,
}

impl Shader {
    /// The shader of heightfield values times `height_scale_m` metres over texels of
    /// `texel_m` metres (east-west, north-south).
    pub fn new(height_scale_m: f64, texel_m: [f64; 2]) -> Self {
        let (az, alt) = (SUN_AZIMUTH_DEG.to_radians(), SUN_ALTITUDE_DEG.to_radians());
        let sun = [alt.cos() * az.sin(), alt.cos() * az.cos(), alt.sin()];
        Shader { height_scale_m, texel_m, sun, flat_light: sun[2], rock_tan: ROCK_SLOPE_DEG.to_radians().tan() }
    }

    /// The colour of texel `(i, j)` of a `w x h` grid whose value at any texel is
    /// `value(i, j)`. Slopes take central differences, one-sided at the grid's edges.
    pub fn texel(&self, i: usize, j: usize, w: usize, h: usize, value: impl Fn(usize, usize) -> f32) -> [u8; 4] {
        let z = |i: usize, j: usize| value(i, j) as f64 * self.height_scale_m;
        let (il, ir) = (i.saturating_sub(1), (i + 1).min(w - 1));
        let (jn, js) = (j.saturating_sub(1), (j + 1).min(h - 1));
        // Row 0 is north: y grows towards smaller j.
        let dzdx = (z(ir, j) - z(il, j)) / (((ir - il).max(1)) as f64 * self.texel_m[0]);
        let dzdy = (z(i, jn) - z(i, js)) / (((js - jn).max(1)) as f64 * self.texel_m[1]);
        let sun = self.sun;
        let norm = (dzdx * dzdx + dzdy * dzdy + 1.0).sqrt();
        let lambert = ((-dzdx * sun[0] - dzdy * sun[1] + sun[2]) / norm).max(0.0);
        // Flat ground keeps its ramp colour; slopes lighten or darken about it.
        let light = 0.3 + 0.7 * lambert / self.flat_light;
        let t = (value(i, j) as f64).sqrt();
        let steep = ((dzdx * dzdx + dzdy * dzdy).sqrt() / self.rock_tan).clamp(0.0, 1.0);
        let base = ramp(t);
        let c =
            [0, 1, 2].map(|k| ((base[k] * (1.0 - steep) + ROCK[k] * steep) * light).round().clamp(0.0, 255.0) as u8);
        [c[0], c[1], c[2], 255]
    }
}

/// The texture of `heightfield` (values times `height_scale_m` are metres above the
/// ground) with texels of `texel_m` metres (east-west, north-south).
pub fn hillshade(
    heightfield: &Heightfield,
    height_scale_m: f64,
    texel_m: [f64; 2],
    progress: &mut dyn FnMut(Progress),
) -> ColorTexture {
    let (w, h) = (heightfield.width() as usize, heightfield.height() as usize);
    let values = heightfield.values();
    let shader = Shader::new(height_scale_m, texel_m);
    let mut texels = Vec::with_capacity(w * h);
    for j in 0..h {
        for i in 0..w {
            texels.push(shader.texel(i, j, w, h, |i, j| values[j * w + i]));
        }
        if j % 64 == 63 || j + 1 == h {
            progress(Progress { stage: Stage::Hillshade, done: j as u64 + 1, total: h as u64 });
        }
    }
    ColorTexture::new(w as u32, h as u32, texels).expect("the heightfield's size")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::no_progress;

    #[test]
    fn slopes_facing_the_sun_are_lighter_and_flat_ground_keeps_the_ramp() {
        // A ridge along y: its west side faces the north-west sun, its east side does not.
        let hf = Heightfield::from_fn(9, 5, |i, _| 1.0 - (i as f32 - 4.0).abs() / 4.0).unwrap();
        let tex = hillshade(&hf, 8.0, [1.0, 1.0], &mut no_progress);
        let lum = |i: i64, j: i64| tex.texel(i, j).truncate().element_sum();
        assert!(lum(2, 2) > lum(6, 2), "west slope {} vs east slope {}", lum(2, 2), lum(6, 2));
        let flat = Heightfield::flat(3, 3, 0.0).unwrap();
        let t = hillshade(&flat, 1.0, [1.0, 1.0], &mut no_progress);
        assert_eq!(t.texels()[4], [118, 146, 96, 255]);
    }
}
