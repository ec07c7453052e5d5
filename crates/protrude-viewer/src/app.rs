//! The window, its event loop and the frame: draw the scene, blit it, draw the panel.

use crate::blit::Blit;
use crate::camera::{CameraController, CameraMode, FlyKeys};
use crate::error::ViewerError;
use crate::scale::RenderScale;
use crate::ui::{self, Controls, Readout, UiActions};
use crate::{CameraPath, ViewerOptions, ViewerReport};
use glam::Vec2;
use protrude::scene::MAX_RELATIVE_HEIGHT_SCALE;
use protrude::{Camera, ImageSize, Method, Scene};
use protrude_gpu::{AdapterPreference, FrameTargets, GpuContext, GpuScene, Renderer};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, OwnedDisplayHandle};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// Read the method pass's GPU time back every this many frames.
const GPU_TIME_EVERY: u64 = 5;
/// GPU time samples the automatic render scale takes at one scale before changing it.
const SETTLE_GPU_SAMPLES: u32 = 2;
/// Frame intervals it takes instead where there are no timestamp queries.
const SETTLE_FRAMES: u32 = 8;
/// Frames left out of the report's means: the first ones compile pipelines and
/// fill caches.
const WARM_UP_FRAMES: u64 = 5;

pub(crate) fn run(options: ViewerOptions) -> Result<ViewerReport, ViewerError> {
    check_display()?;
    let mut builder = EventLoop::builder();
    #[cfg(any(target_os = "linux", target_os = "freebsd", target_os = "netbsd", target_os = "openbsd"))]
    {
        // The viewer may be started from any thread (a test harness runs tests on
        // worker threads); on these platforms that is safe.
        use winit::platform::x11::EventLoopBuilderExtX11;
        builder.with_any_thread(true);
    }
    let event_loop = builder.build().map_err(|e| match e {
        winit::error::EventLoopError::Os(os) => ViewerError::NoDisplay(os.to_string()),
        other => ViewerError::Window(other.to_string()),
    })?;
    let mut app = App { options: Some(options), display: event_loop.owned_display_handle(), view: None, error: None };
    event_loop.run_app(&mut app).map_err(|e| ViewerError::Window(e.to_string()))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let Some(mut view) = app.view else { return Ok(ViewerReport::default()) };
    // However the window closed (frames done, Esc, the close button), the last view
    // is still on the GPU: render the screenshot asked for.
    if let Some(path) = view.final_screenshot.take() {
        view.screenshot(Some(path))?;
    }
    Ok(view.report())
}

/// Fails early, with the message users need, where no display server is named.
fn check_display() -> Result<(), ViewerError> {
    if !cfg!(any(target_os = "linux", target_os = "freebsd", target_os = "netbsd", target_os = "openbsd")) {
        return Ok(());
    }
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if set("DISPLAY") || set("WAYLAND_DISPLAY") || set("WAYLAND_SOCKET") {
        Ok(())
    } else {
        Err(ViewerError::NoDisplay("neither DISPLAY nor WAYLAND_DISPLAY is set".into()))
    }
}

struct App {
    options: Option<ViewerOptions>,
    display: OwnedDisplayHandle,
    view: Option<View>,
    error: Option<ViewerError>,
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some(options) = self.options.take() else { return };
        match View::new(event_loop, options, self.display.clone()) {
            Ok(view) => {
                view.window.request_redraw();
                self.view = Some(view);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(view)) = (cause, &self.view) {
            view.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(view) = &mut self.view else { return };
        if let Err(e) = view.on_event(event_loop, event) {
            self.error = Some(e);
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(view) = &self.view else { return };
        if view.animating() {
            view.window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Wait);
        } else if let Some(at) = view.repaint_at {
            event_loop.set_control_flow(ControlFlow::WaitUntil(at));
        } else {
            event_loop.set_control_flow(ControlFlow::Wait);
        }
    }
}

/// Mouse and key state between events.
#[derive(Default)]
struct Input {
    /// The button of a drag that started outside the panel.
    drag: Option<MouseButton>,
    cursor: Option<Vec2>,
    keys: FlyKeys,
    shift: bool,
    space: bool,
    q: bool,
    e: bool,
}

impl Input {
    fn sync_vertical(&mut self) {
        self.keys.up = self.e || self.space;
        self.keys.down = self.q || self.shift;
    }
}

/// Running sums for the report.
#[derive(Default)]
struct Stats {
    frames: u64,
    frame_ms: (f64, u64),
    cpu_ms: (f64, u64),
    gpu_ms: (f64, u64),
}

/// An open window with everything needed to draw into it.
struct View {
    // Field order is drop order: GPU objects before the surface, the surface before
    // the window it presents to.
    egui_renderer: egui_wgpu::Renderer,
    egui_state: egui_winit::State,
    egui_ctx: egui::Context,
    blit: Blit,
    targets: Option<FrameTargets>,
    /// Whether `targets` has been drawn into since it was made.
    drawn: bool,
    gpu_scene: GpuScene,
    renderer: Renderer,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    window: Arc<Window>,

