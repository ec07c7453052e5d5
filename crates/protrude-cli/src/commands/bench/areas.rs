//! `protrude bench --areas 1,4,16,32`: what a streamed frame costs against the area
//! (issue 23). The generated city of each size is built as a tileset (once, kept under
//! `--out/areas`), then drawn streamed with `protruded-exact` from a fixed-size tile
//! cache, framed whole from the air (the default view) and from a street near its
//! centre (the street view), at one image size. Each size runs in a child process of
//! its own, so that the process's peak memory is that size's. Reported per size and
//! view: the GPU time (median of the timed frames), the tiles drawn per level, the
//! cache's GPU bytes and the tiles resident, and beside them the bytes `mesh` would
//! need for the same area (measured on the 1 km city, extrapolated by texels for the
//! rest, and labelled so). Then, unless `--no-truth`, [`super::area_truth`] measures
//! the streamed frames against the full-resolution truth. Writes `areas.md`,
//! `areas.json` and `areas.svg`.

use super::area_truth::{self, Streaming, TruthReport};
use super::cities::{city_tileset, city_tileset_path};
use super::timing::time_frames;
use anyhow::{bail, Context, Result};
use plotters::prelude::*;
use protrude::{ImageSize, Method, RenderSettings};
use protrude_gpu::{FrameTargets, Renderer, StreamOptions, Uploads};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The views of the series: framed whole from the air, and from a street.
pub const AREA_VIEWS: [&str; 2] = ["default", "street"];

/// What the series asks for.
#[derive(Clone, Debug)]
pub struct AreaPlan {
    /// City sides, km.
    pub kms: Vec<u32>,
    /// The image size.
    pub size: ImageSize,
    /// Timed frames per view.
    pub frames: u32,
    /// The tile cache, MiB.
    pub cache_mib: u64,
    /// The level-of-detail error, pixels.
    pub max_error: f32,
    /// Where the tilesets and the reports go.
    pub out: PathBuf,
    /// `--backend`, passed on to the children.
    pub backend: Option<String>,
    /// Whether to measure the frames against the full-resolution truth too
    /// ([`super::area_truth`]; off with `--no-truth`).
    pub truth: bool,
}

impl AreaPlan {
    /// The plan of `--areas LIST` with the sizes and settings given.
    pub fn parse(list: &str, size: &str, frames: u32, cache_mib: u64, max_error: f32, out: &Path) -> Result<Self> {
        let kms = list
            .split(',')
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .map(|s| match s.parse::<u32>() {
                Ok(km) if (1..=protrude::builtin::city::MAX_CITY_KM).contains(&km) => Ok(km),
                _ => bail!("--areas: '{s}' is not a city side from 1 to {} km", protrude::builtin::city::MAX_CITY_KM),
            })
            .collect::<Result<Vec<_>>>()?;
        if kms.is_empty() {
            bail!("--areas: '{list}' names no city size");
        }
        let size = ImageSize::parse(size).context("--area-size")?;
        if cache_mib == 0 || !(max_error >= 0.0 && max_error.is_finite()) {
            bail!("--cache-mib must be at least 1 and --max-error a number of pixels, 0 or more");
        }
        Ok(AreaPlan {
            kms,
            size,
            frames: frames.max(1),
            cache_mib,
            max_error,
            out: out.to_owned(),
            backend: None,
            truth: true,
        })
    }

    /// The tileset of the `km` city.
    fn tileset(&self, km: u32) -> PathBuf {
        city_tileset_path(&self.out, km)
    }

    /// How the truth part streams: as this plan does.
    fn streaming(&self) -> Streaming<'_> {
        Streaming {
            cache_mib: self.cache_mib,
            max_error: self.max_error,
            out: &self.out,
            backend: self.backend.as_deref(),
        }
    }
}

/// One view of one size.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AreaView {
    /// The view's name.
    pub view: String,
    /// GPU time of the frame, median, ms.
    pub gpu_ms: f64,
    /// Tiles drawn per level (index 0: level 0).
    pub tiles_drawn: Vec<u32>,
    /// The tile cache's GPU bytes.
    pub gpu_bytes: u64,
    /// Tiles resident after the frame.
    pub resident: usize,
    /// Time to load the frame's tiles (a complete frame), ms.
    pub load_ms: f64,
}

/// One size.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AreaRow {
    /// The city's side, km.
    pub km: u32,
    /// Texels at level 0.
    pub level0_texels: u64,
    /// The tileset's bytes.
    pub tileset_bytes: u64,
    /// The views.
    pub views: Vec<AreaView>,
    /// The child process's peak resident memory, bytes.
    pub peak_memory_bytes: Option<u64>,
    /// `mesh`'s buffers for the same area, bytes: measured where `measured`, else
    /// extrapolated from the measured city's bytes per texel.
    pub mesh_bytes: Option<u64>,
    /// Whether `mesh_bytes` was measured.
    pub mesh_measured: bool,
}

