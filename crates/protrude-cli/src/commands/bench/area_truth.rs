//! `bench --areas`' second part: the streamed frame against the full-resolution truth
//! (issue 23's accuracy targets), each measurement one `protrude compare` run in a child
//! process (so its numbers are exactly what `compare` reports for the same command):
//!
//! - **exact where near**: the 4 km city lit, from its street view and from a low
//!   oblique eye (80 m up, 1.5 km south of the centre, looking north-east at a point
//!   300 m south of it): class and shadow mismatch of the streamed frame;
//! - **honest where far**: the 8 km city from its far and default views at 480x360,
//!   against a 4x4 supersampled truth: the FLIP of the streamed frame over the FLIP of
//!   level 0 drawn everywhere (the tileset read whole), and the bytes resident in the
//!   tile cache against those level 0 everywhere would hold (every level-0 tile in a
//!   slot of the same size). Unlit, as `compare` measures by default, against the
//!   bound; lit beside it.
//!
//! Skipped with `--no-truth`.

use super::cities::city_tileset;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// The city whose near views are measured, km a side.
pub const NEAR_KM: u32 = 4;
/// The city whose far views are measured, km a side: small enough to draw whole.
pub const FAR_KM: u32 = 8;
/// The near views' image size.
const NEAR_SIZE: &str = "640x480";
/// The far views' image size and the truth's rays per pixel along each axis.
const FAR_SIZE: &str = "480x360";
const FAR_TRUTH_SAMPLES: u32 = 4;
/// The far views.
const FAR_VIEWS: [&str; 2] = ["far", "default"];
/// The far views' light: the bound is on the unlit frames (what `compare` measures by
/// default: the geometry and the texture); the lit ones, whose shadows a coarse tile
/// casts from its coarse columns, are reported beside them.
const FAR_LIGHTS: [&str; 2] = ["unlit", "lit"];

/// Issue 23's bounds: class and shadow mismatch near, FLIP ratio and byte ratio far.
pub const NEAR_CLASS_BOUND: f64 = 0.001;
pub const NEAR_SHADOW_BOUND: f64 = 0.005;
pub const FAR_FLIP_BOUND: f64 = 1.1;
pub const FAR_BYTES_BOUND: f64 = 4.0;

/// One near view: the streamed frame's mismatches against the truth.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NearRow {
    /// The view: `street` or `low oblique`.
    pub view: String,
    /// Pixels whose class (nothing, ground, roof, wall) differs from the truth's.
    pub class_mismatch: f64,
    /// Lit pixels whose shadow differs from the truth's.
    pub shadow_mismatch: f64,
    /// Tiles drawn per level.
    pub tiles_drawn: Vec<u32>,
}

/// One far view: the streamed frame's FLIP against level 0's, and their bytes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FarRow {
    /// The view's name.
    pub view: String,
    /// `unlit` (the measurement the bound is for: `compare`'s default) or `lit`.
    pub light: String,
    /// Mean FLIP of the streamed frame against the supersampled truth.
    pub flip: f64,
    /// Mean FLIP of level 0 drawn everywhere against the same truth.
    pub flip_level0: f64,
    /// Class mismatch of the streamed frame, and of level 0 everywhere.
    pub class_mismatch: f64,
    pub class_mismatch_level0: f64,
    /// Bytes of the tiles resident for the streamed frame.
    pub resident_bytes: u64,
    /// Bytes level 0 everywhere would hold resident (its tiles, in slots of the same size).
    pub level0_bytes: u64,
    /// Tiles drawn per level.
    pub tiles_drawn: Vec<u32>,
}

/// Both parts.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TruthReport {
    /// Exact where near.
    pub near: Vec<NearRow>,
    /// Honest where far.
    pub far: Vec<FarRow>,
}

/// How the frames measured are streamed, and where the cities and images go.
#[derive(Clone, Copy, Debug)]
pub struct Streaming<'a> {
    /// The tile cache, MiB.
    pub cache_mib: u64,
    /// The level-of-detail error, pixels.
    pub max_error: f32,
    /// The benchmark's folder (the cities' tilesets are under `areas/`).
    pub out: &'a Path,
    /// `--backend`, passed on to `compare`.
    pub backend: Option<&'a str>,
}

