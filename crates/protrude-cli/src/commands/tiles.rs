//! `protrude tiles`: build, merge and describe tilesets (PMTiles archives of a region's
//! quadtree; `docs/tileset.md`).

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use protrude::region::{Region, SceneRegion};
use protrude::tileset::ColourCodec;
use protrude_tiles::{BuildOptions, BuildReport, Shard};
use std::path::{Path, PathBuf};

/// Options of `protrude tiles`.
#[derive(Args, Debug)]
pub struct TilesArgs {
    #[command(subcommand)]
    command: TilesCommand,
}

#[derive(Subcommand, Debug)]
enum TilesCommand {
    /// Build a tileset from a built-in scene, a scene file, an OpenStreetMap extract,
    /// one GeoTIFF or a mosaic of many, or the generated city of any size
    /// (`city --city-km N`).
    Build(BuildArgs),
    /// Join the parts of a sharded build (`tiles build --shard I/N`) into the tileset
    /// one build would have written, byte for byte.
    Merge(MergeArgs),
    /// Describe a tileset: levels, tiles, extent, heights, bytes per layer, sources.
    Info(InfoArgs),
    /// Measure the build: the generated city at several sizes, its throughput and peak
    /// memory, with a table and a chart.
    Bench(super::tiles_bench::TilesBenchArgs),
}