#[derive(Serialize)]
struct AreaReport {
    command: String,
    adapter: String,
    size: [u32; 2],
    cache_mib: u64,
    max_error_px: f32,
    rows: Vec<AreaRow>,
    /// The largest city's GPU time over the smallest's, per view.
    ratios: Vec<(String, f64)>,
    /// The frames against the full-resolution truth, unless `--no-truth`.
    truth: Option<TruthReport>,
}

/// Runs the series: builds what is missing, runs each size in a child, writes the
/// reports.
pub fn run(plan: &AreaPlan, adapter: &str) -> Result<()> {
    std::fs::create_dir_all(plan.out.join("areas"))?;
    let exe = std::env::current_exe().context("finding this program to run the sizes")?;
    let mut rows: Vec<AreaRow> = Vec::new();
    for &km in &plan.kms {
        city_tileset(&exe, &plan.out, km)?;
        eprintln!("streaming the {km} km city");
        let mut child = Command::new(&exe);
        child.args(["bench", "--area-child", "--areas", &km.to_string(), "--area-size"]);
        child.arg(format!("{}x{}", plan.size.width, plan.size.height));
        child.args(["--frames", &plan.frames.to_string(), "--cache-mib", &plan.cache_mib.to_string()]);
        child.args(["--max-error", &plan.max_error.to_string(), "--out"]).arg(&plan.out);
        if let Some(b) = &plan.backend {
            child.args(["--backend", b]);
        }
        let output = child.output()?;
        if !output.status.success() {
            bail!("the {km} km city's run failed: {}", String::from_utf8_lossy(&output.stderr));
        }
        let line = String::from_utf8_lossy(&output.stdout);
        let row: AreaRow = serde_json::from_str(line.trim()).context("reading a size's report")?;
        rows.push(row);
    }
    extrapolate_mesh(&mut rows);
    let ratios = AREA_VIEWS
        .iter()
        .filter_map(|v| {
            let ms = |r: &AreaRow| r.views.iter().find(|x| x.view == *v).map(|x| x.gpu_ms);
            Some((v.to_string(), ms(rows.last()?)? / ms(rows.first()?)?))
        })
        .collect();
    let truth = if plan.truth { Some(area_truth::run(&plan.streaming(), &exe)?) } else { None };
    let report = AreaReport {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        adapter: adapter.to_owned(),
        size: [plan.size.width, plan.size.height],
        cache_mib: plan.cache_mib,
        max_error_px: plan.max_error,
        rows,
        ratios,
        truth,
    };
    std::fs::write(plan.out.join("areas.json"), serde_json::to_string_pretty(&report)?)?;
    std::fs::write(plan.out.join("areas.md"), markdown(&report))?;
    std::fs::write(plan.out.join("areas.svg"), chart(&report.rows)?)?;
    print!("{}", markdown(&report));
    println!("wrote {}/areas.md, areas.json and areas.svg", plan.out.display());
    Ok(())
}

/// One size, in the child: streams its tileset from each view and prints its row as
/// one JSON line.
pub fn run_child(plan: &AreaPlan, renderer: &Renderer) -> Result<()> {
    let km = plan.kms[0];
    let path = plan.tileset(km);
    let (overview, _) = protrude::tileset::open_overview(&path, crate::args::OVERVIEW_SIDE)?;
    let options =
        StreamOptions { cache_bytes: plan.cache_mib << 20, max_error_px: plan.max_error, ..Default::default() };
    let mut stream = renderer.open_stream(&path, options)?;
    let targets = FrameTargets::new(renderer.context(), plan.size);
    let settings = RenderSettings::default();
    let mut out = Vec::new();
    for view in AREA_VIEWS {
        let camera = crate::args::streamed_view(&path, &overview, view)?;
        let frame = stream.prepare(renderer.context(), &camera, plan.size, Uploads::Complete)?;
        let timing = time_frames(
            renderer,
            &targets,
            stream.scene(),
            &camera,
            Method::ProtrudedExact,
            &settings,
            1,
            plan.frames,
        )?;
        out.push(AreaView {
            view: view.to_owned(),
            gpu_ms: timing.median,
            tiles_drawn: frame.tiles_drawn,
            gpu_bytes: frame.gpu_bytes,
            resident: frame.resident,
            load_ms: frame.load_ms,
        });
    }
    let meta = stream.meta();
    // The mesh where the city fits one upload at 1 km: measured.
    let mesh_bytes = if km == 1 {
        let scene = protrude::tileset::open_tileset(&path)?;
        let stats = renderer.upload(&scene)?.build_mesh(renderer.context())?;
        Some(stats.vertex_bytes + stats.index_bytes)
    } else {
        None
    };
    let row = AreaRow {
        km,
        level0_texels: u64::from(meta.width) * u64::from(meta.height),
        tileset_bytes: std::fs::metadata(&path)?.len(),
        views: out,
        peak_memory_bytes: protrude_dsm::report::peak_memory(),
        mesh_measured: mesh_bytes.is_some(),
        mesh_bytes,
    };
    println!("{}", serde_json::to_string(&row)?);
    Ok(())
}

