//! The app: what the viewer holds and draws each frame, and how it reacts.
//!
//! [`View`] is the [`WindowApp`] that [`crate::window`] runs. Each frame it moves
//! the camera (the scripted path, the fly keys), draws the scene into offscreen
//! targets at the render scale, blits them over the window, runs and paints the
//! panel ([`crate::overlay`], [`crate::ui`]), presents, and books the times
//! ([`crate::timing`]). How it reacts to events, keys and the panel is in
//! `events`; images are saved through [`crate::capture`].

use crate::blit::Blit;
use crate::camera::{CameraController, CameraMode};
use crate::capture::{Screenshots, WindowCapture};
use crate::error::ViewerError;
use crate::input::Input;
use crate::overlay::Overlay;
use crate::scale::RenderScale;
use crate::script::Script;
use crate::timing::{CpuClock, FrameTimer, SETTLE_FRAMES, SETTLE_GPU_SAMPLES};
use crate::ui::{self, Controls, Readout, UiActions};
use crate::window::{self, Flow, NextFrame, Surface, WindowApp, WindowSpec};
use crate::{ViewerOptions, ViewerReport};
use protrude::scene::MAX_RELATIVE_HEIGHT_SCALE;
use protrude::{Camera, ImageSize, Scene};
use protrude_gpu::{FrameTargets, GpuContext, GpuScene, Renderer};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use winit::event::WindowEvent;

mod events;

/// Opens the window, runs the viewer in it, and once it closes saves the scripted
/// run's screenshot and reports.
pub(crate) fn run(options: ViewerOptions) -> Result<ViewerReport, ViewerError> {
    let spec = WindowSpec {
        title: format!("protrude view: {}", options.scene.name),
        size: options.window_size,
        backend: options.backend,
        copyable: options.window_capture.is_some(),
    };
    let Some(mut opened) = window::run(spec, |ctx, surface| View::new(options, ctx, surface))? else {
        return Ok(ViewerReport::default());
    };
    // However the window closed (frames done, Esc, the close button), the last view
    // is still on the GPU: render the screenshot asked for.
    if let Some(path) = opened.app.script.take_screenshot() {
        opened.app.screenshot(&opened.surface, Some(path))?;
    }
    Ok(opened.app.report())
}

/// An open viewer: the scene on the GPU, the camera, the panel and the bookkeeping.
struct View {
    // Field order is drop order: GPU objects first (the surface and window are the
    // platform's and go after the view).
    overlay: Overlay,
    blit: Blit,
    targets: Option<FrameTargets>,
    /// Whether `targets` has been drawn into since it was made.
    drawn: bool,
    gpu_scene: GpuScene,
    renderer: Renderer,

    scene: Scene,
    controls: Controls,
    readout: Readout,
    camera: CameraController,
    initial_camera: Camera,
    input: Input,
    script: Script,
    screenshots: Screenshots,
    window_capture: WindowCapture,
    gpu_errors: Arc<Mutex<Option<String>>>,
    /// When egui wants its next repaint, if it asked for one.
    repaint_at: Option<Instant>,
    timer: FrameTimer,
}

