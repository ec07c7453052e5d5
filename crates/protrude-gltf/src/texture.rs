//! Base-colour textures. A model is drawn with one colour a triangle, so a textured
//! triangle takes the mean of its texture over its area: the texture is sampled
//! (bilinearly, wrapping as its sampler says) at the centroids of an even subdivision of
//! the triangle in texture space, finer for a triangle that covers more texels, and the
//! samples averaged in linear colour. `KHR_texture_transform`'s offset, rotation, scale
//! and texCoord override apply. Images are PNG or JPEG, decoded once each under the same
//! limits as a scene's images.

use crate::accessor::{self, Integers};
use crate::uri;
use glam::{Mat3, Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::texture::WrappingMode;
use protrude::scene::file::MAX_DECODED_BYTES;
use protrude::scene::MAX_IMAGE_SIDE;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

/// The most samples a triangle's mean takes along an edge of its subdivision (so at most
/// its square in all).
const MAX_SUBDIVISION: usize = 16;

/// Texels of the texture each sample stands for (a sub-triangle's area).
const TEXELS_PER_SAMPLE: f32 = 16.0;

/// A decoded image, its texels as stored (sRGB-encoded RGBA, rows from the top).
pub(crate) struct Image {
    width: u32,
    height: u32,
    texels: Vec<[u8; 4]>,
}

/// The images of one document, decoded on first use, and the bytes they hold together
/// (bounded like one decoded scene image).
pub(crate) struct Images<'a> {
    document: &'a gltf::Document,
    base: &'a Path,
    buffers: &'a [&'a [u8]],
    decoded: HashMap<usize, Image>,
    bytes: u64,
}

impl<'a> Images<'a> {
    /// No image read yet, of `document` in the folder `base` with these buffers.
    pub(crate) fn new(document: &'a gltf::Document, base: &'a Path, buffers: &'a [&'a [u8]]) -> Self {
        Self { document, base, buffers, decoded: HashMap::new(), bytes: 0 }
    }

    /// The decoded image `image`.
    fn get(&mut self, image: &gltf::Image) -> Result<&Image, String> {
        let index = image.index();
        if !self.decoded.contains_key(&index) {
            let decoded = self.decode(image).map_err(|e| format!("image {index}: {e}"))?;
            self.bytes += decoded.texels.len() as u64 * 4;
            if self.bytes > MAX_DECODED_BYTES {
                return Err(format!(
                    "image {index}: its textures decode to more than the {MAX_DECODED_BYTES} bytes a model's images may hold"
                ));
            }
            self.decoded.insert(index, decoded);
        }
        Ok(&self.decoded[&index])
    }

    fn decode(&self, image: &gltf::Image) -> Result<Image, String> {
        // From the JSON, not `gltf::Image::source`, which unwraps a missing MIME type or URI.
        let json = &self.document.as_json().images[image.index()];
        let encoded = match (json.buffer_view, &json.uri) {
            (Some(index), _) => {
                let view = self.document.views().nth(index.value()).ok_or("names a buffer view that does not exist")?;
                let buffer = self.buffers.get(view.buffer().index()).ok_or("names a buffer that does not exist")?;
                let end = view.offset().checked_add(view.length()).ok_or("has a buffer view past any size")?;
                buffer
                    .get(view.offset()..end)
                    .ok_or_else(|| {
                        format!("reads bytes {}..{end} of a buffer of {} bytes", view.offset(), buffer.len())
                    })?
                    .to_vec()
            }
            (None, Some(uri)) => uri::read(uri, self.base)?,
            (None, None) => return Err("has neither a buffer view nor a URI".into()),
        };
        let mut reader = image::ImageReader::new(Cursor::new(encoded))
            .with_guessed_format()
            .map_err(|e| format!("cannot be read: {e}"))?;
        if reader.format().is_none() {
            return Err("is not in an image format this reader decodes (PNG or JPEG)".into());
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_IMAGE_SIDE);
        limits.max_image_height = Some(MAX_IMAGE_SIDE);
        limits.max_alloc = Some(MAX_DECODED_BYTES);
        reader.limits(limits);
        let rgba = reader.decode().map_err(|e| format!("cannot be decoded: {e}"))?.to_rgba8();
        let (width, height) = rgba.dimensions();
        Ok(Image { width, height, texels: rgba.pixels().map(|p| p.0).collect() })
    }
}

/// A primitive's base-colour texture, ready to average over its triangles.
pub(crate) struct Lookup<'i> {
    image: &'i Image,
    /// Every vertex's texture coordinates, transformed.
    uv: Vec<Vec2>,
    wrap: [WrappingMode; 2],
    /// Whether texels weigh by their alpha (a material that masks or blends).
    by_alpha: bool,
}

