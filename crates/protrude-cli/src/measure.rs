//! Rendering a method on the GPU and measuring it against the ground truth with
//! [`protrude_truth::measure`] (for `compare` and `figures`), and how the reports
//! print.

use anyhow::Result;
use protrude::{Camera, Frame, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::{FrameTargets, GpuScene, Renderer, StreamFrame, TileStream};
use protrude_truth::measure::Subject;
pub use protrude_truth::measure::{MethodReport, Truth};

/// Renders `method` with `renderer` once for the image and `repeat` more times for
/// the timing, into one set of targets, and measures the image against the truth
/// ([`protrude_truth::measure::measure`]).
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
    let subject = Subject { scene, camera, method, truth, iteration_cap: gpu_scene.iteration_cap() };
    protrude_truth::measure::measure(&subject, repeat, || -> Result<Frame> {
        renderer.draw(&targets, gpu_scene, camera, method, settings)?;
        Ok(renderer.read_back(&targets)?)
    })
}

/// An optional figure with `digits` decimals, or "-" where there is none.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|v| format!("{v:.digits$}")).unwrap_or_else(|| "-".into())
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

/// One line on a streamed frame: the tiles drawn per level, those drawn from an
/// ancestor, the cache's use and bytes, and what loading cost.
pub fn stream_line(stream: &TileStream, r: &StreamFrame) -> String {
    let levels: Vec<String> =
        r.tiles_drawn.iter().enumerate().filter(|(_, n)| **n > 0).map(|(l, n)| format!("{n} at level {l}")).collect();
    let ancestors = if r.from_ancestor > 0 { format!(", {} from an ancestor", r.from_ancestor) } else { String::new() };
    format!(
        "streamed: tiles drawn {}{ancestors}; {} loaded in {:.0} ms; {} of {} cache slots resident, {:.1} MiB on the GPU \
         (cache {} MiB)",
        levels.join(", "),
        r.tiles_loaded,
        r.load_ms,
        r.resident,
        stream.slots(),
        r.gpu_bytes as f64 / f64::from(1 << 20),
        stream.options().cache_bytes >> 20
    )
}