impl View {
    /// Uploads the scene to `ctx` and sets up the panel for `surface`.
    fn new(options: ViewerOptions, ctx: GpuContext, surface: &Surface) -> Result<Self, ViewerError> {
        let ViewerOptions { scene, camera, method, settings, tiling, .. } = options;

        // Errors outside an error scope would otherwise panic: show them instead.
        let gpu_errors = Arc::new(Mutex::new(None));
        let sink = gpu_errors.clone();
        ctx.device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            eprintln!("GPU error: {e}");
            if let Ok(mut slot) = sink.lock() {
                *slot = Some(e.to_string());
            }
        }));

        let blit = Blit::new(&ctx.device, surface.format())?;
        let overlay = Overlay::new(&ctx.device, surface.format(), surface.window());
        let adapter = ctx.adapter_label.clone();
        let timestamps = ctx.timestamps;
        let renderer = Renderer::new(ctx)?;
        let gpu_scene = renderer.upload_tiled(&scene, tiling)?;

        let initial_camera = camera.unwrap_or_else(|| protrude::views::default_view(&scene));
        let mut camera = CameraController::new(&initial_camera, scene.bounds());
        camera.mode = CameraMode::Orbit;
        let height_scale = scene.height_scale();
        let limit = MAX_RELATIVE_HEIGHT_SCALE * scene.base.size().max_element();
        let controls = Controls {
            method,
            settings,
            height_scale,
            height_scale_range: (height_scale / 20.0, (height_scale * 5.0).min(limit)),
            render_scale: RenderScale::new(options.render_scale, options.auto_scale, options.frame_budget_ms),
            continuous: false,
            camera_mode: camera.mode,
            fly_speed: camera.fly_speed,
            show_panel: true,
        };
        let readout = Readout {
            timestamps,
            adapter,
            surface_format: format!("{:?}", surface.format()),
            scene_name: scene.name.clone(),
            ground_tiles: {
                let grid = gpu_scene.ground_tiles();
                let [across, down] = grid.counts();
                format!("ground: {across}x{down} tiles of {}x{} texels", grid.tile[0], grid.tile[1])
            },
            attribution: scene.attribution.clone(),
            ..Default::default()
        };
        if let Some(text) = &scene.attribution {
            println!("scene attribution: {text}");
        }
        Ok(View {
            overlay,
            blit,
            targets: None,
            drawn: false,
            gpu_scene,
            renderer,
            scene,
            controls,
            readout,
            camera,
            initial_camera,
            input: Input::default(),
            script: Script::new(options.camera_path, options.frames, options.screenshot),
            screenshots: Screenshots::new(options.screenshot_dir),
            window_capture: WindowCapture::new(options.window_capture),
            gpu_errors,
            repaint_at: None,
            timer: FrameTimer::default(),
        })
    }

    /// Whether frames should follow each other without waiting for input.
    fn animating(&self) -> bool {
        self.controls.continuous
            || self.script.drives_frames()
            || (self.camera.mode == CameraMode::Fly && self.input.fly_keys().any())
    }

    /// Draws the scene into the offscreen targets at the render scale (made anew
    /// when that size changes) and notes the sizes for the panel. `None` where the
    /// surface has no valid size: then nothing is drawn and `false` comes back.
    fn draw_scene(&mut self, surface: &Surface) -> bool {
        let (width, height) = surface.size();
        let Ok(window_size) = ImageSize::new(width, height) else { return false };
        let internal = self.controls.render_scale.internal_size(window_size);
        if self.targets.as_ref().is_none_or(|t| t.size != internal) {
            let targets = FrameTargets::new(self.renderer.context(), internal);
            self.blit.set_source(&self.renderer.context().device, &targets.color);
            self.targets = Some(targets);
            self.drawn = false;
        }
        self.readout.internal = Some(internal);
        self.readout.window = Some(window_size);

        let camera = self.camera.camera();
        if let Some(targets) = &self.targets {
            let c = &self.controls;
            match self.renderer.draw(targets, &self.gpu_scene, &camera, c.method, &c.settings) {
                Ok(()) => self.drawn = true,
                Err(e) => self.readout.status = Some(e.to_string()),
            }
        }
        true
    }

    /// Reads back an earlier frame's GPU time, now and then; by now that frame is
    /// done, so the wait is short.
    fn read_gpu_time(&mut self, start: Instant) {
        if !(self.timer.gpu_time_due(start) && self.drawn) {
            return;
        }
        let Some(targets) = &self.targets else { return };
        match self.timer.gpu_time(start, targets.gpu_ms(self.renderer.context())) {
            Ok(Some(ms)) => {
                self.readout.gpu_ms = Some(ms);
                self.controls.render_scale.observe(ms as f32, SETTLE_GPU_SAMPLES);
            }
            Ok(None) => {}
            Err(e) => self.readout.status = Some(format!("GPU timer: {e}")),
        }
    }

    /// Renders the current view at the window's full size and writes it as a PNG:
    /// to `path`, or to a new numbered file in the screenshot folder.
    fn screenshot(&mut self, surface: &Surface, path: Option<PathBuf>) -> Result<PathBuf, ViewerError> {
        let (width, height) = surface.size();
        let size = ImageSize::new(width, height)?;
        let camera = self.camera.camera();
        let c = &self.controls;
        let frame = self.renderer.render(&self.gpu_scene, &camera, c.method, &c.settings, size)?;
        self.screenshots.save(&frame.color_image(), &self.scene, c.method, path)
    }

    /// What the session did.
    fn report(&self) -> ViewerReport {
        ViewerReport {
            frames: self.timer.frames(),
            adapter: self.readout.adapter.clone(),
            surface_format: self.readout.surface_format.clone(),
            mean_frame_ms: self.timer.mean_frame_ms(),
            mean_cpu_ms: self.timer.mean_cpu_ms(),
            mean_gpu_ms: self.timer.mean_gpu_ms(),
            last_render_size: self.readout.internal,
            screenshots: self.screenshots.written().to_vec(),
            window_capture: self.window_capture.written().cloned(),
        }
    }
}