/// The base-colour texture of `primitive`'s material, if it has one.
pub(crate) fn lookup<'i>(
    primitive: &gltf::Primitive,
    images: &'i mut Images,
    buffers: &[&[u8]],
) -> Result<Option<Lookup<'i>>, String> {
    let material = primitive.material();
    let Some(info) = material.pbr_metallic_roughness().base_color_texture() else {
        return Ok(None);
    };
    let transform = info.texture_transform();
    let set = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
    let coords = primitive.get(&gltf::Semantic::TexCoords(set)).ok_or_else(|| {
        format!("its material's base colour texture reads TEXCOORD_{set}, which the primitive does not have")
    })?;
    accessor::check(
        &coords,
        &[Dimensions::Vec2],
        &[DataType::F32, DataType::U8, DataType::U16, DataType::I8, DataType::I16],
        buffers,
    )
    .map_err(|e| format!("TEXCOORD_{set} {e}"))?;
    // KHR_texture_transform: uv' = T(offset) R(rotation) S(scale) uv, as the extension
    // writes it (column-major, as GLSL's mat3).
    let matrix = match &transform {
        Some(t) => {
            let (s, c) = t.rotation().sin_cos();
            let [ox, oy] = t.offset();
            let [sx, sy] = t.scale();
            Mat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, ox, oy, 1.0])
                * Mat3::from_cols_array(&[c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0])
                * Mat3::from_scale(Vec2::new(sx, sy))
        }
        None => Mat3::IDENTITY,
    };
    let uv = accessor::read_floats::<2>(&coords, buffers, Integers::AsDeclared)
        .into_iter()
        .map(|[u, v]| matrix.transform_point2(Vec2::new(u, v)))
        .collect();
    let texture = info.texture();
    let sampler = texture.sampler();
    let image = images.get(&texture.source())?;
    Ok(Some(Lookup {
        image,
        uv,
        wrap: [sampler.wrap_s(), sampler.wrap_t()],
        by_alpha: material.alpha_mode() != gltf::material::AlphaMode::Opaque,
    }))
}

impl Lookup<'_> {
    /// The number of vertices it has coordinates for.
    pub(crate) fn len(&self) -> usize {
        self.uv.len()
    }

    /// The texture's mean linear colour over the triangle of vertices `corners` (each
    /// below [`Lookup::len`]).
    pub(crate) fn mean(&self, corners: [u32; 3]) -> Vec3 {
        let [a, b, c] = corners.map(|i| self.uv[i as usize]);
        let size = Vec2::new(self.image.width as f32, self.image.height as f32);
        let texels = 0.5 * ((b - a) * size).perp_dot((c - a) * size).abs();
        // A NaN area casts to 0, an infinite one to usize::MAX: both clamp.
        let n = ((texels / TEXELS_PER_SAMPLE).sqrt().ceil() as usize).clamp(1, MAX_SUBDIVISION);
        let mut sum = Vec4::ZERO;
        let inv = 1.0 / n as f32;
        // The centroids of the n² sub-triangles: n(n+1)/2 pointing one way, n(n-1)/2 the other.
        for i in 0..n {
            for j in 0..n - i {
                for (di, dj, fits) in [(1.0 / 3.0, 1.0 / 3.0, true), (2.0 / 3.0, 2.0 / 3.0, i + j + 1 < n)] {
                    if fits {
                        let (wb, wc) = ((i as f32 + di) * inv, (j as f32 + dj) * inv);
                        sum += self.sample(a + (b - a) * wb + (c - a) * wc);
                    }
                }
            }
        }
        if !self.by_alpha {
            sum.truncate() / (n * n) as f32
        } else if sum.w > 0.0 {
            // Premultiplied samples over their total alpha: the visible texels' mean.
            sum.truncate() / sum.w
        } else {
            Vec3::ZERO
        }
    }

    /// The texture at `uv`, bilinearly filtered: linear RGB (premultiplied by alpha where
    /// texels weigh by it) and alpha.
    fn sample(&self, uv: Vec2) -> Vec4 {
        let (w, h) = (self.image.width as i64, self.image.height as i64);
        let x = uv.x * w as f32 - 0.5;
        let y = uv.y * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let texel = |i: i64, j: i64| {
            let i = wrap(i, w, self.wrap[0]);
            let j = wrap(j, h, self.wrap[1]);
            let [r, g, b, alpha] = self.image.texels[(j * w + i) as usize];
            let alpha = alpha as f32 / 255.0;
            let rgb = Vec3::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b));
            (if self.by_alpha { rgb * alpha } else { rgb }).extend(alpha)
        };
        // Past 2^40 texels every coordinate is a whole number anyway; the bound keeps
        // the neighbour's index from overflowing (a fuzzer's find: u near f32::MAX).
        const FAR: i64 = 1 << 40;
        let (i, j) = ((x0 as i64).clamp(-FAR, FAR), (y0 as i64).clamp(-FAR, FAR));
        let top = texel(i, j).lerp(texel(i + 1, j), fx);
        let bottom = texel(i, j + 1).lerp(texel(i + 1, j + 1), fx);
        let value = top.lerp(bottom, fy);
        // Coordinates too large for f32 to hold a fraction give NaN weights.
        if value.is_finite() {
            value
        } else {
            texel(i, j)
        }
    }
}