    scene: Scene,
    controls: Controls,
    readout: Readout,
    camera: CameraController,
    initial_camera: Camera,
    input: Input,
    camera_path: Option<CameraPath>,
    frames_limit: Option<u64>,
    final_screenshot: Option<PathBuf>,
    window_capture: Option<PathBuf>,
    window_captured: Option<PathBuf>,
    screenshot_dir: PathBuf,
    screenshots: Vec<PathBuf>,
    gpu_errors: Arc<Mutex<Option<String>>>,
    last_frame_at: Option<Instant>,
    last_gpu_read: Option<Instant>,
    /// When egui wants its next repaint, if it asked for one.
    repaint_at: Option<Instant>,
    /// Whether the previous frame was drawn back to back with the one before, so
    /// its interval measures drawing, not waiting for input.
    busy: bool,
    stats: Stats,
}

impl View {
    fn new(
        event_loop: &ActiveEventLoop,
        options: ViewerOptions,
        display: OwnedDisplayHandle,
    ) -> Result<Self, ViewerError> {
        let ViewerOptions { scene, camera, method, settings, backend, window_size, .. } = options;
        let attributes = Window::default_attributes()
            .with_title(format!("protrude view: {}", scene.name))
            .with_inner_size(PhysicalSize::new(window_size.width, window_size.height));
        let window = Arc::new(event_loop.create_window(attributes).map_err(|e| ViewerError::Window(e.to_string()))?);

        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(display));
        desc.backends = backend.backends();
        let instance = wgpu::Instance::new(desc);
        let surface = match instance.create_surface(window.clone()) {
            Ok(surface) => surface,
            Err(e) => {
                // Without any adapter on the backend (no driver installed) there is no
                // surface either: say which adapters exist, as the renderer does.
                let none = pollster::block_on(instance.enumerate_adapters(backend.backends())).is_empty();
                if none {
                    pollster::block_on(GpuContext::for_instance(
                        &instance,
                        backend,
                        AdapterPreference::HighPerformance,
                        None,
                    ))?;
                }
                return Err(ViewerError::Surface(format!("creating it: {e}")));
            }
        };
        let ctx = pollster::block_on(GpuContext::for_instance(
            &instance,
            backend,
            AdapterPreference::HighPerformance,
            Some(&surface),
        ))?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&ctx.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| ViewerError::Surface(format!("the adapter {} cannot present to it", ctx.adapter_label)))?;
        let caps = surface.get_capabilities(&ctx.adapter);
        config.format = pick_format(&caps.formats).unwrap_or(config.format);
        config.present_mode = wgpu::PresentMode::AutoVsync;
        if options.window_capture.is_some() {
            if caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
                config.usage |= wgpu::TextureUsages::COPY_SRC;
            } else {
                println!("note: this surface cannot be copied from; no window capture will be saved");
            }
        }
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        surface.configure(&ctx.device, &config);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(ViewerError::Surface(format!("configuring it as {:?}: {e}", config.format)));
        }

        // Errors outside an error scope would otherwise panic: show them instead.
        let gpu_errors = Arc::new(Mutex::new(None));
        let sink = gpu_errors.clone();
        ctx.device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            eprintln!("GPU error: {e}");
            if let Ok(mut slot) = sink.lock() {
                *slot = Some(e.to_string());
            }
        }));

        let blit = Blit::new(&ctx.device, config.format)?;
        let egui_renderer = egui_wgpu::Renderer::new(&ctx.device, config.format, Default::default());
        let max_texture_side = ctx.device.limits().max_texture_dimension_2d as usize;
        let adapter = ctx.adapter_label.clone();
        let timestamps = ctx.timestamps;
        let renderer = Renderer::new(ctx)?;
        let gpu_scene = renderer.upload_tiled(&scene, options.tiling)?;

        let egui_ctx = egui::Context::default();
        ui::install_fonts(&egui_ctx);
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(max_texture_side),
        );

        let initial_camera = camera.unwrap_or_else(|| protrude::views::default_view(&scene));
        let mut camera = CameraController::new(&initial_camera, &scene);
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
            surface_format: format!("{:?}", config.format),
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
            egui_renderer,
            egui_state,
            egui_ctx,
            blit,
            targets: None,
            drawn: false,
            gpu_scene,
            renderer,
            surface,
            config,
            window,
            scene,
            controls,
            readout,
            camera,
            initial_camera,
            input: Input::default(),
            camera_path: options.camera_path,
            frames_limit: options.frames,
            final_screenshot: options.screenshot,
            window_capture: options.window_capture,
            window_captured: None,
            screenshot_dir: options.screenshot_dir,
            screenshots: Vec::new(),
            gpu_errors,
            last_frame_at: None,
            last_gpu_read: None,
            repaint_at: None,
            busy: false,
            stats: Stats::default(),
        })
    }

    /// Whether frames should follow each other without waiting for input.
    fn animating(&self) -> bool {
        self.controls.continuous
            || self.frames_limit.is_some()
            || self.camera_path.is_some()
            || (self.camera.mode == CameraMode::Fly && self.input.keys.any())
    }

    fn on_event(&mut self, event_loop: &ActiveEventLoop, event: WindowEvent) -> Result<(), ViewerError> {
        // Our own keys first (Tab would otherwise move egui's focus), unless egui is
        // taking keyboard input; releases always, so no key stays held.
        if let WindowEvent::KeyboardInput { event: key, .. } = &event {
            let pressed = key.state == ElementState::Pressed;
            let ours = (!pressed || !self.egui_ctx.egui_wants_keyboard_input()) && self.on_key(event_loop, key);
            if ours && pressed {
                self.window.request_redraw();
                return Ok(());
            }
        }
        if let WindowEvent::RedrawRequested = event {
            // Not passed to egui, which would ask for yet another redraw.
            return self.frame(event_loop);
        }
        let response = self.egui_state.on_window_event(&self.window, &event);
        if response.repaint {
            self.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    self.config.width = size.width;
                    self.config.height = size.height;
                    self.surface.configure(&self.renderer.context().device, &self.config);
                }
                self.window.request_redraw();
            }
            WindowEvent::Focused(false) => self.input = Input::default(),
            WindowEvent::MouseInput { state, button, .. } => match state {
                ElementState::Pressed if !response.consumed && !self.egui_ctx.egui_wants_pointer_input() => {
                    self.input.drag = Some(button);
                }
                ElementState::Released if self.input.drag == Some(button) => self.input.drag = None,
                _ => {}
            },
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                if let (Some(button), Some(last)) = (self.input.drag, self.input.cursor) {
                    let delta = p - last;
                    match (self.camera.mode, button) {
                        (CameraMode::Orbit, MouseButton::Left) => self.camera.orbit_drag(delta),
                        (CameraMode::Orbit, MouseButton::Right | MouseButton::Middle) => {
                            self.camera.pan(delta, self.config.height as f32)
                        }
                        (CameraMode::Fly, _) => self.camera.look(delta),
                        _ => {}
                    }
                    self.window.request_redraw();
                }
                self.input.cursor = Some(p);
            }
            WindowEvent::CursorLeft { .. } => self.input.cursor = None,
            WindowEvent::MouseWheel { delta, .. } if !response.consumed && !self.egui_ctx.is_pointer_over_egui() => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 50.0,
                };
                match self.camera.mode {
                    CameraMode::Orbit => self.camera.zoom(steps),
                    CameraMode::Fly => {
                        self.camera.change_fly_speed(steps);
                        self.controls.fly_speed = self.camera.fly_speed;
                    }
                }
                self.window.request_redraw();
            }
            _ => {}
        }
        Ok(())
    }

    /// Handles the viewer's keys; returns whether the key was one of them and so is
    /// not passed on to egui.
    fn on_key(&mut self, event_loop: &ActiveEventLoop, key: &winit::event::KeyEvent) -> bool {
        let PhysicalKey::Code(code) = key.physical_key else { return false };
        let down = key.state == ElementState::Pressed;
        let first = down && !key.repeat;
        let input = &mut self.input;
        match code {
            KeyCode::KeyW => input.keys.forward = down,
            KeyCode::KeyS => input.keys.back = down,
            KeyCode::KeyA => input.keys.left = down,
            KeyCode::KeyD => input.keys.right = down,
            KeyCode::KeyE => input.e = down,
            KeyCode::KeyQ => input.q = down,
            KeyCode::Space => input.space = down,
            KeyCode::ShiftLeft | KeyCode::ShiftRight => input.shift = down,
            KeyCode::ControlLeft | KeyCode::ControlRight => input.keys.fast = down,
            KeyCode::Tab | KeyCode::KeyC => {
                if first {
                    self.camera.mode = self.camera.mode.toggled();
                    self.controls.camera_mode = self.camera.mode;
                }
            }
            KeyCode::KeyR if first => self.reset_camera(),
            KeyCode::F12 | KeyCode::KeyP => {
                if first {
                    self.screenshot_to_status(None);
                }
            }
            KeyCode::Escape if first => event_loop.exit(),
            KeyCode::KeyH if first => self.controls.show_panel = !self.controls.show_panel,
            _ => {
                let digit = match code {
                    KeyCode::Digit1 => Some(0),
                    KeyCode::Digit2 => Some(1),
                    KeyCode::Digit3 => Some(2),
                    KeyCode::Digit4 => Some(3),
                    KeyCode::Digit5 => Some(4),
                    KeyCode::Digit6 => Some(5),
                    KeyCode::Digit7 => Some(6),
                    KeyCode::Digit8 => Some(7),
                    KeyCode::Digit9 => Some(8),
                    KeyCode::Digit0 => Some(9),
                    _ => None,
                };
                match digit.and_then(|i| Method::ALL.get(i)) {
                    Some(&m) if first => {
                        self.controls.method = m;
                        self.controls.settings.aux_edges = None;
                    }
                    Some(_) => {}
                    None => return false,
                }
            }
        }
        self.input.sync_vertical();
        true
    }

    fn reset_camera(&mut self) {
        let mode = self.camera.mode;
        let speed = self.camera.fly_speed;
        self.camera = CameraController::new(&self.initial_camera, &self.scene);
        self.camera.mode = mode;
        self.camera.fly_speed = speed;
    }

    /// One frame: move, draw the scene, blit, panel, present.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let start = Instant::now();
        let dt = self.last_frame_at.map(|t| (start - t).as_secs_f32()).unwrap_or(0.0);
        self.repaint_at = None;

        // Move the camera.
        if let Some(CameraPath::Orbit) = self.camera_path {
            let per_frame = self.frames_limit.map(|n| 360.0 / n as f32).unwrap_or(3.0);
            self.camera.rotate_about_target(per_frame, 0.0);
        }
        if self.camera.mode == CameraMode::Fly && self.input.keys.any() {
            self.camera.fly(self.input.keys, dt);
        }

        // The GPU time of an earlier frame, now and then; by now that frame is done,
        // so the wait is short.
        let due = self.stats.frames.is_multiple_of(GPU_TIME_EVERY)
            || self.last_gpu_read.is_none_or(|t| start - t > Duration::from_millis(500));
        if due && self.drawn {
            if let Some(targets) = &self.targets {
                match targets.gpu_ms(self.renderer.context()) {
                    Ok(Some(ms)) if ms > 0.0 => {
                        self.readout.gpu_ms = Some(ms);
                        self.controls.render_scale.observe(ms as f32, SETTLE_GPU_SAMPLES);
                        self.stats.gpu_ms.0 += ms;
                        self.stats.gpu_ms.1 += 1;
                    }
                    Ok(_) => {}
                    Err(e) => self.readout.status = Some(format!("GPU timer: {e}")),
                }
                self.last_gpu_read = Some(start);
            }
        }

        let (width, height) = (self.config.width, self.config.height);
        let Ok(window_size) = ImageSize::new(width, height) else { return Ok(()) };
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
            match self.renderer.draw(targets, &self.gpu_scene, &self.scene, &camera, c.method, &c.settings) {
                Ok(()) => self.drawn = true,
                Err(e) => self.readout.status = Some(e.to_string()),
            }
        }
        if let Some(e) = self.gpu_errors.lock().ok().and_then(|mut slot| slot.take()) {
            self.readout.status = Some(format!("GPU error: {e}"));
        }

        let acquire = Instant::now();
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Present this one; reconfigure for the next.
                self.window.request_redraw();
                t
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let size = self.window.inner_size();
                self.config.width = size.width.max(1);
                self.config.height = size.height.max(1);
                self.surface.configure(&self.renderer.context().device, &self.config);
                self.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(ViewerError::Surface("acquiring a frame failed validation".into()));
            }
        };

        // Waiting for a free swapchain image is not CPU work.
        let acquire_wait = acquire.elapsed();

        // The panel.
        let raw_input = self.egui_state.take_egui_input(&self.window);
        let mut actions = UiActions::default();
        let mut output = self.egui_ctx.run_pass(raw_input, |ctx| {
            actions = ui::show(ctx, &mut self.controls, &self.readout);
        });
        self.egui_state.handle_platform_output(&self.window, output.platform_output);
        self.repaint_at = output
            .viewport_output
            .values()
            .map(|v| v.repaint_delay)
            .min()
            .filter(|d| *d < Duration::from_secs(1))
            .map(|d| Instant::now() + d);
        let paint_jobs = self.egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen =
            egui_wgpu::ScreenDescriptor { size_in_pixels: [width, height], pixels_per_point: output.pixels_per_point };

        let ctx = self.renderer.context();
        let (device, queue) = (&ctx.device, &ctx.queue);
        // egui checks (in debug builds) that every texture delta is applied.
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                self.egui_renderer.update_texture(device, queue, id, delta);
            }
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("present") });
        let mut commands = self.egui_renderer.update_buffers(device, queue, &mut encoder, &paint_jobs, &screen);
        let last_frame = self.frames_limit.is_some_and(|n| self.stats.frames + 1 >= n);
        let capture =
            last_frame && self.window_capture.is_some() && self.config.usage.contains(wgpu::TextureUsages::COPY_SRC);
        let view = texture.texture.create_view(&Default::default());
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
            self.egui_renderer.render(&mut pass, &paint_jobs, &screen);
        }
        let captured = capture.then(|| WindowCapture::record(self.renderer.context(), &mut encoder, &texture.texture));
        commands.push(encoder.finish());
        let submit = Instant::now();
        queue.submit(commands);
        // On lavapipe the submit waits for the scene pass: GPU work, not CPU.
        let submit_wait = submit.elapsed();
        let cpu_ms = start.elapsed().saturating_sub(acquire_wait + submit_wait).as_secs_f64() * 1e3;
        self.window.pre_present_notify();
        queue.present(texture);
        for id in textures.free.drain() {
            self.egui_renderer.free_texture(&id);
        }
        if let (Some(captured), Some(path)) = (captured, self.window_capture.clone()) {
            let image = captured.read(self.renderer.context(), self.config.format)?;
            write_png(&image, self.scene.attribution.as_deref(), &path)?;
            println!("window capture: {} ({}x{})", path.display(), image.width(), image.height());
            self.window_captured = Some(path);
        }

        // Timings.
        let now = Instant::now();
        self.stats.frames += 1;
        if let Some(last) = self.last_frame_at {
            let frame_ms = (now - last).as_secs_f64() * 1e3;
            if self.busy {
                self.readout.frame_ms = smooth(self.readout.frame_ms, frame_ms as f32);
                if !self.readout.timestamps {
                    self.controls.render_scale.observe(frame_ms as f32, SETTLE_FRAMES);
                }
                if self.stats.frames > WARM_UP_FRAMES {
                    self.stats.frame_ms.0 += frame_ms;
                    self.stats.frame_ms.1 += 1;
                }
            }
        }
        self.readout.cpu_ms = smooth(self.readout.cpu_ms, cpu_ms as f32);
        if self.stats.frames > WARM_UP_FRAMES {
            self.stats.cpu_ms.0 += cpu_ms;
            self.stats.cpu_ms.1 += 1;
        }
        self.last_frame_at = Some(now);
        self.busy = self.animating() || self.input.drag.is_some();

        self.apply(actions);

        if self.frames_limit.is_some_and(|n| self.stats.frames >= n) {
            event_loop.exit();
        }
        Ok(())
    }

    /// Applies what the panel asked for.
    fn apply(&mut self, actions: UiActions) {
        if actions.height_scale_changed {
            match self.scene.set_height_scale(self.controls.height_scale) {
                Ok(()) => self.camera.set_bounds(self.scene.bounds()),
                Err(e) => {
                    self.readout.status = Some(e.to_string());
                    self.controls.height_scale = self.scene.height_scale();
                }
            }
        }
        if actions.camera_changed {
            self.camera.mode = self.controls.camera_mode;
            self.camera.fly_speed = self.controls.fly_speed;
        }
        if actions.reset_camera {
            self.reset_camera();
        }
        if actions.screenshot {
            self.screenshot_to_status(None);
        }
        // Slider values are in range by construction; keep the settings valid anyway.
        if let Err(e) = self.controls.settings.validate() {
            self.readout.status = Some(e.to_string());
            self.controls.settings = Default::default();
        }
        self.controls.camera_mode = self.camera.mode;
        if actions != UiActions::default() {
            self.window.request_redraw();
        }
    }

    /// Takes a screenshot, reporting the outcome in the panel.
    fn screenshot_to_status(&mut self, path: Option<PathBuf>) {
        self.readout.status = Some(match self.screenshot(path) {
            Ok(path) => format!("saved {}", path.display()),
            Err(e) => format!("screenshot failed: {e}"),
        });
        self.window.request_redraw();
    }

    /// Renders the current view at the window's full size and writes it as a PNG:
    /// to `path`, or to a new numbered file in the screenshot folder.
    fn screenshot(&mut self, path: Option<PathBuf>) -> Result<PathBuf, ViewerError> {
        let size = ImageSize::new(self.config.width, self.config.height)?;
        let camera = self.camera.camera();
        let c = &self.controls;
        let frame = self.renderer.render(&self.gpu_scene, &self.scene, &camera, c.method, &c.settings, size)?;
        let path = match path {
            Some(p) => p,
            None => next_free_path(&self.screenshot_dir, &self.scene.name, c.method),
        };
        write_png(&frame.color_image(), self.scene.attribution.as_deref(), &path)?;
        let credit = self.scene.attribution.as_deref().map(|a| format!(" ({a})")).unwrap_or_default();
        println!("screenshot: {} ({}x{}, {}){credit}", path.display(), size.width, size.height, c.method);
        self.screenshots.push(path.clone());
        Ok(path)
    }

    fn report(&self) -> ViewerReport {
        let mean = |(sum, n): (f64, u64)| (n > 0).then(|| sum / n as f64);
        ViewerReport {
            frames: self.stats.frames,
            adapter: self.readout.adapter.clone(),
            surface_format: self.readout.surface_format.clone(),
            mean_frame_ms: mean(self.stats.frame_ms),
            mean_cpu_ms: mean(self.stats.cpu_ms),
            mean_gpu_ms: mean(self.stats.gpu_ms),
            last_render_size: self.readout.internal,
            screenshots: self.screenshots.clone(),
            window_capture: self.window_captured.clone(),
        }
    }
}

