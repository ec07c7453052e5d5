//! Scenes by name or path: the one place `--scene` is resolved, for the CLI, the
//! viewer, the web page's export, the figures, the benchmarks and the tests.
//!
//! A name is, in this order: a built-in scene ([`crate::builtin::NAMES`]), a TOML scene
//! file (`*.toml`, with the images it names), a tileset (`*.pmtiles`, its level 0, where
//! it fits one upload: [`crate::tileset::open_tileset`]), or a greyscale heightmap PNG (a unit base
//! quad, the heights shown as a grey ramp, [`HEIGHTMAP_HEIGHT_SCALE`] unless a height
//! scale is given).

use crate::builtin;
use crate::error::{Error, Result};
use crate::scene::{file, Scene};
use std::path::Path;

/// The height scale of a scene opened from a heightmap image alone, where none is given.
pub const HEIGHTMAP_HEIGHT_SCALE: f32 = 0.5;

/// Opens and validates the scene named `name` (see the module's documentation), at
/// `height_scale` where one is given, else at the scene's own.
pub fn open_scene(name: &str, height_scale: Option<f32>) -> Result<Scene> {
    if builtin::NAMES.contains(&name) {
        return builtin::by_name(name, height_scale);
    }
    let path = Path::new(name);
    if !path.exists() {
        return Err(Error::NoSuchScene { name: name.into(), builtins: builtin::NAMES.join(", ") });
    }
    if crate::tileset::is_tileset_path(path) {
        let mut scene = crate::tileset::open_tileset(path)?;
        if let Some(s) = height_scale {
            scene.set_height_scale(s)?;
        }
        return Ok(scene);
    }
    let is_toml = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let mut scene = if is_toml {
        file::load(path)?
    } else {
        file::load_heightmap_scene(path, height_scale.unwrap_or(HEIGHTMAP_HEIGHT_SCALE))?
    };
    if let Some(s) = height_scale {
        scene.set_height_scale(s)?;
    }
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_names_open_at_their_own_or_the_given_height_scale() {
        let own = open_scene("box", None).unwrap();
        assert_eq!(own.height_scale(), builtin::default_height_scale("box").unwrap());
        assert_eq!(open_scene("box", Some(3.0)).unwrap().height_scale(), 3.0);
    }

    #[test]
    fn an_unknown_name_lists_the_built_ins() {
        let message = open_scene("no-such-scene-here", None).unwrap_err().to_string();
        assert!(message.contains("no-such-scene-here"), "{message}");
        assert!(message.contains("box, block, city"), "{message}");
    }
}
