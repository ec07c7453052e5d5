//! Writing a [`Terrain`] as a scene folder, with the core's writer
//! ([`protrude::import::ImportedScene::write`]): the same files and scene-file format
//! as the OpenStreetMap importer's, staged beside the target and renamed into place when
//! complete, so a failure never leaves half a scene; an existing, non-empty target is
//! replaced only when asked. What is this importer's own is the scene file's comment.

use crate::error::Result;
use crate::progress::Progress;
use crate::terrain::Terrain;
use std::path::{Path, PathBuf};

/// Writes the terrain into the folder `dir` and returns the files written, the scene file
/// first. Refuses an existing, non-empty `dir` unless `replace`.
pub fn write_scene(
    terrain: &Terrain,
    dir: &Path,
    replace: bool,
    progress: &mut dyn FnMut(Progress),
) -> Result<Vec<PathBuf>> {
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
    Ok(terrain.write(dir, replace, &terrain.scene_file(), &comment, progress)?)
}
