//! What the browser tests share: headless Chromium found and driven, a private temp
//! folder, the page's report read back.

#![allow(dead_code)]

use protrude_web::Server;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How long one page may take to render and report.
pub const PAGE_TIMEOUT: Duration = Duration::from_secs(90);

/// One test at a time drives the browser and the software rasterisers (they use every
/// core already).
pub static LOCK: Mutex<()> = Mutex::new(());

/// Headless Chromium, or `None` (with a message) where it is missing and not required.
pub fn chromium() -> Option<PathBuf> {
    let candidates: Vec<PathBuf> = match std::env::var_os("PROTRUDE_CHROMIUM") {
        Some(p) => vec![PathBuf::from(p)],
        None => std::env::var_os("PATH")
            .map(|path| {
                std::env::split_paths(&path).flat_map(|d| [d.join("chromium"), d.join("chromium-browser")]).collect()
            })
            .unwrap_or_default(),
    };
    if let Some(found) = candidates.into_iter().find(|p| p.is_file()) {
        return Some(found);
    }
    let required = std::env::var("PROTRUDE_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    assert!(!required, "PROTRUDE_REQUIRE_BROWSER=1 but no chromium found (scripts/setup.sh installs it)");
    eprintln!(
        "skipping: no chromium on the PATH (scripts/setup.sh installs it; PROTRUDE_REQUIRE_BROWSER=1 makes this fail)"
    );
    None
}

/// A browser process, killed when dropped.
pub struct Browser(Child, #[allow(dead_code)] tempdir::Dir);

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A private temporary folder, removed when dropped.
pub mod tempdir {
    use std::path::{Path, PathBuf};
    use std::sync::atomic::{AtomicU32, Ordering};

    static NEXT: AtomicU32 = AtomicU32::new(0);

    pub struct Dir(PathBuf);

    impl Dir {
        pub fn new(what: &str) -> Self {
            let n = NEXT.fetch_add(1, Ordering::SeqCst);
            let p = std::env::temp_dir().join(format!("protrude-web-{what}-{}-{n}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).expect("temp dir");
            Dir(p)
        }

        pub fn path(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Opens `url` in headless Chromium (with WebGPU where `webgpu`), in a profile of its own;
/// the browser is killed when the value is dropped.
pub fn open_browser(chromium: &Path, url: &str, webgpu: bool) -> Browser {
    let profile = tempdir::Dir::new("profile");
    let mut cmd = Command::new(chromium);
    cmd.arg("--headless=new")
        .arg("--no-sandbox")
        .arg("--no-first-run")
        .arg("--disable-extensions")
        .arg(format!("--user-data-dir={}", profile.path().display()));
    if webgpu {
        cmd.arg("--enable-unsafe-webgpu");
    }
    let child = cmd.arg(url).stdout(Stdio::null()).stderr(Stdio::null()).spawn().expect("starting chromium");
    Browser(child, profile)
}

/// Opens the page `server` serves with `query` (in report mode) and waits for its report.
pub fn page_report(chromium: &Path, server: &Server, query: &str, webgpu: bool) -> Value {
    let url = format!("{}?{query}&report=1", server.url());
    let _browser = open_browser(chromium, &url, webgpu);
    let start = Instant::now();
    let body = server.next_report(PAGE_TIMEOUT).unwrap_or_else(|| panic!("no report from {url} in {PAGE_TIMEOUT:?}"));
    eprintln!("  browser: {query} in {:.1} s", start.elapsed().as_secs_f64());
    serde_json::from_slice(&body).expect("the report is JSON")
}

/// The share of pixels (RGBA) whose every channel is within `tolerance` of the other's.
pub fn matching(a: &[u8], b: &[u8], tolerance: u8) -> f64 {
    let ok = a
        .chunks(4)
        .zip(b.chunks(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.abs_diff(*y) <= tolerance))
        .count();
    ok as f64 / (a.len() / 4) as f64
}

/// Where the browser tests write images (ignored by git).
pub fn out_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/web");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
