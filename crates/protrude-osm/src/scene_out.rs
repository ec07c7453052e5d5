//! Writing a [`City`] as a scene folder, with the core's writer
//! ([`protrude::import::ImportedScene::write`]: `scene.toml` beside `heightmap.png`,
//! `texture.png` and `facade.png`, staged beside the target and renamed into place when
//! complete). What is this importer's own is the scene file's comment and name.

use crate::city::City;
use crate::error::Result;
use crate::progress::Progress;
use protrude::import::output::refuse_occupied;
use protrude::scene::file::SceneFile;
use std::path::{Path, PathBuf};

/// Writes the city into the folder `dir` and returns the files written, the scene file
/// first. The files go into a staging folder beside `dir`, renamed into place when all
/// are written ([`protrude::scene::folder`]), so a failure or an interruption never
/// leaves half a scene; an existing, non-empty `dir` is refused unless `replace`.
pub fn write_scene(city: &City, dir: &Path, replace: bool, progress: &mut dyn FnMut(Progress)) -> Result<Vec<PathBuf>> {
    // Refused before anything else, as the writer would.
    refuse_occupied(dir, replace)?;
    let (w, h) = (city.heightfield.width(), city.heightfield.height());
    let r = &city.report;
    let origin = r.origin.map(|o| format!("{:.7}, {:.7}", o.lat, o.lon)).unwrap_or_else(|| "unknown".into());
    let comment = format!(
        "OpenStreetMap buildings of {source}, imported by protrude-osm.\n\
         World units are metres: x east, y north, z up; the origin is at lat, lon {origin}.\n\
         {w}x{h} texels at {res} m per texel; height_scale is the tallest building in metres.\n\
         {n} buildings and {p} building parts: {m} with a measured height, {e} estimated from levels, \
         {d} at the default height.",
        source = r.source,
        res = r.resolution_m,
        n = r.buildings,
        p = r.parts,
        m = r.measured,
        e = r.estimated,
        d = r.defaulted,
    );
    // The scene's name: the extract's file name up to its first dot ("helsinki").
    let name = Path::new(&r.source)
        .file_name()
        .map(|f| f.to_string_lossy().split('.').next().unwrap_or("city").to_owned())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| "city".into());
    let file = SceneFile { name: Some(name), ..city.scene_file() };
    Ok(city.write(dir, replace, &file, &comment, progress)?)
}