/// Measures both parts, building the two cities' tilesets where they are missing.
pub fn run(plan: &Streaming, exe: &Path) -> Result<TruthReport> {
    let mut report = TruthReport::default();
    let near = city_tileset(exe, plan.out, NEAR_KM)?;
    let low_oblique = ["--eye=-600,-1500,80", "--target", "0,-300,0"].map(String::from);
    let street = ["--view".to_owned(), "street".to_owned()];
    for (view, camera) in [("street", &street[..]), ("low oblique", &low_oblique[..])] {
        eprintln!("comparing the {NEAR_KM} km city's {view} view with its truth");
        let mut args = stream_args(plan, &near, NEAR_SIZE);
        args.extend(camera.iter().cloned());
        args.extend(["--light", "lit"].map(String::from));
        let r = compare(exe, plan, &args, &format!("near-{}", view.replace(' ', "-")))?;
        report.near.push(NearRow {
            view: view.to_owned(),
            class_mismatch: number(&r, "/methods/0/coverage_mismatch")?,
            shadow_mismatch: number(&r, "/methods/0/shadow_mismatch")?,
            tiles_drawn: tiles_drawn(&r)?,
        });
    }

    let far = city_tileset(exe, plan.out, FAR_KM)?;
    let meta = protrude::tileset::Archive::open(&far)?.meta().clone();
    let side = meta.tile_side;
    let level0_tiles = u64::from(meta.width.div_ceil(side)) * u64::from(meta.height.div_ceil(side));
    for (light, view) in FAR_LIGHTS.into_iter().flat_map(|l| FAR_VIEWS.map(|v| (l, v))) {
        eprintln!(
            "comparing the {FAR_KM} km city's {view} view ({light}), streamed and level 0 everywhere, with its truth"
        );
        let samples =
            ["--view", view, "--light", light, "--truth-samples", &FAR_TRUTH_SAMPLES.to_string()].map(String::from);
        let mut args = stream_args(plan, &far, FAR_SIZE);
        args.extend(samples.iter().cloned());
        let streamed = compare(exe, plan, &args, &format!("far-{view}-{light}-streamed"))?;
        let mut args = whole_args(&far, FAR_SIZE);
        args.extend(samples.iter().cloned());
        let whole = compare(exe, plan, &args, &format!("far-{view}-{light}-level0"))?;
        let slot_bytes = number(&streamed, "/stream/gpu_bytes")? / number(&streamed, "/stream/slots")?.max(1.0);
        report.far.push(FarRow {
            view: view.to_owned(),
            light: light.to_owned(),
            flip: number(&streamed, "/methods/0/flip_mean")?,
            flip_level0: number(&whole, "/methods/0/flip_mean")?,
            class_mismatch: number(&streamed, "/methods/0/coverage_mismatch")?,
            class_mismatch_level0: number(&whole, "/methods/0/coverage_mismatch")?,
            resident_bytes: (number(&streamed, "/stream/resident")? * slot_bytes) as u64,
            level0_bytes: (level0_tiles as f64 * slot_bytes) as u64,
            tiles_drawn: tiles_drawn(&streamed)?,
        });
    }
    Ok(report)
}

/// `compare`'s arguments for `protruded-exact` streamed from `path` as the plan says.
fn stream_args(plan: &Streaming, path: &Path, size: &str) -> Vec<String> {
    let mut args = whole_args(path, size);
    args.extend(
        ["--stream", "--cache-mib", &plan.cache_mib.to_string(), "--max-error", &plan.max_error.to_string()]
            .map(String::from),
    );
    args
}

/// `compare`'s arguments for `protruded-exact` on the tileset `path` read whole.
fn whole_args(path: &Path, size: &str) -> Vec<String> {
    let scene = path.display().to_string();
    ["--scene", &scene, "--methods", "protruded-exact", "--size", size, "--repeat", "1", "--json"]
        .map(String::from)
        .to_vec()
}

