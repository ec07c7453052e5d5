//! `protrude compare`: several methods and the exact ground truth from one camera,
//! side by side, with metrics.

use crate::args::{DrawArgs, Prepared};
use crate::measure::{measure, opt, side_by_side, stream_line, MethodReport, Truth};
use anyhow::{Context, Result};
use clap::Args;
use protrude::tileset::Archive;
use protrude::{frame::save_png_attributed, Method};
use protrude_gpu::{StreamFrame, TileStream};
use protrude_truth::TilesetSurface;
use serde::Serialize;
use std::path::PathBuf;

/// Options of `protrude compare`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    draw: DrawArgs,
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
    /// Rays per pixel of the ground truth along each axis, 1 to 16: each truth pixel's
    /// colour is the mean of N x N stratified rays (a supersampled reference for the
    /// filtered texture lookups); its class, hit and shadow stay the centre ray's.
    #[arg(long, default_value_t = 1)]
    truth_samples: u32,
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
    /// Lit or unlit, and the sun (azimuth, elevation in degrees) and shadows when lit.
    light: &'static str,
    sun: [f32; 2],
    shadows: bool,
    truth_ms: f64,
    /// Rays per pixel of the truth along each axis (`--truth-samples`).
    truth_samples: u32,
    /// The methods' texture filter (`--filter`): nearest or mip.
    filter: &'static str,
    image: String,
    attribution: Option<String>,
    methods: Vec<MethodReport>,
    /// A streamed tileset's frame (the last method's), or null.
    stream: Option<StreamReport>,
}

/// What streaming a tileset's frame took.
#[derive(Serialize)]
struct StreamReport {
    /// Tiles drawn per level (index 0: level 0).
    tiles_drawn: Vec<u32>,
    /// Of them, drawn from a resident ancestor.
    from_ancestor: u32,
    /// Tiles loaded for the frame.
    tiles_loaded: u32,
    /// Time to load them (waiting, writing), ms.
    load_ms: f64,
    /// The tile cache's textures on the GPU, bytes.
    gpu_bytes: u64,
    /// The cache's budget, bytes (`--cache-mib`).
    cache_bytes: u64,
    /// Its slots, and those holding a tile.
    slots: u32,
    resident: usize,
    /// The process's peak resident memory, bytes, where the system says.
    peak_memory_bytes: Option<u64>,
    /// The line printed.
    #[serde(skip)]
    line: String,
}

impl StreamReport {
    fn of(stream: &TileStream, r: &StreamFrame) -> Self {
        StreamReport {
            tiles_drawn: r.tiles_drawn.clone(),
            from_ancestor: r.from_ancestor,
            tiles_loaded: r.tiles_loaded,
            load_ms: r.load_ms,
            gpu_bytes: r.gpu_bytes,
            cache_bytes: stream.options().cache_bytes,
            slots: stream.slots(),
            resident: r.resident,
            peak_memory_bytes: protrude_dsm::report::peak_memory(),
            line: stream_line(stream, r),
        }
    }
}

/// Level-0 tiles the truth of a streamed tileset keeps decoded.
const TRUTH_TILES: usize = 32;

