//! The platform side of the viewer: the winit event loop, the window, its wgpu
//! surface (configured at start, on resizes and when it goes out of date), and the
//! error for a missing display.
//!
//! What is drawn and how input is answered is the app's, behind the small
//! [`WindowApp`] trait: this module knows no scene, camera or panel. (The split
//! follows wgpu's `examples/src/framework.rs`: the framework owns the loop and the
//! surface, an example implements a trait.) Data flows one way: the platform hands
//! the app its GPU context once, then events and the surface to draw into.

use crate::error::ViewerError;
use protrude::ImageSize;
use protrude_gpu::{AdapterPreference, Backend, GpuContext};
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{DeviceEvent, DeviceId, ElementState, StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, OwnedDisplayHandle};
use winit::window::{Window, WindowId};

/// The window to open.
pub(crate) struct WindowSpec {
    /// Its title.
    pub title: String,
    /// Its inner size in physical pixels.
    pub size: ImageSize,
    /// The graphics API.
    pub backend: Backend,
    /// Whether to ask for a surface that can be copied from (for a window capture).
    pub copyable: bool,
}

/// Whether the app wants the event loop to go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Flow {
    /// Keep running.
    Continue,
    /// Close the window and return.
    Exit,
}

/// When the app wants its next frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NextFrame {
    /// Straight away: something moves.
    Now,
    /// At this time, unless input asks for one sooner.
    At(Instant),
    /// Only on input.
    OnInput,
}

/// What the platform asks of the app it runs.
pub(crate) trait WindowApp {
    /// Answers a window event other than a redraw. The platform then does its own
    /// part: a resize reconfigures the surface, a close request ends the loop.
    fn event(&mut self, surface: &Surface, event: &WindowEvent) -> Flow;
    /// An X11 wheel button (4 to 7) went down (`pressed`) or up, as the X server's
    /// raw events say; they come before the window's own events for that button.
    /// (winit reports both the press and the release of such a button as a wheel
    /// step; this tells them apart.)
    fn wheel_button(&mut self, pressed: bool);
    /// Draws and presents one frame.
    fn redraw(&mut self, surface: &mut Surface) -> Result<Flow, ViewerError>;
    /// When the next frame is wanted.
    fn next_frame(&self) -> NextFrame;
}

/// The app and the surface it draws into, once the window is open.
pub(crate) struct Opened<A> {
    // Field order is drop order: the app's GPU objects before the surface, which
    // goes before the window it presents to.
    /// The app.
    pub app: A,
    /// Its window and surface.
    pub surface: Surface,
}

/// Opens a window as `spec` says, builds the app in it with `make`, and runs the
/// event loop until the app exits or the window is closed. Returns the app and its
/// surface (`None` if the window never opened), or the first error.
pub(crate) fn run<A: WindowApp>(
    spec: WindowSpec,
    make: impl FnOnce(GpuContext, &Surface) -> Result<A, ViewerError> + 'static,
) -> Result<Option<Opened<A>>, ViewerError> {
    check_display()?;
    let event_loop = event_loop()?;
    let x11 = is_x11(&event_loop);
    if x11 {
        // The raw button events that tell a wheel button's press from its release,
        // whether or not the window has the focus (winit's default is only while it
        // has): a notch over the unfocused window is still one step.
        event_loop.listen_device_events(winit::event_loop::DeviceEvents::Always);
    }
    let mut runner = Runner {
        start: Some((spec, Box::new(make))),
        display: event_loop.owned_display_handle(),
        x11,
        opened: None,
        error: None,
    };
    event_loop.run_app(&mut runner).map_err(|e| ViewerError::Window(e.to_string()))?;
    match runner.error {
        Some(e) => Err(e),
        None => Ok(runner.opened),
    }
}

