//! The app: what the viewer holds and draws each frame, and how it reacts.
//!
//! [`Viewer`] is the [`WindowApp`] that [`crate::window`] runs. Each frame it moves
//! the camera (the scripted path, the keys by their hold time, the damped zoom and
//! orbit), asks [`crate::refine`] what to draw (at the render scale while moving; at
//! full resolution, then jittered samples, once still), draws the scene into
//! offscreen targets, composes them (sky, running mean: [`crate::compose`]), blits
//! the result over the window, runs and paints the panel ([`crate::overlay`],
//! [`crate::ui`]), presents, and books the times ([`crate::timing`]). How it reacts to events, keys and the panel is in
//! `events`; images are saved through [`crate::capture`].

use crate::blit::Blit;
use crate::camera::{CameraController, CameraMode};
use crate::capture::{Screenshots, WindowCapture};
use crate::compose::Compose;
use crate::error::ViewerError;
use crate::gpu_ground::{GpuGround, StreamSource};
use crate::input::Input;
use crate::overlay::Overlay;
use crate::refine::{FrameKey, Pass, Refiner};
use crate::scale::RenderScale;
use crate::script::Script;
use crate::timing::{CpuClock, FrameTimer, SETTLE_FRAMES, SETTLE_GPU_SAMPLES};
use crate::ui::{self, Controls, Place, Readout, UiActions};
use crate::window::{self, Flow, NextFrame, Surface, WindowApp, WindowSpec};
use crate::{ViewerOptions, ViewerReport};
use protrude::scene::MAX_RELATIVE_HEIGHT_SCALE;
use protrude::{Camera, ImageSize, Scene};
use protrude_gpu::{FrameTargets, GpuContext, Renderer};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use winit::event::WindowEvent;

mod events;

/// How often a still view looks for streamed tiles that have arrived.
const STREAM_POLL: std::time::Duration = std::time::Duration::from_millis(30);

/// Opens the window, runs the viewer in it, and once it closes saves the scripted
/// run's screenshot and reports.
pub(crate) fn run(options: ViewerOptions) -> Result<ViewerReport, ViewerError> {
    let spec = WindowSpec {
        title: format!("protrude view: {}", options.scene.name),
        size: options.window_size,
        backend: options.backend,
        copyable: options.window_capture.is_some(),
    };
    let Some(mut opened) = window::run(spec, |ctx, surface| Viewer::new(options, ctx, surface))? else {
        return Ok(ViewerReport::default());
    };
    // However the window closed (frames done, Esc, the close button), the last view
    // is still on the GPU: render the screenshot asked for.
    if let Some(path) = opened.app.script.take_screenshot() {
        opened.app.screenshot(&opened.surface, Some(path))?;
    }
    Ok(opened.app.report())
}

/// Shows the errors raised outside an error scope on `ctx`'s device (which would
/// otherwise panic) in the status line, through `slot`.
fn watch_errors(ctx: &GpuContext, slot: &Arc<Mutex<Option<String>>>) {
    let sink = slot.clone();
    ctx.device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        eprintln!("GPU error: {e}");
        if let Ok(mut slot) = sink.lock() {
            *slot = Some(e.to_string());
        }
    }));
}

/// An open viewer: the scene on the GPU, the camera, the panel and the bookkeeping.
struct Viewer {
    // Field order is drop order: GPU objects first (the surface and window are the
    // platform's and go after the viewer).
    overlay: Overlay,
    blit: Blit,
    compose: Compose,
    targets: Option<FrameTargets>,
    /// Whether `targets` has been drawn into since it was made.
    drawn: bool,
    ground_gpu: GpuGround,
    renderer: Renderer,
    /// The streamed tileset, to open again on a new device.
    stream_source: Option<StreamSource>,
    /// The camera of the last frame (a streamed tileset's tiles are fetched ahead of
    /// the motion since).
    last_camera: Option<Camera>,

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
    refiner: Refiner,
    /// The kind of the last frame drawn into the targets.
    last_pass: Pass,
    /// What this frame did (for the trace): drew as `last_pass`, or nothing new.
    frame_pass: Pass,
    /// Whether the display texture has a frame the present pass has not composed.
    compose_n: Option<u32>,
    /// Stored viewpoints (V), and the one B went to last.
    viewpoints: Vec<Camera>,
    viewpoint: usize,
    /// How to load the scene again (for screenshots' view records).
    scene_source: String,
    tile_texels: u32,
    /// Print a line per frame (for tests and scripts).
    trace: bool,
    /// When the window opened (the trace's clock).
    opened_at: Instant,
    /// Destroy the device before drawing this frame (a test of recovery).
    lose_device_at: Option<u64>,
    /// How many times a lost device was replaced.
    recoveries: u32,
}

