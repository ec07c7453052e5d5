//! `protrude view` screenshots record their view, and `protrude render
//! --from-screenshot` draws exactly the same pixels from it (under Xvfb, on
//! lavapipe); a screenshot path in a missing folder is an error before any window.
//!
//! Skipped with a message without Xvfb, unless `PROTRUDE_REQUIRE_DISPLAY=1`.

use protrude_test_support::scratch;
use protrude_test_support::xvfb::Xvfb;
use std::process::Command;

fn protrude(dir: &std::path::Path, display: Option<&str>, args: &[&str]) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_protrude"));
    cmd.current_dir(dir).args(args).env_remove("WAYLAND_DISPLAY");
    match display {
        Some(d) => cmd.env("DISPLAY", d),
        None => cmd.env_remove("DISPLAY"),
    };
    cmd.output().expect("run protrude")
}

/// Its stdout and stderr, for a failure's message.
fn text_of(out: &std::process::Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// The screenshot `shot` and `render --from-screenshot`'s drawing of its record (into
/// `again.png` in `dir`), on Vulkan.
fn redrawn(dir: &std::path::Path, shot: &std::path::Path) -> (image::RgbaImage, image::RgbaImage) {
    let again = dir.join("again.png");
    let args = ["render", "--from-screenshot", shot.to_str().unwrap(), "--out", again.to_str().unwrap()];
    let render = protrude(dir, None, &[&args[..], &["--backend", "vulkan"]].concat());
    assert!(render.status.success(), "render --from-screenshot failed:\n{}", text_of(&render));
    (image::open(shot).unwrap().to_rgba8(), image::open(&again).unwrap().to_rgba8())
}

/// `protrude view` of the box at 96x72 on Vulkan on `display`, with `args`, its
/// screenshot `shot.png` in `dir`: the run and the screenshot's path.
fn view_box(dir: &std::path::Path, display: &str, args: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let shot = dir.join("shot.png");
    let common = ["view", "--scene", "box", "--size", "96x72", "--backend", "vulkan"];
    let run = protrude(dir, Some(display), &[&common[..], args, &["--screenshot", shot.to_str().unwrap()]].concat());
    (run, shot)
}

/// An Xvfb with a 640x480 screen (see `protrude_test_support::xvfb`), or `None` where
/// the test is skipped.
fn xvfb(test: &str) -> Option<Xvfb> {
    protrude_test_support::xvfb::start_or_skip(test, 640, 480)
}

#[test]
fn a_screenshot_is_drawn_again_pixel_for_pixel_from_its_record() {
    let Some(x) = xvfb("a_screenshot_is_drawn_again_pixel_for_pixel_from_its_record") else { return };
    let dir = scratch("from-screenshot");
    let method = ["--method", "protruded-steep", "--eye", "1.3,-1.7,0.9", "--target", "0.05,0.1,0.1", "--fov", "50"];
    let (view, shot) = view_box(&dir, x.display(), &[&["--frames", "3"][..], &method].concat());
    drop(x);
    assert!(view.status.success(), "view failed:\n{}", text_of(&view));
    let (a, b) = redrawn(&dir, &shot);
    assert_eq!(a.dimensions(), (96, 72));
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert_eq!(differing, 0, "{differing} pixels differ between the screenshot and its redraw");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_screenshot_in_a_missing_folder_is_an_error_before_any_window() {
    let dir = scratch("screenshot-missing-folder");
    let out = protrude(&dir, None, &["view", "--scene", "box", "--screenshot", "/nonexistent-dir/x.png"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("cannot write /nonexistent-dir/x.png") && err.contains("does not exist"), "{err}");
    assert!(!std::path::Path::new("/nonexistent-dir").exists(), "the folder was created");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lost_device_is_replaced_and_the_view_goes_on_drawing_correctly() {
    let Some(x) = xvfb("a_lost_device_is_replaced_and_the_view_goes_on_drawing_correctly") else { return };
    let dir = scratch("lost-device");
    let (view, shot) = view_box(&dir, x.display(), &["--frames", "5", "--lose-device-at-frame", "2"]);
    drop(x);
    let text = text_of(&view);
    assert!(view.status.success(), "view failed after losing its device:\n{text}");
    assert!(text.contains("device was lost") && text.contains("drawing on a new device"), "{text}");
    assert!(text.contains("replaced 1 time"), "{text}");
    // What the new device drew is what a fresh render of the same record draws.
    let (a, b) = redrawn(&dir, &shot);
    assert_eq!(a.as_raw(), b.as_raw(), "the screenshot after the loss differs from a fresh render");
    let _ = std::fs::remove_dir_all(&dir);
}
