//! The error type of the importer.
//!
//! Every variant names the input (the GeoTIFF, the ortho image or the output folder)
//! and says what is wrong, so the message alone tells a user what to fix. Things the
//! importer can work around (a missing georeference, a rotated grid, extra bands) are
//! not errors but warnings in the [`crate::DsmReport`], saying what was assumed. The
//! errors every importer shares are [`protrude::import::Error`]'s, wrapped as
//! [`Error::Import`].

use std::path::PathBuf;

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can stop an import.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file does not start like a TIFF file.
    #[error("{} is not a TIFF file: {reason}", path.display())]
    NotTiff {
        /// The file.
        path: PathBuf,
        /// What was found instead.
        reason: String,
    },
    /// The file's structure or compressed data cannot be decoded.
    #[error("{} is corrupt: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The decoder's explanation.
        reason: String,
    },
    /// The file is a valid TIFF of a kind this importer does not read (a colour image
    /// as elevation, 1-bit samples, JPEG-compressed heights, ...).
    #[error("{} cannot be imported: {reason}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What it holds and what would be accepted.
        reason: String,
    },
    /// The raster is larger than the documented limits.
    #[error("{}: {reason}", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The size found and the limit.
        reason: String,
    },
    /// Every sample is nodata (or NaN): there is no elevation to import.
    #[error("{} holds no elevation: all {texels} samples are nodata{nodata}", path.display())]
    NoData {
        /// The file.
        path: PathBuf,
        /// The number of samples.
        texels: u64,
        /// The nodata value, as ", the nodata value is -9999" (empty without one).
        nodata: String,
    },
    /// The georeference cannot be used (a zero or absurd texel size, a raster too
    /// near a pole for the local projection).
    #[error("{}: bad georeference: {reason}", path.display())]
    Georeference {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The ortho image cannot be read or used.
    #[error("ortho image {}: {reason}", path.display())]
    Ortho {
        /// The ortho image.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A file does not fit the mosaic it is part of: another CRS or texel size than
    /// the first file's, off its grid, a grid that is not north-up, too far from the
    /// others; or the mosaic as a whole cannot be made (no files, no data anywhere, an
    /// extent beyond the limits), named by its first file or folder.
    #[error("{}: {reason}", path.display())]
    Mosaic {
        /// The file (or folder).
        path: PathBuf,
        /// What is wrong, with the values compared.
        reason: String,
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

impl Error {
    /// The importer's error for a failure of the `tiff` decoder on `path`.
    pub(crate) fn from_tiff(path: &std::path::Path, e: tiff::TiffError) -> Self {
        use tiff::{TiffError, TiffFormatError};
        let path = path.to_owned();
        match e {
            TiffError::FormatError(TiffFormatError::TiffSignatureNotFound | TiffFormatError::TiffSignatureInvalid) => {
                Error::NotTiff { path, reason: "it does not start with a TIFF header (II*\\0 or MM\\0*)".into() }
            }
            TiffError::FormatError(TiffFormatError::InvalidDimensions(w, h)) => {
                Error::Corrupt { path, reason: format!("its raster is {w}x{h} texels; an image needs at least one") }
            }
            TiffError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
                protrude::import::Error::Truncated {
                    path,
                    reason: "it ends before the data its directory points to".into(),
                }
                .into()
            }
            TiffError::IoError(io) => Error::Corrupt { path, reason: io.to_string() },
            TiffError::UnsupportedError(u) => Error::Unsupported { path, reason: u.to_string() },
            TiffError::LimitsExceeded => Error::TooLarge {
                path,
                reason: format!(
                    "a strip or tile needs more than the {} MiB one chunk may take when decoded \
                     (re-write the file tiled, e.g. with GDAL's -co TILED=YES)",
                    crate::limits::MAX_CHUNK_BYTES >> 20
                ),
            },
            other => Error::Corrupt { path, reason: other.to_string() },
        }
    }
}
