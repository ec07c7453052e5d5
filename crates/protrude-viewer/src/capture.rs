//! Images saved from the viewer: screenshots (F12 or P, the panel's button, and the
//! one a scripted run ends with), which are the scene rendered afresh at the window's
//! size, and the window capture, a copy of a frame as it was presented (scene, blit
//! and panel). Both carry the scene's attribution in the PNG, screenshots also the
//! view they show ([`crate::shot`]), so `render --from-screenshot` redraws them.

use crate::error::ViewerError;
use crate::shot::{write_png, ShotInfo};
use protrude::{Method, Scene};
use protrude_gpu::readback::Readback;
use protrude_gpu::GpuContext;
use std::path::{Path, PathBuf};

/// Where screenshots go, and those written.
#[derive(Debug)]
pub(crate) struct Screenshots {
    dir: PathBuf,
    written: Vec<PathBuf>,
}

impl Screenshots {
    /// Screenshots without a path of their own go into `dir`.
    pub fn new(dir: PathBuf) -> Self {
        Screenshots { dir, written: Vec::new() }
    }

    /// Writes `image`, a screenshot of `scene` drawn as `info` says (recorded in
    /// the PNG), to `path`, whose folder must exist, or to a new numbered file in
    /// the screenshot folder (made if need be), and says so on stdout.
    pub fn save(
        &mut self,
        image: &image::RgbaImage,
        scene: &Scene,
        info: &ShotInfo,
        path: Option<PathBuf>,
    ) -> Result<PathBuf, ViewerError> {
        let method = info.method;
        let path = match path {
            Some(path) => path,
            None => {
                std::fs::create_dir_all(&self.dir)
                    .map_err(|e| ViewerError::Write { path: self.dir.clone(), reason: e.to_string() })?;
                next_free_path(&self.dir, &scene.name, method)
            }
        };
        write_png(image, scene.attribution.as_deref(), Some(info), &path)?;
        let credit = scene.attribution.as_deref().map(|a| format!(" ({a})")).unwrap_or_default();
        println!("screenshot: {} ({}x{}, {method}){credit}", path.display(), image.width(), image.height());
        self.written.push(path.clone());
        Ok(path)
    }

    /// The screenshots written, in order.
    pub fn written(&self) -> &[PathBuf] {
        &self.written
    }
}

/// The window capture asked for, and whether it was written.
#[derive(Debug)]
pub(crate) struct WindowCapture {
    path: Option<PathBuf>,
    written: Option<PathBuf>,
}

/// A copy of a presented frame on its way to the CPU.
pub(crate) struct CaptureCopy {
    copy: Readback,
    width: u32,
    height: u32,
}

impl WindowCapture {
    /// A capture to be written to `path`, if any.
    pub fn new(path: Option<PathBuf>) -> Self {
        WindowCapture { path, written: None }
    }

    /// Whether a capture is asked for and a surface that is `copyable` allows it.
    pub fn wanted(&self, copyable: bool) -> bool {
        self.path.is_some() && copyable
    }

    /// Records a copy of the frame `texture` into a new buffer.
    pub fn record(ctx: &GpuContext, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) -> CaptureCopy {
        let copy = Readback::record(ctx, encoder, texture, 4);
        CaptureCopy { copy, width: texture.width(), height: texture.height() }
    }

    /// Waits for the copy of a frame presented in `format` and writes it, with the
    /// scene's `attribution`, where the capture was asked for.
    pub fn save(
        &mut self,
        copy: CaptureCopy,
        ctx: &GpuContext,
        format: wgpu::TextureFormat,
        attribution: Option<&str>,
    ) -> Result<(), ViewerError> {
        let Some(path) = self.path.clone() else { return Ok(()) };
        let image = copy.read(ctx, format)?;
        write_png(&image, attribution, None, &path)?;
        println!("window capture: {} ({}x{})", path.display(), image.width(), image.height());
        self.written = Some(path);
        Ok(())
    }

    /// Where the capture was written, if it was.
    pub fn written(&self) -> Option<&PathBuf> {
        self.written.as_ref()
    }
}

impl CaptureCopy {
    /// Waits for the copy and returns the image as RGBA (BGRA surfaces swizzled).
    fn read(self, ctx: &GpuContext, format: wgpu::TextureFormat) -> Result<image::RgbaImage, ViewerError> {
        let bytes = self.copy.read(ctx)?;
        let bgra = matches!(format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
        let out = bytes
            .chunks_exact(4)
            .flat_map(|px| if bgra { [px[2], px[1], px[0], 255] } else { [px[0], px[1], px[2], 255] })
            .collect();
        image::RgbaImage::from_raw(self.width, self.height, out)
            .ok_or_else(|| ViewerError::Surface("reading the window back: the copy does not match its size".into()))
    }
}

/// `DIR/view-SCENE-METHOD-NNN.png` with the first number not yet taken.
fn next_free_path(dir: &Path, scene: &str, method: Method) -> PathBuf {
    let scene: String =
        scene.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
    (1..10_000)
        .map(|n| dir.join(format!("view-{scene}-{method}-{n:03}.png")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| dir.join(format!("view-{scene}-{method}.png")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screenshot_names_are_numbered_and_safe() {
        let dir = std::env::temp_dir().join(format!("protrude-viewer-names-{}", std::process::id()));
        let first = next_free_path(&dir, "a b/c", Method::Protruded);
        assert_eq!(first.file_name().unwrap(), "view-a_b_c-protruded-001.png");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(&first, b"x").unwrap();
        let second = next_free_path(&dir, "a b/c", Method::Protruded);
        assert_eq!(second.file_name().unwrap(), "view-a_b_c-protruded-002.png");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_capture_is_wanted_only_when_asked_for_and_possible() {
        assert!(WindowCapture::new(Some("w.png".into())).wanted(true));
        assert!(!WindowCapture::new(Some("w.png".into())).wanted(false));
        assert!(!WindowCapture::new(None).wanted(true));
    }
}
