//! The frame contract: the render targets every pipeline writes and the readback reads,
//! defined once. Their order is the fragment outputs' `@location` order
//! (`shaders/shared/targets.wgsl`); their formats, bytes per pixel, labels and clear
//! values are [`TARGETS`]'s. [`FrameTargets`] allocates them for one frame size and
//! reads a drawn frame back as a [`Frame`]; the pipelines ([`crate::pipelines`]) and
//! the web page's layout (`protrude-web`) take their formats from here.

use crate::bindings::SceneBindings;
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::readback::Readback;
use crate::timer::Timer;
use protrude::{Frame, ImageSize, PixelClass};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// One colour target of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// Its texture's label.
    pub label: &'static str,
    /// Its format.
    pub format: wgpu::TextureFormat,
    /// Bytes of one pixel, as read back.
    pub bytes_per_pixel: u32,
    /// What a frame's pass clears it to: the background's value.
    pub clear: wgpu::Color,
}

/// The colour target's format. Unorm, not sRGB: colours are compared with the CPU
/// tracer's, which samples the texture's stored values unconverted.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The class target's format: one [`PixelClass`] value per pixel.
pub const CLASS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Uint;
/// The hit target's format: the bits of world xyz and distance from the eye as four
/// f32 (integer, because 32-bit float targets are not renderable on GL).
pub const HIT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The fetch-count target's format: texture reads made by each pixel.
pub const FETCH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The iteration-count target's format: search iterations made by each pixel.
pub const ITERATION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The depth buffer's format; methods write the depth of the point they show, reverse
/// depth (see [`protrude::Camera`]): cleared to [`DEPTH_CLEAR`] (infinitely far),
/// greater is nearer.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The depth a frame's pass clears to: 0, infinitely far in reverse depth.
pub const DEPTH_CLEAR: f32 = 0.0;

/// The bit of the class target that marks a lit frame's pixel as out of the sun (in a
/// shadow, or on a face turned away from it): the lit/shadow state the truth's is
/// compared with, at no extra target. Keep in sync with `SHADOW_BIT` in
/// `shaders/shared/common.wgsl`.
pub const SHADOW_BIT: u8 = 0x80;

/// The colour target (`@location(0)`): the colour of what each pixel shows.
pub const COLOR: usize = 0;
/// The class target (`@location(1)`): [`PixelClass`] values, with [`SHADOW_BIT`].
pub const CLASS: usize = 1;
/// The hit target (`@location(2)`): the world point each pixel shows.
pub const HIT: usize = 2;
/// The fetch-count target (`@location(3)`).
pub const FETCHES: usize = 3;
/// The iteration-count target (`@location(4)`).
pub const ITERATIONS: usize = 4;

/// The colour targets in `@location` order.
pub const TARGETS: [Target; 5] = [
    Target { label: "colour", format: COLOR_FORMAT, bytes_per_pixel: 4, clear: wgpu::Color::BLACK },
    Target { label: "class", format: CLASS_FORMAT, bytes_per_pixel: 1, clear: wgpu::Color::TRANSPARENT },
    Target { label: "hit", format: HIT_FORMAT, bytes_per_pixel: 16, clear: wgpu::Color::TRANSPARENT },
    Target { label: "fetches", format: FETCH_FORMAT, bytes_per_pixel: 4, clear: wgpu::Color::TRANSPARENT },
    Target { label: "iterations", format: ITERATION_FORMAT, bytes_per_pixel: 4, clear: wgpu::Color::TRANSPARENT },
];

/// The pipelines' colour target states, in `@location` order: no blending, each
/// target written where `writes(index)` says so.
pub fn color_target_states(writes: impl Fn(usize) -> bool) -> [Option<wgpu::ColorTargetState>; 5] {
    std::array::from_fn(|i| {
        let write_mask = if writes(i) { wgpu::ColorWrites::ALL } else { wgpu::ColorWrites::empty() };
        Some(wgpu::ColorTargetState { format: TARGETS[i].format, blend: None, write_mask })
    })
}