/// A texel index wrapped into `0..size` as the sampler's mode says.
fn wrap(i: i64, size: i64, mode: WrappingMode) -> i64 {
    match mode {
        WrappingMode::Repeat => i.rem_euclid(size),
        WrappingMode::MirroredRepeat => {
            let t = i.rem_euclid(2 * size);
            if t < size {
                t
            } else {
                2 * size - 1 - t
            }
        }
        WrappingMode::ClampToEdge => i.clamp(0, size - 1),
    }
}

/// An sRGB-encoded 8-bit value as linear light (from a table built once: every
/// sample reads four texels).
fn srgb_to_linear(value: u8) -> f32 {
    static TABLE: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        std::array::from_fn(|v| {
            let s = v as f32 / 255.0;
            if s <= 0.040_45 {
                s / 12.92
            } else {
                ((s + 0.055) / 1.055).powf(2.4)
            }
        })
    })[value as usize]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Image {
        // 2x2: black, white / white, black.
        Image { width: 2, height: 2, texels: vec![[0, 0, 0, 255], [255; 4], [255; 4], [0, 0, 0, 255]] }
    }

    #[test]
    fn wrapping_modes_fold_indices_into_the_image() {
        assert_eq!(wrap(-1, 4, WrappingMode::Repeat), 3);
        assert_eq!(wrap(5, 4, WrappingMode::Repeat), 1);
        assert_eq!(wrap(4, 4, WrappingMode::MirroredRepeat), 3);
        assert_eq!(wrap(-1, 4, WrappingMode::MirroredRepeat), 0);
        assert_eq!(wrap(-7, 4, WrappingMode::ClampToEdge), 0);
        assert_eq!(wrap(9, 4, WrappingMode::ClampToEdge), 3);
        assert_eq!(wrap(i64::MAX, 4, WrappingMode::MirroredRepeat), 0);
    }

    #[test]
    fn a_triangle_over_many_texels_takes_their_mean() {
        let image = checker();
        let big = Lookup {
            image: &image,
            // A triangle covering 32 repeats of the checker: half black, half white.
            uv: vec![Vec2::ZERO, Vec2::new(32.0, 0.0), Vec2::new(0.0, 32.0)],
            wrap: [WrappingMode::Repeat; 2],
            by_alpha: false,
        };
        let mean = big.mean([0, 1, 2]);
        assert!((mean - Vec3::splat(0.5)).abs().max_element() < 0.05, "{mean}");
        // A tiny triangle at the first texel's centre is black.
        let tiny = Lookup { uv: vec![Vec2::splat(0.25), Vec2::new(0.2501, 0.25), Vec2::new(0.25, 0.2501)], ..big };
        assert!(tiny.mean([0, 1, 2]).max_element() < 0.01);
        // Absurd coordinates still give a colour.
        for wrap in [WrappingMode::Repeat, WrappingMode::MirroredRepeat, WrappingMode::ClampToEdge] {
            let uv = vec![Vec2::splat(f32::NAN), Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)];
            let absurd = Lookup { uv, wrap: [wrap; 2], image: &image, by_alpha: false };
            assert!(absurd.mean([0, 1, 2]).is_finite());
            assert!(absurd.sample(Vec2::splat(f32::MAX)).is_finite());
        }
    }

    #[test]
    fn masked_texels_weigh_by_their_alpha() {
        // Red opaque beside transparent green.
        let image = Image { width: 2, height: 1, texels: vec![[255, 0, 0, 255], [0, 255, 0, 0]] };
        let lookup = Lookup {
            image: &image,
            uv: vec![Vec2::ZERO, Vec2::new(8.0, 0.0), Vec2::new(0.0, 8.0)],
            wrap: [WrappingMode::Repeat; 2],
            by_alpha: true,
        };
        let mean = lookup.mean([0, 1, 2]);
        assert!(mean.x > 0.99 && mean.y < 0.01, "{mean}");
    }
}
