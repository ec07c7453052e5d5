//! Scene files, and the images they name: heightmap images, colour images, facade maps.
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
//! facade_map = "facade.png"  # optional RGBA8 PNG, heightmap-sized, encoded as
//!                            # protrude::facade::map describes
//! attribution = "..."        # optional, shown wherever images of the scene appear
//! geo_origin = [60.17, 24.94] # optional: latitude, longitude of world (0, 0), for
//! metres_per_degree = [55800.0, 111400.0] # scenes in metres: east, north (both or neither)
//! ```
//!
//! What a scene may hold is bounded so that everything derived from it stays finite in
//! f32 (see [`super::BaseQuad::new`] and [`super::check_height_scale`]): corners within
//! ±10⁶ world units, sides at least 10⁻³ and the quad within 100 sides of the origin,
//! the height scale between 10⁻⁶ and 10³ times the larger side, images at most
//! [`super::MAX_IMAGE_SIDE`] texels a side.
//!
//! [`SceneFile`] is that document, read and written: [`SceneFile::read`] parses one,
//! [`SceneFile::save`] writes one (the OpenStreetMap importer does), and [`load`] reads
//! one with everything it names into a validated [`Scene`]. Unknown keys are refused,
//! so a misspelt key is an error rather than a silent default. The images are read by
//! [`load_heightmap`] and [`load_texture`] and written, in the same formats, by
//! [`save_heightmap`] and [`save_texture`] (the importers do).

use super::{BaseQuad, ColorTexture, Heightfield, Scene, MAX_IMAGE_SIDE};
use crate::error::{Error, Result};
use glam::Vec2;
use image::{DynamicImage, ImageReader};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The on-disk form of a scene file (see the module docs). Paths are as written,
/// relative to the file's folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// The scene's name; default: the file's stem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The heightmap image.
    pub heightmap: PathBuf,
    /// The colour image; default: a grey ramp of the heights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub texture: Option<PathBuf>,
    /// World height of a heightmap value of 1.
    pub height_scale: f32,
    /// The base quad's corner with the smallest x and y; default `[-1, -1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_min: Option<[f32; 2]>,
    /// The base quad's corner with the largest x and y; default `[1, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_max: Option<[f32; 2]>,
    /// The facade map image (see [`crate::facade::map`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub facade_map: Option<PathBuf>,
    /// Attribution that must accompany images of the scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attribution: Option<String>,
    /// Latitude and longitude of world (0, 0), degrees ([`super::geo::GeoOrigin`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo_origin: Option<[f64; 2]>,
    /// Metres per degree of longitude and of latitude there (with `geo_origin`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metres_per_degree: Option<[f64; 2]>,
}

