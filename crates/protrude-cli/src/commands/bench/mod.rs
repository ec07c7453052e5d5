//! `protrude bench`: every method on the benchmark scenes, at several sizes, from the
//! standard views, timed over repeated frames; a table (or one JSON object),
//! `bench.md`, and two charts: frame time per method and size, and frame time
//! against heightmap size.
//!
//! This module runs the command; its parts:
//!
//! - [`contenders`]: the methods and settings timed, and the two references the
//!   ratios are taken to (`protruded-aux` at the paper's 50+8 steps, and `mesh`);
//! - [`timing`]: timing one contender's frames;
//! - [`report`]: the rows, the ratios, and the per-view summary the charts show;
//! - [`table`], [`markdown`] and [`charts`]: the printed table, `bench.md`, and the
//!   two SVG charts;
//! - [`areas`]: `--areas`, a streamed tileset's cost and memory against its area, and
//!   [`area_truth`], its frames against the full-resolution truth.

pub mod area_truth;
pub mod areas;
pub mod charts;
pub mod cities;
pub mod contenders;
pub mod markdown;
pub mod report;
pub mod table;
pub mod timing;

use self::charts::{methods_chart, scaling_chart};
use self::contenders::{contenders, scaling_contenders, Contender};
use self::markdown::{markdown, utc_date, ChartLinks};
use self::report::{fill_ratios, summarise, CostFitRow, MeshRow, Report, Row, ScalingRow, ScalingSetup};
use self::timing::time_contender;
use crate::args::{open_named_scene, GpuArgs, LightArgs, HELSINKI};
use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use protrude::views::{self, STANDARD_VIEWS};
use protrude::{builtin, ImageSize, Method};
use protrude_gpu::{FrameTargets, GpuScene, Renderer};
use protrude_truth::{coverage_mismatch, trace_with, TraceOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The scene whose content the heightmap-size series blows up.
const SCALING_SCENE: &str = "city";
/// The view of the heightmap-size series.
const SCALING_VIEW: &str = "oblique";

/// Options of `protrude bench`.
#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    /// Methods, comma separated, or `all`. Each runs at its default settings;
    /// `protruded-aux` also at the paper's 50+8 steps, with the search bounds and as
    /// published (the reference of the ratios).
    #[arg(long, default_value = "all")]
    methods: String,
    /// Scenes, comma separated: box, block, city, helsinki (imported from
    /// data/helsinki.osm.pbf), or scene files (TOML or heightmap PNG).
    #[arg(long, default_value = "box,block,city,helsinki")]
    scene: String,
    /// Image sizes, comma separated, each WxH.
    #[arg(long, default_value = "640x480,1000x1000,1920x1080")]
    sizes: String,
    /// Views, comma separated (the names of `render --view`), or `standard`: the five
    /// views of Table 2.
    #[arg(long, default_value = "standard")]
    views: String,
    /// Timed frames per measurement (the median and the min-max spread are reported).
    #[arg(long, default_value_t = 5)]
    frames: u32,
    /// Untimed frames before the timed ones, after the one frame read back for the
    /// fetch and iteration counts and the coverage.
    #[arg(long, default_value_t = 2)]
    warmup: u32,
    /// Skip the exact CPU ground truth (traced once per scene, size and view and shared
    /// by the methods; slow at large sizes on few cores): no coverage mismatch. With
    /// --areas: no measurement against the full-resolution truth.
    #[arg(long)]
    no_truth: bool,
    /// Heightmap sides of the heightmap-size series (the city sampled down to 256² and
    /// blown up to each; multiples of 256), comma separated, or `none`. An 8192²
    /// heightmap is 256 MiB of f32.
    #[arg(long, default_value = "256,1024,4096,8192")]
    scaling_sides: String,
    /// Image size of the heightmap-size series, WxH.
    #[arg(long, default_value = "1000x1000")]
    scaling_size: String,
    /// The folder to write bench.md, bench.json and the charts into.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// Print one JSON object on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Draw every ground tile, even those outside the view (culling off for every
    /// contender), to measure what culling saves.
    #[arg(long)]
    no_culling: bool,
    /// `hybrid`'s cost model, a TOML file (see `render --hybrid-costs`); default: the
    /// costs measured on lavapipe. Whatever `hybrid` runs with, the bench fits the
    /// costs to this run's `mesh` and `protruded-exact` frames and writes them to
    /// `hybrid-costs.toml` in --out, for this device.
    #[arg(long, value_name = "FILE")]
    hybrid_costs: Option<PathBuf>,
    #[command(flatten)]
    gpu: GpuArgs,
    /// `--light lit`: time every method also lit (a second row, "METHOD lit", by the
    /// `--sun`, with shadows unless `--no-shadows`), to measure what light costs; the
    /// main rows stay unlit.
    #[command(flatten)]
    light: LightArgs,
    /// Instead of the method benchmark: the streaming area series. The generated city of
    /// each size (km a side, comma separated, e.g. 1,4,16,32) is built as a tileset (once,
    /// kept in --out/areas) and drawn streamed with protruded-exact, framed whole from the
    /// air and from a street; GPU time and memory against the area, with mesh's memory
    /// for the same area beside them. Then (unless --no-truth) the 4 km city near and the
    /// 8 km city far against the full-resolution truth, through protrude compare: class
    /// and shadow mismatch near, FLIP against level 0's far. Writes areas.md, areas.json
    /// and areas.svg.
    #[arg(long, value_name = "KM,...")]
    areas: Option<String>,
    /// Image size of the area series, WxH.
    #[arg(long, default_value = "1000x1000")]
    area_size: String,
    /// The area series' tile cache, MiB.
    #[arg(long, value_name = "MIB", default_value_t = protrude_gpu::stream::DEFAULT_CACHE_MIB)]
    cache_mib: u64,
    /// The area series' level-of-detail error, pixels.
    #[arg(long, value_name = "PX", default_value_t = protrude_gpu::stream::DEFAULT_MAX_ERROR_PX)]
    max_error: f32,
    /// One size of the area series, in a process of its own (internal).
    #[arg(long, hide = true)]
    area_child: bool,
}

