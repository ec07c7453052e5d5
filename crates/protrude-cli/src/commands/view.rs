//! `protrude view`: the interactive viewer (winit + egui on wgpu).

use crate::args::{CameraArgs, MarchArgs, SceneArgs, StreamArgs};
use anyhow::{Context, Result};
use clap::Args;
use protrude::{builtin, ImageSize, Method};
use protrude_gpu::Backend;
use protrude_viewer::{CameraMode, CameraPath, ViewerOptions};
use std::path::PathBuf;

/// Options of `protrude view`.
#[derive(Args, Clone, Debug)]
pub struct ViewerArgs {
    // The scene (default city), its height scale and the models standing in it, as
    // on `render`.
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    stream: StreamArgs,
    /// The method shown first (default protruded-exact; any of them, switch in the
    /// window).
    #[arg(long)]
    method: Option<String>,
    /// Where the camera starts: a named view, as on `render --view` (default, street,
    /// courtyard, head-on, ...).
    #[arg(long, default_value = "default")]
    view: String,
    /// Eye position X,Y,Z (default: the named view's), as on `render`.
    #[arg(long, allow_hyphen_values = true)]
    eye: Option<String>,
    /// Point looked at X,Y,Z, as on `render`.
    #[arg(long, allow_hyphen_values = true)]
    target: Option<String>,
    /// Vertical field of view in degrees, as on `render`.
    #[arg(long, allow_negative_numbers = true)]
    fov: Option<f32>,
    /// The camera mode to start in: orbit, fly or walk.
    #[arg(long, default_value = "orbit")]
    mode: String,
    /// Print one line per frame (pass, samples, render scale, eye): for scripts and
    /// tests that drive the window.
    #[arg(long, hide = true)]
    trace: bool,
    /// Destroy the GPU device before drawing frame N, as a driver reset would: a test
    /// of the viewer carrying on with a new one.
    #[arg(long, hide = true, value_name = "N")]
    lose_device_at_frame: Option<u64>,
    #[command(flatten)]
    march: MarchArgs,
    /// vulkan, gl, metal, dx12 or auto (default: auto, which honours WGPU_BACKEND).
    #[arg(long)]
    backend: Option<String>,
    /// Side of a ground tile, in heightmap texels (default 512; textures larger than
    /// the device allows are tiled whatever this says).
    #[arg(long)]
    tile_texels: Option<u32>,
    /// The window's size WxH, in physical pixels.
    #[arg(long, default_value = "1024x768")]
    size: String,
    /// Exit after drawing this many frames (for scripts and tests).
    #[arg(long)]
    frames: Option<u64>,
    /// A scripted camera motion: orbit (one turn over --frames) or flight (straight
    /// ahead, level, a five-hundredth of the scene's diagonal a frame).
    #[arg(long)]
    camera_path: Option<String>,
    /// Save a screenshot of the last frame here before exiting.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Also save what the window showed in the last frame (scene and panel, as
    /// presented) here before exiting.
    #[arg(long)]
    window_capture: Option<PathBuf>,
    /// The starting render scale, a fraction of the window's resolution.
    #[arg(long, default_value_t = 0.5)]
    render_scale: f32,
    /// Keep the render scale fixed instead of following the frame time.
    #[arg(long)]
    fixed_scale: bool,
    /// Where the screenshot key (F12 or P) writes its PNGs.
    #[arg(long, default_value = "out")]
    screenshot_dir: PathBuf,
}

/// The scene `view` opens unless `--scene` names one.
const DEFAULT_SCENE: &str = "city";

/// Runs the command.
pub fn run(args: ViewerArgs) -> Result<()> {
    // Opened as every command opens one (`protrude::open_scene`), with the models.
    // A streamed tileset opens as its overview (views, the ground under the camera), the
    // GPU drawing its tiles as they arrive.
    let tileset = args.stream.tileset(args.scene.scene.as_deref())?;
    let scene = match &tileset {
        Some(path) => protrude::tileset::open_overview(path, crate::args::OVERVIEW_SIDE)?.0,
        None => args.scene.load(DEFAULT_SCENE)?,
    };
    let scene_name = args.scene.scene.clone().unwrap_or_else(|| DEFAULT_SCENE.to_owned());
    let mut options = ViewerOptions::new(scene);
    if let Some(path) = tileset {
        options.stream = Some(protrude_viewer::StreamSource { path, options: args.stream.options()? });
    }
    let view = CameraArgs {
        view: args.view.clone(),
        eye: args.eye.clone(),
        target: args.target.clone(),
        fov: args.fov,
        size: args.size.clone(),
    };
    options.camera = Some(match &options.stream {
        Some(s) => view.streamed_camera(&s.path, &options.scene)?,
        None => view.camera(&options.scene)?,
    });
    options.camera_mode = match args.mode.as_str() {
        "orbit" => CameraMode::Orbit,
        "fly" => CameraMode::Fly,
        "walk" => CameraMode::Walk,
        other => anyhow::bail!("--mode '{other}': expected orbit, fly or walk"),
    };
    // Screenshots record how to load the scene again (`render --from-screenshot`).
    options.scene_source = Some(scene_source(&scene_name));
    options.trace = args.trace;
    options.lose_device_at = args.lose_device_at_frame;
    options.method = args.method.as_deref().map(Method::from_name).transpose()?.unwrap_or(Method::DEFAULT);
    options.settings = args.march.settings()?;
    // The viewer starts lit (--light unlit for the geometry's colours).
    options.settings.light = args.march.light.lighting(true)?;
    options.backend = Backend::parse(args.backend.as_deref().unwrap_or("auto"))?;
    options.tiling = crate::args::tiling(args.tile_texels)?;
    options.window_size = ImageSize::parse(&args.size).context("--size")?;
    options.frames = args.frames;
    options.camera_path = args.camera_path.as_deref().map(CameraPath::parse).transpose()?;
    options.screenshot = args.screenshot;
    options.window_capture = args.window_capture;
    options.screenshot_dir = args.screenshot_dir;
    options.render_scale = args.render_scale;
    options.auto_scale = !args.fixed_scale;

    let report = protrude_viewer::run(options)?;
    let ms = |v: Option<f64>| v.map(|v| format!("{v:.1} ms")).unwrap_or_else(|| "n/a".into());
    let size = report.last_render_size.map(|s| format!("{}x{}", s.width, s.height)).unwrap_or_else(|| "-".into());
    println!(
        "{} frames on {}: frame interval {}, CPU {}, GPU (method pass) {}, last drawn at {size}",
        report.frames,
        report.adapter,
        ms(report.mean_frame_ms),
        ms(report.mean_cpu_ms),
        ms(report.mean_gpu_ms),
    );
    if report.device_recoveries > 0 {
        println!("the GPU device was lost and replaced {} time(s)", report.device_recoveries);
    }
    Ok(())
}

/// How a screenshot names the scene to load it again: a built-in's name, or the
/// file's absolute path (so `render --from-screenshot` works from any folder).
fn scene_source(name: &str) -> String {
    if builtin::NAMES.contains(&name) {
        return name.to_owned();
    }
    std::fs::canonicalize(name).map(|p| p.display().to_string()).unwrap_or_else(|_| name.to_owned())
}