impl SceneFile {
    /// Reads and parses a scene file, without loading what it names.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
        toml::from_str(&text).map_err(|e| Error::SceneFile { path: path.to_owned(), reason: e.message().to_owned() })
    }

    /// Writes the scene file to `path`, after `comment` (each of its lines written as a
    /// TOML comment, `# ...`; empty for none).
    pub fn save(&self, path: &Path, comment: &str) -> Result<()> {
        let body = toml::to_string(self)
            .map_err(|e| Error::SceneFile { path: path.to_owned(), reason: format!("cannot be written: {e}") })?;
        let header: String = comment.lines().map(|l| format!("# {l}\n").replace("# \n", "#\n")).collect();
        std::fs::write(path, header + &body).map_err(|source| Error::Write { path: path.to_owned(), source })
    }

    /// Loads everything the file names, resolving paths against `dir` (the scene file's
    /// folder), into a validated scene; errors name `path`, the scene file.
    pub fn to_scene(&self, path: &Path, dir: &Path) -> Result<Scene> {
        let in_file = |e: Error| Error::SceneFile { path: path.to_owned(), reason: e.to_string() };
        // A file it names that cannot be loaded is one error naming both files.
        let named = |key: &str, e: Error| {
            let source = std::error::Error::source(&e).map(|s| format!(": {s}")).unwrap_or_default();
            Error::SceneFile { path: path.to_owned(), reason: format!("{key}: {e}{source}") }
        };
        let heightfield = load_heightmap(&dir.join(&self.heightmap)).map_err(|e| named("heightmap", e))?;
        let texture = match &self.texture {
            Some(t) => load_texture(&dir.join(t)).map_err(|e| named("texture", e))?,
            None => height_ramp_texture(&heightfield),
        };
        let base = BaseQuad::new(
            Vec2::from(self.base_min.unwrap_or([-1.0, -1.0])),
            Vec2::from(self.base_max.unwrap_or([1.0, 1.0])),
        )
        .map_err(in_file)?;
        let facade_map = self
            .facade_map
            .as_ref()
            .map(|f| load_facade_map(&dir.join(f)).map_err(|e| named("facade_map", e)))
            .transpose()?;
        let name = self.name.clone().unwrap_or_else(|| stem(path));
        let mut scene = Scene::new(name, base, heightfield, texture, self.height_scale).map_err(in_file)?;
        if let (Some(file), Some(map)) = (&self.facade_map, facade_map) {
            scene.set_facade_map(Some(map)).map_err(|e| Error::SceneFile {
                path: path.to_owned(),
                reason: format!("facade_map {}: {e}", file.display()),
            })?;
        }
        scene.attribution = self.attribution.clone();
        scene.geo = match (self.geo_origin, self.metres_per_degree) {
            (None, None) => None,
            (Some([lat, lon]), Some(m)) => Some(super::geo::GeoOrigin::new(lat, lon, m).map_err(in_file)?),
            _ => {
                return Err(Error::SceneFile {
                    path: path.to_owned(),
                    reason: "geo_origin and metres_per_degree go together: give both or neither".into(),
                })
            }
        };
        Ok(scene)
    }
}

/// Loads a TOML scene file and everything it names.
pub fn load(path: &Path) -> Result<Scene> {
    SceneFile::read(path)?.to_scene(path, path.parent().unwrap_or(Path::new(".")))
}

/// Loads a scene from a heightmap image alone: unit base quad, the heights shown
/// as a grey ramp, the given height scale.
pub fn load_heightmap_scene(path: &Path, height_scale: f32) -> Result<Scene> {
    let heightfield = load_heightmap(path)?;
    let texture = height_ramp_texture(&heightfield);
    Scene::new(stem(path), BaseQuad::UNIT, heightfield, texture, height_scale)
}

/// The most bytes one image may take when decoded (1 GiB: a 16384² RGBA8 texture, or a
/// 16384² 16-bit heightmap twice over). With [`MAX_IMAGE_SIDE`] it bounds what any
/// image file can make the loaders allocate.
pub const MAX_DECODED_BYTES: u64 = 1 << 30;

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

/// Writes a heightfield as the 16-bit greyscale PNG that [`load_heightmap`] reads:
/// value `v` is stored as `round(v * 65535)`, so a value read back is within
/// `0.5 / 65535` of the one written. Rows are encoded as they are produced, without a
/// second copy of the image in memory.
pub fn save_heightmap(path: &Path, heightfield: &Heightfield) -> Result<()> {
    let (w, h) = (heightfield.width(), heightfield.height());
    write_png(path, w, h, png::ColorType::Grayscale, png::BitDepth::Sixteen, |j, row| {
        let values = &heightfield.values()[j * w as usize..(j + 1) * w as usize];
        for (out, &v) in row.chunks_exact_mut(2).zip(values) {
            out.copy_from_slice(&((v.clamp(0.0, 1.0) * 65535.0).round() as u16).to_be_bytes());
        }
    })
}

/// Writes a colour texture as an 8-bit PNG that [`load_texture`] reads: RGB (alpha
/// dropped) or, with `alpha`, RGBA. Rows are encoded as they are produced.
pub fn save_texture(path: &Path, texture: &ColorTexture, alpha: bool) -> Result<()> {
    let (w, h) = (texture.width(), texture.height());
    let (color, channels) = if alpha { (png::ColorType::Rgba, 4) } else { (png::ColorType::Rgb, 3) };
    write_png(path, w, h, color, png::BitDepth::Eight, |j, row| {
        let texels = &texture.texels()[j * w as usize..(j + 1) * w as usize];
        for (out, t) in row.chunks_exact_mut(channels).zip(texels) {
            out.copy_from_slice(&t[..channels]);
        }
    })
}