/// What the options ask for, checked before anything is loaded or a GPU opened.
struct Plan {
    contenders: Vec<Contender>,
    scenes: Vec<String>,
    sizes: Vec<ImageSize>,
    views: Vec<String>,
    scaling_sides: Vec<u32>,
    scaling_size: ImageSize,
}

impl Plan {
    fn new(args: &BenchArgs) -> Result<Self> {
        let methods = Method::parse_list(&args.methods).context("--methods")?;
        let scenes = names("--scene", &args.scene)?;
        for s in &scenes {
            if !(builtin::NAMES.contains(&s.as_str()) || s == HELSINKI || Path::new(s).exists()) {
                bail!(
                    "--scene: unknown scene '{s}' (expected one of: {}, {HELSINKI}, or an existing scene file)",
                    builtin::NAMES.join(", ")
                );
            }
        }
        let sizes = names("--sizes", &args.sizes)?
            .iter()
            .map(|s| ImageSize::parse(s).context("--sizes"))
            .collect::<Result<Vec<_>>>()?;
        let views = if args.views.trim() == "standard" {
            STANDARD_VIEWS.iter().map(|v| v.name.to_string()).collect()
        } else {
            let views = names("--views", &args.views)?;
            if let Some(v) = views.iter().find(|v| !views::NAMES.contains(&v.as_str())) {
                bail!("--views: unknown view '{v}' (expected standard or some of: {})", views::NAMES.join(", "));
            }
            views
        };
        if args.frames == 0 {
            bail!("--frames: must be at least 1");
        }
        let scaling_sides = if args.scaling_sides.trim() == "none" {
            Vec::new()
        } else {
            names("--scaling-sides", &args.scaling_sides)?
                .iter()
                .map(|s| match s.parse::<u32>() {
                    Ok(side) if side > 0 && side.is_multiple_of(builtin::UPSAMPLED_COARSE_SIDE) => Ok(side),
                    _ => bail!(
                        "--scaling-sides: '{s}' is not a positive multiple of {} texels",
                        builtin::UPSAMPLED_COARSE_SIDE
                    ),
                })
                .collect::<Result<Vec<_>>>()?
        };
        let scaling_size = ImageSize::parse(&args.scaling_size).context("--scaling-size")?;
        args.gpu.tiling()?;
        let light = args.light.lighting(false)?;
        let mut all = contenders(&methods);
        if args.no_culling {
            all.iter_mut().for_each(|c| c.settings.cull_tiles = false);
        }
        if let Some(path) = &args.hybrid_costs {
            let costs = protrude::HybridCosts::read(path)?;
            all.iter_mut().for_each(|c| c.settings.hybrid = costs);
        }
        if light.lit {
            all = all.into_iter().flat_map(|c| [c.clone(), c.lit(light)]).collect();
        }
        Ok(Plan { contenders: all, scenes, sizes, views, scaling_sides, scaling_size })
    }

    /// Measurements in all, for the progress bar.
    fn measurements(&self) -> u64 {
        let main = self.scenes.len() * self.sizes.len() * self.views.len() * self.contenders.len();
        (main + self.scaling_sides.len() * scaling_contenders().len()) as u64
    }
}

/// The comma-separated names of an option, trimmed; none at all is an error.
fn names(option: &str, list: &str) -> Result<Vec<String>> {
    let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
    if names.is_empty() {
        bail!("{option}: '{list}' names nothing");
    }
    Ok(names)
}

