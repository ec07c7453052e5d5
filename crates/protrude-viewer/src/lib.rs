//! # protrude-viewer
//!
//! An interactive window onto protruded displacement mapping: winit for the window
//! and input, egui for the panel, wgpu for everything drawn. Open it with
//! [`run`] (or `protrude view` on the command line).
//!
//! ## How it works
//! Each frame the viewer
//! 1. moves the camera ([`camera::CameraController`]: orbit or fly, one shared
//!    state so switching never jumps; a scripted [`CameraPath`] for tests and demos);
//! 2. draws the scene with `protrude_gpu::Renderer::draw` into reusable offscreen
//!    `FrameTargets` at the *render scale* ([`scale::RenderScale`]) times the
//!    window size, exactly as `protrude render` does, without reading anything back;
//! 3. stretches the colour target over the window with a one-triangle blit
//!    ([`blit`]). The target holds the texture's stored bytes (Rgba8Unorm); the
//!    viewer picks a non-sRGB surface format when there is one, else the blit decodes
//!    sRGB first, so the bytes on screen are the bytes `render` writes to a PNG;
//! 4. draws the egui panel ([`ui`]) on top, at full window resolution, and presents.
//!
//! Frames are drawn on input, while something moves, or continuously when asked
//! (the panel's "redraw continuously", `frames`, a camera path); an idle viewer
//! waits and costs nothing. Once the view has rested for 150 ms it is refined
//! (`refine`): one frame at the window's full resolution, and with the exact method
//! a few more with sub-pixel jittered cameras, averaged (`compose`, which also
//! paints a sky where the renderer leaves the background black).
//!
//! On a software rasteriser (Mesa lavapipe or llvmpipe) the per-pixel ray search
//! costs tens of milliseconds per megapixel, so the scene starts at half the
//! window's resolution and the automatic render scale lowers or raises it to hold a
//! budget (default 20 ms) on the method pass's GPU time, the part the scale
//! controls (the blit, panel and present cost the same at any scale), or on the
//! frame interval where the adapter has no timestamp queries. The panel reads out
//! the method pass's GPU time (timestamp queries, read back every fifth frame, at
//! the start of the next one, so the pipeline does not stall every frame), the CPU
//! time per frame (without the waits for a swapchain image and inside the submit,
//! where lavapipe finishes earlier GPU work) and the frame interval.
//!
//! Screenshots (F12 or P, the panel's button, or [`ViewerOptions::screenshot`] when
//! the window closes) are rendered afresh at the full window size from the current
//! camera with `Renderer::render` (draw and `read_back`): the scene as `protrude
//! render` would write it, without the panel. [`ViewerOptions::window_capture`]
//! instead copies the presented window itself (scene, blit and panel) where the
//! surface allows copies (lavapipe's does, GL's does not). A scene's attribution
//! (for OpenStreetMap data, required) is shown in the panel and in the window's
//! corner, printed with every screenshot's path, and written into the PNG as an
//! iTXt `Copyright` chunk.
//!
//! ## Where the code is
//! - `window`: the platform: the event loop, the window, its surface (configured,
//!   resized, frames acquired and presented) and the missing-display error;
//! - `app`: what the viewer holds and draws each frame, and how it reacts;
//! - `input`: key and mouse state, and what each event asks of the camera or viewer;
//! - `timing`: frame interval, CPU time and GPU time, for the panel and the report;
//! - `capture`: screenshots and the window capture;
//! - `script`: the scripted run (frames, camera path, final screenshot);
//! - `overlay`: egui's context, input state and renderer;
//! - [`camera`], [`scale`], [`blit`], [`ui`]: the camera controller, the render
//!   scale, the blit pipeline and the panel's contents.
//!
//! ## Controls
//! **?** (or F1) opens an overlay of every binding (`input::BINDINGS`). In short:
//! - **Orbit** (default): left-drag turns about the target (damped), the wheel
//!   zooms toward the point under the cursor (damped), right- or middle-drag pans,
//!   double-click focuses the point clicked, arrows turn and tilt, numpad +/- or
//!   Page Up/Down zoom.
//! - **Fly**: W/A/S/D move (horizontally), E or Space up, Q or Shift down, Ctrl
//!   four times faster, by exactly as long as each key is held; drag or the arrows
//!   look around; the wheel changes the speed, in eye heights per second (walking
//!   pace in a street, fast high up; see [`camera::CameraController::fly`]).
//! - **Walk** (G, or Tab twice): fly at 1.7 m above the ground under the eye
//!   ([`ground`]): walls stop the walker, kerbs up to 0.5 m are climbed.
//! - **Tab** or **C** cycles orbit / fly / walk; **R** resets the view, **F** fits
//!   the whole scene; **V** stores the viewpoint, **B** goes to the next stored one;
//!   **1**-**9**, **0**, **-**, **=** pick a method in `Method::ALL` order (`-` is
//!   `protruded-exact`, the default, `=` the `mesh` baseline); **I** switches the
//!   iteration view; **F12** or **P** saves a screenshot (camera and method in its
//!   PNG: `protrude render --from-screenshot FILE.png` draws it again);
//!   **H** hides or shows the panel (the attribution stays); **Esc** quits.
//! - Bottom left: position, heading, height above ground, compass and scale bar;
//!   a hint at the top when the method cannot draw from the eye (below the
//!   rooftops, the paper's methods cannot).
//! - The panel: method, auxiliary faces and facades (for the protruded methods:
//!   `protruded` / `protruded-aux` / `protruded-steep`, the last also without
//!   auxiliary faces), height scale, linear and binary steps, delta, the iteration
//!   view with its legend, render scale, camera mode (and "street level", which flies
//!   down into the scene's longest street), timings, adapter and attribution.
//!
//! ## Errors
//! Nothing here panics on bad input: no display server, no adapter, a surface that
//! cannot be configured, a screenshot path that cannot be written each come back as
//! a [`ViewerError`]. Errors while running (a GPU validation error, a failed
//! screenshot) are shown in the panel and the viewer carries on.

