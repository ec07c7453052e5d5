//! Ground level: which elevation becomes height 0 (the base polygon), and the height
//! scale above it.
//!
//! `--ground auto` puts 0 at the [`GROUND_PERCENTILE`]-th percentile of the elevations
//! (found with a 65 536-bin histogram between the lowest and highest elevation, to within
//! one bin); `--ground METRES` at that elevation. Elevations below it are clamped to 0
//! and counted. The height scale is the range above it, so the highest texel is 1. A
//! 16-bit heightmap then has steps of `range / 65535`: 0.1 m or finer for ranges up to
//! 6553.5 m, which the report states either way.

use crate::options::{Ground, GROUND_PERCENTILE};

/// Bins of the percentile histogram.
const BINS: usize = 1 << 16;

/// The finest step a 16-bit heightmap should keep, metres.
pub const TARGET_STEP_M: f64 = 0.1;

/// Where height 0 was put, and what that did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundLevel {
    /// The elevation at height 0, metres.
    pub ground_m: f64,
    /// The percentile it was taken at (`None`: given by the user).
    pub percentile: Option<f64>,
    /// The range above it: the scene's height scale, metres.
    pub height_scale_m: f64,
    /// Texels below it, clamped to 0.
    pub clamped: u64,
    /// The step of a 16-bit heightmap over the height scale, metres.
    pub step_m: f64,
}

/// The value at percentile `p` (0..=100) of the finite `values`, to within
/// `(max - min) / 65536`; `None` when none is finite.
pub fn percentile(values: &[f32], p: f64) -> Option<f64> {
    let (mut lo, mut hi, mut n) = (f64::MAX, f64::MIN, 0u64);
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v as f64);
        hi = hi.max(v as f64);
        n += 1;
    }
    if n == 0 {
        return None;
    }
    if hi <= lo {
        return Some(lo);
    }
    let width = (hi - lo) / BINS as f64;
    let mut bins = vec![0u64; BINS];
    for &v in values.iter().filter(|v| v.is_finite()) {
        let b = (((v as f64 - lo) / width) as usize).min(BINS - 1);
        bins[b] += 1;
    }
    let rank = ((p.clamp(0.0, 100.0) / 100.0) * (n - 1) as f64).round() as u64;
    let mut seen = 0u64;
    for (b, &c) in bins.iter().enumerate() {
        if seen + c > rank {
            return Some(lo + b as f64 * width);
        }
        seen += c;
    }
    Some(hi)
}

/// Puts height 0 where `ground` says and turns the elevations (metres) into heightfield
/// values in `0..=1`, in place. Every value must be finite (holes filled first).
pub fn normalise(values: &mut [f32], ground: Ground) -> GroundLevel {
    let (ground_m, percentile_used) = match ground {
        Ground::Auto => (percentile(values, GROUND_PERCENTILE).unwrap_or(0.0), Some(GROUND_PERCENTILE)),
        Ground::Metres(m) => (m, None),
    };
    let top = values.iter().copied().fold(f32::MIN, f32::max) as f64;
    let range = top - ground_m;
    // A flat raster (or one all below the ground) still needs a positive height scale.
    let height_scale_m = if range > 1e-6 { range } else { 1.0 };
    let mut clamped = 0u64;
    for v in values.iter_mut() {
        let h = (*v as f64 - ground_m) / height_scale_m;
        if h < 0.0 {
            clamped += 1;
        }
        *v = h.clamp(0.0, 1.0) as f32;
    }
    GroundLevel { ground_m, percentile: percentile_used, height_scale_m, clamped, step_m: height_scale_m / 65535.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_ramp() {
        let v: Vec<f32> = (0..=1000).map(|k| k as f32).collect();
        assert!((percentile(&v, 2.0).unwrap() - 20.0).abs() < 0.05);
        assert_eq!(percentile(&v, 0.0), Some(0.0));
        assert!((percentile(&v, 100.0).unwrap() - 1000.0).abs() < 0.05);
        assert_eq!(percentile(&[f32::NAN, 3.0, 3.0], 50.0), Some(3.0));
        assert_eq!(percentile(&[f32::NAN], 50.0), None);
    }

    #[test]
    fn ground_at_the_percentile_clamps_what_lies_below() {
        // 98 texels of ground at 100 m, one pit at 90 m, one tower at 150 m.
        let mut v = vec![100.0f32; 100];
        v[0] = 90.0;
        v[99] = 150.0;
        let g = normalise(&mut v, Ground::Auto);
        assert!((g.ground_m - 100.0).abs() < 1e-3, "{g:?}");
        assert!((g.height_scale_m - 50.0).abs() < 1e-3);
        assert_eq!(g.clamped, 1);
        assert_eq!(v[0], 0.0);
        assert!(v[1].abs() < 1e-4 && (v[99] - 1.0).abs() < 1e-6);
        assert!(g.step_m < TARGET_STEP_M);
        let mut flat = vec![5.0f32; 4];
        let g = normalise(&mut flat, Ground::Metres(10.0));
        assert_eq!((g.height_scale_m, g.clamped), (1.0, 4));
        assert!(flat.iter().all(|&x| x == 0.0));
    }
}