impl Viewer {
    /// Uploads the scene to `ctx` and sets up the panel for `surface`.
    fn new(options: ViewerOptions, ctx: GpuContext, surface: &Surface) -> Result<Self, ViewerError> {
        let ViewerOptions { scene, camera, method, settings, tiling, .. } = options;
        let stream_source = options.stream.clone();
        let scene_source = options.scene_source.clone().unwrap_or_else(|| scene.name.clone());

        let gpu_errors = Arc::new(Mutex::new(None));
        watch_errors(&ctx, &gpu_errors);

        let blit = Blit::new(&ctx.device, surface.format())?;
        let compose = Compose::new(&ctx.device)?;
        let overlay = Overlay::new(&ctx.device, surface.format(), surface.window());
        let adapter = ctx.adapter_label.clone();
        let timestamps = ctx.timestamps;
        let renderer = Renderer::new(ctx)?;
        let ground_gpu = GpuGround::open(&renderer, &scene, tiling, stream_source.as_ref())?;
        if options.trace {
            // Where the time before the first frame goes: the window and the GPU, then
            // the ground (a streamed tileset's root levels).
            println!("TRACE ground-ready t={:.3}", surface.opened_at.elapsed().as_secs_f64());
        }

        let initial_camera = camera.unwrap_or_else(|| protrude::views::default_view(&scene));
        let mut camera = CameraController::new(&initial_camera, scene.bounds());
        camera.mode = options.camera_mode;
        if camera.mode == CameraMode::Walk {
            camera.walk_by(&scene, glam::Vec2::ZERO);
        }
        let height_scale = scene.height_scale();
        let limit = MAX_RELATIVE_HEIGHT_SCALE * scene.base.size().max_element();
        let controls = Controls {
            method,
            settings,
            height_scale_range: (height_scale / 20.0, (height_scale * 5.0).min(limit)),
            render_scale: RenderScale::new(options.render_scale, options.auto_scale, options.frame_budget_ms),
            continuous: false,
            camera_mode: camera.mode,
            fly_speed: camera.fly_speed,
            show_panel: true,
            show_help: false,
        };
        let readout = Readout {
            timestamps,
            adapter,
            surface_format: format!("{:?}", surface.format()),
            scene_name: scene.name.clone(),
            height_scale,
            ground_tiles: ground_gpu.status(),
            attribution: scene.attribution.clone(),
            ..Default::default()
        };
        if let Some(text) = &scene.attribution {
            println!("scene attribution: {text}");
        }
        Ok(Viewer {
            overlay,
            blit,
            compose,
            targets: None,
            drawn: false,
            ground_gpu,
            renderer,
            stream_source,
            last_camera: None,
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
            refiner: Refiner::default(),
            last_pass: Pass::Moving,
            frame_pass: Pass::Moving,
            compose_n: None,
            viewpoints: Vec::new(),
            viewpoint: 0,
            scene_source,
            tile_texels: tiling.tile_texels,
            trace: options.trace,
            opened_at: surface.opened_at,
            lose_device_at: options.lose_device_at,
            recoveries: 0,
        })
    }

