//! The viewer for real: a window under Xvfb, drawn on Mesa's lavapipe (Vulkan) and
//! llvmpipe (GL), driven by a scripted orbit (one full turn), ending with a
//! screenshot that must show the box scene, and a capture of the presented window
//! (where the surface allows copies: lavapipe does, GL does not) that must show the
//! box in its true colours beside the panel. And one session driven by real input
//! events (XTest through `xdotool`, skipped with a message where it is not
//! installed), read back through the viewer's per-frame `TRACE` lines: the help
//! overlay, one speed step per wheel notch (however long the button is held), motion proportional to hold time, the
//! render scale climbing back to 1.0, refinement when still, walk-mode collision.
//!
//! winit allows one event loop per process, so each viewer runs in a child process:
//! this same test binary, re-run with `--exact viewer_child` and the child's
//! settings in `PROTRUDE_VIEWER_*` variables; the child calls `protrude_viewer::run`.
//! Each test starts its own Xvfb (`-displayfd` picks a free display and says when it
//! accepts connections) and kills it when done, failed or not.
//!
//! Without an `Xvfb` binary the display tests are skipped with a message, unless
//! `PROTRUDE_REQUIRE_DISPLAY=1` (CI sets it), when they fail. A backend without an
//! adapter is skipped likewise unless `PROTRUDE_REQUIRE_BACKENDS` names it, as in
//! the GPU crate's tests. The viewer tests run one at a time: a software
//! rasteriser uses every core already.

use protrude::{builtin, ImageSize, Method};
use protrude_gpu::Backend;
use protrude_test_support::xvfb::{self, display_required, note as say};
use protrude_viewer::{CameraPath, ViewerError, ViewerOptions};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The window the child opens.
const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// Frames the child draws, a full orbit over them.
const FRAMES: u64 = 24;
/// Longest a child may run (a debug build on lavapipe compiles ten pipelines).
const CHILD_TIMEOUT: Duration = Duration::from_secs(300);

/// The virtual screen each test's Xvfb has.
const SCREEN: (u32, u32) = (1024, 768);

/// Held by each viewer test while it runs.
static VIEWER_LOCK: Mutex<()> = Mutex::new(());

/// Whether `PROTRUDE_REQUIRE_BACKENDS` (comma separated) names `backend`.
fn backend_required(backend: &str) -> bool {
    std::env::var("PROTRUDE_REQUIRE_BACKENDS")
        .unwrap_or_default()
        .split(',')
        .any(|b| b.trim().eq_ignore_ascii_case(backend))
}

/// What a child run printed and how it ended.
struct ChildRun {
    success: bool,
    output: String,
}

/// Runs `viewer_child` in a new process with `vars` set, DISPLAY as given (or
/// removed), and no Wayland, within [`CHILD_TIMEOUT`].
fn run_child(name: &str, display: Option<&str>, vars: &[(&str, String)]) -> ChildRun {
    let (child, log) = spawn_child(name, display, vars);
    wait_child(child, &log)
}

