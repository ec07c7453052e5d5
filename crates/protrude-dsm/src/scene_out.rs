//! Writing a [`Terrain`] as a scene folder: `scene.toml` beside `heightmap.png` (16-bit
//! greyscale), `texture.png` (RGB8) and `facade.png` (RGBA8), the same files and scene-file format as the
//! OpenStreetMap importer's (`protrude_osm::scene_out`), written with the core crate's
//! image writers. The folder is staged beside the target and renamed into place when
//! complete ([`protrude::scene::folder`]), so a failure never leaves half a scene; an
//! existing, non-empty target is replaced only when asked.

use crate::error::{Error, Result};
use crate::progress::{Progress, Stage};
use crate::terrain::Terrain;
use protrude::scene::file::{self, SceneFile};
use protrude::scene::folder::{is_occupied, StagedFolder};
use protrude_osm::scene_out::{FACADE_FILE, HEIGHTMAP_FILE, SCENE_FILE, TEXTURE_FILE};
use std::path::{Path, PathBuf};

/// Writes the terrain into the folder `dir` and returns the files written, the scene file
/// first. Refuses an existing, non-empty `dir` unless `replace`.
pub fn write_scene(
    terrain: &Terrain,
    dir: &Path,
    replace: bool,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<PathBuf>> {
    if is_occupied(dir) && !replace {
        return Err(Error::OutputExists { path: dir.to_owned() });
    }
    let staged = StagedFolder::new(dir).map_err(|e| write_error(dir, e))?;
    let mut step = 0;
    let mut tick = |progress: &mut dyn FnMut(Progress)| {
        step += 1;
        progress(Progress { stage: Stage::Write, done: step, total: 4 });
    };
    let at = |name: &str| staged.path().join(name);
    file::save_heightmap(&at(HEIGHTMAP_FILE), &terrain.heightfield)
        .map_err(|e| write_error(&dir.join(HEIGHTMAP_FILE), e))?;
    tick(progress);
    file::save_texture(&at(TEXTURE_FILE), &terrain.texture, false)
        .map_err(|e| write_error(&dir.join(TEXTURE_FILE), e))?;
    tick(progress);
    file::save_texture(&at(FACADE_FILE), &terrain.facade_map, true)
        .map_err(|e| write_error(&dir.join(FACADE_FILE), e))?;
    tick(progress);

    let r = &terrain.report;
    let comment = format!(
        "Elevation raster {source}, imported by protrude-dsm.\n\
         Georeference: {geo}.\n\
         World units are metres: x east, y north (the raster's columns and rows), z up; the origin is the raster's \
         centre.\n\
         {w}x{h} texels of {rx:.4} x {ry:.4} m; height 0 is the elevation {ground:.3} m ({rule}); height_scale is \
         the range above it in metres.\n\
         Walls have facade style {style} with {storey} m storeys everywhere (the raster does not say).",
        source = r.source,
        geo = r.georeference,
        w = r.heightmap_size[0],
        h = r.heightmap_size[1],
        rx = r.resolution_m[0],
        ry = r.resolution_m[1],
        ground = r.ground_m,
        rule = r.ground_rule,
        style = crate::terrain::FACADE_STYLE,
        storey = crate::terrain::STOREY_M,
    );
    let scene_file = SceneFile {
        name: Some(terrain.name.clone()),
        heightmap: HEIGHTMAP_FILE.into(),
        texture: Some(TEXTURE_FILE.into()),
        height_scale: terrain.height_scale,
        base_min: Some(terrain.base.min.to_array()),
        base_max: Some(terrain.base.max.to_array()),
        facade_map: Some(FACADE_FILE.into()),
        attribution: terrain.attribution.clone(),
        geo_origin: terrain.geo.map(|g| [g.lat, g.lon]),
        metres_per_degree: terrain.geo.map(|g| g.metres_per_degree),
    };
    scene_file.save(&at(SCENE_FILE), &comment).map_err(|e| write_error(&dir.join(SCENE_FILE), e))?;
    tick(progress);
    staged.commit().map_err(|e| write_error(dir, e))?;
    Ok([SCENE_FILE, HEIGHTMAP_FILE, TEXTURE_FILE, FACADE_FILE].iter().map(|f| dir.join(f)).collect())
}

/// The importer's write error for a core error about `path`, with the OS's reason.
fn write_error(path: &Path, e: protrude::Error) -> Error {
    let reason = match e {
        protrude::Error::Write { source, .. } => source.to_string(),
        other => other.to_string(),
    };
    Error::Write { path: path.to_owned(), reason }
}
