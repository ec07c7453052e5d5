//! The error type of the importer.
//!
//! Every variant names the input (the PBF file, the data source or the output file) and
//! says what is wrong, so the message alone tells a user what to fix. Problems with
//! single buildings are not errors: they are warnings in the [`crate::ImportReport`], and
//! the rest of the city is still imported. The errors every importer shares are
//! [`protrude::import::Error`]'s, wrapped as [`Error::Import`].

use std::path::PathBuf;

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can stop an import.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file does not start like an OpenStreetMap PBF file.
    #[error("{} is not an OpenStreetMap PBF file: {reason}", path.display())]
    NotPbf {
        /// The file.
        path: PathBuf,
        /// What was found instead.
        reason: String,
    },
    /// A block of the file cannot be decoded (bytes changed, a bad length, a broken
    /// compressed stream).
    #[error("{} is corrupt: the block at byte {offset} cannot be decoded: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The byte offset of the block.
        offset: u64,
        /// The decoder's explanation.
        reason: String,
    },
    /// The file needs a reader feature this importer does not have.
    #[error("{} needs the PBF feature '{feature}', which this importer does not support", path.display())]
    UnsupportedFeature {
        /// The file.
        path: PathBuf,
        /// The feature the file's header requires, e.g. `HistoricalInformation`.
        feature: String,
    },
    /// Nothing that could become a building was found.
    #[error("{source_name}: no buildings found: {reason}")]
    NoBuildings {
        /// The data source (a file name).
        source_name: String,
        /// What was looked for, and what was found or skipped instead.
        reason: String,
    },
    /// A building lies too near a pole for a local metric projection.
    #[error(
        "{source_name}: {element} has a node at latitude {lat:.5}°; extracts beyond ±{max}° are not supported \
         (the local projection degenerates near the poles)"
    )]
    Latitude {
        /// The data source.
        source_name: String,
        /// The building, e.g. "way 123".
        element: String,
        /// The offending latitude in degrees.
        lat: f64,
        /// The largest latitude accepted.
        max: f64,
    },
    /// The buildings span more texels than an image may hold at this resolution.
    #[error(
        "{source_name}: the buildings span {width_m:.0} x {height_m:.0} m, which at {resolution} m per texel needs a \
         {width}x{height} heightmap, more than {max} on a side; use --resolution {suggested} or coarser"
    )]
    TooLarge {
        /// The data source.
        source_name: String,
        /// Extent in metres, east-west.
        width_m: f64,
        /// Extent in metres, north-south.
        height_m: f64,
        /// The resolution asked for.
        resolution: f64,
        /// Texels needed east-west.
        width: u64,
        /// Texels needed north-south.
        height: u64,
        /// The largest side allowed.
        max: u32,
        /// A resolution that fits.
        suggested: f64,
    },
    /// The file holds more kept ways or nodes than an import may
    /// ([`crate::pbf::MAX_WAYS`], [`crate::pbf::MAX_NODES`]).
    #[error("{}: more than {max} {what} ({count} so far); cut a smaller extract (e.g. with osmium extract)", path.display())]
    TooMany {
        /// The file.
        path: PathBuf,
        /// "ways" or "nodes".
        what: &'static str,
        /// How many were found when reading stopped.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// What any import can meet: the file cannot be read or is truncated, an option is
    /// out of range, the output folder is occupied or cannot be written, the core crate
    /// refuses the rasters.
    #[error(transparent)]
    Import(#[from] protrude::import::Error),
}

impl From<protrude::Error> for Error {
    fn from(e: protrude::Error) -> Self {
        Error::Import(e.into())
    }
}
