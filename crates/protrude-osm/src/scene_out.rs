//! Writing a [`City`] as a scene folder: `scene.toml` beside `heightmap.png` (16-bit
//! greyscale), `texture.png` (RGB8) and `facade.png` (RGBA8), all the same size. The
//! scene file is a [`SceneFile`], the format `protrude::scene::file` loads; paths in
//! it are relative to it.

use crate::attribution::ATTRIBUTION;
use crate::city::City;
use crate::error::{Error, Result};
use crate::progress::{Progress, Stage};
use image::ExtendedColorType;
use protrude::scene::file::SceneFile;
use std::path::{Path, PathBuf};
/// The scene file's name in the output folder.
pub const SCENE_FILE: &str = "scene.toml";
/// The heightmap's file name.
pub const HEIGHTMAP_FILE: &str = "heightmap.png";
/// The colour texture's file name.
pub const TEXTURE_FILE: &str = "texture.png";
/// The facade map's file name.
pub const FACADE_FILE: &str = "facade.png";

/// Writes the city into `dir` (created if needed) and returns the files written, the
/// scene file first.
pub fn write_scene(city: &City, dir: &Path, progress: &mut dyn FnMut(Progress)) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Write { path: dir.to_owned(), reason: e.to_string() })?;
    let (w, h) = (city.heightfield.width(), city.heightfield.height());
    let mut step = 0;
    let mut tick = |progress: &mut dyn FnMut(Progress)| {
        step += 1;
        progress(Progress { stage: Stage::Write, done: step, total: 4 });
    };

    let heights: Vec<u8> = city
        .heightfield
        .values()
        .iter()
        .flat_map(|&v| ((v.clamp(0.0, 1.0) * 65535.0).round() as u16).to_ne_bytes())
        .collect();
    let heightmap = dir.join(HEIGHTMAP_FILE);
    save_png(&heightmap, &heights, w, h, ExtendedColorType::L16)?;
    tick(progress);

    let rgb: Vec<u8> = city.texture.texels().iter().flat_map(|t| [t[0], t[1], t[2]]).collect();
    let texture = dir.join(TEXTURE_FILE);
    save_png(&texture, &rgb, w, h, ExtendedColorType::Rgb8)?;
    tick(progress);

    let rgba: Vec<u8> = city.facade_map.texels().iter().flatten().copied().collect();
    let facade = dir.join(FACADE_FILE);
    save_png(&facade, &rgba, w, h, ExtendedColorType::Rgba8)?;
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
    let file = SceneFile {
        name: Some(name),
        heightmap: HEIGHTMAP_FILE.into(),
        texture: Some(TEXTURE_FILE.into()),
        height_scale: city.height_scale,
        base_min: Some(city.base.min.to_array()),
        base_max: Some(city.base.max.to_array()),
        facade_map: Some(FACADE_FILE.into()),
        attribution: Some(ATTRIBUTION.into()),
    };
    let scene = dir.join(SCENE_FILE);
    file.save(&scene, &comment).map_err(|e| {
        let reason = match e {
            protrude::Error::Write { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        Error::Write { path: scene.clone(), reason }
    })?;
    tick(progress);
    Ok(vec![scene, heightmap, texture, facade])
}

fn save_png(path: &Path, bytes: &[u8], w: u32, h: u32, color: ExtendedColorType) -> Result<()> {
    image::save_buffer_with_format(path, bytes, w, h, color, image::ImageFormat::Png)
        .map_err(|e| Error::Write { path: path.to_owned(), reason: e.to_string() })
}
