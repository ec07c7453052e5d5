//! Ordinary triangle meshes standing in a scene (a car, a tree, a marker), drawn by the
//! rasteriser beside the per-pixel methods and composited with them by depth.
//!
//! A [`Model`] is a validated triangle soup in world space: three corners per triangle
//! and one display colour per triangle. Readers of model files (the glTF one is the
//! crate `protrude-gltf`) build it; [`Scene::add_model`](crate::Scene::add_model) puts
//! it in a scene, where the exact tracer intersects it and the GPU renderer draws it.

use crate::error::{Error, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};

pub mod props;

/// The most triangles all of a scene's models may hold together (vertex buffers of
/// about 16 bytes a corner: 240 MiB at the limit).
pub const MAX_TRIANGLES: usize = 5_000_000;

/// The largest absolute world coordinate a model corner may have: far beyond any scene,
/// small enough that every product the camera and tracer form stays finite in `f32`.
pub const MAX_COORDINATE: f32 = 1e7;

/// A triangle mesh in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The file it was read from (for messages and reports).
    pub source: PathBuf,
    /// Three world-space corners per triangle.
    positions: Vec<Vec3>,
    /// One colour per triangle, RGBA8 as displayed (sRGB-encoded, like the scene's
    /// colour texture).
    colors: Vec<[u8; 4]>,
}

impl Model {
    /// A model of `positions.len() / 3` triangles, each coloured by one entry of
    /// `colors`. Fails, naming `source`, when there is no triangle, when the counts
    /// disagree, when there are more than [`MAX_TRIANGLES`], or when a corner is not
    /// finite or lies beyond [`MAX_COORDINATE`]. Degenerate triangles (zero area) are
    /// dropped: they cover no pixel.
    pub fn new(source: impl Into<PathBuf>, positions: Vec<Vec3>, colors: Vec<[u8; 4]>) -> Result<Self> {
        let source = source.into();
        let bad = |reason: String| Error::Model { path: source.clone(), reason };
        if !positions.len().is_multiple_of(3) || positions.len() / 3 != colors.len() {
            return Err(bad(format!(
                "{} corners and {} triangle colours do not make whole triangles",
                positions.len(),
                colors.len()
            )));
        }
        if colors.len() > MAX_TRIANGLES {
            return Err(bad(format!("{} triangles, more than the {MAX_TRIANGLES} allowed", colors.len())));
        }
        if let Some(p) = positions.iter().find(|p| !p.is_finite() || p.abs().max_element() > MAX_COORDINATE) {
            return Err(bad(format!(
                "a corner at {p} is not finite or lies beyond {MAX_COORDINATE} world units of the origin"
            )));
        }
        let mut kept = Model { source: source.clone(), positions: Vec::new(), colors: Vec::new() };
        for (tri, color) in positions.chunks_exact(3).zip(&colors) {
            let area2 = (tri[1] - tri[0]).cross(tri[2] - tri[0]).length();
            if area2 > 0.0 {
                kept.positions.extend_from_slice(tri);
                kept.colors.push(*color);
            }
        }
        if kept.colors.is_empty() {
            return Err(bad("holds no triangle with an area (nothing to draw)".to_string()));
        }
        Ok(kept)
    }

    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.colors.len()
    }

    /// The corners of triangle `i`.
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        [self.positions[3 * i], self.positions[3 * i + 1], self.positions[3 * i + 2]]
    }

    /// Three world-space corners per triangle.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// One display colour per triangle.
    pub fn colors(&self) -> &[[u8; 4]] {
        &self.colors
    }

    /// The unit normal of triangle `i` (counter-clockwise corners face it).
    pub fn normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.triangle(i);
        (b - a).cross(c - a).normalize()
    }

    /// The smallest box holding every corner.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }
}

/// Where a model file goes: `FILE[@X,Y,Z[,SCALE]]`, as `--model` takes it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelPlacement {
    /// The file.
    pub path: PathBuf,
    /// The world point the file's origin is put at; `None`: the centre of the base
    /// polygon, on the ground (z = 0).
    pub position: Option<Vec3>,
    /// A uniform scale from the file's units (glTF: metres) to world units.
    pub scale: f32,
}

impl ModelPlacement {
    /// Parses `FILE[@X,Y,Z[,SCALE]]`. The part after the last `@` is a position only
    /// when it is three or four numbers; otherwise the whole text is the file name (so
    /// a file name may hold an `@`).
    pub fn parse(text: &str) -> Result<Self> {
        let invalid = |reason: String| Error::InvalidValue { name: "--model", value: format!("'{text}'"), reason };
        if let Some((file, place)) = text.rsplit_once('@') {
            let numbers: Vec<&str> = place.split(',').map(str::trim).collect();
            let parsed: Vec<Option<f32>> = numbers.iter().map(|n| n.parse::<f32>().ok()).collect();
            let looks_numeric = numbers.len() >= 2 && parsed.iter().filter(|p| p.is_some()).count() >= 2;
            if looks_numeric || (numbers.len() >= 3 && numbers.len() <= 4) {
                let values: Option<Vec<f32>> = parsed.into_iter().collect();
                let values = match values {
                    Some(v) if v.len() == 3 || v.len() == 4 => v,
                    _ => {
                        return Err(invalid(format!(
                            "the position after '@' must be X,Y,Z or X,Y,Z,SCALE numbers, not '{place}'"
                        )))
                    }
                };
                if let Some(v) = values.iter().find(|v| !v.is_finite() || v.abs() > MAX_COORDINATE) {
                    return Err(invalid(format!("{v} is not a finite number within {MAX_COORDINATE}")));
                }
                let scale = values.get(3).copied().unwrap_or(1.0);
                if scale <= 0.0 {
                    return Err(invalid(format!("the scale {scale} must be positive")));
                }
                if file.is_empty() {
                    return Err(invalid("no file name before '@'".to_string()));
                }
                return Ok(ModelPlacement {
                    path: PathBuf::from(file),
                    position: Some(Vec3::new(values[0], values[1], values[2])),
                    scale,
                });
            }
        }
        if text.is_empty() {
            return Err(invalid("no file name".to_string()));
        }
        Ok(ModelPlacement { path: PathBuf::from(text), position: None, scale: 1.0 })
    }

    /// The file, for messages.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests;
