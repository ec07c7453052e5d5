//! `protrude import-dsm`: a GeoTIFF elevation raster (a DSM or DEM) to a scene folder
//! that `render`, `compare` and `view` load.

use crate::progress::StageBars;
use anyhow::Result;
use clap::Args;
use protrude_dsm::{import_file, Ground, ImportOptions, Progress};
use std::path::PathBuf;

/// Options of `protrude import-dsm`.
#[derive(Args, Clone, Debug)]
pub struct ImportDsmArgs {
    /// The GeoTIFF elevation raster to read (.tif).
    file: PathBuf,
    /// A colour image to lay over the terrain instead of the hillshade: RGB(A) GeoTIFF,
    /// PNG or JPEG, covering the raster's extent (resampled to the heightmap's size).
    #[arg(long)]
    ortho: Option<PathBuf>,
    /// Where height 0 (the base polygon) lies: auto (the 2nd percentile of the
    /// elevations) or an elevation in metres.
    #[arg(long, default_value = "auto", allow_negative_numbers = true)]
    ground: String,
    /// The folder to write scene.toml, heightmap.png, texture.png and facade.png into.
    /// It must not exist, or be empty, unless --force is given.
    #[arg(long)]
    out: PathBuf,
    /// Replace the output folder if it exists.
    #[arg(long)]
    force: bool,
    /// The largest side of the heightmap in texels; a larger raster is reduced by a
    /// whole factor (default and most: 16384).
    #[arg(long, default_value_t = protrude::scene::MAX_IMAGE_SIDE)]
    max_side: u32,
}

/// Runs the command.
pub fn run(args: ImportDsmArgs) -> Result<()> {
    let options = ImportOptions {
        ground: Ground::parse(&args.ground)?,
        ortho: args.ortho.clone(),
        max_side: args.max_side,
        force: args.force,
    };
    let mut bars = StageBars::default();
    let result = import_file(&args.file, &args.out, &options, &mut |p: Progress| {
        bars.update(&p.stage.to_string(), false, p.done, p.total);
    });
    bars.finish();
    let report = result?;
    print!("{report}");
    let (scene, wrote) = protrude::import::report::wrote(&report.files, &args.out);
    println!("{wrote}");
    println!("render it with: protrude render --scene {}", scene.display());
    Ok(())
}
