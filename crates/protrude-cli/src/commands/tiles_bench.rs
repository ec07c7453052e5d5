//! `protrude tiles bench`: the build's throughput and memory against the area, on the
//! generated city of several sizes, each build a child process of its own so that its
//! peak memory is its own; and the 1 km city's archive against its scene folder.
//! Writes `tiles-bench.md`, `tiles-bench.json` and `tiles-bench.svg`.

use anyhow::{bail, Context, Result};
use clap::Args;
use plotters::prelude::*;
use protrude::import::output::ImportedScene;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Options of `protrude tiles bench`.
#[derive(Args, Debug)]
pub struct TilesBenchArgs {
    /// City sizes to build, km a side (each N x N km).
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8,16,32")]
    city_km: Vec<u32>,
    /// Threads of each build; default: one per core.
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Where the report and the archives go (archives are deleted after measuring
    /// unless --keep).
    #[arg(long, default_value = "out/tiles-bench")]
    out: PathBuf,
    /// Keep the archives.
    #[arg(long)]
    keep: bool,
}

/// One build measured.
#[derive(Clone, Debug, Serialize)]
struct Row {
    km: u32,
    level0_texels: u64,
    tiles: u64,
    levels: u8,
    bytes: u64,
    seconds: f64,
    texels_per_second: f64,
    peak_memory_bytes: Option<u64>,
}

#[derive(Serialize)]
struct Report {
    command: String,
    threads: usize,
    rows: Vec<Row>,
    /// The 1 km city: the archive's bytes and the scene folder's (heightmap, texture and
    /// facade map PNGs and the scene file, as the importers write them).
    city_1km_archive_bytes: Option<u64>,
    city_1km_scene_folder_bytes: u64,
}

/// Runs the command.
pub fn run(args: TilesBenchArgs) -> Result<()> {
    if args.city_km.is_empty() {
        bail!("--city-km needs at least one size");
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let exe = std::env::current_exe().context("finding the protrude binary")?;
    let mut rows = Vec::new();
    for &km in &args.city_km {
        let archive = args.out.join(format!("city-{km}km.pmtiles"));
        eprintln!("building the {km} km city ...");
        let out = Command::new(&exe)
            .args(["tiles", "build", "city", "--city-km", &km.to_string(), "--force", "--json"])
            .args(["--jobs", &args.jobs.to_string(), "--out"])
            .arg(&archive)
            .output()
            .context("running tiles build")?;
        if !out.status.success() {
            bail!("the {km} km build failed: {}", String::from_utf8_lossy(&out.stderr).trim());
        }
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).context("reading the build's report")?;
        let num = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let row = Row {
            km,
            level0_texels: num("level0_texels") as u64,
            tiles: num("tiles") as u64,
            levels: num("levels") as u8,
            bytes: num("bytes") as u64,
            seconds: num("seconds"),
            texels_per_second: num("texels_per_second"),
            peak_memory_bytes: r["peak_memory_bytes"].as_u64(),
        };
        eprintln!(
            "  {:.1} s, {:.2} Mtexels/s, {}",
            row.seconds,
            row.texels_per_second / 1e6,
            mib(row.peak_memory_bytes)
        );
        rows.push(row);
        if !args.keep {
            let _ = std::fs::remove_file(&archive);
        }
    }
    let folder = scene_folder_bytes(&args.out.join("city-1km-scene"))?;
    let report = Report {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        threads: if args.jobs == 0 {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        } else {
            args.jobs
        },
        city_1km_archive_bytes: rows.iter().find(|r| r.km == 1).map(|r| r.bytes),
        city_1km_scene_folder_bytes: folder,
        rows,
    };
    let md = markdown(&report);
    print!("{md}");
    std::fs::write(args.out.join("tiles-bench.md"), &md)?;
    std::fs::write(args.out.join("tiles-bench.json"), serde_json::to_string_pretty(&report)?)?;
    std::fs::write(args.out.join("tiles-bench.svg"), chart(&report.rows)?)?;
    eprintln!("wrote {}/tiles-bench.md, .json and .svg", args.out.display());
    Ok(())
}

/// Writes the 1 km city's scene folder as the importers write one
/// ([`ImportedScene::write`]) and returns its bytes.
fn scene_folder_bytes(dir: &Path) -> Result<u64> {
    let city = protrude::builtin::default_city()?;
    let facade = city.facade_map.clone().context("the generated city has a facade map")?;
    let scene = ImportedScene::new(
        city.name.clone(),
        city.base,
        city.heightfield.clone(),
        city.texture.clone(),
        facade,
        city.height_scale(),
    );
    let comment = "the generated 1 km city, as `protrude tiles bench` writes it";
    let files = scene.write::<protrude_dsm::Stage>(dir, true, &scene.scene_file(), comment, &mut |_| {})?;
    let mut total = 0;
    for file in files {
        total += std::fs::metadata(&file).with_context(|| format!("measuring {}", file.display()))?.len();
    }
    Ok(total)
}

fn mib(bytes: Option<u64>) -> String {
    bytes.map(|b| format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64)).unwrap_or_else(|| "-".into())
}

