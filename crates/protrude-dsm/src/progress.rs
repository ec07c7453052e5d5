//! The stages of an import, reported with the core's [`protrude::import::Progress`] to a
//! callback so that the caller decides how to show it (the library itself never prints).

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

impl protrude::import::Stage for Stage {
    const WRITE: Self = Stage::Write;
}

/// One progress report: `done` of `total` units of a [`Stage`] (the core's
/// [`protrude::import::Progress`], in this importer's stages).
pub type Progress = protrude::import::Progress<Stage>;

pub use protrude::import::no_progress;