/// Runs the command.
pub fn run(args: BenchArgs) -> Result<()> {
    let started = Instant::now();
    if let Some(list) = &args.areas {
        let mut plan =
            areas::AreaPlan::parse(list, &args.area_size, args.frames, args.cache_mib, args.max_error, &args.out)?;
        plan.backend = args.gpu.backend.clone();
        plan.truth = !args.no_truth;
        if args.area_child {
            return areas::run_child(&plan, &args.gpu.renderer()?);
        }
        let adapter = args.gpu.renderer()?.context().adapter_label.clone();
        return areas::run(&plan, &adapter);
    }
    let plan = Plan::new(&args)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let renderer = args.gpu.renderer()?;
    let tiling = args.gpu.tiling()?;

    let bar = ProgressBar::new(plan.measurements());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );

    let mut rows = Vec::new();
    let mut meshes = Vec::new();
    // The frames `hybrid`'s costs are fitted to: (predictors, ms) of mesh and exact.
    let (mut mesh_frames, mut walk_frames, mut fit_frames) = (Vec::new(), Vec::new(), Vec::new());
    for name in &plan.scenes {
        bar.set_message(format!("loading {name}"));
        let scene = open_named_scene(name)?;
        let gpu_scene = renderer.upload_tiled(&scene, tiling).with_context(|| format!("uploading {name}"))?;
        for &size in &plan.sizes {
            let targets = FrameTargets::new(renderer.context(), size);
            for view in &plan.views {
                let camera = views::by_name(&scene, view)?;
                let truth = (!args.no_truth).then(|| {
                    bar.set_message(format!("{name} {}x{} {view}: ground truth", size.width, size.height));
                    trace_with(&scene, &camera, size, &TraceOptions::default())
                });
                let mut plain_ms = [None, None];
                for contender in &plan.contenders {
                    bar.set_message(format!("{name} {}x{} {view} {}", size.width, size.height, contender.label));
                    let (frame, timing) =
                        time_contender(&renderer, &targets, &gpu_scene, &camera, contender, args.warmup, args.frames)?;
                    if contender.label == Method::Mesh.name() {
                        plain_ms[0] = Some(timing.median);
                    }
                    if contender.label == Method::ProtrudedExact.name() {
                        plain_ms[1] = Some(timing.median);
                    }
                    let m = contender.settings.march;
                    rows.push(Row {
                        contender: contender.label.clone(),
                        method: contender.method.name(),
                        linear_steps: m.linear_steps,
                        binary_steps: m.binary_steps,
                        scene: scene.name.clone(),
                        size: [size.width, size.height],
                        view: view.clone(),
                        gpu_ms: timing,
                        fetches_per_pixel: frame.mean_fetches(),
                        iterations_per_pixel: frame.iteration_stats().map(|s| s.0),
                        iterations_max: frame.iteration_stats().map(|s| s.1),
                        coverage_mismatch: truth.as_ref().map(|t| coverage_mismatch(t, &frame)).transpose()?,
                        ratio_to_aux_50_8: None,
                        ratio_to_mesh: None,
                    });
                    bar.inc(1);
                }
                if let (Some(shape), [Some(mesh_ms), Some(walk_ms)]) = (gpu_scene.mesh_shape(), plain_ms) {
                    let x = protrude_gpu::hybrid::predictors(&gpu_scene, &camera, size, &shape);
                    fit_frames.push((scene.name.clone(), view.clone(), [size.width, size.height]));
                    mesh_frames.push((x, mesh_ms));
                    walk_frames.push((x, walk_ms));
                }
            }
        }
        meshes.extend(gpu_scene.mesh_stats().map(|s| MeshRow::new(&scene.name, &s)));
    }
    fill_ratios(&mut rows);

    let mut skipped = Vec::new();
    let scaling = scaling_series(&renderer, &plan, tiling, args.warmup, args.frames, &bar, &mut skipped)?;
    bar.finish_and_clear();

    let ctx = renderer.context();
    let clock = if ctx.timestamps { "gpu" } else { "wall" };
    let clock_label = if ctx.timestamps { "GPU" } else { "wall-clock" };
    let mut command: Vec<String> = std::env::args().collect();
    if let Some(first) = command.first_mut() {
        *first = "protrude".into();
    }
    let mut report = Report {
        adapter: ctx.adapter_label.clone(),
        backend: format!("{:?}", ctx.backend()).to_lowercase(),
        clock,
        frames: args.frames,
        warmup: args.warmup,
        spread: "min-max",
        truth: !args.no_truth,
        date: utc_date(),
        seconds: 0.0,
        command: command.join(" "),
        rows,
        scaling_setup: (!plan.scaling_sides.is_empty()).then(|| ScalingSetup {
            scene: SCALING_SCENE.into(),
            size: [plan.scaling_size.width, plan.scaling_size.height],
            view: SCALING_VIEW.into(),
        }),
        scaling,
        skipped,
        meshes,
        hybrid_costs: None,
        hybrid_fit: Vec::new(),
        files: Vec::new(),
    };

    let write = |file: &str, text: &str| -> Result<String> {
        let path = args.out.join(file);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        Ok(path.display().to_string())
    };
    let methods_svg = "gpu-ms.svg";
    let scaling_svg = "scaling.svg";
    report.files.push(write(methods_svg, &methods_chart(&summarise(&report.rows), clock_label)?)?);
    let scaling_written = match &report.scaling_setup {
        Some(setup) if !report.scaling.is_empty() => {
            report.files.push(write(scaling_svg, &scaling_chart(&report.scaling, setup, clock_label)?)?);
            true
        }
        _ => false,
    };
    report.seconds = started.elapsed().as_secs_f64();
    let links = ChartLinks { methods: Some(methods_svg), scaling: scaling_written.then_some(scaling_svg) };
    let fitted = protrude_gpu::hybrid::fit_costs(&mesh_frames, &walk_frames);
    if let Some(costs) = &fitted {
        let note = format!("hybrid's costs on {}, fitted by protrude bench on {}", report.adapter, report.date);
        report.files.push(write("hybrid-costs.toml", &costs.to_toml(&note))?);
        report.hybrid_fit = fit_frames
            .into_iter()
            .zip(mesh_frames.iter().zip(&walk_frames))
            .map(|((scene, view, size), ((x, mesh_ms), (_, walk_ms)))| {
                let (mesh_predicted_ms, walk_predicted_ms) = protrude_gpu::hybrid::predicted_ms(costs, x);
                CostFitRow {
                    scene,
                    view,
                    size,
                    mesh_ms: *mesh_ms,
                    mesh_predicted_ms,
                    walk_ms: *walk_ms,
                    walk_predicted_ms,
                }
            })
            .collect();
    }
    report.hybrid_costs = fitted;
    let md = markdown(&report, &links);
    report.files.push(args.out.join("bench.md").display().to_string());
    report.files.push(args.out.join("bench.json").display().to_string());
    write("bench.md", &md)?;
    let json = serde_json::to_string_pretty(&report)?;
    write("bench.json", &json)?;

    if args.json {
        println!("{json}");
    } else {
        print!("{}", table::text(&report));
        println!("wrote {} in {:.1} s", report.files.join(", "), report.seconds);
    }
    Ok(())
}

