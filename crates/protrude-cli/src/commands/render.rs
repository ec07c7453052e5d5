//! `protrude render`: one scene, one method, one PNG.

use crate::args::{GpuArgs, MarchArgs, Prepared, SceneArgs, ViewArgs};
use anyhow::Result;
use clap::Args;
use protrude::Method;
use std::path::PathBuf;

/// Options of `protrude render`.
#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    view: ViewArgs,
    #[command(flatten)]
    march: MarchArgs,
    #[command(flatten)]
    gpu: GpuArgs,
    /// The method: texture, parallax-offset, steep-parallax, pom, relief, distance,
    /// protruded, protruded-extended, protruded-aux or protruded-steep.
    #[arg(long, default_value = "protruded")]
    method: String,
    /// Where to write the PNG (default: out/<scene>-<method>.png).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: RenderArgs) -> Result<()> {
    let method = Method::from_name(&args.method)?;
    let Prepared { scene, size, camera, settings, renderer, gpu_scene } =
        Prepared::new(&args.scene, &args.view, &args.march, &args.gpu)?;
    let frame = renderer.render(&gpu_scene, &camera, method, &settings, size)?;
    let out = args.out.unwrap_or_else(|| PathBuf::from(format!("out/{}-{}.png", scene.name, method)));
    frame.save_color_png_attributed(scene.attribution.as_deref(), &out)?;
    let time = frame.gpu_ms.map(|ms| format!(", {ms:.2} ms GPU")).unwrap_or_default();
    let [across, down] = gpu_scene.ground_tiles().counts();
    println!(
        "wrote {} ({} {}x{}, {method}{time}, ground in {across}x{down} tiles)",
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
