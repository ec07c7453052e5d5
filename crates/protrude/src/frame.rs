//! The frame: what every renderer returns, and how it is written out.

use crate::error::{Error, Result};
use std::path::Path;

/// The largest side of a rendered image (a frame) accepted, in pixels. Input images
/// (heightmaps, textures) have their own limit, [`crate::scene::MAX_IMAGE_SIDE`].
pub const MAX_FRAME_SIDE: u32 = 8192;

/// An output image size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageSize {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

impl ImageSize {
    /// A size with both sides in `1..=MAX_FRAME_SIDE`.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        for side in [width, height] {
            if side == 0 || side > MAX_FRAME_SIDE {
                return Err(Error::invalid(
                    "image size",
                    format!("{width}x{height}"),
                    format!("both sides must be between 1 and {MAX_FRAME_SIDE} pixels"),
                ));
            }
        }
        Ok(ImageSize { width, height })
    }

    /// Parses `WxH`, e.g. `640x480`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || Error::invalid("image size", text, "expected WIDTHxHEIGHT, e.g. 640x480");
        let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
        let w = w.trim().parse::<u32>().map_err(|_| bad())?;
        let h = h.trim().parse::<u32>().map_err(|_| bad())?;
        Self::new(w, h)
    }

    /// Width over height.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// What a pixel shows. The numeric values, 0 to 4 in this order, are what the GPU writes
/// to its class target (keep in sync with `CLASS_*` in `protrude-gpu`'s
/// `shaders/common.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum PixelClass {
    /// Nothing: the ray left the scene.
    Background,
    /// The base polygon where the heightfield is 0.
    Ground,
    /// The top of a raised column (height > 0).
    Protrusion,
    /// The vertical side of a raised column (the exact tracer counts steps of at
    /// least `protrude_truth::MIN_WALL_STEP` of the height range).
    Wall,
    /// A triangle of one of the scene's models ([`crate::model`]), drawn by the
    /// rasteriser beside the method.
    Mesh,
}

impl PixelClass {
    /// Decodes a class value; unknown values read as background.
    pub fn from_u8(v: u8) -> Self {
        match v {
            1 => PixelClass::Ground,
            2 => PixelClass::Protrusion,
            3 => PixelClass::Wall,
            4 => PixelClass::Mesh,
            _ => PixelClass::Background,
        }
    }

    /// The class as far as *coverage* is concerned: walls are protrusion. Methods
    /// that do not detect walls are not penalised for calling a wall a protrusion.
    pub fn coverage(self) -> Self {
        match self {
            PixelClass::Wall => PixelClass::Protrusion,
            c => c,
        }
    }

    /// A false colour for class images.
    pub fn false_color(self) -> [u8; 4] {
        match self {
            PixelClass::Background => [0, 0, 0, 255],
            PixelClass::Ground => [90, 160, 90, 255],
            PixelClass::Protrusion => [230, 120, 40, 255],
            PixelClass::Wall => [200, 60, 200, 255],
            PixelClass::Mesh => [60, 140, 230, 255],
        }
    }
}

/// One rendered image with what each pixel shows and where it hit.
///
/// Pixels are row-major from the top-left corner.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The image size.
    pub size: ImageSize,
    /// Colour, RGBA8: unlit, with background pixels [`Frame::BACKGROUND`]; or, of a
    /// lit frame ([`crate::light`]), shaded, with the sky behind.
    pub color: Vec<[u8; 4]>,
    /// What each pixel shows.
    pub class: Vec<PixelClass>,
    /// The world-space point each pixel shows (`xyz`), and its distance from the eye
    /// along the ray (`w`). Background pixels hold `[0, 0, 0, f32::INFINITY]`.
    pub hit: Vec<[f32; 4]>,
    /// Texture reads each pixel made (0 for background), where the renderer counts
    /// them (the GPU renderer does; the CPU tracer leaves this empty).
    pub fetches: Vec<u32>,
    /// Search iterations each pixel made (0 for background): linear and binary steps,
    /// sphere-tracing steps, or the exact method's traversal steps, where the renderer
    /// counts them (the GPU renderer does; the CPU tracer leaves this empty). A pixel
    /// of the exact method that reached its safety cap holds the cap
    /// (`protrude_gpu`'s `iteration_cap`).
    pub iterations: Vec<u32>,
    /// Of a lit frame ([`crate::Lighting`]), whether each pixel's point is out of the
    /// sun: in a shadow, or on a face turned away from it (false for background);
    /// empty for an unlit frame.
    pub shadow: Vec<bool>,
    /// GPU time of the frame in milliseconds, where the renderer could measure it.
    pub gpu_ms: Option<f64>,
}

impl Frame {
    /// The colour of background pixels.
    pub const BACKGROUND: [u8; 4] = [0, 0, 0, 255];

    /// An all-background frame.
    pub fn background(size: ImageSize) -> Self {
        let n = size.pixels();
        Frame {
            size,
            color: vec![Self::BACKGROUND; n],
            class: vec![PixelClass::Background; n],
            hit: vec![[0.0, 0.0, 0.0, f32::INFINITY]; n],
            fetches: Vec::new(),
            iterations: Vec::new(),
            shadow: Vec::new(),
            gpu_ms: None,
        }
    }

