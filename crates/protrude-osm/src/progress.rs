//! Progress of a long import, reported to a callback so that the caller decides how to
//! show it (the library itself never prints).

use std::fmt;

/// The steps of an import, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// First pass over the PBF file: every block is decoded, multipolygons kept.
    /// Units: bytes of the file.
    ScanFile,
    /// Second pass: the blocks that hold ways. Units: blocks.
    ReadWays,
    /// Third pass: the blocks that hold nodes. Units: blocks.
    ReadNodes,
    /// Drawing buildings into the heightmap, texture and facade map. Units: buildings.
    Rasterise,
    /// Writing the images and the scene file. Units: files.
    Write,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::ScanFile => "scanning the file",
            Stage::ReadWays => "reading ways",
            Stage::ReadNodes => "reading nodes",
            Stage::Rasterise => "rasterising buildings",
            Stage::Write => "writing files",
        })
    }
}

/// One progress report: `done` of `total` units of `stage`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The current step.
    pub stage: Stage,
    /// Units done in this step.
    pub done: u64,
    /// Units in this step.
    pub total: u64,
}

/// A callback that ignores progress.
pub fn no_progress(_: Progress) {}
