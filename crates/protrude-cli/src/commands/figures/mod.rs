//! `protrude figures`: the paper's figures and its Table 2, rendered, measured and
//! written with a report.
//!
//! This module runs the command; [`catalogue`] lists every figure (which scene, view,
//! method and settings reproduce it) and [`report`] writes `report.md`.

pub mod catalogue;
pub mod report;

use self::catalogue::{catalogue, Figure};
use self::report::{FigureEntry, PrecisionEntry, Report, TableEntry};
use crate::args::{open_named_scene, GpuArgs, LightArgs, HELSINKI};
use crate::measure::{measure, Truth};
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use protrude::frame::save_png_attributed;
use protrude::views::STANDARD_VIEWS;
use protrude::{builtin, ImageSize, Method, RenderSettings, Scene};
use std::path::PathBuf;

/// Options of `protrude figures`.
#[derive(Args, Clone, Debug)]
pub struct FiguresArgs {
    /// The folder to write the figures and `report.md` into.
    #[arg(long, default_value = "out/figures")]
    out: PathBuf,
    /// Image size of every panel, WxH.
    #[arg(long, default_value = "640x480")]
    size: String,
    /// Timed renders per measurement after the one kept.
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    #[command(flatten)]
    gpu: GpuArgs,
    /// The sun of the lit figures (`--sun`; `--light` and `--no-shadows` are ignored:
    /// the geometry figures stay unlit, the lit ones cast shadows).
    #[command(flatten)]
    light: LightArgs,
}