/// Which of a frame's passes a pass is ([`FrameTargets::begin_pass_part`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassPart {
    /// The frame's only pass.
    Whole,
    /// The first of two: clears the targets, starts the timer.
    First,
    /// The last of two: draws over the first's, stops the timer.
    Last,
    /// The render pass after the beams' compute pass ([`crate::beams`]), which started
    /// the timer: clears the targets, stops the timer.
    AfterBeams,
}

/// The render targets of one frame size, on the GPU; reuse them frame after frame.
pub struct FrameTargets {
    /// Their size.
    pub size: ImageSize,
    /// The colour target ([`COLOR_FORMAT`]); sampleable, so a viewer can show it.
    pub color: wgpu::Texture,
    /// The other targets, [`CLASS`] to [`ITERATIONS`] (index `i - 1`).
    others: [wgpu::Texture; 4],
    /// One view per colour target, in `@location` order.
    views: [wgpu::TextureView; 5],
    depth: wgpu::TextureView,
    timer: Option<Timer>,
    /// A copy of the hit target made between a frame's two passes (`hybrid`: what the
    /// mesh pass left, for the walk to read), allocated on first use.
    mesh_hits: OnceLock<(wgpu::Texture, wgpu::TextureView)>,
    /// The beams pass's starts, one a block ([`crate::beams`]), and the bind groups of
    /// the pass that writes them and of the pixels that read them, made on first use.
    beam_starts: OnceLock<(wgpu::Buffer, [wgpu::BindGroup; 2])>,
    /// Whether the last frame drawn into them was lit (it then has a sky and shadow
    /// bits to read back).
    lit: AtomicBool,
}

