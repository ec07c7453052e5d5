//! The one error type of the CPU crate.
//!
//! Every variant names the input it is about (a file, a command-line value) and says
//! what is wrong with it, so that the message alone tells a user what to fix.

use std::path::PathBuf;

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can go wrong while building a scene, a camera or a frame.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read at all. (The OS error is the [`std::error::Error::source`],
    /// not repeated in the message, so `{:#}` chains print it once.)
    #[error("cannot read {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written. (The OS error is the source, as for [`Error::Io`].)
    #[error("cannot write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but is not a usable image (not an image, truncated, corrupt).
    #[error("{} is not a readable {what}: {reason}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// What the file was expected to hold, e.g. "heightmap image".
        what: &'static str,
        /// The decoder's explanation.
        reason: String,
    },
    /// An image decoded fine but its layout is not one we accept.
    #[error("{}: {reason}", path.display())]
    UnsupportedImage {
        /// The file.
        path: PathBuf,
        /// What is wrong, and what would be accepted.
        reason: String,
    },
    /// A scene file is malformed or refers to something invalid.
    #[error("scene file {}: {reason}", path.display())]
    SceneFile {
        /// The scene file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A numeric setting is out of its valid range (NaN, negative, zero, absurd).
    #[error("invalid {name} {value}: {reason}")]
    InvalidValue {
        /// The setting's name as a user knows it, e.g. "height scale".
        name: &'static str,
        /// The offending value, printed.
        value: String,
        /// What the valid range is.
        reason: String,
    },
    /// A camera that cannot produce an image.
    #[error("invalid camera: {0}")]
    InvalidCamera(String),
    /// The `mesh` method's triangles of a scene would not fit the memory they may use
    /// (a byte budget, or the largest buffer a device allows).
    #[error("the column mesh {part} needs at least {needed} bytes, more than the {limit} bytes allowed ({hint})")]
    MeshTooLarge {
        /// Which part: "of the scene", or "of ground tile N" and its buffer.
        part: String,
        /// The bytes it needs at least (the build stops as soon as it knows).
        needed: u64,
        /// The limit it passed.
        limit: u64,
        /// What to do about it.
        hint: &'static str,
    },
    /// A model file (glTF) is unreadable, malformed or holds nothing drawable.
    #[error("model {}: {reason}", path.display())]
    Model {
        /// The model file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A `--scene` that is neither a built-in scene nor an existing file.
    #[error("scene '{name}' is neither a built-in scene ({builtins}) nor an existing file")]
    NoSuchScene {
        /// The name given.
        name: String,
        /// The built-in scenes' names, comma separated.
        builtins: String,
    },
    /// A name (scene, method) that is not known.
    #[error("unknown {kind} '{name}' (expected one of: {expected})")]
    UnknownName {
        /// What kind of name, e.g. "method".
        kind: &'static str,
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// A tileset that cannot be read, or is too large to open whole.
    #[error(transparent)]
    Tileset(#[from] TilesetError),
}

impl Error {
    /// Builds an [`Error::InvalidValue`].
    pub fn invalid(name: &'static str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Error::InvalidValue { name, value: value.to_string(), reason: reason.into() }
    }
}

/// What can go wrong reading a tileset; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum TilesetError {
    /// The archive as a whole: its header, directories or metadata.
    #[error("tileset {}: {reason}", path.display())]
    Archive {
        /// The archive.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// One tile.
    #[error("tileset {}: tile {x}/{y} of level {level}: {reason}", path.display())]
    Tile {
        /// The archive.
        path: PathBuf,
        /// The tile's level.
        level: u8,
        /// Its column.
        x: u32,
        /// Its row.
        y: u32,
        /// What is wrong.
        reason: String,
    },
}
