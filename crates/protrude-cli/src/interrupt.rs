//! Ctrl-C (and SIGTERM, as a cluster sends a task it cancels) for the long commands that
//! stage their output: the first asks the command to stop after the step it is on, and
//! the command then removes everything it had written; a second ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// Starts listening for Ctrl-C and SIGTERM (once per process; a handler that cannot be
/// installed leaves the default, which ends the process).
pub fn watch() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("\ninterrupted again: stopping now");
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping and removing the partial output (Ctrl-C again to stop at once)");
    });
}

/// Whether the command should go on: no Ctrl-C or SIGTERM has come.
pub fn go_on() -> bool {
    !STOP.load(Ordering::Relaxed)
}
