//! `protrude bench`: a tiny run prints the table and writes bench.md, bench.json and
//! both charts; `--json` prints one object with the fields the issue names; bad
//! methods, scenes and sizes get one line naming them and exit status 1.

use protrude_test_support::scratch;
use std::path::Path;
use std::process::{Command, Output};

fn protrude(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_protrude")).current_dir(dir).args(args).output().expect("run protrude")
}

fn required(backend: &str) -> bool {
    std::env::var("PROTRUDE_REQUIRE_BACKENDS").unwrap_or_default().split(',').any(|b| b.trim() == backend)
}

/// The tiny bench of the tests: the box at 64x48 from the five standard views, two
/// methods and the heightmap-size series at 256² only.
const TINY: &[&str] = &[
    "bench",
    "--scene",
    "box",
    "--sizes",
    "64x48",
    "--methods",
    "texture,protruded-exact",
    "--frames",
    "2",
    "--warmup",
    "1",
    "--scaling-sides",
    "256",
    "--scaling-size",
    "64x48",
    "--out",
    "b",
];

/// Runs `args`; `None` (skipped) where there is no GPU adapter and none is required.
fn run_bench(dir: &Path, args: &[&str]) -> Option<Output> {
    let out = protrude(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && !required("vulkan") {
        eprintln!("skipped: {stderr}");
        return None;
    }
    assert!(out.status.success(), "stderr: {stderr}");
    Some(out)
}

#[test]
fn a_tiny_bench_prints_the_table_and_writes_the_report_and_both_charts() {
    let dir = scratch("tiny");
    let Some(out) = run_bench(&dir, TINY) else { return };
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("adapter "), "{stdout}");
    for view in ["head-on", "oblique", "grazing", "across-border", "diagonal"] {
        for method in ["texture", "protruded-exact"] {
            let row = stdout.lines().find(|l| l.contains(view) && l.contains(method));
            assert!(row.is_some_and(|r| r.contains("64x48")), "no row for {method} from {view}: {stdout}");
        }
    }
    assert!(stdout.contains("256²"), "the heightmap-size series is printed: {stdout}");
    for file in ["bench.md", "bench.json", "gpu-ms.svg", "scaling.svg"] {
        let len = std::fs::metadata(dir.join("b").join(file)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{file} missing or empty");
    }
    let md = std::fs::read_to_string(dir.join("b/bench.md")).unwrap();
    assert!(md.contains("](gpu-ms.svg)") && md.contains("](scaling.svg)"), "bench.md shows both charts");
    assert!(md.contains("| `protruded-exact` | 64x48 |"), "{md}");
    for svg in ["gpu-ms.svg", "scaling.svg"] {
        let text = std::fs::read_to_string(dir.join("b").join(svg)).unwrap();
        assert!(text.starts_with("<svg") && text.contains("protruded-exact"), "{svg}: {text}");
    }
}

#[test]
fn bench_json_holds_the_fields_of_every_measurement_and_the_ratios() {
    let dir = scratch("json");
    let args = [&TINY[..6], &["protruded-aux", "--views", "oblique", "--frames", "3", "--scaling-sides", "none"]];
    let mut args = args.concat();
    args.extend(["--json", "--out", "j"]);
    let Some(out) = run_bench(&dir, &args) else { return };
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    assert!(json["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    assert!(["gpu", "wall"].contains(&json["clock"].as_str().unwrap()), "{json}");
    assert_eq!(json["spread"], "min-max");
    let rows = json["rows"].as_array().unwrap();
    let labels: Vec<&str> = rows.iter().map(|r| r["contender"].as_str().unwrap()).collect();
    assert_eq!(
        labels,
        ["protruded-aux 32+8", "protruded-aux 50+8", "protruded-aux 50+8 paper"],
        "the paper's setting comes with protruded-aux, bounded and as published"
    );
    for r in rows {
        assert_eq!(r["method"], "protruded-aux");
        assert_eq!((r["scene"].as_str(), r["view"].as_str()), (Some("box"), Some("oblique")));
        assert_eq!(r["size"], serde_json::json!([64, 48]));
        let ms = &r["gpu_ms"];
        let (median, min, max) =
            (ms["median"].as_f64().unwrap(), ms["min"].as_f64().unwrap(), ms["max"].as_f64().unwrap());
        assert!(0.0 < min && min <= median && median <= max, "{r}");
        assert!(r["fetches_per_pixel"].as_f64().unwrap() > 1.0, "{r}");
        assert!(r["iterations_per_pixel"].as_f64().unwrap() > 1.0, "{r}");
        assert!(r["coverage_mismatch"].as_f64().unwrap() < 0.01, "{r}");
        assert!(r["ratio_to_aux_50_8"].as_f64().unwrap() > 0.0, "{r}");
        assert!(r["ratio_to_mesh"].is_null() || r["ratio_to_mesh"].as_f64().is_some(), "{r}");
    }
    assert_eq!(rows[2]["ratio_to_aux_50_8"].as_f64(), Some(1.0));
    assert_eq!((&rows[1]["linear_steps"], &rows[2]["linear_steps"]), (&50.into(), &50.into()));
    // The bounds skip steps, never pixels: the two 50+8 rows cover the same.
    assert_eq!(rows[1]["coverage_mismatch"], rows[2]["coverage_mismatch"]);
    assert!(json["scaling"].as_array().unwrap().is_empty());
    assert!(dir.join("j/gpu-ms.svg").exists() && !dir.join("j/scaling.svg").exists());
}

/// Asserts that `protrude bench args` exits with 1 and one line on stderr holding
/// `needle`.
fn fails_with_one_line(args: &[&str], needle: &str) {
    let dir = scratch("bad");
    let out = protrude(&dir, &[&["bench"][..], args].concat());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "bench {args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "bench {args:?}: one line: {stderr}");
    assert!(stderr.contains(needle), "bench {args:?}: expected '{needle}' in: {stderr}");
}

#[test]
fn bad_methods_scenes_and_sizes_get_one_line_and_exit_1() {
    fails_with_one_line(&["--methods", "texture,warp"], "unknown method 'warp'");
    fails_with_one_line(&["--scene", "box,atlantis"], "unknown scene 'atlantis'");
    fails_with_one_line(&["--sizes", "640x480,10x"], "image size 10x");
    fails_with_one_line(&["--sizes", "0x5"], "image size 0x5");
    fails_with_one_line(&["--views", "sideways"], "unknown view 'sideways'");
    fails_with_one_line(&["--frames", "0"], "--frames");
    fails_with_one_line(&["--scaling-sides", "256,300"], "'300'");
}
