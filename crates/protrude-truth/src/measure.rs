//! Measuring a method against the ground truth: the one routine behind `protrude
//! compare`, `protrude figures`, `protrude bench` and the GPU tests.
//!
//! - [`Truth`]: the exact reference of a view in both colourings (walls with the
//!   colour texture, and with the facade atlas for the methods that detect walls), and
//!   [`with_facades`], the truth with facades on its own;
//! - [`measure`]: one method's frame, rendered by a closure (this crate draws nothing on
//!   a GPU), timed and held to the truth: a [`MethodReport`];
//! - [`Timing`] and [`median`]: the one median (the mean of the middle two for an even
//!   count) every reported time is;
//! - [`coverage_mismatch`](crate::metrics::coverage_mismatch): the coverage metric alone,
//!   for the benchmarks.

use crate::metrics::{compare, overflow_recall, wall_flip_mean, MetricsError};
use crate::tracer::{trace_surface, trace_with, Surface, TraceOptions};
use protrude::facade::facade_atlas;
use protrude::{Camera, Frame, ImageSize, Lighting, Method, RenderSettings, Scene, SteepSettings};
use serde::Serialize;
use std::time::Instant;

/// The facade atlas and default panel the methods that detect walls paint walls with,
/// at `steep`'s panel size: what [`TraceOptions::facades`] takes to match them.
pub fn facades(steep: &SteepSettings) -> (protrude::ColorTexture, glam::Vec2) {
    (facade_atlas(), steep.facade_panel)
}

/// The truth with walls painted with the facades at the default panel size, as the
/// methods that detect walls paint them, `light` and `samples x samples` rays per
/// pixel (see [`TraceOptions`]).
pub fn with_facades(scene: &Scene, camera: &Camera, size: ImageSize, light: Lighting, samples: u32) -> Frame {
    let facades = Some(facades(&SteepSettings::default()));
    trace_with(scene, camera, size, &TraceOptions { facades, light, samples })
}

/// The ground truth of one view, in both colourings: walls painted with the colour
/// texture (what every method but `protruded-steep` is meant to show) and with the
/// facade atlas (what `protruded-steep` is meant to show).
pub struct Truth {
    /// Walls with the colour texture.
    pub plain: Frame,
    /// Walls with the facades.
    pub facades: Frame,
    /// CPU time of the plain trace, in milliseconds.
    pub ms: f64,
}

impl Truth {
    /// Traces both, with `samples x samples` rays per pixel averaged for the colour
    /// (1: one ray through the centre; see [`TraceOptions::samples`]).
    pub fn trace(scene: &Scene, camera: &Camera, size: ImageSize, settings: &RenderSettings, samples: u32) -> Self {
        Self::trace_surface(scene, camera, size, settings, samples)
    }

    /// [`Truth::trace`] of any [`Surface`]: a scene, or a tileset's level 0 read a tile
    /// at a time ([`crate::TilesetSurface`]): the full-resolution truth of a tileset
    /// however it is drawn.
    pub fn trace_surface<S: Surface>(
        scene: &S,
        camera: &Camera,
        size: ImageSize,
        settings: &RenderSettings,
        samples: u32,
    ) -> Self {
        let start = Instant::now();
        let plain =
            trace_surface(scene, camera, size, &TraceOptions { light: settings.light, samples, ..Default::default() });
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let facades = trace_surface(
            scene,
            camera,
            size,
            &TraceOptions { facades: Some(facades(&settings.steep)), light: settings.light, samples },
        );
        Truth { plain, facades, ms }
    }

    /// The exact CPU tracer's image of what `method` is meant to show (walls with
    /// facades for the methods that detect walls): what `--backend cpu` draws.
    pub fn trace_for(
        scene: &Scene,
        camera: &Camera,
        size: ImageSize,
        method: Method,
        settings: &RenderSettings,
    ) -> Frame {
        let facades = method.detects_walls().then(|| facades(&settings.steep));
        trace_with(scene, camera, size, &TraceOptions { facades, light: settings.light, ..Default::default() })
    }

    /// The reference a method is measured against.
    pub fn for_method(&self, method: Method) -> &Frame {
        if method.detects_walls() {
            &self.facades
        } else {
            &self.plain
        }
    }
}

