//! The ortho image: an aerial or satellite colour image laid over the terrain instead of
//! the hillshade, resampled to the heightmap's size.
//!
//! PNG and JPEG are read by the core crate's texture loader; TIFF (RGB, RGBA or grey, 8
//! or 16 bits, strips or tiles, as [`crate::read`] decodes them) chunk by chunk here.
//! The image is taken to cover the same ground as the elevation raster; where both are
//! georeferenced GeoTIFFs and their extents differ by more than a texel, the report says
//! so (the image is stretched over the raster all the same).

use crate::error::{Error, Result};
use crate::georef::Affine;
use crate::progress::{Progress, Stage};
use crate::read::{for_each_chunk, open};
use image::{imageops, RgbaImage};
use protrude::ColorTexture;
use std::path::Path;
use tiff::decoder::DecodingResult;

/// The ortho image resampled to `width x height`, and any warning about it. `extent`
/// is the elevation raster's transform and size, to compare a GeoTIFF ortho's with.
pub fn load_ortho(
    path: &Path,
    width: u32,
    height: u32,
    extent: Option<(Affine, [u32; 2])>,
    progress: &mut dyn FnMut(Progress),
) -> Result<(ColorTexture, Vec<String>)> {
    let fail = |reason: String| Error::Ortho { path: path.to_owned(), reason };
    let is_tiff =
        path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).is_some_and(|e| e == "tif" || e == "tiff");
    let mut warnings = Vec::new();
    let image = if is_tiff {
        let (image, transform) = read_tiff_rgba(path, progress)?;
        if let (Some(ortho), Some((dem, [dw, dh]))) = (transform, extent) {
            let (ow, oh) = (image.width() as f64, image.height() as f64);
            let corners = |t: &Affine, w: f64, h: f64| [t.apply(0.0, 0.0), t.apply(w, h)];
            let (a, b) = (corners(&ortho, ow, oh), corners(&dem, dw as f64, dh as f64));
            let texel = dem.a.abs().max(dem.e.abs());
            let off = a.iter().zip(&b).map(|(p, q)| (p.0 - q.0).abs().max((p.1 - q.1).abs())).fold(0.0, f64::max);
            if off > texel {
                warnings.push(format!(
                    "the ortho image's extent differs from the raster's by up to {off:.1} model units; it was \
                     stretched over the raster"
                ));
            }
        }
        image
    } else {
        let t = protrude::scene::file::load_texture(path).map_err(|e| fail(e.to_string()))?;
        let bytes: Vec<u8> = t.texels().iter().flatten().copied().collect();
        RgbaImage::from_raw(t.width(), t.height(), bytes)
            .ok_or_else(|| fail("its size does not match its data".into()))?
    };
    let resized = if image.dimensions() == (width, height) {
        image
    } else {
        imageops::resize(&image, width, height, imageops::FilterType::Triangle)
    };
    progress(Progress { stage: Stage::Ortho, done: height as u64, total: height as u64 });
    let texels = resized.pixels().map(|p| p.0).collect();
    let texture = ColorTexture::new(width, height, texels).map_err(|e| fail(e.to_string()))?;
    Ok((texture, warnings))
}

/// The channels of a colour TIFF's pixels (1 grey, 3 RGB, 4 RGBA, of 8 or 16 bits,
/// interleaved): anything else is an [`Error::Ortho`] naming the file. Shared by the
/// one-image ortho and the mosaic's.
pub(crate) fn colour_channels<R: std::io::Read + std::io::Seek>(
    decoder: &mut tiff::decoder::Decoder<R>,
    path: &Path,
) -> Result<usize> {
    let colortype = decoder.colortype().map_err(|e| Error::from_tiff(path, e))?;
    let channels = match colortype {
        tiff::ColorType::RGB(8 | 16) => 3,
        tiff::ColorType::RGBA(8 | 16) => 4,
        tiff::ColorType::Gray(8 | 16) => 1,
        other => {
            return Err(Error::Ortho {
                path: path.to_owned(),
                reason: format!("its pixels are {other:?}; RGB, RGBA or grey of 8 or 16 bits are read"),
            })
        }
    };
    let planar = matches!(decoder.find_tag_unsigned::<u16>(tiff::tags::Tag::PlanarConfiguration), Ok(Some(2)));
    if planar && channels > 1 {
        return Err(Error::Ortho {
            path: path.to_owned(),
            reason: "its colour planes are stored separately (PlanarConfiguration 2), which is not read".into(),
        });
    }
    Ok(channels)
}

/// Decodes a TIFF colour image to RGBA8, with its georeference if it has one.
fn read_tiff_rgba(path: &Path, progress: &mut dyn FnMut(Progress)) -> Result<(RgbaImage, Option<Affine>)> {
    let as_ortho = |e: Error| match e {
        Error::Ortho { .. } => e,
        other => Error::Ortho { path: path.to_owned(), reason: other.to_string() },
    };
    let (mut decoder, geo) = open(path).map_err(as_ortho)?;
    let (w, h) = decoder.dimensions().map_err(|e| as_ortho(Error::from_tiff(path, e)))?;
    let channels = colour_channels(&mut decoder, path).map_err(as_ortho)?;
    if w as u64 * h as u64 > (protrude::scene::MAX_IMAGE_SIDE as u64).pow(2) {
        return Err(Error::Ortho { path: path.to_owned(), reason: format!("it is {w}x{h}, too large to read") });
    }
    let mut image = RgbaImage::new(w, h);
    for_each_chunk(&mut decoder, path, Stage::Ortho, progress, |chunk| {
        let byte = |k: usize| -> u8 {
            match &chunk.data {
                DecodingResult::U8(v) => v[k],
                DecodingResult::U16(v) => (v[k] >> 8) as u8,
                _ => 0,
            }
        };
        for cj in 0..chunk.height as usize {
            for ci in 0..chunk.width as usize {
                let k = (cj * chunk.stride as usize + ci) * chunk.samples;
                let rgba = match channels {
                    1 => [byte(k), byte(k), byte(k), 255],
                    3 => [byte(k), byte(k + 1), byte(k + 2), 255],
                    _ => [byte(k), byte(k + 1), byte(k + 2), byte(k + 3)],
                };
                image.put_pixel(chunk.x0 + ci as u32, chunk.y0 + cj as u32, image::Rgba(rgba));
            }
        }
        Ok(())
    })
    .map_err(as_ortho)?;
    Ok((image, geo.transform))
}
