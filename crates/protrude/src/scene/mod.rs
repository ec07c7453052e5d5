//! The validated scene: a base polygon, a heightfield on it, a colour texture over it.
//!
//! ## Conventions (shared by every renderer, GPU and CPU)
//! - World space is right-handed with **z up**. The base polygon is the axis-aligned
//!   quad [`BaseQuad`] at `z = 0`.
//! - Texture space: `u` runs with `+x`, `v` runs with `-y`, so texel row 0 of an image
//!   lies along the quad's `+y` edge (north is up when seen from above).
//! - The surface is **nearest-texel columns with vertical walls**: heightfield texel
//!   `(i, j)` covers the uv cell `[i/w, (i+1)/w] x [j/h, (j+1)/h]` and raises a flat
//!   column from `z = 0` to `z = value * height_scale`. Outside the quad there is no
//!   volume. This is the surface the exact tracer intersects and the one the GPU
//!   methods sample (they read the heightfield with `textureLoad`, i.e. nearest).
//! - Colours are sampled bilinearly, clamped at the edges, texel centres at
//!   `(i + 0.5) / w`, exactly as a linear-filtering GPU sampler does.

pub mod file;
pub mod folder;
pub mod geo;
mod heightfield;
mod texture;

pub use heightfield::{Heightfield, MAX_IMAGE_SIDE};
pub use texture::{sample_bilinear_texels, ColorTexture};

use crate::error::{Error, Result};
use glam::{Vec2, Vec3};

/// The smallest height step, in heightmap units, whose vertical face is a wall
/// ([`crate::PixelClass::Wall`]), for the exact tracer and the exact GPU method alike.
/// Lower steps (roof roughness, a parapet's lip, 8-bit quantisation) are intersected
/// exactly, but their faces are classed with the top they belong to: a wall is a
/// building's side, not a ripple in its roof.
pub const MIN_WALL_STEP: f32 = 0.02;

/// Largest height scale accepted, in multiples of the base quad's larger side.
/// Beyond it the volume is a needle and every method degenerates.
pub const MAX_RELATIVE_HEIGHT_SCALE: f32 = 1000.0;

/// Smallest height scale accepted, in multiples of the base quad's larger side (a
/// millimetre over a kilometre). Below it the volume is a film whose heights, and what
/// the shaders divide by them, leave f32's normal range.
pub const MIN_RELATIVE_HEIGHT_SCALE: f32 = 1.0e-6;

/// Largest magnitude of a base quad corner's coordinate, in world units (1000 km in
/// metres). With the limits below, every quantity derived from a scene (its bounds and
/// diagonal, the views' eyes, near planes and matrices, the frame uniforms, the texel
/// sizes) stays finite in f32, squares of distances included: the largest is the
/// top of a height scale of [`MAX_RELATIVE_HEIGHT_SCALE`] times a 2·10⁶ side, 2·10⁹.
pub const MAX_COORDINATE: f32 = 1.0e6;

/// Smallest side of the base quad, in world units. Smaller quads' texels and the
/// cameras' distances to them fall below what the camera checks tell apart.
pub const MIN_BASE_SIDE: f32 = 1.0e-3;

/// Largest distance of the base quad from the origin, per axis, in multiples of its
/// side along that axis. Further out, f32 positions no longer resolve a texel of a
/// large heightmap (f32 keeps about 7 digits: 100 sides out, a side still has 10⁵
/// steps).
pub const MAX_OFFSET_RATIO: f32 = 100.0;

/// The flat base polygon: an axis-aligned rectangle in the `z = 0` plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseQuad {
    /// The corner with the smallest x and y.
    pub min: Vec2,
    /// The corner with the largest x and y.
    pub max: Vec2,
}

impl BaseQuad {
    /// The paper's quad, `[-1, 1] x [-1, 1]`.
    pub const UNIT: BaseQuad = BaseQuad { min: Vec2::splat(-1.0), max: Vec2::splat(1.0) };

    /// A quad from two corners; fails unless `min < max` on both axes and all finite,
    /// within the limits that keep what is derived from it finite in f32: coordinates
    /// within ±[`MAX_COORDINATE`], sides at least [`MIN_BASE_SIDE`], and no further from
    /// the origin than [`MAX_OFFSET_RATIO`] sides on either axis.
    pub fn new(min: Vec2, max: Vec2) -> Result<Self> {
        let shown = format!("[{}, {}] .. [{}, {}]", min.x, min.y, max.x, max.y);
        if !(min.is_finite() && max.is_finite() && min.x < max.x && min.y < max.y) {
            return Err(Error::invalid("base quad", shown, "corners must be finite with min < max on both axes"));
        }
        if min.abs().max_element().max(max.abs().max_element()) > MAX_COORDINATE {
            return Err(Error::invalid(
                "base quad",
                shown,
                format!("corner coordinates must lie within ±{MAX_COORDINATE} world units"),
            ));
        }
        let size = max - min;
        if size.min_element() < MIN_BASE_SIDE {
            return Err(Error::invalid(
                "base quad",
                shown,
                format!("its sides must be at least {MIN_BASE_SIDE} world units"),
            ));
        }
        let offset = min.abs().max(max.abs());
        if offset.x > MAX_OFFSET_RATIO * size.x || offset.y > MAX_OFFSET_RATIO * size.y {
            return Err(Error::invalid(
                "base quad",
                shown,
                format!("it must lie within {MAX_OFFSET_RATIO} of its sides of the origin on each axis"),
            ));
        }
        Ok(BaseQuad { min, max })
    }