/// The heightmap-size series: the city blown up to each of the plan's sides, timed
/// with the scaling contenders. A side the device cannot hold is skipped and said so.
fn scaling_series(
    renderer: &Renderer,
    plan: &Plan,
    tiling: protrude_gpu::Tiling,
    warmup: u32,
    frames: u32,
    bar: &ProgressBar,
    skipped: &mut Vec<String>,
) -> Result<Vec<ScalingRow>> {
    let mut out = Vec::new();
    if plan.scaling_sides.is_empty() {
        return Ok(out);
    }
    bar.set_message(format!("generating {SCALING_SCENE}"));
    let source = open_named_scene(SCALING_SCENE)?;
    let contenders = scaling_contenders();
    let size = plan.scaling_size;
    let targets = FrameTargets::new(renderer.context(), size);
    for &side in &plan.scaling_sides {
        bar.set_message(format!("{SCALING_SCENE} at {side}²: uploading"));
        let scene = builtin::upsampled(&source, side)?;
        let gpu_scene: GpuScene = match renderer.upload_tiled(&scene, tiling) {
            Ok(g) => g,
            Err(e) => {
                skipped.push(format!("heightmap {side}²: {e}"));
                bar.inc(contenders.len() as u64);
                continue;
            }
        };
        let camera = views::by_name(&scene, SCALING_VIEW)?;
        for contender in &contenders {
            bar.set_message(format!("{SCALING_SCENE} at {side}²: {}", contender.label));
            let (frame, timing) = time_contender(renderer, &targets, &gpu_scene, &camera, contender, warmup, frames)?;
            out.push(ScalingRow {
                contender: contender.label.clone(),
                method: contender.method.name(),
                side,
                ground_tiles: gpu_scene.ground_tiles().counts(),
                heightmap_bytes: gpu_scene.heightmap_bytes(),
                gpu_ms: timing,
                fetches_per_pixel: frame.mean_fetches(),
                iterations_per_pixel: frame.iteration_stats().map(|s| s.0),
            });
            bar.inc(1);
        }
    }
    Ok(out)
}
