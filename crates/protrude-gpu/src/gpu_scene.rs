//! The GPU scene: a [`Scene`]'s heightfield and colour texture uploaded once, with
//! the bind group every method reads.

use crate::context::GpuContext;
use crate::distance_field::DistanceField;
use crate::error::GpuError;
use crate::uniforms::FrameUniforms;
use protrude::scenes::facade::facade_atlas;
use protrude::Scene;
use std::sync::Mutex;

/// A scene's textures on the GPU, and the uniform buffer and bind group that go
/// with them. Build it with [`crate::Renderer::upload`].
pub struct GpuScene {
    pub(crate) uniforms: wgpu::Buffer,
    /// The bind group every method but `distance` uses (with a 1x1x1 placeholder
    /// distance texture).
    pub(crate) bind_group: wgpu::BindGroup,
    /// The bind group with the real distance texture, built the first time the
    /// `distance` method draws this scene (it costs CPU time and memory that no
    /// other method needs), and rebuilt when the height scale changes (the field's
    /// metric is in world units). Keyed by the height scale's bits.
    distance_bind_group: Mutex<Option<(u32, wgpu::BindGroup)>>,
    views: Views,
}

/// The scene's textures, as bound.
struct Views {
    heightmap: wgpu::TextureView,
    color: wgpu::TextureView,
    facade: wgpu::TextureView,
    facade_map: wgpu::TextureView,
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
        let atlas = facade_atlas();
        let facade = upload(
            ctx,
            "facade atlas",
            wgpu::TextureFormat::Rgba8Unorm,
            atlas.width(),
            atlas.height(),
            bytemuck::cast_slice(atlas.texels()),
            4,
        );
        // The per-texel facade style and storey height; a 1x1 "none" where the scene has
        // no map (the shader then uses the settings' tile size and style 0).
        let none = protrude::ColorTexture::new(1, 1, vec![[0, 0, 0, 0]]).expect("a 1x1 texture");
        let map = scene.facade_map.as_ref().unwrap_or(&none);
        let facade_map = upload(
            ctx,
            "facade map",
            wgpu::TextureFormat::Rgba8Unorm,
            map.width(),
            map.height(),
            bytemuck::cast_slice(map.texels()),
            4,
        );
        let uniforms = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let placeholder = upload_distance(ctx, &DistanceField { dims: [1, 1, 1], texels: vec![0] });
        let views = Views {
            heightmap: heightmap.create_view(&Default::default()),
            color: color.create_view(&Default::default()),
            facade: facade.create_view(&Default::default()),
            facade_map: facade_map.create_view(&Default::default()),
        };
        let bind_group = bind_group(ctx, layout, sampler, &uniforms, &views, &placeholder);
        Ok(GpuScene { uniforms, bind_group, distance_bind_group: Mutex::new(None), views })
    }

    /// The bind group for `method`.
    pub(crate) fn bind_group_for(
        &self,
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        scene: &Scene,
        method: protrude::Method,
    ) -> wgpu::BindGroup {
        if method != protrude::Method::Distance {
            return self.bind_group.clone();
        }
        let key = scene.height_scale().to_bits();
        let mut cache = self.distance_bind_group.lock().unwrap_or_else(|p| p.into_inner());
        match &*cache {
            Some((k, group)) if *k == key => group.clone(),
            _ => {
                let field = upload_distance(ctx, &DistanceField::build(scene));
                let group = bind_group(ctx, layout, sampler, &self.uniforms, &self.views, &field);
                *cache = Some((key, group.clone()));
                group
            }
        }
    }
}

fn bind_group(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    sampler: &wgpu::Sampler,
    uniforms: &wgpu::Buffer,
    views: &Views,
    distance: &wgpu::TextureView,
) -> wgpu::BindGroup {
    ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("scene"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&views.heightmap) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&views.color) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(sampler) },
            wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(distance) },
            wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&views.facade) },
            wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&views.facade_map) },
        ],
    })
}

/// Uploads a distance field as an R8Unorm 3D texture.
fn upload_distance(ctx: &GpuContext, field: &DistanceField) -> wgpu::TextureView {
    let [width, height, depth] = field.dims;
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: depth };
    let format = wgpu::TextureFormat::R8Unorm;
    upload_texture(ctx, "distance field", format, wgpu::TextureDimension::D3, size, &field.texels, 1)
        .create_view(&Default::default())
}

/// Uploads a 2D texture of tightly packed texels.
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
    upload_texture(ctx, label, format, wgpu::TextureDimension::D2, size, bytes, bytes_per_texel)
}

/// Creates a sampled texture and writes tightly packed texels into it.
fn upload_texture(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    dimension: wgpu::TextureDimension,
    size: wgpu::Extent3d,
    bytes: &[u8],
    bytes_per_texel: u32,
) -> wgpu::Texture {
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension,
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
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.width * bytes_per_texel),
            rows_per_image: Some(size.height),
        },
        size,
    );
    texture
}
