//! The errors both importers can meet, whatever they import: each importer's own error
//! type wraps this one, so these messages are written once.
//!
//! Every variant names the input, the option or the output it is about and says what is
//! wrong, so the message alone tells a user what to fix.

use std::path::{Path, PathBuf};

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can stop any import.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The input file could not be opened or read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why (in the message, so not also given as the error's source).
        error: std::io::Error,
    },
    /// The input file ends before its structure or data does.
    #[error("{} is truncated: {reason}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Where it ends and what was being read.
        reason: String,
    },
    /// An import option is out of its valid range.
    #[error("invalid {name} {value}: {reason}")]
    InvalidOption {
        /// The option, as a user knows it.
        name: &'static str,
        /// The value given.
        value: String,
        /// The valid range.
        reason: String,
    },
    /// The output folder exists and is not empty, and replacing it was not asked for.
    #[error("{} already exists and is not empty; nothing was written (pass --force to replace it)", path.display())]
    OutputExists {
        /// The output folder.
        path: PathBuf,
    },
    /// An output file could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The rasters were refused by the core crate (a bug in the importer if it happens).
    #[error("the imported scene is invalid: {0}")]
    Scene(#[from] crate::Error),
}

impl Error {
    /// The write error for a core error about writing `path`, with the OS's reason.
    pub fn write(path: &Path, e: crate::Error) -> Self {
        let reason = match e {
            crate::Error::Write { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        Error::Write { path: path.to_owned(), reason }
    }
}