impl FrameTargets {
    /// Targets of `size` on `ctx`, with a pass timer where timestamps exist.
    pub fn new(ctx: &GpuContext, size: ImageSize) -> Self {
        let device = &ctx.device;
        let extent = wgpu::Extent3d { width: size.width, height: size.height, depth_or_array_layers: 1 };
        let target = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
        };
        let color = target(TARGETS[COLOR].label, TARGETS[COLOR].format);
        let others: [wgpu::Texture; 4] = std::array::from_fn(|i| target(TARGETS[i + 1].label, TARGETS[i + 1].format));
        let depth = target("depth", DEPTH_FORMAT);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let views = std::array::from_fn(|i| if i == COLOR { view(&color) } else { view(&others[i - 1]) });
        let timer = ctx.timestamps.then(|| Timer::new(device));
        FrameTargets {
            size,
            depth: view(&depth),
            color,
            others,
            views,
            timer,
            mesh_hits: OnceLock::new(),
            beam_starts: OnceLock::new(),
            lit: Default::default(),
        }
    }

    /// The per-pixel class target ([`CLASS_FORMAT`], `PixelClass` values); sampleable,
    /// so a viewer can tell the background from the scene.
    pub fn class(&self) -> &wgpu::Texture {
        &self.others[CLASS - 1]
    }

    /// Target `index` (one of [`COLOR`] .. [`ITERATIONS`]).
    fn texture(&self, index: usize) -> &wgpu::Texture {
        if index == COLOR {
            &self.color
        } else {
            &self.others[index - 1]
        }
    }

    /// The GPU time of the last frame drawn into these targets, in milliseconds,
    /// where the adapter has timestamp queries. Waits for the GPU.
    pub fn gpu_ms(&self, ctx: &GpuContext) -> Result<Option<f64>, GpuError> {
        self.timer.as_ref().map(|t| t.read_ms(ctx)).transpose()
    }

    /// Begins one of a frame's passes into these targets, timed where timestamps exist
    /// (`lit` is remembered for the readback): the only one, or the first, clears each
    /// to its [`Target::clear`] and the depth to [`DEPTH_CLEAR`]; the first starts the
    /// frame's timer, the last loads what the first left and stops it (see [`PassPart`]).
    pub(crate) fn begin_pass_part<'e>(
        &'e self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        lit: bool,
        part: PassPart,
    ) -> wgpu::RenderPass<'e> {
        self.lit.store(lit, Ordering::Relaxed);
        let first = part != PassPart::Last;
        let attachments: [Option<wgpu::RenderPassColorAttachment>; 5] = std::array::from_fn(|i| {
            let load = if first { wgpu::LoadOp::Clear(TARGETS[i].clear) } else { wgpu::LoadOp::Load };
            Some(wgpu::RenderPassColorAttachment {
                view: &self.views[i],
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
            })
        });
        let timestamp_writes = self.timer.as_ref().map(|t| {
            let mut w = t.writes();
            if part == PassPart::First {
                w.end_of_pass_write_index = None;
            }
            if matches!(part, PassPart::Last | PassPart::AfterBeams) {
                w.beginning_of_pass_write_index = None;
            }
            w
        });
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: if first { wgpu::LoadOp::Clear(DEPTH_CLEAR) } else { wgpu::LoadOp::Load },
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// Records a copy of the hit target as the passes so far left it, and returns a
    /// view of the copy (`hybrid`'s walk reads where the mesh pass met each pixel's
    /// ray). A colour copy: GL has no depth-texture copies.
    pub(crate) fn copy_hits(&self, ctx: &GpuContext, encoder: &mut wgpu::CommandEncoder) -> &wgpu::TextureView {
        let (texture, view) = self.mesh_hits.get_or_init(|| {
            let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("mesh hits"),
                size: self.others[HIT - 1].size(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: HIT_FORMAT,
                usage: wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            (texture, view)
        });
        encoder.copy_texture_to_texture(self.others[HIT - 1].as_image_copy(), texture.as_image_copy(), texture.size());
        view
    }

    /// The bind groups of the buffer the beams pass writes each block's start to
    /// ([`crate::beams`]): the pass's (writing) and the pixels' after it (reading).
    pub(crate) fn beam_groups(&self, ctx: &GpuContext, bindings: &SceneBindings) -> &[wgpu::BindGroup; 2] {
        &self
            .beam_starts
            .get_or_init(|| {
                let buffer = crate::beams::starts_buffer(&ctx.device, self.size);
                let groups = bindings.beams_groups(&ctx.device, &buffer);
                (buffer, groups)
            })
            .1
    }

    /// The timestamp the beams pass writes at its start, opening the frame's timer.
    pub(crate) fn beams_timestamps(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.timer.as_ref().map(Timer::compute_start)
    }

    /// Records the pass timer's resolve, after the pass.
    pub(crate) fn resolve_timer(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(t) = &self.timer {
            t.resolve(encoder);
        }
    }

    /// Reads the frame drawn into these targets back: colour, classes, hit points,
    /// fetch and iteration counts, and the GPU time.
    pub fn read(&self, ctx: &GpuContext) -> Result<Frame, GpuError> {
        let size = self.size;
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        let copies: Vec<Readback> = (0..TARGETS.len())
            .map(|i| Readback::record(ctx, &mut encoder, self.texture(i), TARGETS[i].bytes_per_pixel))
            .collect();
        ctx.queue.submit([encoder.finish()]);
        let bytes = copies.into_iter().map(|rb| rb.read(ctx)).collect::<Result<Vec<_>, _>>()?;
        let (color_bytes, class_bytes) = (&bytes[COLOR], &bytes[CLASS]);

        let mut frame = Frame::background(size);
        frame.gpu_ms = self.gpu_ms(ctx)?;
        let lit = self.lit.load(Ordering::Relaxed);
        if lit {
            frame.shadow = vec![false; size.pixels()];
        }
        let hits: &[[f32; 4]] = bytemuck::cast_slice(&bytes[HIT]);
        frame.fetches = bytemuck::cast_slice::<u8, u32>(&bytes[FETCHES]).to_vec();
        frame.iterations = bytemuck::cast_slice::<u8, u32>(&bytes[ITERATIONS]).to_vec();
        for i in 0..size.pixels() {
            let c = PixelClass::from_u8(class_bytes[i] & !SHADOW_BIT);
            frame.class[i] = c;
            if lit {
                // The sky, or the lit surface, and whether it is out of the sun.
                frame.color[i] = [color_bytes[4 * i], color_bytes[4 * i + 1], color_bytes[4 * i + 2], 255];
                frame.shadow[i] = class_bytes[i] & SHADOW_BIT != 0;
            }
            if c != PixelClass::Background {
                frame.color[i] = [color_bytes[4 * i], color_bytes[4 * i + 1], color_bytes[4 * i + 2], 255];
                frame.hit[i] = hits[i];
            }
        }
        Ok(frame)
    }
}
