//! A virtual X server for the tests that open windows (the viewer's and `protrude
//! view`'s): [`start_or_skip`] starts Xvfb on a free display and kills it when the
//! returned [`Xvfb`] is dropped, failed test or not.
//!
//! `-displayfd` lets Xvfb pick a display nobody uses and write its number once it
//! accepts connections, so tests running side by side never share a display and
//! never connect too early. Without an `Xvfb` binary a test is skipped with a
//! message, unless `PROTRUDE_REQUIRE_DISPLAY=1` (CI sets it: [`display_required`]),
//! when it fails.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

/// How long Xvfb may take to accept connections.
const READY_TIMEOUT: Duration = Duration::from_secs(30);

/// A running Xvfb, killed on drop.
#[derive(Debug)]
pub struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// Starts Xvfb on a free display with one `width` x `height` screen of 24-bit
    /// colour and waits until it accepts connections. `Ok(None)` where no Xvfb is
    /// installed; an error where it is but does not start or report its display.
    pub fn start(width: u32, height: u32) -> Result<Option<Xvfb>, String> {
        let screen = format!("{width}x{height}x24");
        let spawned = Command::new("Xvfb")
            // -noreset: the server keeps going when its last client leaves (a test
            // may connect several clients one after the other).
            .args(["-displayfd", "1", "-screen", "0", &screen, "-nolisten", "tcp", "-noreset"])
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
        // Xvfb writes the display number once it is ready for clients. (Dropped on
        // an error, it is killed.)
        let mut xvfb = Xvfb { child, display: String::new() };
        match rx.recv_timeout(READY_TIMEOUT) {
            Ok(line) if line.trim().parse::<u32>().is_ok() => {
                xvfb.display = format!(":{}", line.trim());
                Ok(Some(xvfb))
            }
            Ok(line) => Err(format!("Xvfb did not report a display (said {line:?})")),
            Err(_) => Err(format!("Xvfb did not become ready within {} s", READY_TIMEOUT.as_secs())),
        }
    }

    /// The display to pass as `DISPLAY`, such as `:99`.
    pub fn display(&self) -> &str {
        &self.display
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Whether `PROTRUDE_REQUIRE_DISPLAY=1`: a display test that cannot get a display (or
/// a tool it needs) fails instead of being skipped.
pub fn display_required() -> bool {
    std::env::var("PROTRUDE_REQUIRE_DISPLAY").is_ok_and(|v| v == "1")
}

/// Writes a line to stderr past the test harness's capture, so a skip is seen.
pub fn note(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Starts Xvfb as [`Xvfb::start`] does, or says why `test` is skipped (`None`, with a
/// [`note`]); panics where Xvfb is installed but fails, or is missing and
/// [`display_required`].
pub fn start_or_skip(test: &str, width: u32, height: u32) -> Option<Xvfb> {
    match Xvfb::start(width, height) {
        Ok(Some(x)) => Some(x),
        Ok(None) if display_required() => {
            panic!("{test}: PROTRUDE_REQUIRE_DISPLAY=1 but Xvfb is not installed (apt-get install xvfb)")
        }
        Ok(None) => {
            note(&format!(
                "{test}: skipped: Xvfb is not installed (apt-get install xvfb; PROTRUDE_REQUIRE_DISPLAY=1 makes this fail)"
            ));
            None
        }
        Err(e) => panic!("{test}: {e}"),
    }
}
