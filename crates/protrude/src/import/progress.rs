//! Progress of a long import, reported to a callback so that the caller decides how to
//! show it (the importers never print). Each importer names its own [`Stage`]s; the
//! last, writing the scene folder, is reported by [`super::output`].

use std::fmt;

/// The steps of one importer, in order, each printed as what it does ("reading ways").
pub trait Stage: Copy + fmt::Display {
    /// The last step: writing the images and the scene file. Units: files.
    const WRITE: Self;
}

/// One progress report: `done` of `total` units of `stage`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress<S> {
    /// The current step.
    pub stage: S,
    /// Units done in this step.
    pub done: u64,
    /// Units in this step.
    pub total: u64,
}

/// A callback that ignores progress.
pub fn no_progress<S>(_: Progress<S>) {}
