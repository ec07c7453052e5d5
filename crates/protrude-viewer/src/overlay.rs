//! egui's plumbing: its context, the winit state that turns window events into
//! egui input, and the wgpu renderer that paints what egui drew. What the panel
//! shows is [`crate::ui`]'s; this module runs a pass of it and paints the result over
//! the frame.
//!
//! A frame goes [`Overlay::run`] (the UI pass), [`Overlay::upload`] (textures and
//! buffers, before the render pass), [`Overlay::paint`] (inside it), then, once the
//! frame is presented, [`Overlay::finish`] (textures egui no longer needs).

use crate::ui;
use std::time::{Duration, Instant};
use winit::event::WindowEvent;
use winit::window::Window;

/// Repaints egui asks for further ahead than this are not waited for.
const MAX_REPAINT_DELAY: Duration = Duration::from_secs(1);

/// egui's context, input state and renderer.
pub(crate) struct Overlay {
    // Field order is drop order, as before the split: the renderer (GPU objects)
    // first.
    renderer: egui_wgpu::Renderer,
    state: egui_winit::State,
    ctx: egui::Context,
}

/// One UI pass's output, on its way to the screen.
pub(crate) struct Painted {
    jobs: Vec<egui::ClippedPrimitive>,
    screen: egui_wgpu::ScreenDescriptor,
    textures: egui::TexturesDelta,
    /// When egui wants the next repaint, if it asked for one within a second.
    pub repaint_at: Option<Instant>,
}

impl Overlay {
    /// An overlay for `window`, painting into `format` on `device`, with the
    /// panel's fonts.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, window: &Window) -> Self {
        let renderer = egui_wgpu::Renderer::new(device, format, Default::default());
        let max_texture_side = device.limits().max_texture_dimension_2d as usize;
        let ctx = egui::Context::default();
        ui::install_fonts(&ctx);
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(max_texture_side),
        );
        Overlay { renderer, state, ctx }
    }

    /// Passes a window event to egui.
    pub fn on_window_event(&mut self, window: &Window, event: &WindowEvent) -> egui_winit::EventResponse {
        self.state.on_window_event(window, event)
    }

    /// Whether egui is taking keyboard input (a text field has focus).
    pub fn wants_keyboard(&self) -> bool {
        self.ctx.egui_wants_keyboard_input()
    }

    /// Whether egui is using the pointer (a drag on a slider, say).
    pub fn wants_pointer(&self) -> bool {
        self.ctx.egui_wants_pointer_input()
    }

    /// Whether the pointer is over an egui area.
    pub fn pointer_over(&self) -> bool {
        self.ctx.is_pointer_over_egui()
    }

    /// Runs one UI pass of `show` for `window`, whose surface is `size` pixels.
    pub fn run(&mut self, window: &Window, size: [u32; 2], show: impl FnMut(&egui::Context)) -> Painted {
        let raw_input = self.state.take_egui_input(window);
        let mut output = self.ctx.run_pass(raw_input, show);
        self.state.handle_platform_output(window, output.platform_output);
        let repaint_at = output
            .viewport_output
            .values()
            .map(|v| v.repaint_delay)
            .min()
            .filter(|d| *d < MAX_REPAINT_DELAY)
            .map(|d| Instant::now() + d);
        let jobs = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: size, pixels_per_point: output.pixels_per_point };
        // egui checks (in debug builds) that every texture delta is applied.
        let textures = std::mem::take(&mut output.textures_delta);
        Painted { jobs, screen, textures, repaint_at }
    }

    /// Uploads a pass's new textures, then its buffers through `encoder`; returns
    /// command buffers to submit before `encoder`'s.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        painted: &mut Painted,
    ) -> Vec<wgpu::CommandBuffer> {
        for (id, deltas) in painted.textures.set.drain() {
            for delta in &deltas {
                self.renderer.update_texture(device, queue, id, delta);
            }
        }
        self.renderer.update_buffers(device, queue, encoder, &painted.jobs, &painted.screen)
    }

    /// Paints an uploaded pass into `pass`.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'static>, painted: &Painted) {
        self.renderer.render(pass, &painted.jobs, &painted.screen);
    }

    /// Frees the textures the pass let go of, once its frame is presented.
    pub fn finish(&mut self, mut painted: Painted) {
        for id in painted.textures.free.drain() {
            self.renderer.free_texture(&id);
        }
    }
}