    /// The colour image.
    pub fn color_image(&self) -> image::RgbaImage {
        let bytes = self.color.iter().flatten().copied().collect();
        image::RgbaImage::from_raw(self.size.width, self.size.height, bytes).expect("frame buffers match its size")
    }

    /// The classes as a false-colour image.
    pub fn class_image(&self) -> image::RgbaImage {
        let bytes = self.class.iter().flat_map(|c| c.false_color()).collect();
        image::RgbaImage::from_raw(self.size.width, self.size.height, bytes).expect("frame buffers match its size")
    }

    /// Distances from the eye as a grey image, near white, far dark, background black.
    pub fn depth_image(&self) -> image::RgbaImage {
        let finite = self.hit.iter().map(|h| h[3]).filter(|d| d.is_finite());
        let (lo, hi) = finite.fold((f32::MAX, f32::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)));
        let span = (hi - lo).max(1e-6);
        let bytes = self
            .hit
            .iter()
            .flat_map(|h| {
                if h[3].is_finite() {
                    let g = (255.0 - 200.0 * (h[3] - lo) / span) as u8;
                    [g, g, g, 255]
                } else {
                    [0, 0, 0, 255]
                }
            })
            .collect();
        image::RgbaImage::from_raw(self.size.width, self.size.height, bytes).expect("frame buffers match its size")
    }

    /// The mean number of texture reads over the pixels that show something, if the
    /// renderer counted them.
    pub fn mean_fetches(&self) -> Option<f64> {
        if self.fetches.len() != self.class.len() {
            return None;
        }
        let (sum, n) = self
            .fetches
            .iter()
            .zip(&self.class)
            .filter(|(_, c)| **c != PixelClass::Background)
            .fold((0u64, 0u64), |(s, n), (f, _)| (s + *f as u64, n + 1));
        Some(if n == 0 { 0.0 } else { sum as f64 / n as f64 })
    }

    /// The mean and the largest number of search iterations over the pixels that show
    /// something, if the renderer counted them; `None` too when no pixel shows anything.
    pub fn iteration_stats(&self) -> Option<(f64, u32)> {
        if self.iterations.len() != self.class.len() {
            return None;
        }
        let shown = self.iterations.iter().zip(&self.class).filter(|(_, c)| **c != PixelClass::Background);
        let (sum, n, max) = shown.fold((0u64, 0u64, 0u32), |(s, n, m), (i, _)| (s + *i as u64, n + 1, m.max(*i)));
        (n > 0).then(|| (sum as f64 / n as f64, max))
    }

    /// The number of pixels whose iteration count reached `cap`.
    pub fn pixels_at_cap(&self, cap: u32) -> usize {
        self.iterations.iter().filter(|&&i| i >= cap).count()
    }

    /// Writes the colour image as a PNG.
    pub fn save_color_png(&self, path: &Path) -> Result<()> {
        save_png(&self.color_image(), path)
    }

    /// Writes the colour image as PNG carrying `attribution` (see
    /// [`save_png_attributed`]).
    pub fn save_color_png_attributed(&self, attribution: Option<&str>, path: &Path) -> Result<()> {
        save_png_attributed(&self.color_image(), attribution, path)
    }
}

/// Writes an image as PNG, creating its folder; errors name the file.
pub fn save_png(image: &image::RgbaImage, path: &Path) -> Result<()> {
    save_png_attributed(image, None, path)
}

/// Writes an image as PNG with `attribution` (if any) in an iTXt `Copyright` chunk,
/// so the credit a scene's data asks for (OpenStreetMap's, say) travels with every
/// image made from it. Creates the folder; errors name the file.
pub fn save_png_attributed(image: &image::RgbaImage, attribution: Option<&str>, path: &Path) -> Result<()> {
    let io = |source: std::io::Error| Error::Io { path: path.to_owned(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.to_owned(), source })?;
    }
    let file = std::fs::File::create(path).map_err(io)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), image.width(), image.height());
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let encoding = |e: png::EncodingError| io(std::io::Error::other(e.to_string()));
    if let Some(text) = attribution {
        encoder.add_itxt_chunk("Copyright".into(), text.into()).map_err(encoding)?;
    }
    let mut writer = encoder.write_header().map_err(encoding)?;
    writer.write_image_data(image.as_raw()).map_err(encoding)?;
    writer.finish().map_err(encoding)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_classes_are_the_numbers_the_gpu_writes() {
        use PixelClass::*;
        assert_eq!([Background, Ground, Protrusion, Wall, Mesh].map(|c| c as u8), [0, 1, 2, 3, 4]);
    }

    #[test]
    fn images_carry_the_scene_attribution() {
        let dir = std::env::temp_dir().join(format!("protrude-png-{}", std::process::id()));
        let path = dir.join("sub").join("a.png");
        let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([10, 20, 30, 255]));
        save_png_attributed(&img, Some("© OpenStreetMap contributors"), &path).unwrap();
        assert_eq!(image::open(&path).unwrap().to_rgba8(), img);
        let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let reader = decoder.read_info().unwrap();
        let texts: Vec<String> = reader.info().utf8_text.iter().map(|t| t.get_text().unwrap_or_default()).collect();
        assert_eq!(texts, ["© OpenStreetMap contributors"]);
        std::fs::remove_dir_all(&dir).unwrap();
        let err = save_png(&img, Path::new("/proc/no/such/dir/a.png")).unwrap_err().to_string();
        assert!(err.contains("/proc/no/such"), "{err}");
    }
}
