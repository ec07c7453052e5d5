//! `protrude import-osm`: an OpenStreetMap extract (`.osm.pbf`) to a scene folder that
//! `render` and `compare` load.

use crate::progress::StageBars;
use anyhow::Result;
use clap::Args;
use protrude_osm::{import_file, ImportOptions, Progress, Stage};
use std::path::PathBuf;

/// Options of `protrude import-osm`.
#[derive(Args, Clone, Debug)]
pub struct ImportOsmArgs {
    /// The OpenStreetMap extract to read (.osm.pbf).
    file: PathBuf,
    /// The folder to write scene.toml, heightmap.png, texture.png and facade.png into.
    /// It must not exist, or be empty, unless --force is given; it appears only once
    /// every file is written.
    #[arg(long)]
    out: PathBuf,
    /// Replace the output folder if it exists.
    #[arg(long)]
    force: bool,
    /// Metres per texel of the heightmap, texture and facade map.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    resolution: f64,
    /// Metres per storey, for buildings known only by their number of levels.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    storey_height: f64,
    /// Height in metres of buildings with neither a height nor levels.
    #[arg(long, default_value_t = 9.0, allow_negative_numbers = true)]
    default_height: f64,
}

/// Runs the command.
pub fn run(args: ImportOsmArgs) -> Result<()> {
    let options = ImportOptions {
        resolution_m: args.resolution,
        storey_height_m: args.storey_height,
        default_height_m: args.default_height,
        force: args.force,
        ..ImportOptions::default()
    };
    let mut bars = StageBars::default();
    let result = import_file(&args.file, &args.out, &options, &mut |p: Progress| {
        bars.update(&p.stage.to_string(), p.stage == Stage::ScanFile, p.done, p.total);
    });
    bars.finish();
    let report = result?;
    print!("{report}");
    let (scene, wrote) = protrude::import::report::wrote(&report.files, &args.out);
    println!("{wrote}");
    println!("images of it must carry the attribution: {}", protrude_osm::ATTRIBUTION);
    println!("render it with: protrude render --scene {}", scene.display());
    Ok(())
}
