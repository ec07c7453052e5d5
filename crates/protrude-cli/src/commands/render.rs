//! `protrude render`: one scene, one method, one PNG.

use crate::args::{DrawArgs, GpuArgs, Prepared, SceneArgs};
use crate::measure::Truth;
use anyhow::{bail, Result};
use clap::Args;
use protrude::{Camera, DebugView, ImageSize, Method, RenderSettings, Scene};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `protrude render`.
#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    draw: DrawArgs,
    /// The method: protruded-exact (the default), texture, parallax-offset,
    /// steep-parallax, pom, relief, distance, protruded, protruded-extended,
    /// protruded-aux, protruded-steep or mesh (the explicit-geometry baseline).
    #[arg(long)]
    method: Option<String>,
    /// Where to write the PNG (default: out/<scene>-<method>.png, with -iterations
    /// for the iteration view; with --from-screenshot, out/<file>-again.png).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw again what a screenshot of `protrude view` shows: its scene, height
    /// scale, camera, method, settings and size come from the view recorded in the
    /// PNG (only --backend, --out and the scene's file location may still be given).
    #[arg(long)]
    from_screenshot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: RenderArgs) -> Result<()> {
    if let Some(shot) = &args.from_screenshot {
        return from_screenshot(&args, shot);
    }
    let method = args.method.as_deref().map(Method::from_name).transpose()?.unwrap_or(Method::DEFAULT);
    args.draw.stream.check_methods(&[method])?;
    let Prepared { scene, size, camera, settings, gpu, .. } = Prepared::new(&args.draw, "city")?;
    let Some((renderer, mut ground)) = gpu else {
        return run_on_cpu(&scene, &camera, size, method, &settings, args.out);
    };
    let gpu_scene = ground.ready(&renderer, &camera, size)?;
    let frame = renderer.render(gpu_scene, &camera, method, &settings, size)?;
    let ([across, down], cap) = (gpu_scene.ground_tiles().counts(), gpu_scene.iteration_cap());
    let debug = settings.debug == DebugView::Iterations;
    let suffix = if debug { "-iterations" } else { "" };
    let out = args.out.unwrap_or_else(|| PathBuf::from(format!("out/{}-{}{suffix}.png", scene.name, method)));
    if debug {
        let image = protrude::debug_view::with_legend(&frame.color_image(), settings.debug_scale);
        protrude::frame::save_png_attributed(&image, scene.attribution.as_deref(), &out)?;
    } else {
        frame.save_color_png_attributed(scene.attribution.as_deref(), &out)?;
    }
    let time = frame.gpu_ms.map(|ms| format!(", {ms:.2} ms GPU")).unwrap_or_default();
    println!(
        "wrote {} ({} {}x{}, {method}{time}, ground in {across}x{down} tiles)",
        out.display(),
        scene.name,
        size.width,
        size.height
    );
    if let Some((stream, Some(report))) = ground.streamed() {
        println!("{}", crate::measure::stream_line(stream, report));
    }
    if let Some((mean, max)) = frame.iteration_stats() {
        let capped = frame.pixels_at_cap(cap);
        let capped =
            if method == Method::ProtrudedExact { format!(", {capped} at the safety cap") } else { String::new() };
        println!("search iterations per pixel: mean {mean:.1}, max {max}{capped}");
    }
    if let Some(a) = &scene.attribution {
        println!("images of this scene must carry its attribution (written into the PNG): {a}");
    }
    Ok(())
}

/// `render --from-screenshot FILE.png`: the view recorded in a viewer screenshot,
/// drawn again exactly (same scene, camera bit for bit, method, settings, size and
/// ground tiles), so on the same adapter the pixels are the screenshot's.
fn from_screenshot(args: &RenderArgs, shot: &Path) -> Result<()> {
    let info = protrude_viewer::shot::read_info(shot)?;
    // --scene may point at the scene's file where it has moved since.
    let source = args.draw.scene.scene.clone().unwrap_or_else(|| info.scene.clone());
    // Models are not recorded: give them again with --model.
    let scene = SceneArgs {
        scene: Some(source),
        height_scale: Some(info.height_scale),
        models: args.draw.scene.models.clone(),
        street_cars: args.draw.scene.street_cars,
        city_km: args.draw.scene.city_km,
    }
    .load("city")?;
    let gpu = GpuArgs { backend: args.draw.gpu.backend.clone(), tile_texels: Some(info.tile_texels) };
    let renderer = gpu.renderer()?;
    let gpu_scene = renderer.upload_tiled(&scene, gpu.tiling()?)?;
    let frame = renderer.render(&gpu_scene, &info.camera, info.method, &info.settings, info.size)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = shot.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "screenshot".into());
        PathBuf::from(format!("out/{stem}-again.png"))
    });
    frame.save_color_png_attributed(scene.attribution.as_deref(), &out)?;
    println!(
        "wrote {} ({} {}x{}, {}, from the view recorded in {})",
        out.display(),
        scene.name,
        info.size.width,
        info.size.height,
        info.method,
        shot.display()
    );
    Ok(())
}

/// `render` without a GPU: the exact CPU tracer's image of the surface (what every
/// method approximates and `protruded-exact` draws), walls with facades for the
/// methods that detect them.
fn run_on_cpu(
    scene: &Scene,
    camera: &Camera,
    size: ImageSize,
    method: Method,
    settings: &RenderSettings,
    out: Option<PathBuf>,
) -> Result<()> {
    if settings.debug == DebugView::Iterations {
        bail!("--debug iterations needs a GPU: the exact CPU tracer has no search iterations to show");
    }
    let start = Instant::now();
    let frame = Truth::trace_for(scene, camera, size, method, settings);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let out = out.unwrap_or_else(|| PathBuf::from(format!("out/{}-cpu.png", scene.name)));
    frame.save_color_png_attributed(scene.attribution.as_deref(), &out)?;
    println!(
        "wrote {} ({} {}x{}, the exact CPU tracer in {ms:.0} ms: the surface {method} approximates)",
        out.display(),
        scene.name,
        size.width,
        size.height
    );
    if let Some(a) = &scene.attribution {
        println!("images of this scene must carry its attribution (written into the PNG): {a}");
    }
    Ok(())
}
