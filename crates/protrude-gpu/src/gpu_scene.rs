//! The GPU scene: a [`Scene`]'s heightfield and colour texture uploaded once, with
//! the bind group every method reads.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::uniforms::FrameUniforms;
use protrude::Scene;

/// A scene's textures on the GPU, and the uniform buffer and bind group that go
/// with them. Build it with [`crate::Renderer::upload`].
pub struct GpuScene {
    pub(crate) uniforms: wgpu::Buffer,
    pub(crate) bind_group: wgpu::BindGroup,
    _heightmap: wgpu::Texture,
    _color: wgpu::Texture,
}

impl GpuScene {
    pub(crate) fn new(
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        scene: &Scene,
    ) -> Result<Self, GpuError> {
        let limit = ctx.device.limits().max_texture_dimension_2d;
        let hf = &scene.heightfield;
        let tex = &scene.texture;
        for (what, w, h) in [("heightmap", hf.width(), hf.height()), ("colour texture", tex.width(), tex.height())] {
            if w > limit || h > limit {
                return Err(GpuError::TextureTooLarge { what, width: w, height: h, limit });
            }
        }
        let heightmap = upload(
            ctx,
            "heightmap",
            wgpu::TextureFormat::R32Float,
            hf.width(),
            hf.height(),
            bytemuck::cast_slice(hf.values()),
            4,
        );
        let color = upload(
            ctx,
            "colour texture",
            wgpu::TextureFormat::Rgba8Unorm,
            tex.width(),
            tex.height(),
            bytemuck::cast_slice(tex.texels()),
            4,
        );
        let uniforms = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let hview = heightmap.create_view(&Default::default());
        let cview = color.create_view(&Default::default());
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&hview) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&cview) },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(sampler) },
            ],
        });
        Ok(GpuScene { uniforms, bind_group, _heightmap: heightmap, _color: color })
    }
}

fn upload(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    bytes: &[u8],
    bytes_per_texel: u32,
) -> wgpu::Texture {
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytes,
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(width * bytes_per_texel), rows_per_image: None },
        size,
    );
    texture
}