    /// After a lost device: a new one for `surface`, and everything on the GPU made
    /// again on it (the renderer, the scene from its current state, the compose, blit
    /// and panel passes); the camera, method, settings and viewpoints stay.
    fn recover(&mut self, surface: &mut Surface) -> Result<(), ViewerError> {
        let ctx = surface.new_device()?;
        watch_errors(&ctx, &self.gpu_errors);
        self.blit = Blit::new(&ctx.device, surface.format())?;
        self.compose = Compose::new(&ctx.device)?;
        self.overlay = Overlay::new(&ctx.device, surface.format(), surface.window());
        self.readout.adapter = ctx.adapter_label.clone();
        self.readout.timestamps = ctx.timestamps;
        let renderer = Renderer::new(ctx)?;
        let tiling = protrude_gpu::Tiling { tile_texels: self.tile_texels };
        self.ground_gpu = GpuGround::open(&renderer, &self.scene, tiling, self.stream_source.as_ref())?;
        self.renderer = renderer;
        self.targets = None;
        self.drawn = false;
        self.compose_n = None;
        self.refiner = Refiner::default();
        self.recoveries += 1;
        Ok(())
    }

    /// Whether frames should follow each other without waiting for input.
    fn animating(&self) -> bool {
        self.controls.continuous || self.script.drives_frames() || self.input.moving() || self.camera.is_settling()
    }

    /// Draws the scene into the offscreen targets as `pass` says: at the render
    /// scale while moving, at the window's size (jittered past the first sample)
    /// once still, nothing new when the refinement is done. The targets are made
    /// anew when the size changes. Returns `false` where the surface has no valid
    /// size: then nothing is drawn.
    fn draw_scene(&mut self, surface: &Surface, pass: Pass) -> bool {
        let (width, height) = surface.size();
        let Ok(window_size) = ImageSize::new(width, height) else { return false };
        let (internal, n, jitter) = match pass {
            Pass::Moving => (self.controls.render_scale.internal_size(window_size), 1, glam::Vec2::ZERO),
            Pass::Full { n, jitter } => (window_size, n, jitter),
            Pass::Done => match &self.targets {
                Some(t) if self.drawn => {
                    self.readout.internal = Some(t.size);
                    return true;
                }
                _ => (window_size, 1, glam::Vec2::ZERO),
            },
        };
        if self.targets.as_ref().is_none_or(|t| t.size != internal) {
            let targets = FrameTargets::new(self.renderer.context(), internal);
            let display = self.compose.set_source(&self.renderer.context().device, &targets);
            self.blit.set_source(&self.renderer.context().device, display);
            self.targets = Some(targets);
            self.drawn = false;
        }
        self.readout.internal = Some(internal);
        self.readout.window = Some(window_size);

        let camera = self.camera.camera();
        if let Some(targets) = &self.targets {
            let c = &self.controls;
            match self.renderer.draw_jittered(targets, self.ground_gpu.scene(), &camera, jitter, c.method, &c.settings)
            {
                Ok(()) => {
                    self.drawn = true;
                    self.compose_n = Some(n);
                    self.last_pass = pass;
                }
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
                // Only frames at the render scale tell the scale anything.
                if self.last_pass == Pass::Moving {
                    self.controls.render_scale.observe(ms as f32, SETTLE_GPU_SAMPLES);
                }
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
        if self.ground_gpu.is_streamed() {
            // A screenshot is a still image: every tile of its view at its level.
            if let GpuGround::Streamed { stream, .. } = &mut self.ground_gpu {
                stream.prepare(self.renderer.context(), &camera, size, protrude_gpu::Uploads::Complete)?;
            }
        }
        let frame = self.renderer.render(self.ground_gpu.scene(), &camera, c.method, &c.settings, size)?;
        let info = crate::shot::ShotInfo {
            scene: self.scene_source.clone(),
            height_scale: self.scene.height_scale(),
            method: c.method,
            settings: c.settings,
            camera,
            size,
            tile_texels: self.tile_texels,
        };
        self.screenshots.save(&frame.color_image(), &self.scene, &info, path)
    }

    /// The where-am-I readout and the hint, from the camera now.
    fn update_place(&mut self, window_height: f32, pixels_per_point: f32) {
        let eye = self.camera.eye();
        let (yaw, _) = self.camera.angles();
        let in_metres = crate::ground::metre(&self.scene) == 1.0;
        self.readout.place = Some(Place {
            position: eye,
            heading_deg: (90.0 - yaw).rem_euclid(360.0),
            above_ground: self.camera.height_above_ground(&self.scene),
            units_per_point: self.camera.units_per_pixel(window_height) * pixels_per_point,
            unit: if in_metres { "m" } else { "units" },
            lat_lon: self.scene.geo.map(|g| g.format(eye.truncate())),
        });
        let top = self.ground_gpu.scene().bounds().1.z;
        let uv = self.scene.base.uv(eye.truncate());
        let inside = uv.cmpge(glam::Vec2::ZERO).all() && uv.cmple(glam::Vec2::ONE).all();
        self.readout.hint = ui::method_hint(self.controls.method, inside && eye.z < top);
        self.readout.viewpoints = self.viewpoints.len();
        self.readout.refinement = if self.refiner.samples() == 0 {
            format!("moving: scale {:.2}", self.controls.render_scale.value)
        } else if self.refiner.done() {
            format!("still: full, {} sample(s)", self.refiner.samples())
        } else {
            format!("refining: {} sample(s)", self.refiner.samples())
        };
    }

    /// One line about the frame just drawn, for tests and scripts.
    fn trace_line(&self) {
        let e = self.camera.eye();
        let size = self.readout.internal.map(|s| format!("{}x{}", s.width, s.height)).unwrap_or_default();
        let pass = match self.frame_pass {
            Pass::Moving => "moving".to_owned(),
            Pass::Full { n, .. } => format!("full{n}"),
            Pass::Done => "done".to_owned(),
        };
        println!(
            "TRACE frame={} t={:.3} pass={pass} samples={} scale={:.2} size={size} eye={},{},{} ground={} mode={} speed={} help={} viewpoints={} held={:.4}",
            self.timer.frames(),
            self.opened_at.elapsed().as_secs_f64(),
            self.refiner.samples(),
            self.controls.render_scale.value,
            e.x,
            e.y,
            e.z,
            self.camera.height_above_ground(&self.scene),
            self.camera.mode.name(),
            self.camera.fly_speed,
            u8::from(self.controls.show_help),
            self.viewpoints.len(),
            self.input.held_seconds(),
        );
        if let Some(f) = self.ground_gpu.last_frame() {
            // A streamed tileset's frame: what it drew from, and what is still coming.
            println!(
                "TRACE stream frame={} resident={} pending={} from_ancestor={} loaded={} gpu_bytes={}",
                self.timer.frames(),
                f.resident,
                f.pending,
                f.from_ancestor,
                f.tiles_loaded,
                f.gpu_bytes
            );
        }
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
            device_recoveries: self.recoveries,
        }
    }
}

impl WindowApp for Viewer {
    fn event(&mut self, surface: &Surface, event: &WindowEvent) -> Flow {
        self.on_event(surface, event)
    }