mod app;
pub mod blit;
pub mod camera;
mod capture;
pub mod compose;
pub mod error;
mod gpu_ground;
pub mod ground;
mod input;
mod overlay;
mod refine;
pub mod scale;
mod script;
pub mod shot;
mod timing;
pub mod ui;
mod window;

/// Parses and validates a WGSL source with naga, panicking with naga's report.
#[cfg(test)]
fn validated_wgsl(source: &str) -> naga::Module {
    let module = match naga::front::wgsl::parse_str(source) {
        Ok(m) => m,
        Err(e) => panic!("{}", e.emit_to_string(source)),
    };
    let mut validator =
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
    if let Err(e) = validator.validate(&module) {
        panic!("{}", e.emit_to_string(source));
    }
    module
}

pub use camera::{CameraController, CameraMode};
pub use error::ViewerError;

use protrude::{Camera, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::{Backend, Tiling};
use std::path::PathBuf;

pub use gpu_ground::{StreamSource, UPLOADS_PER_FRAME};

/// A scripted camera motion, for tests and demos.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraPath {
    /// Turn about the target at the starting distance and elevation: one full turn
    /// over [`ViewerOptions::frames`] frames, or 3 degrees a frame without a limit.
    Orbit,
    /// Fly straight ahead, level, at the starting height: each frame the eye moves a
    /// five-hundredth of the scene's diagonal along the view's horizontal direction
    /// (for the 32 km city, 93 m a frame): a fast flight across a large area, for
    /// measuring how streaming keeps up.
    Flight,
}

impl CameraPath {
    /// Parses a path name (`orbit`, `flight`).
    pub fn parse(name: &str) -> Result<Self, ViewerError> {
        match name.to_ascii_lowercase().as_str() {
            "orbit" => Ok(CameraPath::Orbit),
            "flight" => Ok(CameraPath::Flight),
            _ => Err(ViewerError::InvalidOption {
                name: "camera path",
                reason: format!("unknown path '{name}' (expected: orbit or flight)"),
            }),
        }
    }
}

/// What to show and how to open the window. Build it with [`ViewerOptions::new`]
/// and change the fields you need.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct ViewerOptions {
    /// The scene.
    pub scene: Scene,
    /// The starting view (default: [`protrude::views::default_view`]).
    pub camera: Option<Camera>,
    /// The method drawn first.
    pub method: Method,
    /// Its settings.
    pub settings: RenderSettings,
    /// The graphics API.
    pub backend: Backend,
    /// How the ground is split into tiles (see `protrude_gpu::tiles`).
    pub tiling: Tiling,
    /// The window's inner size in physical pixels.
    pub window_size: ImageSize,
    /// Exit after drawing this many frames (then save [`Self::screenshot`]).
    pub frames: Option<u64>,
    /// A scripted camera motion.
    pub camera_path: Option<CameraPath>,
    /// Save a screenshot here before exiting.
    pub screenshot: Option<PathBuf>,
    /// Save what the window showed in the last frame (the stretched scene and the
    /// panel, as presented) here before exiting: a check of the display path
    /// itself. Needs a surface that allows copies; where it does not, a note is
    /// printed and nothing is saved.
    pub window_capture: Option<PathBuf>,
    /// Where the screenshot key writes its PNGs.
    pub screenshot_dir: PathBuf,
    /// The starting render scale (fraction of the window's resolution).
    pub render_scale: f32,
    /// Whether the render scale follows the frame time.
    pub auto_scale: bool,
    /// The camera mode to start in.
    pub camera_mode: CameraMode,
    /// How to load the scene again (a built-in's name or a file's path), recorded in
    /// screenshots for `render --from-screenshot` (default: the scene's name).
    pub scene_source: Option<String>,
    /// Destroy the GPU device before drawing this frame, as a driver reset would: a
    /// test of the viewer making a new one and carrying on.
    pub lose_device_at: Option<u64>,
    /// Print one `TRACE` line per frame on stdout (pass, samples, render scale,
    /// eye, mode, ...): for tests and scripts that drive the window.
    pub trace: bool,
    /// A tileset to stream instead of uploading `scene` (then `scene` is its overview:
    /// the views and the ground under the camera come from it).
    pub stream: Option<StreamSource>,
    /// The time the automatic render scale aims for, in milliseconds: the method
    /// pass's GPU time where the adapter has timestamp queries, else the frame
    /// interval.
    pub frame_budget_ms: f32,
}