/// Starts `viewer_child` as [`run_child`] does; returns it and its log file (its
/// stdout and stderr, written as it runs).
fn spawn_child(name: &str, display: Option<&str>, vars: &[(&str, String)]) -> (Child, PathBuf) {
    let exe = std::env::current_exe().expect("the test binary's path");
    let out_dir = std::env::temp_dir().join(format!("protrude-viewer-child-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).expect("a temp folder");
    let log = out_dir.join(format!("{name}.log"));
    let log_file = std::fs::File::create(&log).expect("a log file");
    let mut cmd = Command::new(exe);
    cmd.args(["--exact", "viewer_child", "--ignored", "--nocapture", "--test-threads=1"])
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env("PROTRUDE_VIEWER_CHILD", "1")
        .stdin(Stdio::null())
        .stdout(log_file.try_clone().expect("a log handle"))
        .stderr(log_file);
    match display {
        Some(d) => cmd.env("DISPLAY", d),
        None => cmd.env_remove("DISPLAY"),
    };
    for (k, v) in vars {
        cmd.env(k, v);
    }
    (cmd.spawn().expect("the test binary runs"), log)
}

/// Waits for a child of [`spawn_child`] (killed after [`CHILD_TIMEOUT`]) and reads its log.
fn wait_child(mut child: Child, log: &Path) -> ChildRun {
    let start = Instant::now();
    let status = loop {
        match child.try_wait().expect("waiting for the child") {
            Some(status) => break Some(status),
            None if start.elapsed() > CHILD_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            None => std::thread::sleep(Duration::from_millis(100)),
        }
    };
    let output = std::fs::read_to_string(log).unwrap_or_default();
    let _ = std::fs::remove_file(log);
    if status.is_none() {
        return ChildRun { success: false, output: format!("{output}\n(killed after {CHILD_TIMEOUT:?})") };
    }
    ChildRun { success: status.is_some_and(|s| s.success()), output }
}

/// Pixel counts of an image of the box scene.
#[derive(Debug, Default)]
struct Counts {
    /// The box (roof and, stretched, walls): blue.
    blue: usize,
    /// The sum of the blue pixels' colours, for their mean.
    blue_sum: [u64; 3],
    /// The ground: yellow.
    yellow: usize,
    /// Background.
    black: usize,
}

fn count(img: &image::RgbaImage) -> Counts {
    let mut c = Counts::default();
    for p in img.pixels() {
        let [r, g, b, _] = p.0;
        // The box's blue (40, 80, 220): blue well above green, which the sky's
        // gradient never is (its zenith, 64, 115, 204, is the nearest).
        if b > 150 && r < 110 && g < 140 && i32::from(b) - i32::from(g) > 110 {
            c.blue += 1;
            for (sum, v) in c.blue_sum.iter_mut().zip([r, g, b]) {
                *sum += v as u64;
            }
        } else if r > 180 && g > 150 && b < 110 {
            c.yellow += 1;
        } else if r < 10 && g < 10 && b < 10 {
            c.black += 1;
        }
    }
    c
}

fn open_png(path: &Path, output: &str) -> image::RgbaImage {
    let img =
        image::open(path).unwrap_or_else(|e| panic!("{}: {e}\nchild output:\n{output}", path.display())).to_rgba8();
    assert_eq!((img.width(), img.height()), (WIDTH, HEIGHT), "{} has the window's size", path.display());
    img
}

/// The screenshot (the scene rendered afresh at the window's size) shows the box on
/// its ground and is not blank.
fn check_box_screenshot(path: &Path, output: &str) {
    let c = count(&open_png(path, output));
    let n = (WIDTH * HEIGHT) as usize;
    eprintln!("screenshot {}: {c:?} of {n}", path.display());
    assert!(c.blue > n / 50, "too few blue (box) pixels: {} of {n}\n{output}", c.blue);
    assert!(c.yellow > n / 10, "too few yellow (ground) pixels: {} of {n}\n{output}", c.yellow);
    assert!(c.black < n * 9 / 10, "the screenshot is almost all black\n{output}");
}

/// The window capture (what was presented) shows the box in the texture's own blue,
/// so the blit neither lost the scene nor converted its colours twice, and shows the
/// panel's dark grey in its corner.
fn check_window_capture(path: &Path, output: &str) {
    let img = open_png(path, output);
    let c = count(&img);
    let n = (WIDTH * HEIGHT) as usize;
    eprintln!("window capture {}: {c:?} of {n}", path.display());
    assert!(c.blue > n / 100, "too few blue (box) pixels in the window: {} of {n}\n{output}", c.blue);
    assert!(c.yellow > n / 20, "too few yellow (ground) pixels in the window: {} of {n}\n{output}", c.yellow);
    let mean = c.blue_sum.map(|s| s as f64 / c.blue as f64);
    let box_blue = [40.0, 80.0, 220.0];
    for (m, want) in mean.iter().zip(box_blue) {
        assert!((m - want).abs() < 30.0, "the box's blue came out as {mean:?}, not about {box_blue:?}");
    }
    let panel = (8..200)
        .flat_map(|y| (20..260).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let [r, g, b, _] = img.get_pixel(x, y).0;
            r.abs_diff(g) < 4 && g.abs_diff(b) < 4 && (15..80).contains(&r)
        })
        .count();
    assert!(panel > 240 * 192 / 3, "the panel is missing from the window: {panel} grey pixels\n{output}");
}

/// The whole round trip on one backend: open, orbit, screenshot, check.
fn viewer_shows_the_box(backend: &str) {
    let test = format!("viewer_shows_the_box_on_{backend}");
    let _lock = VIEWER_LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(xvfb) = xvfb::start_or_skip(&test, SCREEN.0, SCREEN.1) else { return };
    let dir = std::env::temp_dir().join(format!("protrude-viewer-test-{}-{backend}", std::process::id()));
    let shot: PathBuf = dir.join(format!("box-{backend}.png"));
    let capture: PathBuf = dir.join(format!("window-{backend}.png"));
    // Screenshots go into existing folders only.
    std::fs::create_dir_all(&dir).expect("a temp folder");
    let _ = std::fs::remove_file(&shot);
    let _ = std::fs::remove_file(&capture);
    let run = run_child(
        &test,
        Some(xvfb.display()),
        &[
            ("PROTRUDE_VIEWER_BACKEND", backend.to_owned()),
            ("PROTRUDE_VIEWER_SCREENSHOT", shot.display().to_string()),
            ("PROTRUDE_VIEWER_CAPTURE", capture.display().to_string()),
        ],
    );
    drop(xvfb);
    eprintln!("{test} child output:\n{}", run.output);
    if !run.success && run.output.contains("no GPU adapter found") && !backend_required(backend) {
        say(&format!("{test}: skipped: no {backend} adapter (PROTRUDE_REQUIRE_BACKENDS={backend} makes this fail)"));
        return;
    }
    assert!(run.success, "{test}: the viewer failed:\n{}", run.output);
    assert!(run.output.contains(&format!("frames={FRAMES} ")), "{test}: not every frame was drawn:\n{}", run.output);
    check_box_screenshot(&shot, &run.output);
    if run.output.contains("surface cannot be copied from") {
        say(&format!("{test}: this backend's surface allows no copies; window capture not checked"));
        assert!(backend != "vulkan", "lavapipe's surfaces allow copies\n{}", run.output);
    } else {
        check_window_capture(&capture, &run.output);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn viewer_shows_the_box_on_vulkan() {
    viewer_shows_the_box("vulkan");
}

#[test]
fn viewer_shows_the_box_on_gl() {
    viewer_shows_the_box("gl");
}

/// No DISPLAY (and no Wayland): a clear error, not a panic. Needs no Xvfb.
#[test]
fn no_display_is_a_clear_error() {
    let run = run_child("no-display", None, &[("PROTRUDE_VIEWER_EXPECT_ERROR", "no-display".into())]);
    assert!(run.success, "{}", run.output);
    assert!(run.output.contains("no display: run under X11/Wayland, or xvfb-run"), "{}", run.output);
}

/// A DISPLAY naming no server: an error, not a panic.
#[test]
fn an_absent_x_server_is_a_clear_error() {
    let run = run_child("absent-server", Some(":4711"), &[("PROTRUDE_VIEWER_EXPECT_ERROR", "no-display".into())]);
    assert!(run.success, "{}", run.output);
    assert!(run.output.contains("no display"), "{}", run.output);
    let message = run.output.lines().find(|l| l.contains("expected error")).unwrap_or_default();
    assert!(!message.contains(".rs:"), "winit's source path is in the message: {message}");
}

/// One `TRACE` line of the child (see `ViewerOptions::trace`), parsed.
#[derive(Clone, Debug, Default)]
struct Trace {
    pass: String,
    samples: u32,
    scale: f32,
    size: String,
    eye: [f32; 3],
    ground: f32,
    mode: String,
    speed: f32,
    help: bool,
    /// Seconds the movement keys were held, all told, as the viewer's frames took them.
    held: f32,
}

fn traces(log: &Path) -> Vec<Trace> {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    text.lines()
        // One line a frame; the viewer's other trace lines (the stream's, the ground's
        // readiness) are not frames.
        .filter(|l| l.starts_with("TRACE frame="))
        .filter_map(|l| l.strip_prefix("TRACE "))
        .map(|l| {
            let mut t = Trace::default();
            for (k, v) in l.split(' ').filter_map(|kv| kv.split_once('=')) {
                match k {
                    "pass" => t.pass = v.into(),
                    "samples" => t.samples = v.parse().unwrap_or(0),
                    "scale" => t.scale = v.parse().unwrap_or(0.0),
                    "size" => t.size = v.into(),
                    "eye" => {
                        let p: Vec<f32> = v.split(',').filter_map(|x| x.parse().ok()).collect();
                        if p.len() == 3 {
                            t.eye = [p[0], p[1], p[2]];
                        }
                    }
                    "ground" => t.ground = v.parse().unwrap_or(0.0),
                    "mode" => t.mode = v.into(),
                    "speed" => t.speed = v.parse().unwrap_or(0.0),
                    "help" => t.help = v == "1",
                    "held" => t.held = v.parse().unwrap_or(0.0),
                    _ => {}
                }
            }
            t
        })
        .collect()
}

/// Waits (up to `secs`) until the child's last trace line satisfies `ok`.
fn wait_for(log: &Path, secs: f32, what: &str, ok: impl Fn(&Trace) -> bool) -> Trace {
    let start = Instant::now();
    loop {
        if let Some(t) = traces(log).last().filter(|t| ok(t)) {
            return t.clone();
        }
        if start.elapsed().as_secs_f32() > secs {
            let text = std::fs::read_to_string(log).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(15).collect();
            panic!(
                "waited {secs} s for {what}; last lines:\n{}",
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Waits (up to 30 s) until the child is at rest after its first `seen` trace lines:
/// its last line is a refined frame (five samples), so it draws nothing more until
/// input comes. Returns the eye's y there, the number of lines seen and the seconds
/// the movement keys were held until then.
fn at_rest(log: &Path, seen: usize) -> (f32, usize, f32) {
    let start = Instant::now();
    loop {
        let t = traces(log);
        if let Some(last) = t.last().filter(|last| t.len() > seen && last.samples == 5) {
            return (last.eye[1], t.len(), last.held);
        }
        if start.elapsed() > Duration::from_secs(30) {
            // The same report of the last lines as `wait_for`'s.
            wait_for(log, 0.0, "the viewer to rest", |_| false);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Runs `xdotool` with `args` on `display`; `None` where it is not installed.
fn xdotool(display: &str, args: &[&str]) -> Option<String> {
    let out = Command::new("xdotool").env("DISPLAY", display).args(args).output().ok()?;
    assert!(out.status.success(), "xdotool {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    Some(String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// Holds `keys` (xdotool's names, `+` joined) for `secs` seconds: press, wait and
/// release chained in one xdotool process, so a busy machine's process start-up does
/// not lengthen the hold.
fn hold(display: &str, keys: &str, secs: f32) {
    xdotool(display, &["keydown", keys, "sleep", &format!("{secs}"), "keyup", keys]);
}

/// Real input events (XTest, through `xdotool`) on a real X server drive the viewer:
/// F1 opens and closes the help overlay; one wheel notch is one speed step; motion
/// is proportional to how long a key is held; the automatic render scale climbs from
/// 0.20 back to 1.0 on a cheap scene; a still view refines to full resolution and
/// several samples; walking stops at the box's wall, at eye height above the ground.
#[test]
fn real_input_events_drive_the_viewer() {
    let test = "real_input_events_drive_the_viewer";
    let _lock = VIEWER_LOCK.lock().unwrap_or_else(|p| p.into_inner());
    if Command::new("xdotool").arg("version").output().is_err() {
        // scripts/setup.sh installs it; where a display is required, so is it.
        assert!(
            !display_required(),
            "{test}: xdotool is not installed (apt-get install xdotool) and PROTRUDE_REQUIRE_DISPLAY is set"
        );
        say(&format!("{test}: skipped: xdotool is not installed (apt-get install xdotool)"));
        return;
    }
    let Some(xvfb) = xvfb::start_or_skip(test, SCREEN.0, SCREEN.1) else { return };
    let d = xvfb.display().to_owned();
    let (mut child, log) = spawn_child(test, Some(&d), &[("PROTRUDE_VIEWER_SCENARIO", "input".into())]);
    // Without a Vulkan adapter the child ends at once: skip, as the other tests do.
    let start = Instant::now();
    while traces(&log).is_empty() && start.elapsed() < CHILD_TIMEOUT {
        if child.try_wait().ok().flatten().is_some() {
            let output = std::fs::read_to_string(&log).unwrap_or_default();
            if output.contains("no GPU adapter found") && !backend_required("vulkan") {
                say(&format!("{test}: skipped: no vulkan adapter (PROTRUDE_REQUIRE_BACKENDS=vulkan makes this fail)"));
                return;
            }
            panic!("{test}: the viewer ended before its first frame:\n{output}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let first = wait_for(&log, 1.0, "the first frame", |_| true);
    assert_eq!(first.mode, "fly");
    let window = xdotool(&d, &["search", "--sync", "--name", "protrude view"]).unwrap_or_default();
    let window = window.lines().next().unwrap_or_default().to_owned();
    xdotool(&d, &["windowfocus", "--sync", &window]);
    xdotool(&d, &["mousemove", "--window", &window, "400", "200"]);

    // The help overlay. (The first key may come before the window has the focus on
    // a busy machine: press again until it opens.)
    std::thread::sleep(Duration::from_millis(500));
    for attempt in 0.. {
        xdotool(&d, &["windowfocus", "--sync", &window]);
        xdotool(&d, &["key", "F1"]);
        if attempt == 3 {
            wait_for(&log, 10.0, "the help overlay", |t| t.help);
            break;
        }
        std::thread::sleep(Duration::from_secs(2));
        if traces(&log).last().is_some_and(|t| t.help) {
            break;
        }
    }
    xdotool(&d, &["key", "F1"]);
    wait_for(&log, 10.0, "the help overlay to close", |t| !t.help);

    // Wheel notches: one speed step (x1.25 up, /1.25 down) each, not two. XTest's
    // notch is a press and a release of button 4 or 5, which winit reports as a
    // wheel step each; the release must not count however late it comes. (On a
    // loaded machine it once came over 15 ms after the press and counted: "one
    // notch took the speed from 0.5 to 0.78125".) The second and third notches hold
    // the button for a quarter of a second, later than any load delays a click.
    let notch = |args: &[&str], x: &str| -> (f32, f32) {
        let before = traces(&log).last().unwrap().speed;
        xdotool(&d, args);
        std::thread::sleep(Duration::from_millis(300));
        xdotool(&d, &["mousemove", "--window", &window, x, "200"]);
        let after = wait_for(&log, 10.0, "the speed to change", |t| t.speed != before).speed;
        std::thread::sleep(Duration::from_millis(300));
        (before, traces(&log).last().map_or(after, |t| t.speed))
    };
    for (args, x, step) in [
        (&["click", "4"][..], "401", 1.25),
        (&["mousedown", "5", "sleep", "0.25", "mouseup", "5"][..], "400", 0.8),
        (&["mousedown", "4", "sleep", "0.25", "mouseup", "4"][..], "401", 1.25),
    ] {
        let (before, after) = notch(args, x);
        let args = args.join(" ");
        assert!((after / before - step).abs() < 1e-3, "one notch ({args}) took the speed from {before} to {after}");
    }
    let after = traces(&log).last().unwrap().speed;

    // Motion proportional to hold time: A (sideways, along +y) for 0.3 s, then 1.2 s.
    // Each hold starts and ends with the viewer at rest (refined, idle), not after
    // a fixed wait: on a loaded machine a refinement frame can outlast one. The
    // viewer times a hold from the press to the release as it handles them, so a key
    // that comes while a slow frame is drawn is noted when the frame is done: the
    // hold it sees can differ from the one sent by up to a frame at each end. So the
    // motion is held to the hold the viewer saw (exactly: speed times seconds), and
    // the hold it saw to the one sent (within a generous frame at each end).
    let (y0, seen, h0) = at_rest(&log, 0);
    hold(&d, "a", 0.3);
    let (y1, seen, h1) = at_rest(&log, seen);
    hold(&d, "a", 1.2);
    let (y2, _, h2) = at_rest(&log, seen);
    let (short, long) = (y1 - y0, y2 - y1);
    let (short_held, long_held) = (h1 - h0, h2 - h1);
    eprintln!("{test}: held 0.3 s (seen {short_held:.3}) moved {short}, 1.2 s (seen {long_held:.3}) moved {long}");
    let speed = after * first.eye[2];
    for (sent, seen_s, moved) in [(0.3, short_held, short), (1.2, long_held, long)] {
        assert!((seen_s - sent).abs() < 0.25, "a {sent} s hold was seen as {seen_s} s");
        let rate = moved / seen_s;
        assert!((rate / speed - 1.0).abs() < 0.01, "{moved} moved in {seen_s} s held: {rate} a second, not {speed}");
    }

    // The scale climbs back to 1.0 while moving over a cheap scene (tilting up,
    // which leaves the eye where it is).
    let start = Instant::now();
    xdotool(&d, &["keydown", "Up"]);
    let climbed = loop {
        let t = traces(&log);
        if t.iter().any(|t| t.pass == "moving" && t.scale >= 0.999) {
            break true;
        }
        if start.elapsed() > Duration::from_secs(20) {
            break false;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    xdotool(&d, &["keyup", "Up"]);
    let scales: Vec<f32> = traces(&log).iter().filter(|t| t.pass == "moving").map(|t| t.scale).collect();
    assert!(climbed, "the scale stuck: {:?}", &scales[scales.len().saturating_sub(20)..]);

    // Still: full resolution, then five samples, within a second or two.
    let stopped = Instant::now();
    let refined = wait_for(&log, 30.0, "the refinement", |t| t.samples == 5 && t.size == "480x360");
    eprintln!("{test}: refined to {} samples at {} in {:?}", refined.samples, refined.size, stopped.elapsed());

    // Walk (G): at eye height over the ground; Ctrl+W toward the box stops at its wall.
    xdotool(&d, &["key", "g"]);
    let walking = wait_for(&log, 10.0, "walk mode", |t| t.mode == "walk");
    let eye_height = 1.7 * 0.5 / 150.0;
    assert!((walking.ground - eye_height).abs() < 1e-4, "walking {} above the ground", walking.ground);
    let x0 = walking.eye[0];
    assert!(walking.eye[1].abs() < 0.3, "the walker should face the box's west wall: {:?}", walking.eye);
    hold(&d, "ctrl+w", 2.5);
    std::thread::sleep(Duration::from_millis(300));
    let end = traces(&log).last().unwrap().clone();
    eprintln!("{test}: walked from x {x0} to {}", end.eye[0]);
    assert!(end.eye[0] > x0 + 0.01, "the walker hardly moved: {x0} -> {}", end.eye[0]);
    assert!(end.eye[0] < -0.375, "walked through the wall at x = -0.375: {}", end.eye[0]);
    assert!((end.ground - eye_height).abs() < 1e-4, "not at eye height: {}", end.ground);

    xdotool(&d, &["key", "Escape"]);
    let run = wait_child(child, &log);
    drop(xvfb);
    assert!(run.success, "{test}: the viewer failed:\n{}", run.output);
}

/// The child: one viewer session as the parent's variables describe. Does nothing
/// when run by hand (no `PROTRUDE_VIEWER_CHILD`).
#[test]
#[ignore = "run by the other tests in a child process"]
fn viewer_child() {
    if std::env::var_os("PROTRUDE_VIEWER_CHILD").is_none() {
        return;
    }
    let var = |name: &str| std::env::var(name).ok();
    let scene = builtin::by_name("box", None).expect("the box scene");
    if var("PROTRUDE_VIEWER_SCENARIO").as_deref() == Some("input") {
        // Driven by the parent's input events: a fly camera at x = -0.40, 0.025 in
        // front of the box's west wall, looking east at it; the scale starting at
        // its floor; a line per frame.
        let mut options = ViewerOptions::new(scene);
        options.backend = Backend::parse("vulkan").unwrap();
        options.window_size = ImageSize::new(480, 360).unwrap();
        options.camera = Some(
            protrude::Camera::new(glam::Vec3::new(-0.40, 0.0, 0.2), glam::Vec3::new(0.0, 0.0, 0.2), 60.0).unwrap(),
        );
        options.camera_mode = protrude_viewer::CameraMode::Fly;
        options.render_scale = 0.2;
        // A budget the box meets at full resolution even on a loaded machine: the
        // scale is to climb back from its floor (it once stuck at 0.20).
        options.frame_budget_ms = 250.0;
        options.trace = true;
        let report = protrude_viewer::run(options).expect("the viewer runs");
        println!("REPORT frames={}", report.frames);
        return;
    }
    let mut options = ViewerOptions::new(scene);
    options.backend = Backend::parse(&var("PROTRUDE_VIEWER_BACKEND").unwrap_or_else(|| "vulkan".into())).unwrap();
    options.method = Method::ProtrudedAux;
    options.window_size = ImageSize::new(WIDTH, HEIGHT).unwrap();
    options.frames = Some(FRAMES);
    options.camera_path = Some(CameraPath::Orbit);
    options.screenshot = var("PROTRUDE_VIEWER_SCREENSHOT").map(PathBuf::from);
    options.window_capture = var("PROTRUDE_VIEWER_CAPTURE").map(PathBuf::from);
    options.screenshot_dir = std::env::temp_dir();
    let result = protrude_viewer::run(options);
    match (var("PROTRUDE_VIEWER_EXPECT_ERROR").as_deref(), result) {
        (None, Ok(report)) => println!(
            "REPORT frames={} adapter={} surface={} frame_ms={:?} cpu_ms={:?} gpu_ms={:?} size={:?}",
            report.frames,
            report.adapter,
            report.surface_format,
            report.mean_frame_ms,
            report.mean_cpu_ms,
            report.mean_gpu_ms,
            report.last_render_size
        ),
        (None, Err(e)) => panic!("the viewer failed: {e}"),
        (Some("no-display"), Err(e @ ViewerError::NoDisplay(_))) => println!("expected error: {e}"),
        (Some(want), other) => panic!("expected a {want} error, got {other:?}"),
    }
}
