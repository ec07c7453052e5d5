//! Writing a [`City`] as a scene folder: `scene.toml` beside `heightmap.png` (16-bit
//! greyscale), `texture.png` (RGB8) and `facade.png` (RGBA8), all the same size. The
//! scene file is a [`SceneFile`], the format `protrude::scene::file` loads; paths in
//! it are relative to it. The images are written by `protrude::scene::file`'s
//! `save_heightmap` and `save_texture`, beside the loaders that read them back. The
//! folder is staged beside the target and renamed into place when complete.

use crate::attribution::ATTRIBUTION;
use crate::city::City;
use crate::error::{Error, Result};
use crate::progress::{Progress, Stage};
use protrude::scene::file::{self, SceneFile};
use protrude::scene::folder::{is_occupied, StagedFolder};
use std::path::{Path, PathBuf};
/// The scene file's name in the output folder.
pub const SCENE_FILE: &str = "scene.toml";
/// The heightmap's file name.
pub const HEIGHTMAP_FILE: &str = "heightmap.png";
/// The colour texture's file name.
pub const TEXTURE_FILE: &str = "texture.png";
/// The facade map's file name.
pub const FACADE_FILE: &str = "facade.png";

/// Writes the city into the folder `dir` and returns the files written, the scene file
/// first. The files go into a staging folder beside `dir`, renamed into place when all
/// are written ([`protrude::scene::folder`]), so a failure or an interruption never
/// leaves half a scene; an existing, non-empty `dir` is refused unless `replace`.
pub fn write_scene(city: &City, dir: &Path, replace: bool, progress: &mut dyn FnMut(Progress)) -> Result<Vec<PathBuf>> {
    if is_occupied(dir) && !replace {
        return Err(Error::OutputExists { path: dir.to_owned() });
    }
    let staged = StagedFolder::new(dir).map_err(|e| write_error(dir, e))?;
    let staging = staged.path().to_owned();
    let (w, h) = (city.heightfield.width(), city.heightfield.height());
    let mut step = 0;
    let mut tick = |progress: &mut dyn FnMut(Progress)| {
        step += 1;
        progress(Progress { stage: Stage::Write, done: step, total: 4 });
    };

    let heightmap = dir.join(HEIGHTMAP_FILE);
    let heightmap_staged = staging.join(HEIGHTMAP_FILE);
    file::save_heightmap(&heightmap_staged, &city.heightfield).map_err(|e| write_error(&heightmap, e))?;
    tick(progress);

    let texture = dir.join(TEXTURE_FILE);
    let texture_staged = staging.join(TEXTURE_FILE);
    file::save_texture(&texture_staged, &city.texture, false).map_err(|e| write_error(&texture, e))?;
    tick(progress);

    let facade = dir.join(FACADE_FILE);
    let facade_staged = staging.join(FACADE_FILE);
    file::save_texture(&facade_staged, &city.facade_map, true).map_err(|e| write_error(&facade, e))?;
    tick(progress);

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
    let geo = city.geo()?;
    let file = SceneFile {
        name: Some(name),
        heightmap: HEIGHTMAP_FILE.into(),
        texture: Some(TEXTURE_FILE.into()),
        height_scale: city.height_scale,
        base_min: Some(city.base.min.to_array()),
        base_max: Some(city.base.max.to_array()),
        facade_map: Some(FACADE_FILE.into()),
        attribution: Some(ATTRIBUTION.into()),
        geo_origin: Some([geo.lat, geo.lon]),
        metres_per_degree: Some(geo.metres_per_degree),
    };
    let scene = dir.join(SCENE_FILE);
    file.save(&staging.join(SCENE_FILE), &comment).map_err(|e| write_error(&scene, e))?;
    tick(progress);
    staged.commit().map_err(|e| write_error(dir, e))?;
    Ok(vec![scene, heightmap, texture, facade])
}

/// The importer's write error for a core error about `path`, with the OS's reason.
fn write_error(path: &Path, e: protrude::Error) -> Error {
    let reason = match e {
        protrude::Error::Write { source, .. } => source.to_string(),
        other => other.to_string(),
    };
    Error::Write { path: path.to_owned(), reason }
}
