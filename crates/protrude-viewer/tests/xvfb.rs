//! The viewer for real: a window under Xvfb, drawn on Mesa's lavapipe (Vulkan) and
//! llvmpipe (GL), driven by a scripted orbit (one full turn), ending with a
//! screenshot that must show the box scene, and a capture of the presented window
//! (where the surface allows copies: lavapipe does, GL does not) that must show the
//! box in its true colours beside the panel.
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

use protrude::{scenes, ImageSize, Method};
use protrude_gpu::Backend;
use protrude_viewer::{CameraPath, ViewerError, ViewerOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};

/// The window the child opens.
const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// Frames the child draws, a full orbit over them.
const FRAMES: u64 = 24;
/// Longest a child may run (a debug build on lavapipe compiles ten pipelines).
const CHILD_TIMEOUT: Duration = Duration::from_secs(300);

/// Held by each viewer test while it runs.
static VIEWER_LOCK: Mutex<()> = Mutex::new(());

/// Whether `PROTRUDE_REQUIRE_BACKENDS` (comma separated) names `backend`.
fn backend_required(backend: &str) -> bool {
    std::env::var("PROTRUDE_REQUIRE_BACKENDS")
        .unwrap_or_default()
        .split(',')
        .any(|b| b.trim().eq_ignore_ascii_case(backend))
}

/// Writes a line to stderr past the test harness's capture, so a skip is seen.
fn say(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// A running Xvfb, killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// Starts Xvfb on a free display and waits until it accepts connections.
    /// `Ok(None)` where no Xvfb is installed.
    fn start() -> Result<Option<Xvfb>, String> {
        let spawned = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp", "-noreset"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn();
        let mut child = match spawned {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("cannot start Xvfb: {e}")),
        };
        let stdout = child.stdout.take().ok_or("Xvfb has no stdout")?;
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        // Xvfb writes the display number once it is ready for clients.
        let mut xvfb = Xvfb { child, display: String::new() };
        match rx.recv_timeout(Duration::from_secs(30)) {
            Ok(line) if line.trim().parse::<u32>().is_ok() => {
                xvfb.display = format!(":{}", line.trim());
                Ok(Some(xvfb))
            }
            Ok(line) => Err(format!("Xvfb did not report a display (said {line:?})")),
            Err(_) => Err("Xvfb did not become ready within 30 s".into()),
        }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts Xvfb, or says why the test is skipped (`None`); panics where a display is
/// required and cannot be had.
fn display_or_skip(test: &str) -> Option<Xvfb> {
    let required = std::env::var("PROTRUDE_REQUIRE_DISPLAY").is_ok_and(|v| v == "1");
    match Xvfb::start() {
        Ok(Some(x)) => Some(x),
        Ok(None) if required => {
            panic!("{test}: PROTRUDE_REQUIRE_DISPLAY=1 but Xvfb is not installed (apt-get install xvfb)")
        }
        Ok(None) => {
            say(&format!(
                "{test}: skipped: Xvfb is not installed (apt-get install xvfb; PROTRUDE_REQUIRE_DISPLAY=1 makes this fail)"
            ));
            None
        }
        Err(e) => panic!("{test}: {e}"),
    }
}

/// What a child run printed and how it ended.
struct ChildRun {
    success: bool,
    output: String,
}

/// Runs `viewer_child` in a new process with `vars` set, DISPLAY as given (or
/// removed), and no Wayland, within [`CHILD_TIMEOUT`].
fn run_child(name: &str, display: Option<&str>, vars: &[(&str, String)]) -> ChildRun {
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
    let mut child = cmd.spawn().expect("the test binary runs");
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
    let output = std::fs::read_to_string(&log).unwrap_or_default();
    let _ = std::fs::remove_file(&log);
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
        if b > 150 && r < 110 && g < 140 {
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
    let Some(xvfb) = display_or_skip(&test) else { return };
    let dir = std::env::temp_dir().join(format!("protrude-viewer-test-{}-{backend}", std::process::id()));
    let shot: PathBuf = dir.join(format!("box-{backend}.png"));
    let capture: PathBuf = dir.join(format!("window-{backend}.png"));
    let _ = std::fs::remove_file(&shot);
    let _ = std::fs::remove_file(&capture);
    let run = run_child(
        &test,
        Some(&xvfb.display),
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
    let scene = scenes::builtin("box", None).expect("the box scene");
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
