//! Loading scenes from files: heightmap images, colour images and TOML scene files.
//!
//! A scene file is a small TOML document; paths in it are relative to the file:
//!
//! ```toml
//! name = "helsinki"          # optional; default: the file's stem
//! heightmap = "height.png"   # 8- or 16-bit greyscale PNG (grey+alpha: alpha ignored)
//! texture = "colour.png"     # optional, PNG or JPEG; default: a grey ramp of the heights
//! height_scale = 0.5         # world height of a heightmap value of 1
//! base_min = [-1.0, -1.0]    # optional, the base quad's corners (default [-1,1]^2)
//! base_max = [1.0, 1.0]
//! facade_map = "facade.png"  # optional RGBA8 PNG, heightmap-sized: R = facade style
//!                            # (0 = none), G = storey height in decimetres
//! attribution = "..."        # optional, shown wherever images of the scene appear
//! ```

use super::{BaseQuad, ColorTexture, Heightfield, Scene};
use crate::error::{Error, Result};
use glam::Vec2;
use image::{DynamicImage, ImageReader};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The on-disk form of a scene file (see the module docs).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Option<String>,
    heightmap: PathBuf,
    texture: Option<PathBuf>,
    height_scale: f32,
    base_min: Option<[f32; 2]>,
    base_max: Option<[f32; 2]>,
    facade_map: Option<PathBuf>,
    attribution: Option<String>,
}

/// Loads a TOML scene file and everything it names.
pub fn load(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
    let file: SceneFile = toml::from_str(&text)
        .map_err(|e| Error::SceneFile { path: path.to_owned(), reason: e.message().to_owned() })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let heightfield = load_heightmap(&dir.join(&file.heightmap))?;
    let texture = match &file.texture {
        Some(t) => load_texture(&dir.join(t))?,
        None => height_ramp_texture(&heightfield),
    };
    let base = BaseQuad::new(
        Vec2::from(file.base_min.unwrap_or([-1.0, -1.0])),
        Vec2::from(file.base_max.unwrap_or([1.0, 1.0])),
    )
    .map_err(|e| Error::SceneFile { path: path.to_owned(), reason: e.to_string() })?;
    let facade_map = match &file.facade_map {
        Some(f) => {
            let map = load_texture(&dir.join(f))?;
            if (map.width(), map.height()) != (heightfield.width(), heightfield.height()) {
                return Err(Error::SceneFile {
                    path: path.to_owned(),
                    reason: format!(
                        "facade_map {} is {}x{} but the heightmap is {}x{}; they must match",
                        f.display(),
                        map.width(),
                        map.height(),
                        heightfield.width(),
                        heightfield.height()
                    ),
                });
            }
            Some(map)
        }
        None => None,
    };
    let name = file.name.clone().unwrap_or_else(|| stem(path));
    let mut scene = Scene::new(name, base, heightfield, texture, file.height_scale)
        .map_err(|e| Error::SceneFile { path: path.to_owned(), reason: e.to_string() })?;
    scene.facade_map = facade_map;
    scene.attribution = file.attribution;
    Ok(scene)
}

/// Loads a scene from a heightmap image alone: unit base quad, the heights shown
/// as a grey ramp, the given height scale.
pub fn load_heightmap_scene(path: &Path, height_scale: f32) -> Result<Scene> {
    let heightfield = load_heightmap(path)?;
    let texture = height_ramp_texture(&heightfield);
    Scene::new(stem(path), BaseQuad::UNIT, heightfield, texture, height_scale)
}

/// Reads a heightmap: an 8- or 16-bit greyscale PNG (an alpha channel is ignored).
/// Colour images are refused rather than guessed at.
pub fn load_heightmap(path: &Path) -> Result<Heightfield> {
    let image = decode(path, "heightmap image")?;
    let (w, h) = (image.width(), image.height());
    let values: Vec<f32> = match &image {
        DynamicImage::ImageLuma8(img) => img.pixels().map(|p| p.0[0] as f32 / 255.0).collect(),
        DynamicImage::ImageLumaA8(img) => img.pixels().map(|p| p.0[0] as f32 / 255.0).collect(),
        DynamicImage::ImageLuma16(img) => img.pixels().map(|p| p.0[0] as f32 / 65535.0).collect(),
        DynamicImage::ImageLumaA16(img) => img.pixels().map(|p| p.0[0] as f32 / 65535.0).collect(),
        other => {
            let bits = other.color().bits_per_pixel() / other.color().channel_count() as u16;
            return Err(Error::UnsupportedImage {
                path: path.to_owned(),
                reason: format!(
                    "a heightmap must be greyscale (1 channel, or grey + alpha), 8 or 16 bits; \
                     this image has {} channels of {bits} bits ({:?})",
                    other.color().channel_count(),
                    other.color()
                ),
            });
        }
    };
    Heightfield::new(w, h, values).map_err(|e| Error::UnsupportedImage { path: path.to_owned(), reason: e.to_string() })
}

