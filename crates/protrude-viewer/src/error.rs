//! The viewer's error type.

use protrude_gpu::GpuError;

/// What can stop the viewer. Each message says what failed and, where it helps, what
/// to do about it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewerError {
    /// There is no display server to open a window on.
    #[error("no display: run under X11/Wayland, or xvfb-run ({0})")]
    NoDisplay(String),
    /// The windowing system refused the event loop or the window.
    #[error("cannot open a window: {0}")]
    Window(String),
    /// The window's surface could not be created or configured.
    #[error("cannot present to the window: {0}")]
    Surface(String),
    /// A viewer option is out of range.
    #[error("invalid viewer option {name}: {reason}")]
    InvalidOption {
        /// The option, as a user knows it.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A file (a screenshot) could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        reason: String,
    },
    /// A file (a screenshot's view record) could not be read.
    #[error("cannot read {}: {reason}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        reason: String,
    },
    /// A screenshot's view record is malformed.
    #[error("the view record is malformed: {0}")]
    Metadata(String),
    /// The GPU side failed (no adapter, a shader, a readback).
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// A scene, camera or image operation failed (e.g. writing a screenshot).
    #[error(transparent)]
    Core(#[from] protrude::Error),
}
