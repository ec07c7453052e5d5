//! The stages of an import, reported with the core's [`protrude::import::Progress`] to a
//! callback so that the caller decides how to show it (the library itself never prints).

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

impl protrude::import::Stage for Stage {
    const WRITE: Self = Stage::Write;
}

/// One progress report: `done` of `total` units of a [`Stage`] (the core's
/// [`protrude::import::Progress`], in this importer's stages).
pub type Progress = protrude::import::Progress<Stage>;

pub use protrude::import::no_progress;