/// Runs the command.
pub fn run(args: CompareArgs) -> Result<()> {
    // Streamed, `all` is the one method that draws a stream.
    let methods = match args.draw.stream.stream && args.methods.trim() == "all" {
        true => vec![Method::ProtrudedExact],
        false => Method::parse_list(&args.methods)?,
    };
    args.draw.stream.check_methods(&methods)?;
    let truth_samples = crate::args::truth_samples(args.truth_samples)?;
    let Prepared { scene, tileset, size, camera, settings, mut gpu } = Prepared::new(&args.draw, "box")?;
    // The ground made ready before the (long) truth is traced, so that a cache too
    // small for the view is said at once.
    if let Some((renderer, ground)) = gpu.as_mut() {
        ground.ready(renderer, &camera, size)?;
    }

    // A streamed tileset is measured against its full-resolution truth, read from its
    // level 0 a tile at a time, never against the level of detail drawn.
    let truth = match &tileset {
        Some(path) => {
            let surface = TilesetSurface::new(Archive::open(path)?, TRUTH_TILES)?;
            let truth = Truth::trace_surface(&surface, &camera, size, &settings, truth_samples);
            if let Some(e) = surface.take_error() {
                return Err(e).context("tracing the truth");
            }
            truth
        }
        None => Truth::trace(&scene, &camera, size, &settings, truth_samples),
    };
    let mut frames = Vec::new();
    let mut rows = Vec::new();
    let mut stream = None;
    // Without a GPU only the truth is drawn: the methods are GPU shaders.
    if let Some((renderer, ground)) = gpu.as_mut() {
        for &method in &methods {
            let gpu_scene = ground.ready(renderer, &camera, size)?;
            let (frame, row) =
                measure(renderer, gpu_scene, &scene, &camera, method, &settings, size, args.repeat, &truth)?;
            rows.push(row);
            frames.push(frame);
        }
        stream = ground.streamed().and_then(|(s, r)| Some(StreamReport::of(s, r?)));
    }

    let out = args.out.unwrap_or_else(|| PathBuf::from(format!("out/compare-{}.png", scene.name)));
    // The truth each method is measured against: walls in the colour texture, with the
    // facades for the methods that detect walls; both where the methods are of both kinds.
    let (plain, facades) = (methods.iter().any(|m| !m.detects_walls()), methods.iter().any(|m| m.detects_walls()));
    let truths = [(&truth.plain, plain || !facades), (&truth.facades, facades)];
    let all: Vec<_> = truths.into_iter().filter(|(_, shown)| *shown).map(|(f, _)| f).chain(&frames).collect();
    save_png_attributed(&side_by_side(&all), scene.attribution.as_deref(), &out)
        .with_context(|| "writing the comparison image")?;

    let report = Report {
        scene: scene.name.clone(),
        size: [size.width, size.height],
        adapter: gpu.as_ref().map_or(CPU_ADAPTER.into(), |(r, _)| r.context().adapter_label.clone()),
        backend: gpu.as_ref().map_or("cpu".into(), |(r, _)| format!("{:?}", r.context().backend()).to_lowercase()),
        eye: camera.eye.to_array(),
        target: camera.target.to_array(),
        fov_deg: camera.fov_y_deg,
        height_scale: scene.height_scale(),
        linear_steps: settings.march.linear_steps,
        binary_steps: settings.march.binary_steps,
        light: if settings.light.lit { "lit" } else { "unlit" },
        sun: [settings.light.sun.azimuth, settings.light.sun.elevation],
        shadows: settings.light.shadows,
        truth_ms: truth.ms,
        truth_samples,
        filter: settings.filter.name(),
        image: out.display().to_string(),
        attribution: scene.attribution.clone(),
        methods: rows,
        stream,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    if gpu.is_none() {
        eprintln!("note: without a GPU only the exact ground truth is drawn and nothing is compared with it");
    }
    Ok(())
}

/// The `adapter` of a report drawn without a GPU.
const CPU_ADAPTER: &str = "none (the exact CPU tracer)";

fn print_table(r: &Report) {
    println!("scene {} at {}x{}, adapter {}", r.scene, r.size[0], r.size[1], r.adapter);
    println!(
        "ground truth traced in {:.1} ms (CPU), {} x {} rays per pixel; methods' textures filtered: {}",
        r.truth_ms, r.truth_samples, r.truth_samples, r.filter
    );
    // Coverage and FLIP are over every pixel; the hit error and wall accuracy over
    // the pixels in their `_px` columns, "-" where there are none.
    let all = r.size[0] as usize * r.size[1] as usize;
    println!("coverage and flip over all {all} pixels; hit_err and wall_acc over the pixels counted beside them");
    if r.light == "lit" {
        let shadows = if r.shadows { "with shadows" } else { "without shadows" };
        println!("lit by a sun at azimuth {} and elevation {} degrees, {shadows}", r.sun[0], r.sun[1]);
    }
    println!(
        "{:<19} {:>9} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7} {:>6}",
        "method",
        "coverage",
        "flip",
        "hit_err",
        "hit_px",
        "wall_acc",
        "wall_px",
        "gpu_ms",
        "wall_ms",
        "fetches",
        "it_mean",
        "it_max"
    );
    for m in &r.methods {
        println!(
            "{:<19} {:>9.5} {:>9.4} {:>9} {:>8} {:>9} {:>8} {:>8} {:>8.2} {:>8} {:>7} {:>6}",
            m.method,
            m.coverage_mismatch,
            m.flip_mean,
            opt(m.hit_error_mean, 4),
            m.hit_error_pixels,
            opt(m.wall_accuracy, 4),
            m.wall_pixels,
            opt(m.gpu_ms, 2),
            m.wall_ms,
            opt(m.fetches_per_pixel, 1),
            opt(m.iterations_mean, 1),
            m.iterations_max.map(|v| v.to_string()).unwrap_or_else(|| "-".into()),
        );
        if let Some(s) = m.shadow_mismatch {
            println!("  {}: shadow mismatch {s:.5} over {} visible pixels", m.method, m.shadow_pixels);
        }
        if m.capped > 0 {
            println!("  {}: {} pixels reached the traversal's safety cap", m.method, m.capped);
        }
    }
    if let Some(s) = &r.stream {
        let peak =
            s.peak_memory_bytes.map(|b| format!("; process peak memory {:.0} MiB", b as f64 / f64::from(1 << 20)));
        println!("{}{}", s.line, peak.unwrap_or_default());
    }
    println!("image (the truth each method is measured against, then each method; classes below): {}", r.image);
    if let Some(a) = &r.attribution {
        println!("scene data: {a}");
    }
}