impl ViewerOptions {
    /// Options for `scene`: [`Method::DEFAULT`] (`protruded-exact`), default settings, automatic
    /// backend, a 1024x768 window, half-resolution rendering with automatic scale,
    /// screenshots into `out/`.
    pub fn new(scene: Scene) -> Self {
        ViewerOptions {
            scene,
            camera: None,
            method: Method::DEFAULT,
            settings: RenderSettings::default(),
            backend: Backend::Auto,
            tiling: Tiling::default(),
            window_size: ImageSize { width: 1024, height: 768 },
            frames: None,
            camera_path: None,
            screenshot: None,
            window_capture: None,
            screenshot_dir: PathBuf::from("out"),
            render_scale: 0.5,
            auto_scale: true,
            camera_mode: CameraMode::Orbit,
            scene_source: None,
            trace: false,
            lose_device_at: None,
            stream: None,
            frame_budget_ms: 20.0,
        }
    }

    /// Checks the options that the types do not: a frame count of at least one, a
    /// finite render scale and budget, valid settings and camera.
    pub fn validate(&self) -> Result<(), ViewerError> {
        if self.frames == Some(0) {
            return Err(ViewerError::InvalidOption { name: "frames", reason: "must be at least 1".into() });
        }
        if !(self.render_scale.is_finite() && self.render_scale > 0.0 && self.render_scale <= 1.0) {
            return Err(ViewerError::InvalidOption {
                name: "render scale",
                reason: format!("{} must lie in (0, 1]", self.render_scale),
            });
        }
        if !(self.frame_budget_ms.is_finite() && self.frame_budget_ms > 0.0) {
            return Err(ViewerError::InvalidOption {
                name: "frame budget",
                reason: format!("{} ms must be a positive number", self.frame_budget_ms),
            });
        }
        self.settings.validate()?;
        // A mistyped folder is an error now, not a new folder or a failure at exit.
        for path in [&self.screenshot, &self.window_capture].into_iter().flatten() {
            shot::check_writable(path)?;
        }
        if let Some(camera) = &self.camera {
            camera.validate()?;
        }
        Ok(())
    }
}

/// What a viewer session did, returned when its window closes.
#[derive(Clone, Debug, Default)]
pub struct ViewerReport {
    /// Frames drawn.
    pub frames: u64,
    /// The adapter used.
    pub adapter: String,
    /// The surface format presented in.
    pub surface_format: String,
    /// Mean frame interval over the frames after the first few, ms.
    pub mean_frame_ms: Option<f64>,
    /// Mean CPU time per frame over the same frames, ms.
    pub mean_cpu_ms: Option<f64>,
    /// Mean GPU time of the method pass over the frames sampled, ms.
    pub mean_gpu_ms: Option<f64>,
    /// The render size of the last frame.
    pub last_render_size: Option<ImageSize>,
    /// The screenshots written, in order.
    pub screenshots: Vec<PathBuf>,
    /// The window capture written, if one was asked for and the surface allowed it.
    pub window_capture: Option<PathBuf>,
    /// How many times a lost GPU device was replaced by a new one.
    pub device_recoveries: u32,
}

/// Opens the viewer and runs it until the window is closed, Esc is pressed, or
/// [`ViewerOptions::frames`] frames have been drawn.
///
/// Fails with [`ViewerError::NoDisplay`] where there is no X11 or Wayland display
/// (run under `xvfb-run` on a headless machine). A process can open the viewer only
/// once (winit allows one event loop per process).
pub fn run(options: ViewerOptions) -> Result<ViewerReport, ViewerError> {
    options.validate()?;
    app::run(options)
}