/// Runs the command.
pub fn run(args: FiguresArgs) -> Result<()> {
    let size = ImageSize::parse(&args.size)?;
    let sun = args.light.lighting(true)?.sun;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let Some(renderer) = args.gpu.renderer_or_cpu()? else {
        return run_on_cpu(&args, size, sun);
    };
    let figures = catalogue();
    let table_scenes = ["box", "block"];
    let precision_methods = precision_methods();
    let total = figures.len()
        + table_scenes.len() * STANDARD_VIEWS.len() * Method::ALL.len()
        + PRECISION_SCENES.len() * (STANDARD_VIEWS.len() + 2) * precision_methods.len();
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").expect("a valid template").progress_chars("=> "),
    );

    let mut figure_entries = Vec::new();
    let mut helsinki: Option<Scene> = None;
    let mut attributions = Vec::new();
    for fig in &figures {
        bar.set_message(fig.id.clone());
        let scene = figure_scene(fig, &mut helsinki)?;
        if let Some(a) = &scene.attribution {
            if !attributions.contains(a) {
                attributions.push(a.clone());
            }
        }
        let gpu_scene = renderer.upload(&scene)?;
        let (camera, settings) = figure_view(fig, &scene, sun)?;
        let truth = Truth::trace(&scene, &camera, size, &settings, 1);
        let (frame, metrics) = measure(&renderer, &gpu_scene, &scene, &camera, fig.method, &settings, size, 0, &truth)?;
        let reference = truth.for_method(fig.method);
        let mut pair = image::RgbaImage::new(size.width * 2, size.height);
        image::imageops::replace(&mut pair, &frame.color_image(), 0, 0);
        image::imageops::replace(&mut pair, &reference.color_image(), size.width as i64, 0);
        save_png_attributed(&pair, scene.attribution.as_deref(), &args.out.join(format!("{}.png", fig.id)))?;
        figure_entries.push(FigureEntry { id: fig.id.clone(), caption: fig.caption, metrics });
        bar.inc(1);
    }

    let settings = RenderSettings::default();
    let mut table = Vec::new();
    for name in table_scenes {
        let scene = builtin::by_name(name, None)?;
        let gpu_scene = renderer.upload(&scene)?;
        for view in &STANDARD_VIEWS {
            let camera = view.camera(&scene).with_context(|| format!("view {}", view.name))?;
            let truth = Truth::trace(&scene, &camera, size, &settings, 1);
            for &method in Method::ALL {
                bar.set_message(format!("{name} {} {method}", view.name));
                let (_, metrics) =
                    measure(&renderer, &gpu_scene, &scene, &camera, method, &settings, size, args.repeat, &truth)?;
                table.push(TableEntry { scene: name, view: view.name, metrics });
                bar.inc(1);
            }
        }
    }

    // Precision: the exact method beside the paper's full method at its two settings,
    // on every scene, from the standard views and from the street and a courtyard.
    let mut precision = Vec::new();
    for name in PRECISION_SCENES {
        let scene = scene_named(name, &mut helsinki)?;
        if let Some(a) = &scene.attribution {
            if !attributions.contains(a) {
                attributions.push(a.clone());
            }
        }
        let gpu_scene = renderer.upload(&scene)?;
        for (view, camera) in protrude::views::measured(&scene)? {
            let truth = Truth::trace(&scene, &camera, size, &settings, 1);
            for (label, method, settings) in &precision_methods {
                bar.set_message(format!("{name} {view} {label}"));
                let (_, metrics) =
                    measure(&renderer, &gpu_scene, &scene, &camera, *method, settings, size, args.repeat, &truth)?;
                precision.push(PrecisionEntry { scene: name, view, label, metrics });
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();

    let report = Report {
        adapter: renderer.context().adapter_label.clone(),
        size: [size.width, size.height],
        settings: format!(
            "{} linear steps, {} binary steps, delta {}",
            settings.march.linear_steps, settings.march.binary_steps, settings.steep.delta
        ),
        figures: figure_entries,
        table,
        precision,
        attributions,
    };
    let path = args.out.join("report.md");
    std::fs::write(&path, report.markdown()).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} figures and {}", figures.len(), path.display());
    Ok(())
}

/// `figures` without a GPU: each figure's exact reference, traced on the CPU (the
/// right half of the GPU run's pairs), and a report saying what was not measured.
fn run_on_cpu(args: &FiguresArgs, size: ImageSize, sun: protrude::Sun) -> Result<()> {
    let figures = catalogue();
    let mut helsinki: Option<Scene> = None;
    let mut rows = String::new();
    let bar = ProgressBar::new(figures.len() as u64);
    for fig in &figures {
        bar.set_message(fig.id.clone());
        let scene = figure_scene(fig, &mut helsinki)?;
        let (camera, settings) = figure_view(fig, &scene, sun)?;
        let frame = Truth::trace_for(&scene, &camera, size, fig.method, &settings);
        let file = format!("{}.png", fig.id);
        frame.save_color_png_attributed(scene.attribution.as_deref(), &args.out.join(&file))?;
        rows.push_str(&format!("| [{}]({file}) | {} |\n", fig.id, fig.caption));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let report = format!(
        "# Figures, without a GPU\n\nThere was no GPU, so each figure is only its exact reference, traced on the \
         CPU at {}x{}: the surface its method approximates (walls with facades for the methods that detect \
         them). The methods themselves, Table 2 and the precision table need a GPU and were not measured.\n\n\
         | figure | caption |\n|---|---|\n{rows}",
        size.width, size.height
    );
    let path = args.out.join("report.md");
    std::fs::write(&path, report).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} reference figures (CPU, no GPU methods) and {}", figures.len(), path.display());
    Ok(())
}

/// The scene of figure `fig` (Helsinki imported once, into `helsinki`), with its cars.
fn figure_scene(fig: &Figure, helsinki: &mut Option<Scene>) -> Result<Scene> {
    let mut scene = match builtin::default_height_scale(fig.scene) {
        Some(base) => builtin::by_name(fig.scene, Some(base * fig.height_factor))?,
        None => scene_named(fig.scene, helsinki)?,
    };
    // The city and imported scenes are in metres.
    for car in protrude::model::props::street_cars(&scene, fig.cars, 1.0) {
        scene.add_model(car)?;
    }
    Ok(scene)
}

/// The camera and settings of figure `fig`: from the street or its view, lit by
/// `sun` where it is lit.
fn figure_view(fig: &Figure, scene: &Scene, sun: protrude::Sun) -> Result<(protrude::Camera, RenderSettings)> {
    let camera = if fig.street {
        protrude::views::street_view(scene)
    } else {
        fig.view.camera(scene).with_context(|| format!("figure {}", fig.id))?
    };
    let mut settings = fig.settings;
    if fig.lit {
        settings.light = protrude::Lighting::lit(sun);
    }
    Ok((camera, settings))
}

/// The scenes of the precision table: the paper's two and two whole cities.
const PRECISION_SCENES: [&str; 4] = ["box", "block", "city", HELSINKI];

/// The methods of the precision table: the paper's full method at its two step
/// counts (32+8, our default, and 50+8, the paper's finer setting), with its wall
/// detection at 50+8, and the exact one.
fn precision_methods() -> Vec<(&'static str, Method, RenderSettings)> {
    let steps = |linear| RenderSettings {
        march: protrude::MarchSettings { linear_steps: linear, binary_steps: 8 },
        ..RenderSettings::default()
    };
    // protruded-steep is protruded-aux plus §4.2's wall detection: the same search,
    // so the same coverage, and a wall accuracy to compare.
    vec![
        ("protruded-aux 32+8", Method::ProtrudedAux, steps(32)),
        ("protruded-aux 50+8", Method::ProtrudedAux, steps(50)),
        ("protruded-steep 50+8", Method::ProtrudedSteep, steps(50)),
        ("protruded-exact", Method::ProtrudedExact, RenderSettings::default()),
    ]
}

/// A scene of the figures by name: a built-in at its own height scale, or
/// [`HELSINKI`], imported once into `helsinki` and cloned from there after.
fn scene_named(name: &str, helsinki: &mut Option<Scene>) -> Result<Scene> {
    if name != HELSINKI {
        return Ok(builtin::by_name(name, None)?);
    }
    if let Some(scene) = helsinki {
        return Ok(scene.clone());
    }
    let scene = open_named_scene(HELSINKI)?;
    *helsinki = Some(scene.clone());
    Ok(scene)
}
