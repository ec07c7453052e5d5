//! The heightfield: a grid of heights in `0..=1` over the base polygon.

use crate::error::{Error, Result};
use glam::Vec2;

/// The largest heightfield or texture side accepted, in texels. Larger images are
/// almost certainly a mistake on this path (city-sized inputs are tiled elsewhere).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Heights in `0..=1`, row-major, row 0 along the base quad's `+y` edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Heightfield {
    width: u32,
    height: u32,
    values: Vec<f32>,
    max_value: f32,
}

impl Heightfield {
    /// A heightfield from row-major values. Fails on a zero or oversized grid, a value
    /// count that does not match, or a value outside `0..=1` (NaN included).
    pub fn new(width: u32, height: u32, values: Vec<f32>) -> Result<Self> {
        check_side("heightfield width", width)?;
        check_side("heightfield height", height)?;
        let expected = width as usize * height as usize;
        if values.len() != expected {
            return Err(Error::invalid(
                "heightfield value count",
                values.len(),
                format!("a {width}x{height} grid needs {expected} values"),
            ));
        }
        if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !(0.0..=1.0).contains(*v)) {
            return Err(Error::invalid(
                "heightfield value",
                v,
                format!("at texel ({}, {}): values must lie in 0..=1", i % width as usize, i / width as usize),
            ));
        }
        let max_value = values.iter().copied().fold(0.0, f32::max);
        Ok(Heightfield { width, height, values, max_value })
    }

    /// A heightfield of one constant value.
    pub fn flat(width: u32, height: u32, value: f32) -> Result<Self> {
        Self::new(width, height, vec![value; width as usize * height as usize])
    }

    /// Builds a heightfield by evaluating `f(i, j)` for every texel.
    pub fn from_fn(width: u32, height: u32, f: impl Fn(u32, u32) -> f32) -> Result<Self> {
        Self::new(width, height, row_major(width, height, f))
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The row-major values.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The largest value (0 for a flat ground).
    pub fn max_value(&self) -> f32 {
        self.max_value
    }

    /// The value of texel `(i, j)`; panics out of range (an internal-use accessor).
    pub fn at(&self, i: u32, j: u32) -> f32 {
        self.values[j as usize * self.width as usize + i as usize]
    }

    /// The value of the texel that contains `uv` (nearest), clamped to the grid.
    pub fn at_uv(&self, uv: Vec2) -> f32 {
        let i = ((uv.x * self.width as f32).floor() as i64).clamp(0, self.width as i64 - 1) as u32;
        let j = ((uv.y * self.height as f32).floor() as i64).clamp(0, self.height as i64 - 1) as u32;
        self.at(i, j)
    }
}

/// Checks one side of an image or grid: at least 1, at most [`MAX_IMAGE_SIDE`].
pub(crate) fn check_side(name: &'static str, side: u32) -> Result<()> {
    if side == 0 || side > MAX_IMAGE_SIDE {
        return Err(Error::invalid(name, side, format!("must be between 1 and {MAX_IMAGE_SIDE}")));
    }
    Ok(())
}

/// `f(i, j)` for every texel of a `width x height` grid, row by row: the texels of a
/// grid built from a function.
pub(crate) fn row_major<T>(width: u32, height: u32, f: impl Fn(u32, u32) -> T) -> Vec<T> {
    row_major_into(Vec::new(), width, height, f)
}

/// [`row_major`] into `texels`, whose contents are replaced and whose allocation is
/// reused where it is large enough.
pub(crate) fn row_major_into<T>(mut texels: Vec<T>, width: u32, height: u32, f: impl Fn(u32, u32) -> T) -> Vec<T> {
    texels.clear();
    texels.reserve_exact(width as usize * height as usize);
    let f = &f;
    texels.extend((0..height).flat_map(|j| (0..width).map(move |i| f(i, j))));
    texels
}