    fn wheel_button(&mut self, pressed: bool) {
        self.input.wheel_button(pressed);
    }

    /// One frame: move, draw the scene, blit, panel, present.
    fn redraw(&mut self, surface: &mut Surface) -> Result<Flow, ViewerError> {
        // A lost device (a driver reset, the GPU gone) cannot draw again: make a new
        // one and carry on; where none can be had, end with the loss as the error,
        // which the caller prints, instead of hanging on it.
        if self.lose_device_at == Some(self.timer.frames()) {
            self.lose_device_at = None;
            self.renderer.context().device.destroy();
        }
        if let Some(lost @ protrude_gpu::GpuError::DeviceLost(_)) = self.renderer.context().fault() {
            if let Err(e) = self.recover(surface) {
                eprintln!("{lost}; a new device could not be made: {e}");
                return Err(lost.into());
            }
            let line = format!("{lost}; drawing on a new device");
            println!("{line}");
            self.readout.status = Some(line);
        }
        let start = Instant::now();
        let mut cpu = CpuClock::new(start);
        // Damped motion plays out by the time since the last frame (at most a
        // twentieth of a second a frame, so it stays smooth after an idle wait).
        let dt = self.timer.since_last(start).min(0.05);
        self.repaint_at = None;

        // Move the camera: the script, the keys by how long they were held, and
        // what is left of a damped zoom or orbit.
        self.script.step(&mut self.camera);
        let motion = self.input.take_motion(start);
        if motion.any() {
            self.camera.apply_motion(motion, &self.scene);
        }
        let settling = self.camera.settle(dt);

        self.read_gpu_time(start);
        let (width, height) = surface.size();
        let window = ImageSize::new(width, height).unwrap_or(ImageSize { width: 1, height: 1 });
        // A streamed tileset: the tiles this view needs asked for (and, moving, those
        // where the motion leads), those arrived written.
        let camera_now = self.camera.camera();
        let ahead = self.last_camera.and_then(|before| crate::gpu_ground::ahead_of(&before, &camera_now));
        self.last_camera = Some(camera_now);
        let still = ahead.is_none() && !motion.any() && !settling && !self.input.dragging();
        match self.ground_gpu.prepare(&self.renderer, &camera_now, ahead.as_ref(), still, window) {
            Ok(failures) => {
                for line in failures {
                    eprintln!("warning: {line}");
                    self.readout.status = Some(line);
                }
            }
            Err(e) => self.readout.status = Some(e.to_string()),
        }
        self.readout.ground_tiles = self.ground_gpu.status();
        let key = FrameKey {
            camera: self.camera.camera(),
            method: self.controls.method,
            settings: self.controls.settings,
            height_scale: self.scene.height_scale(),
            window,
            ground: self.ground_gpu.generation(),
        };
        let busy = motion.any() || settling || self.input.dragging() || self.controls.continuous;
        let busy = busy || self.script.drives_frames() && self.script.moves();
        let pass = self.refiner.plan(key, start, busy);
        self.frame_pass = pass;
        if !self.draw_scene(surface, pass) {
            return Ok(Flow::Continue);
        }
        if let Some(e) = self.gpu_errors.lock().ok().and_then(|mut slot| slot.take()) {
            self.readout.status = Some(format!("GPU error: {e}"));
        }

        // Waiting for a free swapchain image is not CPU work.
        let Some(frame) = cpu.wait(|| surface.acquire())? else { return Ok(Flow::Continue) };

        // The panel.
        let pixels_per_point = surface.window().scale_factor() as f32;
        self.update_place(height as f32, pixels_per_point.max(0.1));
        // The panel shows the scene's height scale; a change comes back as an action.
        self.readout.height_scale = self.scene.height_scale();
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
        if let Some(n) = self.compose_n.take() {
            self.compose.record(&mut encoder, n);
        }
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("blit and panel"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            // Sky blue where nothing is drawn yet (the scene covers it).
                            load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.36, g: 0.55, b: 0.80, a: 1.0 }),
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
        let busy = self.animating() || self.input.dragging() || self.refiner.next_frame().is_some();
        let interval = self.timer.frame_done(start, Instant::now(), cpu_ms, busy);
        // Without timestamp queries the render scale follows the frame interval of
        // frames at the render scale.
        if let Some(ms) = interval.filter(|_| !self.readout.timestamps && pass == Pass::Moving) {
            self.controls.render_scale.observe(ms, SETTLE_FRAMES);
        }
        self.readout.frame_ms = self.timer.frame_ms();
        self.readout.cpu_ms = self.timer.cpu_ms();

        self.apply(surface, actions);
        if self.trace {
            self.trace_line();
        }
        Ok(if self.script.is_done(self.timer.frames()) { Flow::Exit } else { Flow::Continue })
    }

    fn next_frame(&self) -> NextFrame {
        if self.animating() {
            return NextFrame::Now;
        }
        if self.ground_gpu.refining() {
            // Tiles are on their way: look again shortly.
            return NextFrame::At(Instant::now() + STREAM_POLL);
        }
        match [self.repaint_at, self.refiner.next_frame()].into_iter().flatten().min() {
            Some(at) => NextFrame::At(at),
            None => NextFrame::OnInput,
        }
    }
}
