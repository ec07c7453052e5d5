//! # protrude-dsm
//!
//! Turns a GeoTIFF elevation raster (a digital surface model with its buildings, or a
//! terrain model) into a protrude scene: the elevations become a 16-bit heightmap
//! standing on the base polygon, the terrain gets a hillshade texture (or an ortho image
//! laid over it), and a TOML scene file ties them together, in metres.
//!
//! Data flows one way, each step in its own module:
//!
//! 1. [`read`] opens the file and decodes its samples strip by strip or tile by tile
//!    into one grid (reduced by a whole factor if it is larger than a heightmap may be),
//!    nodata and NaN marked as holes; [`georef`] reads the GeoTIFF tags and says how
//!    large a texel is in metres;
//! 2. [`nodata`] fills the holes from their neighbours; [`ground`] puts the ground at
//!    height 0 and scales the range above it to `0..=1`;
//! 3. [`hillshade`] colours the terrain by height and slope, or [`ortho`] resamples a
//!    colour image over it; the result is a [`Terrain`] ([`terrain`]), which converts to
//!    a core [`protrude::Scene`];
//! 4. [`scene_out`] writes the images and the scene file into a staged folder renamed
//!    into place; a [`DsmReport`] ([`report`]) says what was read, filled and clamped.
//!
//! Areas too large for one scene (a national surface model of thousands of tiles) are
//! read as a [`Mosaic`] ([`mosaic`]): a [`protrude::region::Region`] whose blocks are
//! decoded from the strips and tiles of the files they touch, on demand, with the same
//! nodata filling (within a halo), ground level and hillshade or ortho per block, for a
//! tileset builder that never holds the whole area.
//!
//! ## Promises
//! - World units are metres, x east and y north along the raster's columns and rows,
//!   z up; the base quad is the raster's extent centred on the origin; height 0 is the
//!   ground level (see [`ground`]), `height_scale` the range above it. A raster too
//!   large for one texture is drawn in tiles by the GPU crate like any large scene.
//! - Limits: rasters up to [`limits::MAX_SOURCE_SIDE`] texels a side, strips or tiles up to
//!   [`limits::MAX_CHUNK_BYTES`] decoded, heightmaps up to
//!   [`protrude::scene::MAX_IMAGE_SIDE`] a side (larger rasters reduced by up to
//!   [`limits::MAX_FACTOR`]), texels between [`georef::MIN_TEXEL_M`] and
//!   [`georef::MAX_TEXEL_M`] metres.
//! - Bad input never panics. A file that is missing, empty, not a TIFF, truncated or
//!   corrupt, of an unsupported kind, beyond the limits, or all nodata, is an [`Error`]
//!   naming the file and the problem. What can be worked around (no georeference, no
//!   CRS keys, a rotated grid, several bands) is a warning saying what was assumed.
//! - A [`Mosaic`] is at most [`mosaic::MAX_MOSAIC_SIDE`] texels a side, its files on one
//!   grid; its blocks are pure functions of their rectangle, whatever the files' layout
//!   (see [`mosaic`] for the rules of overlaps, gaps and the nodata filling's halo).
//! - The library never prints; long steps report [`Progress`] to a callback.

pub mod error;
pub mod georef;
pub mod ground;
pub mod hillshade;
pub mod limits;
pub mod mosaic;
pub mod nodata;
pub mod options;
pub mod ortho;
pub mod progress;
pub mod read;
pub mod report;
pub mod scene_out;
pub mod terrain;
pub mod utm;

pub use error::{Error, Result};
pub use mosaic::{Mosaic, MosaicOptions, MosaicReport};
pub use options::{Ground, ImportOptions, GROUND_PERCENTILE};
pub use progress::{no_progress, Progress, Stage};
pub use report::DsmReport;
pub use scene_out::write_scene;
pub use terrain::{build_terrain, Terrain};

use std::path::Path;
use std::time::Instant;

/// Imports a GeoTIFF elevation raster into a scene folder: builds the terrain and writes
/// `out_dir/scene.toml` with its images. Returns the report (with the files written and
/// the process's peak memory).
pub fn import_file(
    input: &Path,
    out_dir: &Path,
    options: &ImportOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<DsmReport> {
    options.validate()?;
    protrude::import::output::refuse_occupied(out_dir, options.force)?;
    let mut terrain = build_terrain(input, options, progress)?;
    let start = Instant::now();
    let files = write_scene(&terrain, out_dir, options.force, progress)?;
    terrain.report.time.write = start.elapsed();
    terrain.report.files = files;
    terrain.report.peak_memory = report::peak_memory();
    Ok(terrain.report)
}
