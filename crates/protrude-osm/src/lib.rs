//! # protrude-osm
//!
//! Turns an OpenStreetMap extract into a protrude scene: building footprints become
//! columns in a heightmap, the ground gets a colour texture (streets, green areas, water,
//! roofs), and every building texel gets a facade style and storey height in a facade
//! map; a TOML scene file ties them together with the OSM attribution.
//!
//! Data flows one way, each step in its own module:
//!
//! 1. [`pbf`] reads a `.osm.pbf` file into the in-memory [`OsmData`] model ([`model`]),
//!    keeping only the elements and tags a city needs;
//! 2. [`features`] finds buildings (closed ways and multipolygons, holes included),
//!    streets and areas, takes heights from the tags ([`height`]) and projects
//!    everything to a local metric plane ([`geometry`], with the core's
//!    [`protrude::scene::geo::Projection`]);
//! 3. [`raster`] fills the footprints into the heightmap, texture and facade map; the
//!    result is a [`City`] ([`city`]), which converts to a core [`protrude::Scene`];
//! 4. [`scene_out`] writes the images and the scene file; an [`ImportReport`]
//!    ([`report`]) says what was read, drawn and skipped.
//!
//! For a tileset, [`OsmRegion`] ([`region`]) takes steps 1-2 and draws step 3 a block at a
//! time, so an extract of any area is built without holding its rasters.
//!
//! Steps 2-4 take the in-memory model, so they are tested without PBF files.
//!
//! ## Promises
//! - World units are metres, x east, y north, z up; the base quad is the buildings'
//!   extent plus a margin, centred on the origin; `height_scale` is the tallest building.
//! - Bad input never panics. A file that is missing, not PBF, truncated or corrupt, or
//!   that holds no buildings, is an [`Error`] naming the file and the problem. A bad
//!   building (unparseable height, self-intersecting or degenerate footprint, missing
//!   nodes) is a warning naming its OSM id, and the rest of the city is imported.
//! - The library never prints; long steps report [`Progress`] to a callback.

pub mod attribution;
pub mod city;
pub mod error;
pub mod features;
pub mod geometry;
pub mod height;
pub mod model;
pub mod options;
pub mod palette;
pub mod pbf;
pub mod progress;
pub mod raster;
pub mod region;
pub mod report;
pub mod resolve;
pub mod runs;
pub mod scene_out;
pub mod scratch;
pub mod shipped;
pub mod store;

pub use attribution::ATTRIBUTION;
pub use city::{build_city, City};
pub use error::{Error, Result};
pub use model::{ElementId, LatLon, OsmData};
pub use options::ImportOptions;
pub use progress::{no_progress, Progress, Stage};
pub use region::OsmRegion;
pub use report::{ImportReport, SkipReason};
pub use scene_out::write_scene;

use std::path::Path;
use std::time::Instant;

/// Imports a `.osm.pbf` file into a scene folder: reads it, builds the city and writes
/// `out_dir/scene.toml` with its images, all at once (see [`write_scene`]). An existing,
/// non-empty `out_dir` is refused unless `options.force`. Returns the report (with the
/// files written).
pub fn import_file(
    input: &Path,
    out_dir: &Path,
    options: &ImportOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<ImportReport> {
    options.validate()?;
    // Refused before the (long) read, and again by `write_scene` at the end.
    protrude::import::output::refuse_occupied(out_dir, options.force)?;
    let start = Instant::now();
    let data = pbf::read(input, progress)?;
    let read_time = start.elapsed();
    let mut city = build_city(&data, options, progress)?;
    drop(data);
    let start = Instant::now();
    let files = write_scene(&city, out_dir, options.force, progress)?;
    city.report.time.read = read_time;
    city.report.time.write = start.elapsed();
    city.report.files = files;
    Ok(city.report)
}
