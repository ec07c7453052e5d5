//! What a user does first: `protrude` with no arguments, `protrude compare --json`
//! on each backend that is available, `figures`, and importing and rendering Helsinki.

use protrude_test_support::scratch;
use std::process::Command;

fn protrude(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_protrude")).current_dir(dir).args(args).output().expect("run protrude")
}

fn required(backend: &str) -> bool {
    std::env::var("PROTRUDE_REQUIRE_BACKENDS").unwrap_or_default().split(',').any(|b| b.trim() == backend)
}

#[test]
fn no_arguments_renders_the_city_exactly_and_says_where() {
    let dir = scratch("default");
    let out = protrude(&dir, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && !required("vulkan") {
        eprintln!("skipped: {stderr}");
        return;
    }
    assert!(out.status.success(), "stderr: {stderr}");
    assert!(stdout.contains("wrote out/city-protruded-exact.png"), "stdout: {stdout}");
    assert!(stdout.contains("0 at the safety cap"), "stdout: {stdout}");
    assert!(stderr.contains("adapter:"), "the adapter is named: {stderr}");
    let img = image::open(dir.join("out/city-protruded-exact.png")).expect("a PNG was written").to_rgba8();
    assert_eq!(img.dimensions(), (640, 480));
    // The city fills most of the view.
    let shown = img.pixels().filter(|p| p[0] > 0 || p[1] > 0 || p[2] > 0).count();
    assert!(shown > 640 * 480 / 3, "only {shown} pixels show the city");
}

#[test]
fn compare_json_reports_every_method_on_each_backend() {
    for backend in ["vulkan", "gl"] {
        let dir = scratch(backend);
        let out = protrude(&dir, &["compare", "--json", "--size", "160x120", "--repeat", "2", "--backend", backend]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() && stderr.contains("no GPU adapter") && !required(backend) {
            eprintln!("[{backend}] skipped: {stderr}");
            continue;
        }
        assert!(out.status.success(), "[{backend}] stderr: {stderr}");
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
        assert_eq!(json["scene"], "box");
        assert_eq!(json["size"], serde_json::json!([160, 120]));
        assert!(json["adapter"].as_str().is_some_and(|a| !a.is_empty()));
        assert_eq!(json["backend"], backend);
        let methods = json["methods"].as_array().unwrap();
        let get = |name: &str| methods.iter().find(|m| m["method"] == name).unwrap_or_else(|| panic!("{name}"));
        let cov = |name: &str| get(name)["coverage_mismatch"].as_f64().unwrap();
        assert!(cov("protruded") < 0.01, "[{backend}] {json}");
        assert!(cov("relief") > 10.0 * cov("protruded"), "[{backend}] {json}");
        for m in methods {
            assert!(m["flip_mean"].as_f64().is_some(), "{m}");
            assert!(m["gpu_ms"].is_null() || m["gpu_ms"].as_f64().unwrap() > 0.0, "{m}");
        }
        assert!(dir.join("out/compare-box.png").exists());
    }
}

#[test]
fn figures_writes_every_figure_and_the_measured_table() {
    let dir = scratch("figures");
    let out = protrude(&dir, &["figures", "--size", "80x60", "--repeat", "0", "--out", "figs"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && !required("vulkan") {
        eprintln!("skipped: {stderr}");
        return;
    }
    assert!(out.status.success(), "stderr: {stderr}");
    let report = std::fs::read_to_string(dir.join("figs/report.md")).expect("report.md");
    let figures = ["3a", "3b", "3c", "3d", "6a", "6b", "6c", "6d", "6e", "6f", "14a", "14b", "14c", "14d"]
        .iter()
        .map(|f| format!("fig{f}"))
        .chain(["15a", "15b", "15c", "15d", "15e", "15f"].iter().map(|f| format!("fig{f}")));
    for fig in figures {
        assert!(dir.join(format!("figs/{fig}.png")).exists(), "{fig}.png missing");
        assert!(report.contains(&format!("({fig}.png)")), "{fig} not in the report");
    }
    for method in [
        "parallax-offset",
        "steep-parallax",
        "pom",
        "relief",
        "distance",
        "protruded-aux",
        "protruded-steep",
        "protruded-exact",
    ] {
        assert!(report.contains(&format!("| `{method}` |")), "{method} missing from Table 2");
    }
    assert!(report.contains("### Scene `box`") && report.contains("### Scene `block`"));
    // The precision table: the exact method beside the paper's, on the cities too.
    let precision = report.split("## Precision").nth(1).expect("a precision section");
    for row in ["| `protruded-aux 32+8` |", "| `protruded-aux 50+8` |", "| `protruded-exact` |"] {
        assert!(precision.contains(row), "{row} missing from the precision table");
    }
    assert!(precision.contains("### Scene `city`") && precision.contains("### Scene `helsinki`"));
    for fig in ["fig16a-city", "fig16h-paper-helsinki"] {
        assert!(dir.join(format!("figs/{fig}.png")).exists(), "{fig}.png missing");
    }
}

#[test]
fn helsinki_imports_and_renders_in_tiles_carrying_its_attribution() {
    // The path from a fresh clone: import the shipped extract, render it.
    let dir = scratch("helsinki");
    let pbf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/helsinki.osm.pbf");
    let out = protrude(&dir, &["import-osm", pbf.to_str().unwrap(), "--out", "hel"]);
    assert!(out.status.success(), "import: {}", String::from_utf8_lossy(&out.stderr));
    // Again, into the scene just written: refused without --force, nothing touched.
    let again = protrude(&dir, &["import-osm", pbf.to_str().unwrap(), "--out", "hel"]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success() && stderr.contains("--force") && stderr.contains("hel"), "{stderr}");
    let args = ["render", "--scene", "hel/scene.toml", "--method", "protruded-steep", "--size", "200x150"];
    let out = protrude(&dir, &[&args[..], &["--tile-texels", "256", "--out", "hel.png"]].concat());
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && !required("vulkan") {
        eprintln!("skipped: {stderr}");
        return;
    }
    assert!(out.status.success(), "render: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    // 1051x1696 texels in tiles of 256.
    assert!(stdout.contains("ground in 5x7 tiles"), "{stdout}");
    assert!(stdout.contains("OpenStreetMap"), "the attribution is named: {stdout}");
    let bytes = std::fs::read(dir.join("hel.png")).unwrap();
    let carried = bytes.windows(b"OpenStreetMap contributors".len()).any(|w| w == b"OpenStreetMap contributors");
    assert!(carried, "the PNG carries the attribution");
    let img = image::load_from_memory(&bytes).unwrap().to_rgba8();
    let lit = img.pixels().filter(|p| p[0] > 0 || p[1] > 0 || p[2] > 0).count();
    assert!(lit > 200 * 150 / 4, "the city fills the view: {lit} lit pixels");
}

/// A view of nothing but sky: the metrics over the pixels a method draws have no
/// value (null in JSON, "-" in the table) over 0 pixels, not a perfect 0 or 1.
#[test]
fn compare_metrics_over_no_pixels_have_no_value() {
    let dir = scratch("compare-nothing");
    let view = ["--size", "64x48", "--repeat", "0", "--backend", "vulkan", "--methods", "relief,protruded-steep"];
    let sky = ["--eye", "0.9,0.9,0.05", "--target", "3,3,3"];
    let out = protrude(&dir, &[&["compare", "--json"][..], &view, &sky].concat());
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && !required("vulkan") {
        eprintln!("skipped: {stderr}");
        return;
    }
    assert!(out.status.success(), "stderr: {stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");
    for m in json["methods"].as_array().unwrap() {
        assert_eq!(m["pixels"], 64 * 48, "{m}");
        assert!(m["hit_error_mean"].is_null() && m["hit_error_pixels"] == 0, "{m}");
        assert!(m["wall_accuracy"].is_null() && m["wall_pixels"] == 0, "{m}");
    }
    let out = protrude(&dir, &[&["compare"][..], &view, &sky].concat());
    let table = String::from_utf8_lossy(&out.stdout);
    let row = table.lines().find(|l| l.starts_with("protruded-steep")).unwrap_or_default();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!((cells[3], cells[4], cells[5], cells[6]), ("-", "0", "-", "0"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}
