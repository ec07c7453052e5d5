//! `protrude import-osm`: an OpenStreetMap extract (`.osm.pbf`) to a scene folder that
//! `render` and `compare` load.

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use protrude_osm::{import_file, ImportOptions, Progress, Stage};
use std::path::PathBuf;

/// Options of `protrude import-osm`.
#[derive(Args, Clone, Debug)]
pub struct ImportOsmArgs {
    /// The OpenStreetMap extract to read (.osm.pbf).
    file: PathBuf,
    /// The folder to write scene.toml, heightmap.png, texture.png and facade.png into
    /// (created if needed).
    #[arg(long)]
    out: PathBuf,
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
        ..ImportOptions::default()
    };
    // One bar per stage on stderr (drawn only when stderr is a terminal).
    let mut bar: Option<(Stage, ProgressBar)> = None;
    let result = import_file(&args.file, &args.out, &options, &mut |p: Progress| {
        if bar.as_ref().map(|(stage, _)| *stage) != Some(p.stage) {
            if let Some((_, old)) = bar.take() {
                old.finish_and_clear();
            }
            let template = if p.stage == Stage::ScanFile {
                "{msg:24} [{bar:40}] {binary_bytes}/{binary_total_bytes}"
            } else {
                "{msg:24} [{bar:40}] {pos}/{len}"
            };
            let style = ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar());
            bar = Some((p.stage, ProgressBar::new(p.total).with_style(style).with_message(p.stage.to_string())));
        }
        if let Some((_, b)) = &bar {
            b.set_position(p.done);
        }
    });
    if let Some((_, b)) = bar {
        b.finish_and_clear();
    }
    let report = result?;
    print!("{report}");
    let scene = report.files.first().cloned().unwrap_or_else(|| args.out.join("scene.toml"));
    let others: Vec<String> = report.files.iter().skip(1).map(|f| f.display().to_string()).collect();
    println!("wrote {} ({})", scene.display(), others.join(", "));
    println!("images of it must carry the attribution: {}", protrude_osm::ATTRIBUTION);
    println!("render it with: protrude render --scene {}", scene.display());
    Ok(())
}
