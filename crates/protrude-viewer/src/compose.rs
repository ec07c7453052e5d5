//! From the renderer's frame to what the window shows: the display texture, the
//! frame's size, with the sky painted in where the renderer left a black void, and
//! the running mean of the jittered frames a still view refines with (see
//! `shaders/compose.wgsl`). The blit then stretches the display texture over the
//! window.

use protrude_gpu::{pipelines, shaders, FrameTargets, GpuError};

/// The compose shader's source, before its imports are resolved.
pub const COMPOSE_WGSL: &str = include_str!("shaders/compose.wgsl");

/// The compose shader, its imports (protrude-gpu's `shared/fullscreen.wgsl` and
/// `shared/light.wgsl`, the sky's colours) resolved.
pub fn compose_source() -> Result<String, GpuError> {
    Ok(shaders::resolve_over("compose.wgsl", &[("compose.wgsl", COMPOSE_WGSL)])?)
}
/// The display texture's format: the colour target's stored bytes, averaged.
const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The compose pipeline and the display texture of the current frame size.
pub struct Compose {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    /// The display texture and the bind group of the targets it composes from.
    current: Option<(wgpu::Texture, wgpu::TextureView, wgpu::BindGroup)>,
}

impl Compose {
    /// Builds the pipeline.
    pub fn new(device: &wgpu::Device) -> Result<Self, GpuError> {
        let texture = |binding, sample_type| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("compose"),
            entries: &[
                texture(0, wgpu::TextureSampleType::Float { filterable: false }),
                texture(1, wgpu::TextureSampleType::Uint),
            ],
        });
        let blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Constant,
            dst_factor: wgpu::BlendFactor::OneMinusConstant,
            operation: wgpu::BlendOperation::Add,
        };
        let target = wgpu::ColorTargetState {
            format: DISPLAY_FORMAT,
            blend: Some(wgpu::BlendState { color: blend, alpha: blend }),
            write_mask: wgpu::ColorWrites::ALL,
        };
        let source = compose_source()?;
        let doing = "building the compose pipeline";
        let pipeline = pipelines::fullscreen_pipeline(device, doing, "compose", &source, &[&layout], &[], target)?;
        Ok(Compose { pipeline, layout, current: None })
    }

    /// Composes from new `targets`: a display texture of their size. Returns it, for
    /// the blit to show.
    pub fn set_source(&mut self, device: &wgpu::Device, targets: &FrameTargets) -> &wgpu::Texture {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("display"),
            size: wgpu::Extent3d { width: targets.size.width, height: targets.size.height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DISPLAY_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let color = targets.color.create_view(&Default::default());
        let class = targets.class().create_view(&Default::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("compose"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&color) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&class) },
            ],
        });
        &self.current.insert((texture, view, bind_group)).0
    }

    /// Records the composition of the frame just drawn as the `n`-th sample of the
    /// mean (1: replace what the display texture held).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, n: u32) {
        let Some((_, view, bind_group)) = &self.current else { return };
        let replace = n <= 1;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("compose"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if replace { wgpu::LoadOp::Clear(wgpu::Color::BLACK) } else { wgpu::LoadOp::Load },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let c = 1.0 / n.max(1) as f64;
        pass.set_blend_constant(wgpu::Color { r: c, g: c, b: c, a: c });
        pipelines::draw_fullscreen(&mut pass, &self.pipeline, bind_group);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blit_and_compose_shaders_validate_with_their_imports() {
        for (name, source) in [("blit", crate::blit::blit_source()), ("compose", compose_source())] {
            let module = crate::validated_wgsl(&source.unwrap());
            let entry_points: Vec<&str> = module.entry_points.iter().map(|e| e.name.as_str()).collect();
            assert_eq!(entry_points, ["vs_main", "fs_main"], "{name}");
            let srgb = module.overrides.iter().any(|(_, o)| o.name.as_deref() == Some("SRGB_TARGET"));
            assert_eq!(srgb, name == "blit", "{name}: the SRGB_TARGET override");
        }
    }
}