/// Runs `protrude compare ARGS` and returns its report; its image is
/// `OUT/areas/compare-NAME.png`, beside the tilesets.
fn compare(exe: &Path, plan: &Streaming, args: &[String], name: &str) -> Result<Value> {
    let mut child = Command::new(exe);
    child.arg("compare").args(args).arg("--out").arg(plan.out.join("areas").join(format!("compare-{name}.png")));
    if let Some(b) = plan.backend {
        child.args(["--backend", b]);
    }
    let output = child.output().context("running protrude compare")?;
    if !output.status.success() {
        bail!("protrude compare {} failed: {}", args.join(" "), String::from_utf8_lossy(&output.stderr).trim());
    }
    serde_json::from_slice(&output.stdout).context("reading protrude compare's report")
}

/// The number at `pointer` in a `compare` report.
fn number(report: &Value, pointer: &str) -> Result<f64> {
    report
        .pointer(pointer)
        .and_then(Value::as_f64)
        .with_context(|| format!("protrude compare's report has no number at {pointer}"))
}

/// The streamed frame's tiles drawn per level.
fn tiles_drawn(report: &Value) -> Result<Vec<u32>> {
    report
        .pointer("/stream/tiles_drawn")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter_map(Value::as_u64).map(|n| n as u32).collect())
        .context("protrude compare's report has no tiles drawn")
}

/// The report's markdown section, each row with whether its bound holds.
pub fn markdown(r: &TruthReport) -> String {
    let holds = |ok: bool| if ok { "holds" } else { "**misses**" };
    let mut md = format!(
        "\n## Against the full-resolution truth\n\n**Exact where near** ({NEAR_KM} km city, lit, {NEAR_SIZE}; bounds: \
         class mismatch {:.1} %, shadow mismatch {:.1} %):\n\n",
        NEAR_CLASS_BOUND * 100.0,
        NEAR_SHADOW_BOUND * 100.0
    );
    md += "| view | class mismatch | shadow mismatch | tiles drawn | bound |\n|---|---:|---:|---|---|\n";
    for n in &r.near {
        let ok = n.class_mismatch <= NEAR_CLASS_BOUND && n.shadow_mismatch <= NEAR_SHADOW_BOUND;
        md += &format!(
            "| {} | {:.3} % | {:.3} % | {:?} | {} |\n",
            n.view,
            n.class_mismatch * 100.0,
            n.shadow_mismatch * 100.0,
            n.tiles_drawn,
            holds(ok)
        );
    }
    md += &format!(
        "\n**Honest where far** ({FAR_KM} km city, {FAR_SIZE}, truth {FAR_TRUTH_SAMPLES}x{FAR_TRUTH_SAMPLES} rays a \
         pixel; bounds, on the unlit frames: FLIP at most {FAR_FLIP_BOUND}x level 0's, at least {FAR_BYTES_BOUND}x \
         fewer resident bytes; lit beside them):\n\n"
    );
    md += "| view | light | FLIP streamed | FLIP level 0 | ratio | class mismatch (streamed, level 0) | resident | \
           level 0 | fewer bytes | tiles drawn | bound |\n|---|---|---:|---:|---:|---|---:|---:|---:|---|---|\n";
    for f in &r.far {
        let ratio = f.flip / f.flip_level0.max(1e-9);
        let fewer = f.level0_bytes as f64 / (f.resident_bytes.max(1)) as f64;
        md += &format!(
            "| {} | {} | {:.4} | {:.4} | {ratio:.2}x | {:.2} %, {:.2} % | {:.0} MiB | {:.0} MiB | {fewer:.0}x | {:?} | \
             {} |\n",
            f.view,
            f.light,
            f.flip,
            f.flip_level0,
            f.class_mismatch * 100.0,
            f.class_mismatch_level0 * 100.0,
            f.resident_bytes as f64 / f64::from(1 << 20),
            f.level0_bytes as f64 / f64::from(1 << 20),
            f.tiles_drawn,
            match f.light.as_str() {
                "unlit" => holds(ratio <= FAR_FLIP_BOUND && fewer >= FAR_BYTES_BOUND),
                _ => "(beside)",
            }
        );
    }
    md
}
