//! What an import makes: an [`ImportedScene`], turned into a core [`Scene`] or written
//! as a scene folder: `scene.toml` beside `heightmap.png` (16-bit greyscale),
//! `texture.png` (RGB8) and `facade.png` (RGBA8), all the same size (the names are
//! [`crate::scene::folder`]'s). The scene file is a [`SceneFile`], the format
//! [`crate::scene::file`] loads, with paths relative to it; the images are written by
//! that module's `save_heightmap` and `save_texture`, beside the loaders that read them
//! back. The folder is staged beside the target and renamed into place when complete
//! ([`StagedFolder`]), so a failure or an interruption never leaves half a scene; an
//! existing, non-empty target is replaced only when asked.

use super::error::{Error, Result};
use super::progress::{Progress, Stage};
use crate::scene::file::{save_heightmap, save_texture, SceneFile};
use crate::scene::folder::{is_occupied, StagedFolder, FACADE_FILE, HEIGHTMAP_FILE, SCENE_FILE, TEXTURE_FILE};
use crate::scene::geo::GeoOrigin;
use crate::{BaseQuad, ColorTexture, Heightfield, Scene};
use std::path::{Path, PathBuf};

/// An imported scene (held by the importer's result: a city, a terrain): its rasters
/// over a base quad in metres centred on the origin, x east, y north, z up, with where
/// it lies and its credit.
#[derive(Clone, Debug)]
pub struct ImportedScene {
    /// A short name (the input file's stem).
    pub name: String,
    /// The base quad, metres, centred on the origin.
    pub base: BaseQuad,
    /// Heights divided by [`ImportedScene::height_scale`].
    pub heightfield: Heightfield,
    /// The colour texture, heightfield-sized.
    pub texture: ColorTexture,
    /// Per texel, the facade style, storey height and levels of the walls there,
    /// encoded as [`crate::facade::map`] describes; heightfield-sized.
    pub facade_map: ColorTexture,
    /// World height of a heightfield value of 1, metres.
    pub height_scale: f32,
    /// The credit images of it must carry, if any.
    pub attribution: Option<String>,
    /// Where it lies on the Earth, if known.
    pub geo: Option<GeoOrigin>,
}

/// Refuses an occupied `dir` ([`is_occupied`]) unless `replace`: an import checks this
/// before its (long) read, and [`ImportedScene::write`] again at the end.
pub fn refuse_occupied(dir: &Path, replace: bool) -> Result<()> {
    if is_occupied(dir) && !replace {
        return Err(Error::OutputExists { path: dir.to_owned() });
    }
    Ok(())
}

impl ImportedScene {
    /// The scene of these rasters, with no attribution and no georeference yet.
    pub fn new(
        name: String,
        base: BaseQuad,
        heightfield: Heightfield,
        texture: ColorTexture,
        facade_map: ColorTexture,
        height_scale: f32,
    ) -> Self {
        ImportedScene { name, base, heightfield, texture, facade_map, height_scale, attribution: None, geo: None }
    }

    /// The scene as a core [`Scene`] (the rasters copied), with its facade map,
    /// attribution and georeference.
    pub fn to_scene(&self) -> crate::Result<Scene> {
        let mut scene =
            Scene::new(&self.name, self.base, self.heightfield.clone(), self.texture.clone(), self.height_scale)?;
        scene.set_facade_map(Some(self.facade_map.clone()))?;
        scene.attribution = self.attribution.clone();
        scene.geo = self.geo;
        Ok(scene)
    }

    /// The scene file that describes the folder's images (an importer may change it
    /// before [`ImportedScene::write`]).
    pub fn scene_file(&self) -> SceneFile {
        SceneFile {
            name: Some(self.name.clone()),
            heightmap: HEIGHTMAP_FILE.into(),
            texture: Some(TEXTURE_FILE.into()),
            height_scale: self.height_scale,
            base_min: Some(self.base.min.to_array()),
            base_max: Some(self.base.max.to_array()),
            facade_map: Some(FACADE_FILE.into()),
            attribution: self.attribution.clone(),
            geo_origin: self.geo.map(|g| [g.lat, g.lon]),
            metres_per_degree: self.geo.map(|g| g.metres_per_degree),
        }
    }

    /// Writes the scene into the folder `dir` (see the module docs): the images, and
    /// `file` (usually [`ImportedScene::scene_file`]) headed by `comment`, reporting each
    /// file written as `S::WRITE`; returns the files written, the scene file first. An
    /// existing, non-empty `dir` is refused unless `replace`.
    pub fn write<S: Stage>(
        &self,
        dir: &Path,
        replace: bool,
        file: &SceneFile,
        comment: &str,
        progress: &mut dyn FnMut(Progress<S>),
    ) -> Result<Vec<PathBuf>> {
        refuse_occupied(dir, replace)?;
        let staged = StagedFolder::new(dir).map_err(|e| Error::write(dir, e))?;
        let at = |name: &str| staged.path().join(name);
        let mut step = 0;
        let mut tick = |progress: &mut dyn FnMut(Progress<S>)| {
            step += 1;
            progress(Progress { stage: S::WRITE, done: step, total: 4 });
        };
        save_heightmap(&at(HEIGHTMAP_FILE), &self.heightfield)
            .map_err(|e| Error::write(&dir.join(HEIGHTMAP_FILE), e))?;
        tick(progress);
        save_texture(&at(TEXTURE_FILE), &self.texture, false).map_err(|e| Error::write(&dir.join(TEXTURE_FILE), e))?;
        tick(progress);
        save_texture(&at(FACADE_FILE), &self.facade_map, true).map_err(|e| Error::write(&dir.join(FACADE_FILE), e))?;
        tick(progress);
        file.save(&at(SCENE_FILE), comment).map_err(|e| Error::write(&dir.join(SCENE_FILE), e))?;
        tick(progress);
        staged.commit().map_err(|e| Error::write(dir, e))?;
        Ok([SCENE_FILE, HEIGHTMAP_FILE, TEXTURE_FILE, FACADE_FILE].iter().map(|f| dir.join(f)).collect())
    }
}
