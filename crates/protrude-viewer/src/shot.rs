//! Screenshots that know how they were made: the camera, the method, its settings,
//! the scene and the image size, written into the PNG as an iTXt chunk
//! ([`KEYWORD`]), so `protrude render --from-screenshot FILE.png` can draw the same
//! image again.
//!
//! The format is defined here once, its writer ([`ShotInfo::encode`],
//! [`write_png`]) beside its reader ([`ShotInfo::decode`], [`read_info`]): one
//! `key=value` per line, numbers in Rust's shortest round-trip form, so every `f32`
//! comes back bit for bit and the camera is exactly the viewer's.

use crate::error::ViewerError;
use glam::Vec3;
use protrude::{Camera, DebugView, ImageSize, MarchSettings, Method, RenderSettings};
use std::io::{BufReader, BufWriter};
use std::path::Path;

/// The iTXt keyword the view is stored under.
pub const KEYWORD: &str = "protrude:view";
/// The first line of the chunk: the format and its version.
const HEADER: &str = "protrude-view 1";

/// What a screenshot was rendered from.
#[derive(Clone, Debug, PartialEq)]
pub struct ShotInfo {
    /// How to load the scene again: a built-in's name or a file's path (as given
    /// to `view --scene`).
    pub scene: String,
    /// The scene's height scale when the screenshot was taken.
    pub height_scale: f32,
    /// The method drawn.
    pub method: Method,
    /// Its settings (those a viewer can change; the rest are defaults).
    pub settings: RenderSettings,
    /// The camera, near plane included, exactly.
    pub camera: Camera,
    /// The image size.
    pub size: ImageSize,
    /// The ground tile side in texels the scene was uploaded with.
    pub tile_texels: u32,
}

impl ShotInfo {
    /// The chunk's text.
    pub fn encode(&self) -> String {
        let v = |v: Vec3| format!("{},{},{}", v.x, v.y, v.z);
        let s = &self.settings;
        let mut lines = vec![
            HEADER.to_owned(),
            format!("scene={}", self.scene.replace('\n', " ")),
            format!("height_scale={}", self.height_scale),
            format!("method={}", self.method.name()),
            format!("eye={}", v(self.camera.eye)),
            format!("target={}", v(self.camera.target)),
            format!("up={}", v(self.camera.up)),
            format!("fov={}", self.camera.fov_y_deg),
            format!("near={}", self.camera.near),
            format!("size={}x{}", self.size.width, self.size.height),
            format!("tile_texels={}", self.tile_texels),
            format!("linear_steps={}", s.march.linear_steps),
            format!("binary_steps={}", s.march.binary_steps),
            format!("delta={}", s.steep.delta),
            format!("debug={}", if s.debug == DebugView::Iterations { "iterations" } else { "none" }),
            format!("debug_scale={}", s.debug_scale),
            format!("tile_bounds={}", s.tile_bounds),
            format!("cull_tiles={}", s.cull_tiles),
            format!("beams={}", s.beams),
            format!("lit={}", s.light.lit),
            format!("shadows={}", s.light.shadows),
            format!("sun={},{}", s.light.sun.azimuth, s.light.sun.elevation),
            format!("filter={}", s.filter.name()),
        ];
        if let Some(mask) = s.aux_edges {
            lines.push(format!("aux_edges={mask}"));
        }
        lines.join("\n")
    }

    /// Reads a chunk's text back; an error names what is missing or malformed.
    pub fn decode(text: &str) -> Result<Self, ViewerError> {
        let bad = |reason: String| ViewerError::Metadata(reason);
        let mut lines = text.lines();
        if lines.next().map(str::trim) != Some(HEADER) {
            return Err(bad(format!("not a '{HEADER}' record")));
        }
        let pairs: Vec<(&str, &str)> = lines.filter_map(|l| l.split_once('=')).collect();
        let get = |key: &str| {
            pairs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v).ok_or_else(|| bad(format!("no '{key}'")))
        };
        fn num<T: std::str::FromStr>(key: &str, text: &str) -> Result<T, ViewerError> {
            text.trim().parse().map_err(|_| ViewerError::Metadata(format!("'{key}' is not a number: {text}")))
        }
        let vec3 = |key: &str| -> Result<Vec3, ViewerError> {
            let parts: Vec<&str> = get(key)?.split(',').collect();
            if parts.len() != 3 {
                return Err(bad(format!("'{key}' needs three numbers")));
            }
            Ok(Vec3::new(num(key, parts[0])?, num(key, parts[1])?, num(key, parts[2])?))
        };
        let camera = Camera {
            eye: vec3("eye")?,
            target: vec3("target")?,
            up: vec3("up")?,
            fov_y_deg: num("fov", get("fov")?)?,
            near: num("near", get("near")?)?,
        };
        camera.validate().map_err(|e| bad(e.to_string()))?;
        let size = ImageSize::parse(get("size")?).map_err(|e| bad(e.to_string()))?;
        let method = Method::from_name(get("method")?).map_err(|e| bad(e.to_string()))?;
        let mut settings = RenderSettings {
            march: MarchSettings::new(
                num("linear_steps", get("linear_steps")?)?,
                num("binary_steps", get("binary_steps")?)?,
            )
            .map_err(|e| bad(e.to_string()))?,
            ..Default::default()
        };
        settings.steep.delta = num("delta", get("delta")?)?;
        settings.debug = DebugView::parse(get("debug")?).map_err(|e| bad(e.to_string()))?;
        settings.debug_scale = num("debug_scale", get("debug_scale")?)?;
        settings.tile_bounds = num("tile_bounds", get("tile_bounds")?)?;
        settings.cull_tiles = num("cull_tiles", get("cull_tiles")?)?;
        // Records from before the beams have none: the default (the image is the same either way).
        if let Ok(beams) = get("beams") {
            settings.beams = num("beams", beams)?;
        }
        settings.aux_edges = get("aux_edges").ok().map(|v| num("aux_edges", v)).transpose()?;
        // Records from before filtering have none: the unfiltered lookup of then.
        if let Ok(filter) = get("filter") {
            settings.filter = protrude::TextureFilter::parse(filter).map_err(|e| bad(e.to_string()))?;
        }
        // Records from before lighting have none of its keys: unlit.
        if let Ok(lit) = get("lit") {
            settings.light.lit = num("lit", lit)?;
            settings.light.shadows = num("shadows", get("shadows")?)?;
            settings.light.sun = protrude::Sun::parse(get("sun")?).map_err(|e| bad(e.to_string()))?;
        }
        settings.validate().map_err(|e| bad(e.to_string()))?;
        Ok(ShotInfo {
            scene: get("scene")?.to_owned(),
            height_scale: num("height_scale", get("height_scale")?)?,
            method,
            settings,
            camera,
            size,
            tile_texels: num("tile_texels", get("tile_texels")?)?,
        })
    }
}