fn markdown(report: &Report) -> String {
    let mut md = String::from("# Tileset builds: the generated city\n\n");
    md += &format!("`{}`, {} threads.\n\n", report.command, report.threads);
    md += "| city | level-0 texels | tiles | levels | archive | time | Mtexels/s | peak memory |\n";
    md += "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for r in &report.rows {
        md += &format!(
            "| {} km | {:.3} G | {} | {} | {:.1} MiB | {:.1} s | {:.2} | {} |\n",
            r.km,
            r.level0_texels as f64 / 1e9,
            r.tiles,
            r.levels,
            r.bytes as f64 / (1u64 << 20) as f64,
            r.seconds,
            r.texels_per_second / 1e6,
            mib(r.peak_memory_bytes)
        );
    }
    if let Some(a) = report.city_1km_archive_bytes {
        md += &format!(
            "\nThe 1 km city: archive {:.2} MiB against its scene folder's {:.2} MiB ({:.2}x).\n",
            a as f64 / (1u64 << 20) as f64,
            report.city_1km_scene_folder_bytes as f64 / (1u64 << 20) as f64,
            a as f64 / report.city_1km_scene_folder_bytes as f64
        );
    }
    md
}

fn chart(rows: &[Row]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 380)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(380);
        let km: Vec<f64> = rows.iter().map(|r| r.km as f64).collect();
        let (lo, hi) =
            (km.iter().copied().fold(f64::MAX, f64::min) / 1.4, km.iter().copied().fold(0.0, f64::max) * 1.4);
        for (area, title, value, unit) in [
            (&left, "build throughput", (|r: &Row| r.texels_per_second / 1e6) as fn(&Row) -> f64, "Mtexels/s"),
            (&right, "peak memory", |r: &Row| r.peak_memory_bytes.unwrap_or(0) as f64 / (1u64 << 20) as f64, "MiB"),
        ] {
            let top = rows.iter().map(value).fold(0.0, f64::max).max(1e-3) * 1.2;
            let mut c = ChartBuilder::on(area)
                .caption(format!("{title} against city size"), ("sans-serif", 15))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(54)
                .build_cartesian_2d((lo..hi).log_scale().with_key_points(km.clone()), 0.0..top)?;
            c.configure_mesh()
                .x_label_formatter(&|v| format!("{} km", v.round()))
                .x_desc("city side (N x N km)")
                .y_desc(unit)
                .label_style(("sans-serif", 11))
                .draw()?;
            let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.km as f64, value(r))).collect();
            c.draw_series(LineSeries::new(points.clone(), BLUE.stroke_width(2)))?;
            c.draw_series(points.into_iter().map(|p| Circle::new(p, 4, BLUE.filled())))?;
        }
        root.present()?;
    }
    Ok(svg)
}