/// Whether the event loop talks to an X11 server (not Wayland, not another platform).
fn is_x11(event_loop: &EventLoop<()>) -> bool {
    #[cfg(any(target_os = "linux", target_os = "freebsd", target_os = "netbsd", target_os = "openbsd"))]
    {
        use winit::platform::x11::EventLoopExtX11;
        event_loop.is_x11()
    }
    #[cfg(not(any(target_os = "linux", target_os = "freebsd", target_os = "netbsd", target_os = "openbsd")))]
    {
        let _ = event_loop;
        false
    }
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

/// The event loop; a display that cannot be reached is [`ViewerError::NoDisplay`].
fn event_loop() -> Result<EventLoop<()>, ViewerError> {
    let mut builder = EventLoop::builder();
    #[cfg(any(target_os = "linux", target_os = "freebsd", target_os = "netbsd", target_os = "openbsd"))]
    {
        // The viewer may be started from any thread (a test harness runs tests on
        // worker threads); on these platforms that is safe.
        use winit::platform::x11::EventLoopBuilderExtX11;
        builder.with_any_thread(true);
    }
    builder.build().map_err(|e| match e {
        winit::error::EventLoopError::Os(os) => ViewerError::NoDisplay(without_source_path(&os.to_string())),
        other => ViewerError::Window(without_source_path(&other.to_string())),
    })
}

/// A winit message without the source location winit puts in front of an OS
/// error ("os error at src/platform_impl/linux/x11/mod.rs:123: ..."): users need
/// the reason, not winit's file name.
fn without_source_path(message: &str) -> String {
    let mut out = message.to_owned();
    while let Some(start) = out.find("os error at ") {
        let rest = &out[start + "os error at ".len()..];
        // The location ends at the first ": " after ".rs:LINE".
        match rest.find(".rs:").and_then(|i| rest[i..].find(": ").map(|j| i + j + 2)) {
            Some(end) => out = format!("{}{}", &out[..start], &rest[end..]),
            None => break,
        }
    }
    out
}

/// Builds the app once its window is open.
type MakeApp<A> = Box<dyn FnOnce(GpuContext, &Surface) -> Result<A, ViewerError>>;

/// The event loop's handler: opens the window when the loop starts, passes events
/// to the app, and keeps frames coming as the app asks.
struct Runner<A> {
    /// What to open, until it is opened.
    start: Option<(WindowSpec, MakeApp<A>)>,
    display: OwnedDisplayHandle,
    /// Whether the display is X11's, whose raw wheel-button events the app is told of.
    x11: bool,
    opened: Option<Opened<A>>,
    error: Option<ViewerError>,
}

impl<A> Runner<A> {
    /// Ends the loop on an error or when the app asks.
    fn follow(&mut self, event_loop: &ActiveEventLoop, flow: Result<Flow, ViewerError>) {
        match flow {
            Ok(Flow::Continue) => {}
            Ok(Flow::Exit) => event_loop.exit(),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }
}

impl<A: WindowApp> ApplicationHandler for Runner<A> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some((spec, make)) = self.start.take() else { return };
        let opened = Surface::open(event_loop, &spec, self.display.clone())
            .and_then(|(surface, ctx)| Ok(Opened { app: make(ctx, &surface)?, surface }));
        match opened {
            Ok(opened) => {
                opened.surface.request_redraw();
                self.opened = Some(opened);
            }
            Err(e) => self.follow(event_loop, Err(e)),
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(opened)) = (cause, &self.opened) {
            opened.surface.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(Opened { app, surface }) = &mut self.opened else { return };
        let flow = match event {
            WindowEvent::RedrawRequested => app.redraw(surface),
            event => {
                let flow = app.event(surface, &event);
                match event {
                    WindowEvent::CloseRequested => event_loop.exit(),
                    WindowEvent::Resized(size) => surface.resize(size),
                    _ => {}
                }
                Ok(flow)
            }
        };
        self.follow(event_loop, flow);
    }

    fn device_event(&mut self, _event_loop: &ActiveEventLoop, _id: DeviceId, event: DeviceEvent) {
        let Some(Opened { app, .. }) = &mut self.opened else { return };
        // X11's buttons 4 to 7 are the wheel's (elsewhere the numbers mean other buttons).
        if let (true, DeviceEvent::Button { button: 4..=7, state }) = (self.x11, event) {
            app.wheel_button(state == ElementState::Pressed);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(opened) = &self.opened else { return };
        let control = match opened.app.next_frame() {
            NextFrame::Now => {
                opened.surface.request_redraw();
                ControlFlow::Wait
            }
            NextFrame::At(at) => ControlFlow::WaitUntil(at),
            NextFrame::OnInput => ControlFlow::Wait,
        };
        event_loop.set_control_flow(control);
    }
}

/// The window and the wgpu surface that presents to it.
pub(crate) struct Surface {
    // Field order is drop order: the surface before the window it presents to.
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The device the surface is configured for (a handle to the app's).
    device: wgpu::Device,
    /// The instance and backend it was made with, for a new device after a loss.
    instance: wgpu::Instance,
    backend: Backend,
    window: Arc<Window>,
    /// When the window was created: the clock of the viewer's trace, so that its times
    /// (the first frame, the first complete one) count from the window opening.
    pub(crate) opened_at: Instant,
}

impl Surface {
    /// Opens the window, a GPU context that can present to it, and configures the
    /// surface: a non-sRGB format where there is one, vsync, and copies allowed
    /// where `spec` asks and the surface can (else a note is printed).
    fn open(
        event_loop: &ActiveEventLoop,
        spec: &WindowSpec,
        display: OwnedDisplayHandle,
    ) -> Result<(Surface, GpuContext), ViewerError> {
        let attributes = Window::default_attributes()
            .with_title(spec.title.as_str())
            .with_inner_size(PhysicalSize::new(spec.size.width, spec.size.height));
        let opened_at = Instant::now();
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewerError::Window(without_source_path(&e.to_string())))?,
        );

        let backend = spec.backend;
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
        if spec.copyable {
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
        Ok((Surface { surface, config, device: ctx.device.clone(), instance, backend, window, opened_at }, ctx))
    }

    /// A new GPU context for this surface once the old device is lost (a driver
    /// reset, the GPU removed): a fresh adapter and device from the same instance,
    /// with the surface configured for it as before.
    pub fn new_device(&mut self) -> Result<GpuContext, ViewerError> {
        let ctx = pollster::block_on(GpuContext::for_instance(
            &self.instance,
            self.backend,
            AdapterPreference::HighPerformance,
            Some(&self.surface),
        ))?;
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.surface.configure(&ctx.device, &self.config);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(ViewerError::Surface(format!("configuring it for the new device: {e}")));
        }
        self.device = ctx.device.clone();
        Ok(ctx)
    }

    /// The window.
    pub fn window(&self) -> &Window {
        &self.window
    }

    /// Asks for a frame to be drawn.
    pub fn request_redraw(&self) {
        self.window.request_redraw();
    }

    /// The format frames are presented in.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.config.format
    }

    /// The surface's width and height in pixels (each at least 1).
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Whether frames can be copied from (for a window capture).
    pub fn copyable(&self) -> bool {
        self.config.usage.contains(wgpu::TextureUsages::COPY_SRC)
    }

    /// Follows a resize of the window (a minimised, zero-sized one keeps the old
    /// size) and asks for a frame.
    fn resize(&mut self, size: PhysicalSize<u32>) {
        if size.width > 0 && size.height > 0 {
            self.configure(size.width, size.height);
        }
        self.window.request_redraw();
    }

    fn configure(&mut self, width: u32, height: u32) {
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
    }

    /// The next frame to draw into, or `None` where there is none to be had now
    /// (another frame is asked for; an out-of-date surface is reconfigured first).
    pub fn acquire(&mut self) -> Result<Option<wgpu::SurfaceTexture>, ViewerError> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => Ok(Some(t)),
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Present this one; reconfigure for the next.
                self.window.request_redraw();
                Ok(Some(t))
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                self.window.request_redraw();
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let size = self.window.inner_size();
                self.configure(size.width.max(1), size.height.max(1));
                self.window.request_redraw();
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                Err(ViewerError::Surface("acquiring a frame failed validation".into()))
            }
        }
    }

    /// Shows a frame drawn into (its commands already submitted on `queue`).
    pub fn present(&self, queue: &wgpu::Queue, frame: wgpu::SurfaceTexture) {
        self.window.pre_present_notify();
        queue.present(frame);
    }
}

/// A non-sRGB 8-bit format if the surface offers one (our colour is stored bytes,
/// and egui prefers a gamma-space target too).
fn pick_format(formats: &[wgpu::TextureFormat]) -> Option<wgpu::TextureFormat> {
    use wgpu::TextureFormat::{Bgra8Unorm, Rgba8Unorm};
    formats.iter().copied().find(|f| matches!(f, Bgra8Unorm | Rgba8Unorm)).or_else(|| formats.first().copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winit_source_paths_are_left_out_of_messages() {
        let m = "os error at /root/.cargo/registry/src/index/winit-0.30.13/src/platform_impl/linux/x11/mod.rs:805: \
                 failed to open display \":4711\"";
        assert_eq!(without_source_path(m), "failed to open display \":4711\"");
        assert_eq!(without_source_path("no display"), "no display");
    }

    #[test]
    fn unorm_formats_are_preferred() {
        use wgpu::TextureFormat::*;
        assert_eq!(pick_format(&[Bgra8UnormSrgb, Bgra8Unorm]), Some(Bgra8Unorm));
        assert_eq!(pick_format(&[Rgba8UnormSrgb]), Some(Rgba8UnormSrgb));
        assert_eq!(pick_format(&[]), None);
    }
}