/// Encodes a PNG row by row: `fill(j, row)` writes row `j`'s bytes (big-endian samples).
fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    mut fill: impl FnMut(usize, &mut [u8]),
) -> Result<()> {
    let fail = |e: std::io::Error| Error::Write { path: path.to_owned(), source: e };
    let png_fail = |e: png::EncodingError| match e {
        png::EncodingError::IoError(e) => fail(e),
        other => fail(std::io::Error::other(other.to_string())),
    };
    let file = std::fs::File::create(path).map_err(fail)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    // fdeflate's fast mode: on a 4096² import about 5x quicker to write than the default
    // (1.1 s against 5.3 s) for files about 40 % larger.
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(png_fail)?;
    let bytes_per_texel = color.samples() * if depth == png::BitDepth::Sixteen { 2 } else { 1 };
    let mut row = vec![0u8; width as usize * bytes_per_texel];
    {
        let mut stream = writer.stream_writer().map_err(png_fail)?;
        for j in 0..height as usize {
            fill(j, &mut row);
            std::io::Write::write_all(&mut stream, &row).map_err(fail)?;
        }
        stream.finish().map_err(png_fail)?;
    }
    writer.finish().map_err(png_fail)
}

/// Reads a colour texture from a PNG or JPEG (any layout; converted to RGBA8).
pub fn load_texture(path: &Path) -> Result<ColorTexture> {
    let image = decode(path, "colour image")?.into_rgba8();
    let (w, h) = image.dimensions();
    let texels = image.pixels().map(|p| p.0).collect();
    ColorTexture::new(w, h, texels)
        .map_err(|e| Error::UnsupportedImage { path: path.to_owned(), reason: e.to_string() })
}

/// Reads a facade map: an 8-bit RGBA PNG in the encoding of [`crate::facade::map`].
/// Any other layout (a greyscale heightmap given by mistake, RGB, 16 bits) is refused
/// with what it is and what it must be, rather than converted into styles nobody
/// wrote. (Its size and styles are checked when a scene gets it.)
pub fn load_facade_map(path: &Path) -> Result<ColorTexture> {
    let image = decode(path, "facade map")?;
    let DynamicImage::ImageRgba8(image) = image else {
        let bits = image.color().bits_per_pixel() / image.color().channel_count() as u16;
        return Err(Error::UnsupportedImage {
            path: path.to_owned(),
            reason: format!(
                "a facade map must be an RGBA PNG of 8 bits per channel (R: style, G: storey height in \
                 decimetres, B: storeys, A: 255); this image has {} channels of {bits} bits ({:?})",
                image.color().channel_count(),
                image.color()
            ),
        });
    };
    let (w, h) = image.dimensions();
    ColorTexture::new(w, h, image.pixels().map(|p| p.0).collect())
        .map_err(|e| Error::UnsupportedImage { path: path.to_owned(), reason: e.to_string() })
}

