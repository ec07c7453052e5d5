//! # protrude-tiles
//!
//! Tilesets: a region of any size ([`protrude::region::Region`]) as one PMTiles v3
//! archive holding a quadtree of tiles, level 0 at full resolution and each level
//! above at half the one below, up to one tile for the whole area. The format is
//! `protrude::tileset`'s (and `docs/tileset.md`'s); this crate writes it.
//!
//! - [`build()`]: a region to an archive, out of core and on every core, or one shard of
//!   it (`--shard I/N`);
//! - [`merge()`]: the shards' parts to the archive one build would have written;
//! - [`info()`]: what an archive holds;
//! - [`quadtree`]: which tiles exist, their children and valid parts.
//!
//! Data flows one way: a region hands out blocks → level-0 tiles → their parents
//! ([`levels`]) → encoded tiles, in segments and a spool → the archive, written in the
//! quadtree's post-order and renamed into place (`output`). The same input gives the same bytes however many
//! threads or shards build it.

pub mod build;
pub mod info;
pub mod levels;
pub mod merge;
mod output;
pub mod quadtree;
mod spill;

pub use build::{build, BuildOptions, Shard, DEFAULT_QUALITY, DEFAULT_TILE_SIDE};
pub use info::{info, TilesetInfo};
pub use merge::merge;

use protrude::tileset::TilesetMeta;
use std::path::{Path, PathBuf};

/// What can go wrong building, merging or reading tilesets; every variant names what it
/// is about.
#[derive(Debug, thiserror::Error)]
pub enum TilesError {
    /// A region's source could not be read.
    #[error(transparent)]
    Region(#[from] protrude::Error),
    /// An archive could not be read.
    #[error(transparent)]
    Tileset(#[from] protrude::tileset::TilesetError),
    /// A file could not be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The output exists and `--force` was not given.
    #[error("{} exists; pass --force to replace it", path.display())]
    Exists {
        /// The output.
        path: PathBuf,
    },
    /// The PMTiles writer failed.
    #[error("writing {}: {reason}", path.display())]
    Pmtiles {
        /// The output.
        path: PathBuf,
        /// What the writer said.
        reason: String,
    },
    /// Options or inputs that do not fit together.
    #[error("{0}")]
    Invalid(String),
    /// The progress callback asked to stop (Ctrl-C); nothing was left behind.
    #[error("interrupted; the partial output was removed")]
    Interrupted,
}

/// What a build or a merge did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BuildReport {
    /// The archive written.
    pub path: String,
    /// Levels.
    pub levels: u8,
    /// Tiles written.
    pub tiles: u64,
    /// Level-0 texels covered.
    pub level0_texels: u64,
    /// The archive's bytes.
    pub bytes: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Level-0 texels per second.
    pub texels_per_second: f64,
    /// The process's peak resident memory, where the system reports it.
    pub peak_memory_bytes: Option<u64>,
}

impl BuildReport {
    fn new(path: &Path, meta: &TilesetMeta, tiles: u64, level0_texels: u64, bytes: u64, seconds: f64) -> Self {
        BuildReport {
            path: path.display().to_string(),
            levels: meta.levels,
            tiles,
            level0_texels,
            bytes,
            seconds,
            texels_per_second: level0_texels as f64 / seconds.max(1e-9),
            peak_memory_bytes: peak_memory(),
        }
    }
}

/// The process's peak resident set size (`VmHWM` on Linux), or `None` elsewhere.
pub fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
