//! What the importers share: both `protrude-osm` (OpenStreetMap) and `protrude-dsm`
//! (GeoTIFF elevation rasters) follow one pattern, defined here once.
//!
//! - An import reads its input, builds an [`ImportedScene`] (rasters over a base quad in
//!   metres, where it lies on the Earth, its credit) and writes it as a scene folder
//!   ([`output`]): staged beside the target and renamed into place, an occupied target
//!   refused unless replacing was asked for, the files named as
//!   [`crate::scene::folder`] says.
//! - Long steps report [`Progress`] in the importer's own [`Stage`]s to a callback
//!   ([`progress`]); the library never prints.
//! - The report's shared parts and its printing helpers (durations, warnings, the files
//!   written) are in [`report`]; each importer's report holds only its own figures.
//! - The errors every import can meet (the input cannot be read or is cut short, an
//!   option is out of range, the output folder is occupied or cannot be written) are one
//!   [`Error`] ([`error`]), which each importer's error wraps.
//!
//! The local metric projection the importers put degrees into metres with is
//! [`crate::scene::geo::Projection`], beside the [`crate::scene::geo::GeoOrigin`] a
//! scene keeps.

pub mod error;
pub mod output;
pub mod progress;
pub mod report;

pub use error::{Error, Result};
pub use output::ImportedScene;
pub use progress::{no_progress, Progress, Stage};
pub use report::Timings;