/// Opens and fully decodes an image, turning every failure into an error that names
/// the file: missing, unreadable, not an image, truncated or corrupt.
fn decode(path: &Path, what: &'static str) -> Result<DynamicImage> {
    let mut reader = ImageReader::open(path)
        .map_err(|source| Error::Io { path: path.to_owned(), source })?
        .with_guessed_format()
        .map_err(|source| Error::Io { path: path.to_owned(), source })?;
    // Refused from the header, before anything is allocated: a few bytes cannot make
    // the decoder reserve gigabytes.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_DECODED_BYTES);
    reader.limits(limits);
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
    use protrude_test_support::scratch;

    #[test]
    fn eight_and_sixteen_bit_greyscale_heightmaps_load_exactly() {
        let dir = scratch("scene-file-depths");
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
    fn heightmaps_and_textures_saved_load_back() {
        let dir = scratch("scene-file-save-images");
        let hf = Heightfield::from_fn(5, 3, |i, j| (i * 3 + j) as f32 / 14.0).unwrap();
        save_heightmap(&dir.join("h.png"), &hf).unwrap();
        let back = load_heightmap(&dir.join("h.png")).unwrap();
        for (a, b) in back.values().iter().zip(hf.values()) {
            assert!((a - b).abs() <= 0.5 / 65535.0 + 1e-7, "{a} vs {b}");
        }
        let tex = ColorTexture::from_fn(4, 2, |i, j| [i as u8 * 50, j as u8 * 90, 7, 128]).unwrap();
        save_texture(&dir.join("rgb.png"), &tex, false).unwrap();
        save_texture(&dir.join("rgba.png"), &tex, true).unwrap();
        let rgb = load_texture(&dir.join("rgb.png")).unwrap();
        assert_eq!(rgb.texels()[5], [50, 90, 7, 255]);
        assert_eq!(load_texture(&dir.join("rgba.png")).unwrap(), tex);
        let err = save_heightmap(&dir.join("missing/h.png"), &hf).unwrap_err().to_string();
        assert!(err.contains("missing/h.png"), "{err}");
    }

    #[test]
    fn color_textures_load_from_png_and_jpeg() {
        let dir = scratch("scene-file-colour");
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
        let dir = scratch("scene-file-toml");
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

    #[test]
    fn a_scene_file_beyond_the_limits_is_refused_naming_the_file() {
        let dir = scratch("scene-file-limits");
        image::GrayImage::from_fn(4, 4, |x, _| image::Luma([x as u8 * 80])).save(dir.join("h.png")).unwrap();
        let cases = [
            ("base_min = [-1e30, -1e30]\nbase_max = [1e30, 1e30]\n", "within ±"),
            ("base_min = [0, 0]\nbase_max = [1e-5, 1]\n", "at least 0.001"),
            ("base_min = [5000, 0]\nbase_max = [5001, 1]\n", "of the origin"),
        ];
        for (i, (corners, needle)) in cases.iter().enumerate() {
            let path = dir.join(format!("s{i}.toml"));
            std::fs::write(&path, format!("heightmap = \"h.png\"\nheight_scale = 1\n{corners}")).unwrap();
            let err = load(&path).unwrap_err().to_string();
            assert!(err.contains(&format!("s{i}.toml")) && err.contains(needle), "{needle}: {err}");
        }
        let path = dir.join("flat.toml");
        std::fs::write(&path, "heightmap = \"h.png\"\nheight_scale = 1e-9\n").unwrap();
        let err = load(&path).unwrap_err().to_string();
        assert!(err.contains("flat.toml") && err.contains("at least"), "{err}");
    }

    #[test]
    fn a_georeference_loads_into_the_scene_and_half_of_one_is_refused() {
        let dir = scratch("scene-file-geo");
        image::GrayImage::from_fn(4, 4, |x, _| image::Luma([x as u8 * 60])).save(dir.join("h.png")).unwrap();
        let write = |name: &str, extra: &str| {
            let path = dir.join(name);
            std::fs::write(
                &path,
                format!(
                    "heightmap = \"h.png\"\nheight_scale = 20.0\nbase_min = [-50, -50]\nbase_max = [50, 50]\n{extra}"
                ),
            )
            .unwrap();
            path
        };
        let good = write("good.toml", "geo_origin = [60.17, 24.94]\nmetres_per_degree = [55800.0, 111400.0]\n");
        let geo = load(&good).unwrap().geo.expect("georeferenced");
        assert_eq!((geo.lat, geo.lon, geo.metres_per_degree), (60.17, 24.94, [55800.0, 111400.0]));
        let none = write("none.toml", "");
        assert_eq!(load(&none).unwrap().geo, None);
        for (name, extra, needle) in [
            ("half.toml", "geo_origin = [60.17, 24.94]\n", "both or neither"),
            ("pole.toml", "geo_origin = [89.5, 0]\nmetres_per_degree = [900.0, 111400.0]\n", "85 degrees"),
            ("scale.toml", "geo_origin = [0, 0]\nmetres_per_degree = [-1.0, 111400.0]\n", "positive"),
        ] {
            let err = load(&write(name, extra)).unwrap_err().to_string();
            assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
        }
    }

    #[test]
    fn a_scene_file_saved_reads_back_the_same() {
        let dir = scratch("scene-file-save");
        let file = SceneFile {
            name: Some("town".into()),
            heightmap: "heightmap.png".into(),
            texture: Some("texture.png".into()),
            height_scale: 70.0,
            base_min: Some([-525.5, -848.0]),
            base_max: Some([525.5, 848.0]),
            facade_map: Some("facade.png".into()),
            attribution: Some("© OpenStreetMap contributors, ODbL 1.0".into()),
            geo_origin: Some([60.1699, 24.9384]),
            metres_per_degree: Some([55_799.5, 111_412.8]),
        };
        let path = dir.join("scene.toml");
        file.save(&path, "Made by a test.\n\nSecond paragraph.").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("# Made by a test.\n#\n# Second paragraph.\nname = \"town\"\n"), "{text}");
        assert_eq!(SceneFile::read(&path).unwrap(), file);
        // Optional keys left out are not written.
        let bare = SceneFile {
            name: None,
            texture: None,
            base_min: None,
            base_max: None,
            facade_map: None,
            attribution: None,
            geo_origin: None,
            metres_per_degree: None,
            ..file
        };
        bare.save(&path, "").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "heightmap = \"heightmap.png\"\nheight_scale = 70.0\n");
        assert_eq!(SceneFile::read(&path).unwrap(), bare);
    }

    #[test]
    fn a_facade_map_with_a_style_past_the_atlas_is_refused_naming_file_texel_and_value() {
        use crate::facade::{FacadeTexel, FACADE_STYLES, NO_FACADE};
        let dir = scratch("scene-file-facade-style");
        image::GrayImage::from_fn(3, 2, |x, _| image::Luma([x as u8 * 80])).save(dir.join("h.png")).unwrap();
        let good = FacadeTexel::new(FACADE_STYLES, 3.2, 4).unwrap().encode();
        let write = |bad: [u8; 4]| {
            image::RgbaImage::from_fn(3, 2, |x, y| {
                image::Rgba(if (x, y) == (2, 1) {
                    bad
                } else if x == 1 {
                    good
                } else {
                    NO_FACADE
                })
            })
            .save(dir.join("f.png"))
            .unwrap()
        };
        std::fs::write(dir.join("s.toml"), "heightmap = \"h.png\"\nheight_scale = 1\nfacade_map = \"f.png\"\n")
            .unwrap();
        write(good);
        let scene = load(&dir.join("s.toml")).unwrap();
        let map = scene.facade_map.as_ref().unwrap();
        assert_eq!(map.texels()[5], good);
        let (style, _) = crate::facade::facade_at(Some(map), Vec2::new(0.9, 0.9), Vec2::ONE);
        assert_eq!(style, FACADE_STYLES);
        write([FACADE_STYLES as u8 + 1, 30, 2, 255]);
        let err = load(&dir.join("s.toml")).unwrap_err().to_string();
        for part in ["s.toml", "f.png", "(2, 1)", &format!("style {}", FACADE_STYLES + 1)] {
            assert!(err.contains(part), "{part} missing from: {err}");
        }
        // A greyscale image (a heightmap given by mistake) is refused with what a
        // facade map must be.
        image::GrayImage::from_pixel(3, 2, image::Luma([9])).save(dir.join("f.png")).unwrap();
        let err = load(&dir.join("s.toml")).unwrap_err().to_string();
        assert!(err.contains("f.png") && err.contains("RGBA") && err.contains("1 channels of 8 bits"), "{err}");
        // A map of the wrong size names both sizes.
        image::RgbaImage::from_pixel(2, 2, image::Rgba(NO_FACADE)).save(dir.join("f.png")).unwrap();
        let err = load(&dir.join("s.toml")).unwrap_err().to_string();
        assert!(err.contains("f.png") && err.contains("2x2") && err.contains("3x2"), "{err}");
    }
}