/// Fills the mesh bytes of the sizes not measured from the measured one's bytes per
/// texel (the cities are alike district by district).
fn extrapolate_mesh(rows: &mut [AreaRow]) {
    let Some(per_texel) =
        rows.iter().find(|r| r.mesh_measured).and_then(|r| r.mesh_bytes.map(|b| b as f64 / r.level0_texels as f64))
    else {
        return;
    };
    for r in rows.iter_mut().filter(|r| !r.mesh_measured) {
        r.mesh_bytes = Some((per_texel * r.level0_texels as f64) as u64);
    }
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / f64::from(1 << 20)
}

fn markdown(r: &AreaReport) -> String {
    let mut md = format!(
        "# Streaming against the area\n\n`{}` on {}, {}x{}, tile cache {} MiB, max error {} px; \
         `protruded-exact` streamed.\n\n",
        r.command, r.adapter, r.size[0], r.size[1], r.cache_mib, r.max_error_px
    );
    md += "| city | level-0 texels | tileset | view | GPU ms | tiles drawn (per level from 0) | cache on GPU | \
           resident | load ms | peak memory | mesh for the area |\n";
    md += "|---|---:|---:|---|---:|---|---:|---:|---:|---:|---:|\n";
    for row in &r.rows {
        let mesh = match (row.mesh_bytes, row.mesh_measured) {
            (Some(b), true) => format!("{:.0} MiB (measured)", mib(b)),
            (Some(b), false) => format!("{:.0} MiB (extrapolated)", mib(b)),
            (None, _) => "-".into(),
        };
        for v in &row.views {
            md += &format!(
                "| {} km | {:.3} G | {:.0} MiB | {} | {:.1} | {:?} | {:.0} MiB | {} | {:.0} | {} | {mesh} |\n",
                row.km,
                row.level0_texels as f64 / 1e9,
                mib(row.tileset_bytes),
                v.view,
                v.gpu_ms,
                v.tiles_drawn,
                mib(v.gpu_bytes),
                v.resident,
                v.load_ms,
                row.peak_memory_bytes.map(|b| format!("{:.0} MiB", mib(b))).unwrap_or_else(|| "-".into()),
            );
        }
    }
    md += "\n";
    for (view, ratio) in &r.ratios {
        md += &format!("- {view}: the largest city's GPU time is {ratio:.2}x the smallest's\n");
    }
    if let Some(truth) = &r.truth {
        md += &area_truth::markdown(truth);
    }
    md
}

fn chart(rows: &[AreaRow]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 380)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(380);
        let km: Vec<f64> = rows.iter().map(|r| f64::from(r.km)).collect();
        let (lo, hi) =
            (km.iter().copied().fold(f64::MAX, f64::min) / 1.4, km.iter().copied().fold(0.0, f64::max) * 1.4);
        let ms = |r: &AreaRow, v: &str| r.views.iter().find(|x| x.view == v).map_or(0.0, |x| x.gpu_ms);
        let top = rows.iter().flat_map(|r| AREA_VIEWS.map(|v| ms(r, v))).fold(0.0, f64::max).max(1e-3) * 1.2;
        let mut c = ChartBuilder::on(&left)
            .caption("GPU time of a streamed frame", ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(54)
            .build_cartesian_2d((lo..hi).log_scale().with_key_points(km.clone()), 0.0..top)?;
        c.configure_mesh()
            .x_label_formatter(&|v| format!("{} km", v.round()))
            .x_desc("city side (N x N km)")
            .y_desc("ms")
            .label_style(("sans-serif", 11))
            .draw()?;
        for (view, colour) in [("default", BLUE), ("street", RED)] {
            let points: Vec<(f64, f64)> = rows.iter().map(|r| (f64::from(r.km), ms(r, view))).collect();
            c.draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                .label(if view == "default" { "from the air" } else { "from a street" })
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
            c.draw_series(points.into_iter().map(|p| Circle::new(p, 4, colour.filled())))?;
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
        let memory = |r: &AreaRow| {
            [
                r.views.iter().map(|v| v.gpu_bytes).max().unwrap_or(0) as f64,
                r.peak_memory_bytes.unwrap_or(0) as f64,
                r.mesh_bytes.unwrap_or(0) as f64,
            ]
        };
        let top = rows.iter().flat_map(memory).fold(1.0, f64::max) / f64::from(1 << 20) * 2.0;
        let mut c = ChartBuilder::on(&right)
            .caption("memory (mesh: measured at 1 km, extrapolated)", ("sans-serif", 13))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(54)
            .build_cartesian_2d((lo..hi).log_scale().with_key_points(km), (1.0..top).log_scale())?;
        c.configure_mesh()
            .x_label_formatter(&|v| format!("{} km", v.round()))
            .x_desc("city side (N x N km)")
            .y_desc("MiB")
            .label_style(("sans-serif", 11))
            .draw()?;
        for (k, (label, colour)) in
            [("tile cache on the GPU", BLUE), ("process peak", GREEN), ("mesh buffers", RED)].into_iter().enumerate()
        {
            let points: Vec<(f64, f64)> =
                rows.iter().map(|r| (f64::from(r.km), (memory(r)[k] / f64::from(1 << 20)).max(1.0))).collect();
            c.draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
            c.draw_series(points.into_iter().map(|p| Circle::new(p, 4, colour.filled())))?;
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}
