//! Rendering a method and measuring it against the ground truth: the one routine
//! behind `compare` and `figures`.

use anyhow::Result;
use protrude::facade::facade_atlas;
use protrude::{Camera, Frame, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::{FrameTargets, GpuScene, Renderer};
use protrude_truth::{compare, overflow_recall, trace_with, wall_flip_mean, TraceOptions};
use serde::Serialize;
use std::time::Instant;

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
        let start = Instant::now();
        let plain =
            trace_with(scene, camera, size, &TraceOptions { light: settings.light, samples, ..Default::default() });
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let facades = trace_with(
            scene,
            camera,
            size,
            &TraceOptions {
                facades: Some((facade_atlas(), settings.steep.facade_panel)),
                light: settings.light,
                samples,
            },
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
        let facades = method.detects_walls().then(|| (facade_atlas(), settings.steep.facade_panel));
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

/// Renders `method` once for the image and `repeat` more times for the timing, and
/// measures the image against the truth.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    renderer: &Renderer,
    gpu_scene: &GpuScene,
    scene: &Scene,
    camera: &Camera,
    method: Method,
    settings: &RenderSettings,
    size: ImageSize,
    repeat: u32,
    truth: &Truth,
) -> Result<(Frame, MethodReport)> {
    // One set of targets for the image and every timed render.
    let targets = FrameTargets::new(renderer.context(), size);
    let render = || -> Result<Frame> {
        renderer.draw(&targets, gpu_scene, camera, method, settings)?;
        Ok(renderer.read_back(&targets)?)
    };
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
        gpu_ms: median(&mut gpu).or(frame.gpu_ms),
        wall_ms: median(&mut wall).unwrap_or(f64::NAN),
        fetches_per_pixel: frame.mean_fetches(),
        iterations_mean: frame.iteration_stats().map(|s| s.0),
        iterations_max: frame.iteration_stats().map(|s| s.1),
        shadow_mismatch: m.shadow_mismatch,
        shadow_pixels: m.shadow_pixels,
        capped: if method == Method::ProtrudedExact { frame.pixels_at_cap(gpu_scene.iteration_cap()) } else { 0 },
    };
    Ok((frame, report))
}

/// An optional figure with `digits` decimals, or "-" where there is none.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|v| format!("{v:.digits$}")).unwrap_or_else(|| "-".into())
}

/// The median of some values, if any.
pub fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(values[values.len() / 2])
}

/// Frames side by side: colour images in the top row, class images below.
pub fn side_by_side(frames: &[&Frame]) -> image::RgbaImage {
    let (w, h) = (frames[0].size.width, frames[0].size.height);
    let mut out = image::RgbaImage::new(w * frames.len() as u32, h * 2);
    for (i, f) in frames.iter().enumerate() {
        image::imageops::replace(&mut out, &f.color_image(), (i as u32 * w) as i64, 0);
        image::imageops::replace(&mut out, &f.class_image(), (i as u32 * w) as i64, h as i64);
    }
    out
}