/// Reads a colour texture from a PNG or JPEG (any layout; converted to RGBA8).
pub fn load_texture(path: &Path) -> Result<ColorTexture> {
    let image = decode(path, "colour image")?.into_rgba8();
    let (w, h) = image.dimensions();
    let texels = image.pixels().map(|p| p.0).collect();
    ColorTexture::new(w, h, texels)
        .map_err(|e| Error::UnsupportedImage { path: path.to_owned(), reason: e.to_string() })
}

/// Opens and fully decodes an image, turning every failure into an error that names
/// the file: missing, unreadable, not an image, truncated or corrupt.
fn decode(path: &Path, what: &'static str) -> Result<DynamicImage> {
    let reader = ImageReader::open(path)
        .map_err(|source| Error::Io { path: path.to_owned(), source })?
        .with_guessed_format()
        .map_err(|source| Error::Io { path: path.to_owned(), source })?;
    if reader.format().is_none() {
        return Err(Error::Decode {
            path: path.to_owned(),
            what,
            reason: "the file is not in a known image format (expected PNG or JPEG)".into(),
        });
    }
    reader.decode().map_err(|e| Error::Decode { path: path.to_owned(), what, reason: e.to_string() })
}

/// The default texture of a scene without one: the heights as a grey ramp, so the
/// shapes are visible.
fn height_ramp_texture(h: &Heightfield) -> ColorTexture {
    ColorTexture::from_fn(h.width(), h.height(), |i, j| {
        let g = (60.0 + 180.0 * h.at(i, j)) as u8;
        [g, g, g, 255]
    })
    .expect("same size as a valid heightfield")
}

fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("protrude-scene-file-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn eight_and_sixteen_bit_greyscale_heightmaps_load_exactly() {
        let dir = scratch("depths");
        let p8 = dir.join("h8.png");
        image::GrayImage::from_fn(4, 3, |x, y| image::Luma([(x * 60 + y) as u8])).save(&p8).unwrap();
        let h8 = load_heightmap(&p8).unwrap();
        assert_eq!((h8.width(), h8.height()), (4, 3));
        assert_eq!(h8.at(2, 1), 121.0 / 255.0);
        let p16 = dir.join("h16.png");
        let img: image::ImageBuffer<image::Luma<u16>, Vec<u16>> =
            image::ImageBuffer::from_fn(5, 2, |x, y| image::Luma([(x * 10000 + y * 7) as u16]));
        img.save(&p16).unwrap();
        let h16 = load_heightmap(&p16).unwrap();
        assert_eq!(h16.at(4, 1), 40007.0 / 65535.0);
        // Grey + alpha: the alpha is ignored.
        let pla = dir.join("hla.png");
        image::GrayAlphaImage::from_fn(2, 2, |_, _| image::LumaA([255, 7])).save(&pla).unwrap();
        assert_eq!(load_heightmap(&pla).unwrap().max_value(), 1.0);
    }

    #[test]
    fn colour_textures_load_from_png_and_jpeg() {
        let dir = scratch("colour");
        let rgb = image::RgbImage::from_fn(8, 4, |x, _| image::Rgb([x as u8 * 30, 100, 200]));
        rgb.save(dir.join("c.png")).unwrap();
        rgb.save(dir.join("c.jpg")).unwrap();
        let png = load_texture(&dir.join("c.png")).unwrap();
        assert_eq!(png.texels()[3], [90, 100, 200, 255]);
        let jpg = load_texture(&dir.join("c.jpg")).unwrap();
        assert_eq!((jpg.width(), jpg.height()), (8, 4));
    }

    #[test]
    fn a_scene_file_resolves_paths_beside_it() {
        let dir = scratch("toml");
        image::GrayImage::from_fn(4, 4, |x, _| image::Luma([x as u8 * 80])).save(dir.join("h.png")).unwrap();
        std::fs::write(
            dir.join("s.toml"),
            "heightmap = \"h.png\"\nheight_scale = 2.5\nbase_min = [0, 0]\nbase_max = [8, 4]\nattribution = \"me\"\n",
        )
        .unwrap();
        let scene = load(&dir.join("s.toml")).unwrap();
        assert_eq!(scene.name, "s");
        assert_eq!(scene.height_scale(), 2.5);
        assert_eq!(scene.base.size(), Vec2::new(8.0, 4.0));
        assert_eq!(scene.attribution.as_deref(), Some("me"));
        std::fs::write(dir.join("bad.toml"), "heightmap = \"h.png\"\nheight_scale = 1\ncolour = 3\n").unwrap();
        let err = load(&dir.join("bad.toml")).unwrap_err().to_string();
        assert!(err.contains("bad.toml") && err.contains("colour"), "{err}");
    }
}