/// Checks that a PNG can be written to `path` without creating anything: its folder
/// must exist already (a mistyped folder is an error, not a new folder).
pub fn check_writable(path: &Path) -> Result<(), ViewerError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(ViewerError::Write {
            path: path.to_owned(),
            reason: format!("the folder {} does not exist", dir.display()),
        });
    }
    Ok(())
}

/// Writes `image` as a PNG carrying the scene's `attribution` (an iTXt `Copyright`
/// chunk) and, where given, the view it shows. The folder must exist.
pub fn write_png(
    image: &image::RgbaImage,
    attribution: Option<&str>,
    info: Option<&ShotInfo>,
    path: &Path,
) -> Result<(), ViewerError> {
    check_writable(path)?;
    let fail = |reason: String| ViewerError::Write { path: path.to_owned(), reason };
    let file = std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    let mut encoder = png::Encoder::new(BufWriter::new(file), image.width(), image.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    if let Some(text) = attribution {
        encoder.add_itxt_chunk("Copyright".into(), text.into()).map_err(|e| fail(e.to_string()))?;
    }
    if let Some(info) = info {
        encoder.add_itxt_chunk(KEYWORD.into(), info.encode()).map_err(|e| fail(e.to_string()))?;
    }
    let mut writer = encoder.write_header().map_err(|e| fail(e.to_string()))?;
    writer.write_image_data(image.as_raw()).map_err(|e| fail(e.to_string()))?;
    writer.finish().map_err(|e| fail(e.to_string()))
}

/// Reads the view recorded in a screenshot.
pub fn read_info(path: &Path) -> Result<ShotInfo, ViewerError> {
    let fail = |reason: String| ViewerError::Read { path: path.to_owned(), reason };
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let reader = png::Decoder::new(BufReader::new(file)).read_info().map_err(|e| fail(e.to_string()))?;
    let text = reader
        .info()
        .utf8_text
        .iter()
        .find(|t| t.keyword == KEYWORD)
        .ok_or_else(|| fail(format!("no '{KEYWORD}' record: not a screenshot of `protrude view`")))?
        .get_text()
        .map_err(|e| fail(e.to_string()))?;
    ShotInfo::decode(&text).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> ShotInfo {
        let mut settings = RenderSettings { aux_edges: Some(5), ..Default::default() };
        settings.steep.delta = 0.123_456_79;
        settings.light = protrude::Lighting::lit(protrude::Sun::new(123.456_79, 12.345_679).unwrap());
        settings.light.shadows = false;
        settings.filter = protrude::TextureFilter::Mip;
        ShotInfo {
            scene: "city".into(),
            height_scale: 150.0,
            method: Method::ProtrudedSteep,
            settings,
            camera: Camera {
                eye: Vec3::new(0.1, -2.345_678_9, 1.0e-7),
                target: Vec3::new(1.0 / 3.0, 2.0, -0.5),
                up: Vec3::Z,
                fov_y_deg: 45.000_004,
                near: 0.012_345_679,
            },
            size: ImageSize::new(64, 48).unwrap(),
            tile_texels: 512,
        }
    }

    #[test]
    fn the_record_round_trips_bit_for_bit() {
        let info = info();
        assert_eq!(ShotInfo::decode(&info.encode()).unwrap(), info);
    }

    #[test]
    fn bad_records_are_errors() {
        assert!(ShotInfo::decode("hello").is_err());
        let text = info().encode().replace("fov=", "fov=x");
        assert!(ShotInfo::decode(&text).unwrap_err().to_string().contains("fov"));
        let text = info().encode().replace("method=protruded-steep", "method=nope");
        assert!(ShotInfo::decode(&text).is_err());
    }

    #[test]
    fn pngs_carry_it_and_missing_folders_are_errors() {
        let dir = std::env::temp_dir().join(format!("protrude-shot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([1, 2, 3, 255]));
        write_png(&img, Some("credit"), Some(&info()), &path).unwrap();
        assert_eq!(read_info(&path).unwrap(), info());
        assert_eq!(image::open(&path).unwrap().to_rgba8(), img);
        let missing = dir.join("no-such-folder").join("b.png");
        let err = write_png(&img, None, None, &missing).unwrap_err().to_string();
        assert!(err.contains("cannot write") && err.contains("does not exist"), "{err}");
        assert!(!missing.parent().unwrap().exists(), "no folder is created");
        // Writing where nothing may be written says so (not "cannot read").
        let err = write_png(&img, None, None, Path::new("/proc/protrude-x.png")).unwrap_err().to_string();
        assert!(err.starts_with("cannot write /proc/protrude-x.png"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
