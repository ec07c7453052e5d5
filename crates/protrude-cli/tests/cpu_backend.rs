//! `--backend cpu`, and the fallback to it on a machine with no GPU driver at all:
//! `render`, `compare` (the truth only) and `figures` run the real binary with every
//! Vulkan and GL driver hidden from wgpu.
//!
//! What hides them here: the Vulkan loader reads its driver list from
//! `VK_DRIVER_FILES` (and the older `VK_ICD_FILENAMES`), so pointing both at a file that
//! does not exist leaves it no driver; libglvnd's EGL reads its vendor list from
//! `__EGL_VENDOR_LIBRARY_FILENAMES`, the same. With all three, wgpu finds no adapter on
//! any backend (without the fallback, `render` fails with "no GPU adapter found").

use protrude_test_support::scratch;
use std::process::Command;

/// Runs `protrude` with every GPU driver hidden; returns (success, stdout, stderr).
fn without_drivers(args: &[&str]) -> (bool, String, String) {
    let nothing = std::env::temp_dir().join("protrude-no-such-driver.json");
    let out = Command::new(env!("CARGO_BIN_EXE_protrude"))
        .args(args)
        .env("VK_DRIVER_FILES", &nothing)
        .env("VK_ICD_FILENAMES", &nothing)
        .env("__EGL_VENDOR_LIBRARY_FILENAMES", &nothing)
        .env_remove("WGPU_BACKEND")
        .output()
        .expect("run protrude");
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.success(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn without_any_driver_render_falls_back_to_the_cpu_tracer_in_one_line() {
    let dir = scratch("render");
    let png = dir.join("box.png");
    let (ok, stdout, stderr) =
        without_drivers(&["render", "--scene", "box", "--size", "48x36", "--out", png.to_str().unwrap()]);
    assert!(ok, "render failed without drivers: {stderr}");
    let fallback: Vec<&str> = stderr.lines().filter(|l| l.contains("no GPU adapter found")).collect();
    assert_eq!(fallback.len(), 1, "one line says so: {stderr}");
    assert!(stdout.contains("exact CPU tracer"), "{stdout}");
    let image = image::open(&png).expect("a PNG was written").to_rgba8();
    assert_eq!(image.dimensions(), (48, 36));
    // The box is drawn: not every pixel is the background.
    assert!(image.pixels().any(|p| p.0[0] > 40), "the image shows the scene");
    // A backend named explicitly is not replaced: no Vulkan is an error.
    let (ok, _, stderr) = without_drivers(&["render", "--scene", "box", "--size", "8x6", "--backend", "vulkan"]);
    assert!(!ok && stderr.contains("no GPU adapter found for backend vulkan"), "{stderr}");
}

#[test]
fn compare_and_figures_run_on_the_cpu_backend_without_drivers() {
    let dir = scratch("compare");
    let out = dir.join("compare.png");
    let (ok, stdout, stderr) = without_drivers(&[
        "compare",
        "--backend",
        "cpu",
        "--scene",
        "box",
        "--size",
        "32x24",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "compare failed: {stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object");
    assert_eq!(report["backend"], "cpu");
    assert_eq!(report["methods"].as_array().map(Vec::len), Some(0), "the truth only");
    assert!(stderr.contains("only the exact ground truth"), "a note says so: {stderr}");
    assert!(out.exists());

    let figures = dir.join("figures");
    let (ok, stdout, stderr) =
        without_drivers(&["figures", "--backend", "cpu", "--size", "16x12", "--out", figures.to_str().unwrap()]);
    assert!(ok, "figures failed: {stderr}");
    assert!(stdout.contains("reference figures"), "{stdout}");
    let report = std::fs::read_to_string(figures.join("report.md")).unwrap();
    assert!(report.contains("need a GPU") && figures.join("fig3a.png").exists(), "{report}");
}
