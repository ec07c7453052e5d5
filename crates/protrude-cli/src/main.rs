//! `protrude`: render protruded displacement mapping and hold it against the exact
//! ground truth.
//!
//! - `protrude render`: one method, one image (with no arguments: the built-in city
//!   with `protruded-exact`, the default method, from its default view).
//! - `protrude compare`: several methods and the ground truth from one camera,
//!   side by side, with metrics (`--json` for machines).
//! - `protrude figures`: the paper's figures and a measured Table 2.
//! - `protrude bench`: every method timed on the benchmark scenes, sizes and views,
//!   with `bench.md` and charts.
//! - `protrude import-osm`: an OpenStreetMap extract to a scene.
//! - `protrude import-dsm`: a GeoTIFF elevation raster (DSM or DEM) to a scene.
//! - `protrude tiles build|merge|info`: a region (up to a country) as one PMTiles
//!   tileset, built out of core, on every core or in shards.
//! - `protrude view`: the interactive viewer.
//! - `protrude web`: a static WebGPU page of a scene, from the same WGSL (`--serve`
//!   shows it on 127.0.0.1).

mod args;
mod commands;
mod interrupt;
mod measure;
mod progress;

use clap::{Parser, Subcommand};

/// Per-pixel displacement mapping of shapes that protrude from a surface
/// (Yoo & Han 2006), on wgpu, measured against an exact CPU ground truth.
#[derive(Parser)]
#[command(name = "protrude", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene with one method and write a PNG.
    Render(commands::render::RenderArgs),
    /// Render several methods and the exact ground truth from one camera, write
    /// them side by side and print the metrics.
    Compare(commands::compare::CompareArgs),
    /// Render the paper's figures and measure its Table 2, with a report.
    Figures(commands::figures::FiguresArgs),
    /// Time every method on the benchmark scenes, sizes and views; print a table and
    /// write bench.md and charts of frame time per method and size and against
    /// heightmap size.
    Bench(commands::bench::BenchArgs),
    /// Turn an OpenStreetMap extract into a scene (heightmap, texture, facade map).
    ImportOsm(commands::import_osm::ImportOsmArgs),
    /// Turn a GeoTIFF elevation raster (a DSM or DEM) into a scene (heightmap, texture).
    ImportDsm(commands::import_dsm::ImportDsmArgs),
    /// Build, merge and describe tilesets: a region of any size as one PMTiles archive
    /// of tiles at every level.
    Tiles(commands::tiles::TilesArgs),
    /// Open the interactive viewer: orbit or fly over a scene, switch methods and
    /// settings live, save screenshots.
    View(commands::view::ViewerArgs),
    /// Write a static WebGPU page of a scene, drawn by the renderer's own WGSL
    /// (`--serve` serves it on 127.0.0.1).
    Web(commands::web::WebArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        // No command at all: `render` with every default (the city, protruded-exact).
        None => match Cli::parse_from(["protrude", "render"]).command {
            Some(Command::Render(args)) => commands::render::run(args),
            _ => unreachable!("parsing `render` gives the render command"),
        },
        Some(Command::Render(args)) => commands::render::run(args),
        Some(Command::Compare(args)) => commands::compare::run(args),
        Some(Command::Figures(args)) => commands::figures::run(args),
        Some(Command::Bench(args)) => commands::bench::run(args),
        Some(Command::ImportOsm(args)) => commands::import_osm::run(args),
        Some(Command::ImportDsm(args)) => commands::import_dsm::run(args),
        Some(Command::Tiles(args)) => commands::tiles::run(args),
        Some(Command::View(args)) => commands::view::run(args),
        Some(Command::Web(args)) => commands::web::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            // 128 + SIGINT, as shells report a command stopped by Ctrl-C.
            let interrupted = matches!(e.downcast_ref(), Some(protrude_tiles::TilesError::Interrupted));
            std::process::ExitCode::from(if interrupted { 130 } else { 1 })
        }
    }
}
