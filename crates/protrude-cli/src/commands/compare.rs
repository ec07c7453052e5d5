//! `protrude compare`: several methods and the exact ground truth from one camera,
//! side by side, with metrics.

use crate::args::{GpuArgs, MarchArgs, SceneArgs, ViewArgs};
use anyhow::{Context, Result};
use clap::Args;
use protrude::{frame::save_png, Frame, Method};
use protrude_truth::{compare, trace, Metrics};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `protrude compare`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    view: ViewArgs,
    #[command(flatten)]
    march: MarchArgs,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Methods to compare, comma separated, or `all`.
    #[arg(long, default_value = "all")]
    methods: String,
    /// Timed renders per method after a warm-up one; the median is reported.
    #[arg(long, default_value_t = 5)]
    repeat: u32,
    /// Where to write the side-by-side image (default: out/compare-<scene>.png).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    json: bool,
}

/// One method's row of the report.
#[derive(Serialize)]
struct MethodReport {
    method: &'static str,
    coverage_mismatch: f64,
    flip_mean: f64,
    hit_error_mean: f64,
    gpu_ms: Option<f64>,
    wall_ms: f64,
}

/// The whole report, as `--json` prints it.
#[derive(Serialize)]
struct Report {
    scene: String,
    size: [u32; 2],
    adapter: String,
    backend: String,
    eye: [f32; 3],
    target: [f32; 3],
    fov_deg: f32,
    height_scale: f32,
    linear_steps: u32,
    binary_steps: u32,
    truth_ms: f64,
    image: String,
    methods: Vec<MethodReport>,
}

/// Runs the command.
pub fn run(args: CompareArgs) -> Result<()> {
    let methods = Method::parse_list(&args.methods)?;
    let scene = args.scene.load()?;
    let size = args.view.size()?;
    let camera = args.view.camera(&scene)?;
    let settings = args.march.settings()?;
    let renderer = args.gpu.renderer()?;
    let gpu_scene = renderer.upload(&scene)?;

    let start = Instant::now();
    let truth = trace(&scene, &camera, size);
    let truth_ms = start.elapsed().as_secs_f64() * 1e3;

    let mut frames = Vec::new();
    let mut rows = Vec::new();
    for &method in &methods {
        let frame = renderer.render(&gpu_scene, &scene, &camera, method, &settings, size)?;
        let mut gpu = Vec::new();
        let mut wall = Vec::new();
        for _ in 0..args.repeat {
            let start = Instant::now();
            let f = renderer.render(&gpu_scene, &scene, &camera, method, &settings, size)?;
            wall.push(start.elapsed().as_secs_f64() * 1e3);
            gpu.extend(f.gpu_ms);
        }
        let metrics: Metrics = compare(&truth, &frame)?;
        rows.push(MethodReport {
            method: method.name(),
            coverage_mismatch: metrics.coverage_mismatch,
            flip_mean: metrics.flip_mean,
            hit_error_mean: metrics.hit_error_mean,
            gpu_ms: median(&mut gpu),
            wall_ms: median(&mut wall).unwrap_or(f64::NAN),
        });
        frames.push(frame);
    }

    let out = args.out.unwrap_or_else(|| PathBuf::from(format!("out/compare-{}.png", scene.name)));
    save_png(&side_by_side(&truth, &frames), &out).with_context(|| "writing the comparison image")?;

    let report = Report {
        scene: scene.name.clone(),
        size: [size.width, size.height],
        adapter: renderer.context().adapter_label.clone(),
        backend: format!("{:?}", renderer.context().backend()).to_lowercase(),
        eye: camera.eye.to_array(),
        target: camera.target.to_array(),
        fov_deg: camera.fov_y_deg,
        height_scale: scene.height_scale(),
        linear_steps: settings.march.linear_steps,
        binary_steps: settings.march.binary_steps,
        truth_ms,
        image: out.display().to_string(),
        methods: rows,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(values[values.len() / 2])
}

/// Colour images in the top row (truth first, then each method in order), class
/// images below them.
fn side_by_side(truth: &Frame, frames: &[Frame]) -> image::RgbaImage {
    let (w, h) = (truth.size.width, truth.size.height);
    let all: Vec<&Frame> = std::iter::once(truth).chain(frames).collect();
    let mut out = image::RgbaImage::new(w * all.len() as u32, h * 2);
    for (i, f) in all.iter().enumerate() {
        image::imageops::replace(&mut out, &f.color_image(), (i as u32 * w) as i64, 0);
        image::imageops::replace(&mut out, &f.class_image(), (i as u32 * w) as i64, h as i64);
    }
    out
}

fn print_table(r: &Report) {
    println!("scene {} at {}x{}, adapter {}", r.scene, r.size[0], r.size[1], r.adapter);
    println!("ground truth traced in {:.1} ms (CPU)", r.truth_ms);
    println!(
        "{:<12} {:>18} {:>10} {:>10} {:>9} {:>9}",
        "method", "coverage_mismatch", "flip_mean", "hit_error", "gpu_ms", "wall_ms"
    );
    for m in &r.methods {
        let gpu = m.gpu_ms.map(|v| format!("{v:.2}")).unwrap_or_else(|| "n/a".into());
        println!(
            "{:<12} {:>18.5} {:>10.4} {:>10.4} {:>9} {:>9.2}",
            m.method, m.coverage_mismatch, m.flip_mean, m.hit_error_mean, gpu, m.wall_ms
        );
    }
    println!("image (truth, then each method; classes below): {}", r.image);
}