/// Options of `protrude tiles build`.
#[derive(Args, Debug)]
pub struct BuildArgs {
    /// What to build from: a built-in scene (box, block, city), a scene file (.toml), a
    /// heightmap (.png), an OpenStreetMap extract (.osm.pbf), or GeoTIFF elevation
    /// rasters (.tif; several files or folders make one mosaic, stitched by their
    /// georeference; where they overlap, the later file on the command line wins).
    #[arg(required = true)]
    sources: Vec<String>,
    /// The archive to write (.pmtiles). It must not exist unless --force is given.
    #[arg(long)]
    out: PathBuf,
    /// Replace the archive if it exists.
    #[arg(long)]
    force: bool,
    /// With the source `city`: generate an N x N km city (N from 1 to 256), each square
    /// kilometre a district of its own, seeded and repeatable.
    #[arg(long, value_name = "N")]
    city_km: Option<u32>,
    /// The generated city's seed (the source `city`, with or without --city-km).
    #[arg(long, default_value_t = protrude::builtin::city::DEFAULT_SEED)]
    seed: u64,
    /// Tile side in height texels, a power of two from 16 to 4096.
    #[arg(long, default_value_t = protrude_tiles::DEFAULT_TILE_SIDE)]
    tile_side: u32,
    /// JPEG quality of the colour (1-100), or `lossless`.
    #[arg(long, default_value = "90")]
    quality: String,
    /// Threads; default: one per core.
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Build only shard I of N (counted from 1): whole blocks of the quadtree, so that
    /// `tiles merge` of all N parts gives the archive one build would have.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// OpenStreetMap sources: metres per texel.
    #[arg(long, default_value_t = 1.0)]
    resolution: f64,
    /// GeoTIFF sources: where height 0 lies, `auto` (a low percentile of all the
    /// elevations) or an elevation in metres.
    #[arg(long, default_value = "auto", allow_negative_numbers = true)]
    ground: String,
    /// GeoTIFF sources: colour images (RGB GeoTIFFs, one or a mosaic) laid over the
    /// terrain instead of the hillshade.
    #[arg(long, num_args = 1..)]
    ortho: Vec<PathBuf>,
    /// Print the build's report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Options of `protrude tiles merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Every part of one sharded build, in any order.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The archive to write.
    #[arg(long)]
    out: PathBuf,
    /// Replace the archive if it exists.
    #[arg(long)]
    force: bool,
    /// Threads; default: one per core.
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Print the report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Options of `protrude tiles info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The archive.
    file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: TilesArgs) -> Result<()> {
    match args.command {
        TilesCommand::Build(a) => build(a),
        TilesCommand::Merge(a) => merge(a),
        TilesCommand::Bench(a) => super::tiles_bench::run(a),
        TilesCommand::Info(a) => {
            let info = protrude_tiles::info(&a.file)?;
            if a.json {
                println!("{}", serde_json::to_string_pretty(&info)?);
            } else {
                println!("{info}");
            }
            Ok(())
        }
    }
}

fn build(args: BuildArgs) -> Result<()> {
    let colour = if args.quality.eq_ignore_ascii_case("lossless") {
        ColourCodec::Lossless
    } else {
        let q: u8 = args.quality.parse().ok().filter(|q| (1..=100).contains(q)).with_context(|| {
            format!("--quality '{}' is neither a JPEG quality from 1 to 100 nor `lossless`", args.quality)
        })?;
        ColourCodec::Jpeg(q)
    };
    let region = open_region(&args)?;
    let options =
        BuildOptions { tile_side: args.tile_side, colour, jobs: args.jobs, shard: args.shard, force: args.force };
    let bar = tile_bar();
    crate::interrupt::watch();
    let result = protrude_tiles::build(region.as_ref(), &args.out, &options, &|done, total| {
        bar.set_length(total);
        bar.set_position(done);
        crate::interrupt::go_on()
    });
    bar.finish_and_clear();
    report(&result?, args.json)
}

fn merge(args: MergeArgs) -> Result<()> {
    let bar = tile_bar();
    crate::interrupt::watch();
    let result = protrude_tiles::merge(&args.parts, &args.out, args.force, args.jobs, &|done, total| {
        bar.set_length(total);
        bar.set_position(done);
        crate::interrupt::go_on()
    });
    bar.finish_and_clear();
    report(&result?, args.json)
}

fn tile_bar() -> ProgressBar {
    let style = ProgressStyle::with_template("tiles {bar:40} {pos}/{len} ({per_sec}, {eta} left)")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    ProgressBar::new(0).with_style(style)
}

fn report(r: &BuildReport, json: bool) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(r)?);
        return Ok(());
    }
    let memory =
        r.peak_memory_bytes.map(|b| format!("{:.0} MiB", b as f64 / (1 << 20) as f64)).unwrap_or("unknown".into());
    println!(
        "wrote {}: {} tiles in {} levels, {:.1} MiB; {:.3} Gtexels at level 0 in {:.1} s ({:.2} Mtexels/s); peak memory {memory}",
        r.path,
        r.tiles,
        r.levels,
        r.bytes as f64 / (1 << 20) as f64,
        r.level0_texels as f64 / 1e9,
        r.seconds,
        r.texels_per_second / 1e6,
    );
    println!("describe it with: protrude tiles info {}", r.path);
    Ok(())
}

/// The region a build reads (see `BuildArgs::sources`).
fn open_region(args: &BuildArgs) -> Result<Box<dyn Region>> {
    let first = args.sources[0].as_str();
    let all_geotiff = args.sources.iter().all(|s| is_geotiff_source(Path::new(s)));
    if args.city_km.is_some() && first != "city" {
        bail!("--city-km goes with the source `city`, not '{first}'");
    }
    if !args.ortho.is_empty() && !all_geotiff {
        bail!("--ortho goes with GeoTIFF sources");
    }
    if args.sources.len() > 1 && !all_geotiff {
        bail!("several sources make a mosaic of GeoTIFFs; '{}' is not one (a .tif, .tiff or a folder of them)", {
            args.sources.iter().find(|s| !is_geotiff_source(Path::new(s))).map(String::as_str).unwrap_or("")
        });
    }
    if let Some(km) = args.city_km {
        let city = protrude::builtin::city::CityRegion::new(args.seed, km, None)?;
        return Ok(Box::new(city));
    }
    if all_geotiff {
        let paths: Vec<PathBuf> = args.sources.iter().map(PathBuf::from).collect();
        let options = protrude_dsm::mosaic::MosaicOptions {
            ground: protrude_dsm::Ground::parse(&args.ground)?,
            ortho: args.ortho.clone(),
            ..Default::default()
        };
        let mut bars = crate::progress::StageBars::default();
        let mosaic = protrude_dsm::mosaic::Mosaic::open(&paths, &options, &mut |p: protrude_dsm::Progress| {
            bars.update(&p.stage.to_string(), false, p.done, p.total);
        });
        bars.finish();
        let mosaic = mosaic?;
        // On stderr: stdout carries only the build's report (JSON with --json).
        eprint!("{}", mosaic.report());
        return Ok(Box::new(mosaic));
    }
    let name = file_name(first);
    if first.to_ascii_lowercase().ends_with(".pbf") {
        // Drawn a tile at a time: an extract of any area, never its rasters whole.
        let options = protrude_osm::ImportOptions { resolution_m: args.resolution, ..Default::default() };
        let mut bars = crate::progress::StageBars::default();
        let region = protrude_osm::OsmRegion::open(Path::new(first), &options, &mut |p: protrude_osm::Progress| {
            bars.update(&p.stage.to_string(), p.stage == protrude_osm::Stage::ScanFile, p.done, p.total);
        });
        bars.finish();
        let region = region?;
        // On stderr, as the mosaic's: stdout carries only the build's report.
        eprint!("{}", region.report());
        return Ok(Box::new(region));
    }
    let scene = if first == "city" {
        // The built-in city of `--seed` (the 1 km city; --city-km gives the districted one).
        protrude::builtin::city::city_scene(args.seed, None)?
    } else {
        protrude::open_scene(first, None)?
    };
    Ok(Box::new(SceneRegion::new(scene, vec![name])?))
}

fn is_geotiff_source(path: &Path) -> bool {
    path.is_dir() || path.extension().is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
}

/// A source as the metadata records it: a file's name, never this machine's path.
fn file_name(source: &str) -> String {
    Path::new(source).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| source.to_owned())
}
