//! Showing the scene's colour target in the window: one fullscreen triangle that
//! samples it (bilinearly, so a reduced render scale is stretched smoothly).

use protrude_gpu::{pipelines, shaders, GpuError};

/// The blit shader's source, before its imports are resolved.
pub const BLIT_WGSL: &str = include_str!("shaders/blit.wgsl");

/// The blit shader, its imports (protrude-gpu's `shared/fullscreen.wgsl`) resolved.
pub fn blit_source() -> Result<String, GpuError> {
    Ok(shaders::resolve_over("blit.wgsl", &[("blit.wgsl", BLIT_WGSL)])?)
}

/// The blit pipeline for one surface format, and the bind group of the target it
/// currently shows.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    bind_group: Option<wgpu::BindGroup>,
}

impl Blit {
    /// Builds the pipeline for drawing into `format`. An sRGB format gets the
    /// shader's decoding, so stored colour bytes reach the screen unchanged.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self, GpuError> {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let srgb = [("SRGB_TARGET", if format.is_srgb() { 1.0 } else { 0.0 })];
        let target = wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL };
        let source = blit_source()?;
        let pipeline = pipelines::fullscreen_pipeline(
            device,
            "building the blit pipeline",
            "blit",
            &source,
            &[&layout],
            &srgb,
            target,
        )?;
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Ok(Blit { pipeline, layout, sampler, bind_group: None })
    }

    /// Points the blit at a (new) colour target.
    pub fn set_source(&mut self, device: &wgpu::Device, color: &wgpu::Texture) {
        let view = color.create_view(&Default::default());
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        }));
    }

    /// Draws the source over the whole pass; nothing if no source was set.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(bind_group) = &self.bind_group {
            pipelines::draw_fullscreen(pass, &self.pipeline, bind_group);
        }
    }
}
