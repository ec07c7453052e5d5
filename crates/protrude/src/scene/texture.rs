//! The colour texture laid over the base polygon.

use super::heightfield::{check_side, row_major, row_major_into};
use crate::error::{Error, Result};
use glam::{Vec2, Vec4};

/// An RGBA8 image, row-major, row 0 along the base quad's `+y` edge.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorTexture {
    width: u32,
    height: u32,
    texels: Vec<[u8; 4]>,
}

impl ColorTexture {
    /// A texture from row-major texels; fails on a zero or oversized image or a
    /// texel count that does not match.
    pub fn new(width: u32, height: u32, texels: Vec<[u8; 4]>) -> Result<Self> {
        check_side("texture width", width)?;
        check_side("texture height", height)?;
        if texels.len() != width as usize * height as usize {
            return Err(Error::invalid(
                "texture texel count",
                texels.len(),
                format!("a {width}x{height} image needs {} texels", width as usize * height as usize),
            ));
        }
        Ok(ColorTexture { width, height, texels })
    }

    /// Builds a texture by evaluating `f(i, j)` for every texel.
    pub fn from_fn(width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Result<Self> {
        Self::new(width, height, row_major(width, height, f))
    }

    /// [`ColorTexture::from_fn`] into `texels`, whose allocation is reused (its contents
    /// are replaced): to make many textures of one size without allocating each.
    pub fn from_fn_into(
        width: u32,
        height: u32,
        texels: Vec<[u8; 4]>,
        f: impl Fn(u32, u32) -> [u8; 4],
    ) -> Result<Self> {
        Self::new(width, height, row_major_into(texels, width, height, f))
    }

    /// The row-major texels, giving the texture up (to reuse their allocation).
    pub fn into_texels(self) -> Vec<[u8; 4]> {
        self.texels
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The row-major texels.
    pub fn texels(&self) -> &[[u8; 4]] {
        &self.texels
    }

    /// Texel `(i, j)` as floats in `0..=1`, clamped to the image.
    pub fn texel(&self, i: i64, j: i64) -> Vec4 {
        let i = i.clamp(0, self.width as i64 - 1) as usize;
        let j = j.clamp(0, self.height as i64 - 1) as usize;
        let t = self.texels[j * self.width as usize + i];
        Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32) / 255.0
    }

    /// Bilinear sample at `uv`, clamp-to-edge, texel centres at `(i + 0.5) / w`:
    /// what a GPU sampler with linear filtering returns at mip level 0.
    pub fn sample_bilinear(&self, uv: Vec2) -> Vec4 {
        sample_bilinear_texels((self.width, self.height), uv, |i, j| {
            self.texels[j as usize * self.width as usize + i as usize]
        })
    }
}

/// [`ColorTexture::sample_bilinear`] of a `size` (width, height) texture held anywhere:
/// `texel(i, j)` gives its RGBA8 texel `(i, j)`, which lies inside it (coordinates are
/// clamped before the call).
pub fn sample_bilinear_texels(size: (u32, u32), uv: Vec2, texel: impl Fn(u32, u32) -> [u8; 4]) -> Vec4 {
    let (w, h) = size;
    let at = |i: i64, j: i64| {
        let t = texel(i.clamp(0, w as i64 - 1) as u32, j.clamp(0, h as i64 - 1) as u32);
        Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32) / 255.0
    };
    let x = uv.x * w as f32 - 0.5;
    let y = uv.y * h as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (i, j) = (x0 as i64, y0 as i64);
    let top = at(i, j).lerp(at(i + 1, j), fx);
    let bottom = at(i, j + 1).lerp(at(i + 1, j + 1), fx);
    top.lerp(bottom, fy)
}