/// One method's measurements.
#[derive(Clone, Debug, Serialize)]
pub struct MethodReport {
    /// The method's name.
    pub method: &'static str,
    /// Pixels compared: those the coverage mismatch and the FLIP mean are over.
    pub pixels: usize,
    /// Fraction of pixels whose class differs from the truth.
    pub coverage_mismatch: f64,
    /// Mean FLIP error of the colour against the truth.
    pub flip_mean: f64,
    /// Mean relative error of the distance to the point shown; `None` (null in
    /// JSON) where no pixel shows something in both the truth and the method.
    pub hit_error_mean: Option<f64>,
    /// The pixels the hit error is over.
    pub hit_error_pixels: usize,
    /// Wall detection accuracy, for methods that detect walls; `None` for the
    /// others and where no pixel shows a protrusion in both.
    pub wall_accuracy: Option<f64>,
    /// The pixels the wall accuracy is over (0 for methods that detect no walls).
    pub wall_pixels: usize,
    /// Mean FLIP error over the truth's wall pixels, against the truth with facades:
    /// how well steep faces are drawn (paper §4).
    pub wall_flip: f64,
    /// Of the truth's protrusion pixels beyond the border (overflow, §3.2), the
    /// fraction the method shows: the silhouette at the border. `None` where the
    /// view overflows nowhere.
    pub silhouette: Option<f64>,
    /// Median GPU time of the render pass, where timestamps exist.
    pub gpu_ms: Option<f64>,
    /// Median wall-clock time of a whole render with readback.
    pub wall_ms: f64,
    /// Mean texture reads per covered pixel, counted by the shaders.
    pub fetches_per_pixel: Option<f64>,
    /// Mean search iterations per covered pixel (linear and binary steps, sphere
    /// tracing steps, or traversal steps), counted by the shaders.
    pub iterations_mean: Option<f64>,
    /// The most search iterations any pixel made.
    pub iterations_max: Option<u32>,
    /// Of a lit frame: the fraction of the visible pixels (those of
    /// `shadow_pixels`) whose lit/shadow state differs from the truth's; `None` unlit.
    pub shadow_mismatch: Option<f64>,
    /// The pixels `shadow_mismatch` is over: visible in the frame and the truth.
    pub shadow_pixels: usize,
    /// Pixels of `protruded-exact` that reached the traversal's safety cap (0 for a
    /// correct walk; reported, never hidden).
    pub capped: usize,
}

/// What [`measure`] measures: a method's view, and how it is drawn.
pub struct Subject<'a> {
    /// The scene drawn.
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a Camera,
    /// The method drawn.
    pub method: Method,
    /// The truth of the view.
    pub truth: &'a Truth,
    /// The traversal's safety cap of `protruded-exact` on the scene as drawn (its
    /// pixels that reach it are [`MethodReport::capped`]).
    pub iteration_cap: u32,
}

/// Draws `subject.method` once with `render` for the image and `repeat` more times for
/// the timing (each render's wall-clock time, and its GPU time where the frame has
/// one, the medians reported), and measures the image against the truth.
pub fn measure<E: From<MetricsError>>(
    subject: &Subject,
    repeat: u32,
    mut render: impl FnMut() -> Result<Frame, E>,
) -> Result<(Frame, MethodReport), E> {
    let Subject { scene, camera, method, truth, iteration_cap } = *subject;
    let frame = render()?;
    let mut gpu = Vec::new();
    let mut wall = Vec::new();
    for _ in 0..repeat {
        let start = Instant::now();
        let f = render()?;
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        gpu.extend(f.gpu_ms);
    }
    let m = compare(truth.for_method(method), &frame)?;
    let report = MethodReport {
        method: method.name(),
        pixels: m.pixels,
        coverage_mismatch: m.coverage_mismatch,
        flip_mean: m.flip_mean,
        hit_error_mean: m.hit_error.value,
        hit_error_pixels: m.hit_error.pixels,
        wall_accuracy: m.walls.value.filter(|_| method.detects_walls()),
        wall_pixels: if method.detects_walls() { m.walls.pixels } else { 0 },
        wall_flip: wall_flip_mean(&truth.facades, &frame)?,
        silhouette: overflow_recall(scene, camera, &truth.plain, &frame)?,
        gpu_ms: median(&gpu).or(frame.gpu_ms),
        wall_ms: median(&wall).unwrap_or(f64::NAN),
        fetches_per_pixel: frame.mean_fetches(),
        iterations_mean: frame.iteration_stats().map(|s| s.0),
        iterations_max: frame.iteration_stats().map(|s| s.1),
        shadow_mismatch: m.shadow_mismatch,
        shadow_pixels: m.shadow_pixels,
        capped: if method == Method::ProtrudedExact { frame.pixels_at_cap(iteration_cap) } else { 0 },
    };
    Ok((frame, report))
}

/// The times of some timed frames, in milliseconds: the median and the spread as the
/// fastest and slowest frame.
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

/// The median of some values: the middle one of an odd count, the mean of the middle
/// two of an even count; `None` if there are none. The one median of every report
/// (`compare`, `figures`, `bench`).
pub fn median(values: &[f64]) -> Option<f64> {
    Timing::of(values).map(|t| t.median)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_reports_the_median_and_the_extremes() {
        assert_eq!(Timing::of(&[3.0, 1.0, 2.0]), Some(Timing { median: 2.0, min: 1.0, max: 3.0 }));
        assert_eq!(Timing::of(&[4.0, 1.0, 2.0, 3.0]), Some(Timing { median: 2.5, min: 1.0, max: 4.0 }));
        assert_eq!(Timing::of(&[]), None);
        assert_eq!(median(&[5.0, 1.0, 4.0, 2.0]), Some(3.0));
        assert_eq!(median(&[]), None);
    }
}