    /// Width and depth of the quad.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// The uv coordinates of a world point's x and y (see the module conventions).
    pub fn uv(&self, p: Vec2) -> Vec2 {
        let s = self.size();
        Vec2::new((p.x - self.min.x) / s.x, (self.max.y - p.y) / s.y)
    }

    /// The world x, y of a uv coordinate; the inverse of [`BaseQuad::uv`].
    pub fn world(&self, uv: Vec2) -> Vec2 {
        let s = self.size();
        Vec2::new(self.min.x + uv.x * s.x, self.max.y - uv.y * s.y)
    }
}

/// Checks a height scale for a base quad: finite, `> 0`, and between
/// [`MIN_RELATIVE_HEIGHT_SCALE`] and [`MAX_RELATIVE_HEIGHT_SCALE`] times the quad's
/// larger side.
pub fn check_height_scale(base: &BaseQuad, s: f32) -> Result<()> {
    let side = base.size().max_element();
    let (least, limit) = (MIN_RELATIVE_HEIGHT_SCALE * side, MAX_RELATIVE_HEIGHT_SCALE * side);
    if !s.is_finite() || s <= 0.0 {
        return Err(Error::invalid("height scale", s, "must be a finite number greater than 0"));
    }
    if s > limit {
        return Err(Error::invalid("height scale", s, format!("must be at most {limit} for this base quad")));
    }
    if s < least {
        return Err(Error::invalid("height scale", s, format!("must be at least {least} for this base quad")));
    }
    Ok(())
}

/// A validated scene. Build it with [`Scene::new`], from a scene file with
/// [`file::load`], or from [`crate::builtin`].
#[derive(Clone, Debug)]
pub struct Scene {
    /// A short name for reports ("box", a file stem, ...).
    pub name: String,
    /// The base polygon.
    pub base: BaseQuad,
    /// Heights in `0..=1`, 0 being the base polygon.
    pub heightfield: Heightfield,
    /// Colour over the base polygon.
    pub texture: ColorTexture,
    /// Optional per-texel facade data for steep walls, heightfield-sized, encoded as
    /// [`crate::facade::map`] describes. Set it with [`Scene::set_facade_map`], which
    /// checks its size and styles.
    pub facade_map: Option<ColorTexture>,
    /// Attribution that must accompany images of this scene (e.g. OpenStreetMap's).
    pub attribution: Option<String>,
    /// Where the scene lies on the Earth, for imported scenes in metres.
    pub geo: Option<geo::GeoOrigin>,
    /// World height of a heightfield value of 1.
    height_scale: f32,
    /// Triangle meshes standing in the scene ([`Scene::add_model`]).
    models: Vec<crate::model::Model>,
}

impl Scene {
    /// Assembles a scene, checking the height scale (see [`Scene::set_height_scale`]).
    pub fn new(
        name: impl Into<String>,
        base: BaseQuad,
        heightfield: Heightfield,
        texture: ColorTexture,
        height_scale: f32,
    ) -> Result<Self> {
        let mut scene = Scene {
            name: name.into(),
            base,
            heightfield,
            texture,
            facade_map: None,
            attribution: None,
            geo: None,
            height_scale: 1.0,
            models: Vec::new(),
        };
        scene.set_height_scale(height_scale)?;
        Ok(scene)
    }

    /// World height of a heightfield value of 1.
    pub fn height_scale(&self) -> f32 {
        self.height_scale
    }

    /// Changes the height scale. It must be finite and `> 0`, and at most
    /// [`MAX_RELATIVE_HEIGHT_SCALE`] times the quad's larger side.
    pub fn set_height_scale(&mut self, s: f32) -> Result<()> {
        check_height_scale(&self.base, s)?;
        self.height_scale = s;
        Ok(())
    }

    /// The axis-aligned box that holds all of the volume: `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let top = self.heightfield.max_value() * self.height_scale;
        (self.base.min.extend(0.0), self.base.max.extend(top))
    }

    /// The triangle meshes standing in the scene, in the order they were added.
    pub fn models(&self) -> &[crate::model::Model] {
        &self.models
    }

    /// Puts a model in the scene. Fails when all the models together would hold more
    /// than [`crate::model::MAX_TRIANGLES`] triangles.
    pub fn add_model(&mut self, model: crate::model::Model) -> Result<()> {
        let total: usize = self.models.iter().map(|m| m.triangle_count()).sum::<usize>() + model.triangle_count();
        if total > crate::model::MAX_TRIANGLES {
            return Err(crate::Error::Model {
                path: model.source.clone(),
                reason: format!(
                    "the scene's models would hold {total} triangles together, more than the {} allowed",
                    crate::model::MAX_TRIANGLES
                ),
            });
        }
        self.models.push(model);
        Ok(())
    }

    /// The world height of the surface at a world point's x, y (nearest texel), or
    /// `None` outside the base quad.
    pub fn surface_height(&self, p: Vec2) -> Option<f32> {
        let uv = self.base.uv(p);
        if !(0.0..=1.0).contains(&uv.x) || !(0.0..=1.0).contains(&uv.y) {
            return None;
        }
        Some(self.heightfield.at_uv(uv) * self.height_scale)
    }
}