impl WindowApp for View {
    fn event(&mut self, surface: &Surface, event: &WindowEvent) -> Flow {
        self.on_event(surface, event)
    }

    /// One frame: move, draw the scene, blit, panel, present.
    fn redraw(&mut self, surface: &mut Surface) -> Result<Flow, ViewerError> {
        // A lost device (a driver reset, the GPU gone) cannot draw again: end with it
        // as the error, which the caller prints, instead of hanging on it.
        if let Some(lost @ protrude_gpu::GpuError::DeviceLost(_)) = self.renderer.context().fault() {
            self.readout.status = Some(lost.to_string());
            return Err(lost.into());
        }
        let start = Instant::now();
        let mut cpu = CpuClock::new(start);
        let dt = self.timer.since_last(start);
        self.repaint_at = None;

        // Move the camera.
        self.script.step(&mut self.camera);
        let keys = self.input.fly_keys();
        if self.camera.mode == CameraMode::Fly && keys.any() {
            self.camera.fly(keys, dt);
        }

        self.read_gpu_time(start);
        if !self.draw_scene(surface) {
            return Ok(Flow::Continue);
        }
        if let Some(e) = self.gpu_errors.lock().ok().and_then(|mut slot| slot.take()) {
            self.readout.status = Some(format!("GPU error: {e}"));
        }

        // Waiting for a free swapchain image is not CPU work.
        let Some(frame) = cpu.wait(|| surface.acquire())? else { return Ok(Flow::Continue) };

        // The panel.
        let (width, height) = surface.size();
        let mut actions = UiActions::default();
        let mut painted = self.overlay.run(surface.window(), [width, height], |ctx| {
            actions = ui::show(ctx, &mut self.controls, &self.readout);
        });
        self.repaint_at = painted.repaint_at;

        let ctx = self.renderer.context();
        let (device, queue) = (&ctx.device, &ctx.queue);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("present") });
        let mut commands = self.overlay.upload(device, queue, &mut encoder, &mut painted);
        let capture = self.script.is_last_frame(self.timer.frames()) && self.window_capture.wanted(surface.copyable());
        let view = frame.texture.create_view(&Default::default());
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("blit and panel"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            if self.drawn {
                self.blit.draw(&mut pass);
            }
            self.overlay.paint(&mut pass, &painted);
        }
        let copy = capture.then(|| WindowCapture::record(ctx, &mut encoder, &frame.texture));
        commands.push(encoder.finish());
        // On lavapipe the submit waits for the scene pass: GPU work, not CPU.
        cpu.wait(|| queue.submit(commands));
        let cpu_ms = cpu.ms();
        surface.present(queue, frame);
        self.overlay.finish(painted);
        if let Some(copy) = copy {
            self.window_capture.save(copy, ctx, surface.format(), self.scene.attribution.as_deref())?;
        }

        // Timings.
        let busy = self.animating() || self.input.dragging();
        let interval = self.timer.frame_done(Instant::now(), cpu_ms, busy);
        // Without timestamp queries the render scale follows the frame interval.
        if let Some(ms) = interval.filter(|_| !self.readout.timestamps) {
            self.controls.render_scale.observe(ms, SETTLE_FRAMES);
        }
        self.readout.frame_ms = self.timer.frame_ms();
        self.readout.cpu_ms = self.timer.cpu_ms();

        self.apply(surface, actions);
        Ok(if self.script.is_done(self.timer.frames()) { Flow::Exit } else { Flow::Continue })
    }

    fn next_frame(&self) -> NextFrame {
        if self.animating() {
            NextFrame::Now
        } else if let Some(at) = self.repaint_at {
            NextFrame::At(at)
        } else {
            NextFrame::OnInput
        }
    }
}