/// A copy of a presented frame on its way to the CPU.
struct WindowCapture {
    copy: protrude_gpu::readback::Readback,
    width: u32,
    height: u32,
}

impl WindowCapture {
    /// Records a copy of the surface texture into a new buffer.
    fn record(ctx: &GpuContext, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) -> Self {
        let copy = protrude_gpu::readback::Readback::record(ctx, encoder, texture, 4);
        WindowCapture { copy, width: texture.width(), height: texture.height() }
    }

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

/// Writes a PNG carrying the scene's attribution.
fn write_png(image: &image::RgbaImage, attribution: Option<&str>, path: &Path) -> Result<(), ViewerError> {
    Ok(protrude::frame::save_png_attributed(image, attribution, path)?)
}

/// A non-sRGB 8-bit format if the surface offers one (our colour is stored bytes,
/// and egui prefers a gamma-space target too).
fn pick_format(formats: &[wgpu::TextureFormat]) -> Option<wgpu::TextureFormat> {
    use wgpu::TextureFormat::{Bgra8Unorm, Rgba8Unorm};
    formats.iter().copied().find(|f| matches!(f, Bgra8Unorm | Rgba8Unorm)).or_else(|| formats.first().copied())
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

fn smooth(old: f32, new: f32) -> f32 {
    if old > 0.0 {
        0.8 * old + 0.2 * new
    } else {
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_formats_are_preferred() {
        use wgpu::TextureFormat::*;
        assert_eq!(pick_format(&[Bgra8UnormSrgb, Bgra8Unorm]), Some(Bgra8Unorm));
        assert_eq!(pick_format(&[Rgba8UnormSrgb]), Some(Rgba8UnormSrgb));
        assert_eq!(pick_format(&[]), None);
    }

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
}
