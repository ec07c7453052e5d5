//! The one helper that builds test devices.
//!
//! GPU tests run on every backend in [`BACKENDS`] that has an adapter, preferring the
//! software (CPU) adapter so results match CI's lavapipe and llvmpipe, and print the
//! adapter they got. A backend without an adapter is skipped with a message, unless
//! `PROTRUDE_REQUIRE_BACKENDS` (comma separated, e.g. `vulkan,gl`, as CI sets it)
//! names it: then its absence fails the test, so CI cannot pass by skipping.
//! GPU tests hold one lock while they run: the software rasterisers use every core
//! already, and running them one at a time keeps timings and memory sane.

#![allow(dead_code)]

pub mod random;

use protrude::{Camera, Frame, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::{AdapterPreference, Backend, GpuContext, Renderer, Tiling};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// The backends every GPU test runs on.
pub const BACKENDS: &[(&str, Backend)] = &[("vulkan", Backend::Vulkan), ("gl", Backend::Gl)];

static GPU_LOCK: Mutex<()> = Mutex::new(());

/// A renderer on one backend, holding the GPU lock.
pub struct TestGpu {
    /// The backend's name.
    pub name: &'static str,
    /// The renderer.
    pub renderer: Renderer,
    _lock: MutexGuard<'static, ()>,
}

impl TestGpu {
    /// Renders one frame of a scene.
    pub fn render(&self, scene: &Scene, camera: &Camera, method: Method, size: ImageSize) -> Frame {
        self.render_with(scene, camera, method, &RenderSettings::default(), size)
    }

    /// Renders one frame with the scene uploaded in tiles of `tiling`.
    pub fn render_tiled(
        &self,
        scene: &Scene,
        camera: &Camera,
        method: Method,
        tiling: Tiling,
        size: ImageSize,
    ) -> Frame {
        let gpu_scene = self.renderer.upload_tiled(scene, tiling).expect("upload");
        self.renderer
            .render(&gpu_scene, camera, method, &RenderSettings::default(), size)
            .unwrap_or_else(|e| panic!("{}: rendering {method} in tiles of {}: {e}", self.name, tiling.tile_texels))
    }

    /// Renders one frame with explicit march settings.
    pub fn render_with(
        &self,
        scene: &Scene,
        camera: &Camera,
        method: Method,
        settings: &RenderSettings,
        size: ImageSize,
    ) -> Frame {
        let gpu_scene = self.renderer.upload(scene).expect("upload");
        self.renderer
            .render(&gpu_scene, camera, method, settings, size)
            .unwrap_or_else(|e| panic!("{}: rendering {method}: {e}", self.name))
    }
}

fn required() -> Vec<String> {
    std::env::var("PROTRUDE_REQUIRE_BACKENDS")
        .unwrap_or_default()
        .split(',')
        .map(|s| s.trim().to_ascii_lowercase())
        .filter(|s| !s.is_empty())
        .collect()
}

/// Runs `test` once per available backend.
pub fn for_each_backend(test: impl FnMut(&TestGpu)) {
    for_each_backend_with(|_| {}, test)
}

/// Runs `test` once per available backend, on a device whose limits are the
/// adapter's lowered by `lower` (to play a smaller device).
pub fn for_each_backend_with(lower: impl Fn(&mut wgpu::Limits), mut test: impl FnMut(&TestGpu)) {
    let required = required();
    let mut ran = 0;
    for &(name, backend) in BACKENDS {
        let lock = GPU_LOCK.lock().unwrap_or_else(|p| p.into_inner());
        match GpuContext::with_limits(backend, AdapterPreference::Software, &lower) {
            Ok(ctx) => {
                eprintln!("[{name}] adapter: {}", ctx.adapter_label);
                let renderer = Renderer::new(ctx).unwrap_or_else(|e| panic!("{name}: {e}"));
                test(&TestGpu { name, renderer, _lock: lock });
                ran += 1;
            }
            Err(e) if required.iter().any(|r| r == name) => {
                panic!("backend {name} is required by PROTRUDE_REQUIRE_BACKENDS but unavailable: {e}")
            }
            Err(e) => eprintln!("[{name}] skipped: {e}"),
        }
    }
    if ran == 0 {
        eprintln!("no GPU backend available: GPU assertions were not run");
    }
}

/// A camera on a sphere about the box scene's centre.
pub fn orbit(distance: f32, azimuth: f32, elevation: f32) -> Camera {
    let mut cam = Camera::orbit(glam::Vec3::new(0.0, 0.0, 0.1), distance, azimuth, elevation, 40.0).unwrap();
    cam.fit_near_plane(glam::Vec3::new(-1.0, -1.0, 0.0), glam::Vec3::new(1.0, 1.0, 1.0));
    cam
}

/// Where tests write images when they fail (ignored by git).
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output");
    std::fs::create_dir_all(&dir).ok();
    dir
}

/// Writes the reference and the test frame (colour and classes) for a failed check.
pub fn dump(name: &str, truth: &Frame, frame: &Frame) -> PathBuf {
    let dir = output_dir();
    let _ = truth.color_image().save(dir.join(format!("{name}-truth.png")));
    let _ = frame.color_image().save(dir.join(format!("{name}-actual.png")));
    let _ = truth.class_image().save(dir.join(format!("{name}-truth-class.png")));
    let _ = frame.class_image().save(dir.join(format!("{name}-actual-class.png")));
    dir
}
