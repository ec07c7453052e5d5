//! Timing a contender's frames, and the one image metric the bench reports.

use super::contenders::Contender;
use anyhow::{bail, Result};
use protrude::{Camera, Frame};
use protrude_gpu::{FrameTargets, GpuScene, Renderer};
use serde::Serialize;
use std::time::Instant;

/// The times of a contender's timed frames, in milliseconds: the median and the
/// spread as the fastest and slowest frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Timing {
    /// The median (the mean of the middle two for an even count).
    pub median: f64,
    /// The fastest frame.
    pub min: f64,
    /// The slowest frame.
    pub max: f64,
}

impl Timing {
    /// The timing of some samples, `None` if there are none.
    pub fn of(samples: &[f64]) -> Option<Self> {
        if samples.is_empty() {
            return None;
        }
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) };
        Some(Timing { median, min: s[0], max: s[n - 1] })
    }
}

/// The median of some values (the mean of the middle two for an even count), `None`
/// if there are none.
pub fn median(values: &[f64]) -> Option<f64> {
    Timing::of(values).map(|t| t.median)
}

/// Renders `contender` into `targets` once and reads that frame back (for its fetch
/// and iteration counts and its classes), draws `warmup` more frames untimed, then
/// times `frames` frames one at a time: each the render pass's GPU time where the
/// adapter has timestamp queries, else the wall-clock time from submitting the frame
/// to the GPU being idle.
pub fn time_contender(
    renderer: &Renderer,
    targets: &FrameTargets,
    gpu_scene: &GpuScene,
    camera: &Camera,
    contender: &Contender,
    warmup: u32,
    frames: u32,
) -> Result<(Frame, Timing)> {
    let ctx = renderer.context();
    let (method, settings) = (contender.method, &contender.settings);
    renderer.draw(targets, gpu_scene, camera, method, settings)?;
    let frame = renderer.read_back(targets)?;
    for _ in 0..warmup {
        renderer.draw(targets, gpu_scene, camera, method, settings)?;
        ctx.wait_idle()?;
    }
    let mut samples = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        let start = Instant::now();
        renderer.draw(targets, gpu_scene, camera, method, settings)?;
        let gpu = targets.gpu_ms(ctx)?;
        ctx.wait_idle()?;
        samples.push(gpu.unwrap_or_else(|| start.elapsed().as_secs_f64() * 1e3));
    }
    match Timing::of(&samples) {
        Some(t) => Ok((frame, t)),
        None => bail!("no frames were timed (--frames must be at least 1)"),
    }
}

/// The fraction of pixels whose coverage (background, ground or protrusion: walls
/// count as protrusion) differs between `truth` and `frame`, as `compare` reports it.
pub fn coverage_mismatch(truth: &Frame, frame: &Frame) -> Result<f64> {
    if truth.size != frame.size {
        bail!(
            "frames of different sizes: {}x{} and {}x{}",
            truth.size.width,
            truth.size.height,
            frame.size.width,
            frame.size.height
        );
    }
    let differ = truth.class.iter().zip(&frame.class).filter(|(a, b)| a.coverage() != b.coverage()).count();
    Ok(differ as f64 / truth.size.pixels() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_reports_the_median_and_the_extremes() {
        assert_eq!(Timing::of(&[3.0, 1.0, 2.0]), Some(Timing { median: 2.0, min: 1.0, max: 3.0 }));
        assert_eq!(Timing::of(&[4.0, 1.0, 2.0, 3.0]), Some(Timing { median: 2.5, min: 1.0, max: 4.0 }));
        assert_eq!(Timing::of(&[]), None);
    }

    #[test]
    fn coverage_mismatch_counts_walls_as_protrusions() {
        use protrude::{ImageSize, PixelClass};
        let size = ImageSize::new(4, 1).unwrap();
        let mut a = Frame::background(size);
        let mut b = Frame::background(size);
        a.class = vec![PixelClass::Wall, PixelClass::Ground, PixelClass::Background, PixelClass::Protrusion];
        b.class = vec![PixelClass::Protrusion, PixelClass::Ground, PixelClass::Ground, PixelClass::Protrusion];
        assert_eq!(coverage_mismatch(&a, &b).unwrap(), 0.25);
        let c = Frame::background(ImageSize::new(2, 2).unwrap());
        assert!(coverage_mismatch(&a, &c).is_err());
    }
}
