//! Progress of a long import, reported to a callback so that the caller decides how to
//! show it (the library itself never prints), as the OpenStreetMap importer does.

use std::fmt;

/// The steps of an import, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stage {
    /// Decoding the elevation raster, one strip or tile at a time. Units: strips or tiles.
    ReadRaster,
    /// Filling nodata holes from their neighbours. Units: hole texels.
    FillHoles,
    /// Reading and resampling the ortho image. Units: rows of the heightmap.
    Ortho,
    /// Colouring the terrain by height and slope. Units: rows of the heightmap.
    Hillshade,
    /// Writing the images and the scene file. Units: files.
    Write,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::ReadRaster => "reading the raster",
            Stage::FillHoles => "filling nodata holes",
            Stage::Ortho => "resampling the ortho",
            Stage::Hillshade => "shading the terrain",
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
