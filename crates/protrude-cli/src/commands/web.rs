//! `protrude web`: the scene as a static WebGPU page, drawn by the renderer's own WGSL;
//! `--serve` shows it on 127.0.0.1.

use crate::args::SceneArgs;
use anyhow::{bail, Result};
use clap::Args;
use protrude::Method;
use protrude_web::{export_tileset, ArchiveAt, ExportOptions, Link, Server, TilesetExportOptions};
use std::path::PathBuf;

/// Options of `protrude web`.
#[derive(Args, Clone, Debug)]
pub struct WebArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Side of a ground tile, in heightmap texels (default 512, as on `render`). The
    /// export opens no GPU: the page is planned for WebGPU's default limits.
    #[arg(long)]
    tile_texels: Option<u32>,
    /// The site's folder: written by the export, read by --serve (default: site).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace an earlier export in the output folder.
    #[arg(long)]
    force: bool,
    /// Serve the site on 127.0.0.1 (after exporting, when a scene is named too).
    #[arg(long)]
    serve: bool,
    /// The port of --serve.
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// With --serve: serve as over a link of this many megabits a second (every request
    /// shares it), to see how the page does on a slow connection.
    #[arg(long, value_name = "MBIT")]
    link_mbps: Option<f64>,
    /// With --link-mbps: the link's latency before each response, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 50.0)]
    link_latency_ms: f64,
    /// The method the printed link opens with (default: the page's, protruded-exact).
    #[arg(long)]
    method: Option<String>,
    /// With --scene FILE.pmtiles: the URL the page streams the archive from (absolute, or
    /// relative to the page), for an archive on another host that answers range requests.
    /// Without it the archive is placed beside the page (hard-linked, or copied).
    #[arg(long, value_name = "URL")]
    tiles_url: Option<String>,
}

/// Runs the command.
pub fn run(args: WebArgs) -> Result<()> {
    if args.link_mbps.is_some() && !args.serve {
        bail!("--link-mbps slows what --serve serves: it needs --serve");
    }
    let link = args.link_mbps.map(|mbps| Link::new(mbps, args.link_latency_ms)).transpose()?;
    let method = args.method.as_deref().map(Method::from_name).transpose()?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("site"));
    // Export unless only asked to serve an existing site.
    let export = args.scene.scene.is_some() || !args.serve;
    let tileset = args.scene.scene.as_deref().map(PathBuf::from).filter(|p| protrude::tileset::is_tileset_path(p));
    if args.tiles_url.is_some() && tileset.is_none() {
        bail!("--tiles-url names where a tileset's page streams its archive from: it needs --scene FILE.pmtiles");
    }
    if let Some(path) = tileset {
        if args.tile_texels.is_some() {
            bail!("--tile-texels does not apply to a tileset: its tiles are those it was built with");
        }
        if out.exists() && !args.force {
            return Err(protrude_web::WebError::OutputExists(out).into());
        }
        let archive = match args.tiles_url.clone() {
            Some(url) => ArchiveAt::Url(url),
            None => ArchiveAt::Beside,
        };
        let summary = export_tileset(&path, &out, &TilesetExportOptions { force: args.force, archive })?;
        let (across, down, levels) = summary.tiles;
        println!(
            "wrote {} ({} files, {:.1} MB), streaming {} ({across}x{down} tiles at level 0, {levels} levels){}",
            out.display(),
            summary.files,
            summary.bytes as f64 / 1e6,
            summary.archive_url,
            if summary.copied { "; the archive was copied beside the page (another file system)" } else { "" }
        );
    } else if export {
        let scene = args.scene.load("city")?;
        if out.exists() && !args.force {
            return Err(protrude_web::WebError::OutputExists(out).into());
        }
        let options = ExportOptions { force: args.force, tiling: crate::args::tiling(args.tile_texels)? };
        let summary = protrude_web::export(&scene, &out, options)?;
        let [across, down] = summary.ground_tiles;
        println!(
            "wrote {} ({} files, {:.1} MB: {}, ground in {across}x{down} tiles)",
            out.display(),
            summary.files,
            summary.bytes as f64 / 1e6,
            scene.name
        );
        if let Some(a) = &scene.attribution {
            println!("the page shows the scene's attribution: {a}");
        }
    }
    if args.serve {
        let server = Server::start_with(&out, args.port, link)?;
        let query = method.map(|m| format!("?method={}", m.name())).unwrap_or_default();
        println!("serving {} at {}{query} (Ctrl-C to stop)", out.display(), server.url());
        server.wait();
    } else {
        println!("open it with `protrude web --serve --out {}` (a page needs a server: browsers refuse ES modules from file://)", out.display());
    }
    Ok(())
}
