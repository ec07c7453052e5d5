//! The GPU scene: a [`Scene`]'s heightfield, colour texture and facade map uploaded
//! once, split into tiles ([`crate::tiles`]), with the bind group every method reads.

use crate::context::GpuContext;
use crate::distance_field::DistanceField;
use crate::error::GpuError;
use crate::tiles::{TileGrid, TileLimits, Tiling};
use crate::uniforms::{FrameUniforms, SceneTiles};
use protrude::facade::facade_atlas;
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
    grids: SceneGrids,
}

/// How each tiled texture is split.
struct SceneGrids {
    height: TileGrid,
    color: TileGrid,
    facade: TileGrid,
}

/// Texels of apron around each colour layer: the bilinear filter's reach (see
/// [`crate::tiles`]). Keep in sync with `COLOR_APRON` in `shaders/common.wgsl`.
const COLOR_APRON: u32 = 1;

/// The scene's textures, as bound.
struct Views {
    heightmap: wgpu::TextureView,
    color: wgpu::TextureView,
    facade: wgpu::TextureView,
    facade_map: wgpu::TextureView,
    tiles: wgpu::Buffer,
}

impl GpuScene {
    pub(crate) fn new(
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        scene: &Scene,
        tiling: Tiling,
    ) -> Result<Self, GpuError> {
        let limits = TileLimits::of(&ctx.device.limits());
        let hf = &scene.heightfield;
        let tex = &scene.texture;
        // The per-texel facade style and storey height; a 1x1 "none" where the scene has
        // no map (the shader then uses the settings' tile size and style 0).
        let none = protrude::ColorTexture::new(1, 1, vec![[0, 0, 0, 0]]).expect("a 1x1 texture");
        let map = scene.facade_map.as_ref().unwrap_or(&none);
        let t = tiling.tile_texels;
        let grids = SceneGrids {
            height: TileGrid::plan("heightmap", [hf.width(), hf.height()], t, 0, limits)?,
            color: TileGrid::plan("colour texture", [tex.width(), tex.height()], t, COLOR_APRON, limits)?,
            facade: TileGrid::plan("facade map", [map.width(), map.height()], t, 0, limits)?,
        };
        // A scene too large for the GPU's memory is an error to report, not a panic.
        let out_of_memory = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let heightmap = upload_tiles(ctx, "heightmap", wgpu::TextureFormat::R32Float, &grids.height, hf.values());
        let color = upload_tiles(ctx, "colour texture", wgpu::TextureFormat::Rgba8Unorm, &grids.color, tex.texels());
        let facade_map = upload_tiles(ctx, "facade map", wgpu::TextureFormat::Rgba8Unorm, &grids.facade, map.texels());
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
        let uniforms = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let tiles =
            SceneTiles { height: grids.height.layout(), color: grids.color.layout(), facade: grids.facade.layout() };
        let tiles_buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene tiles"),
            size: std::mem::size_of::<SceneTiles>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue.write_buffer(&tiles_buffer, 0, bytemuck::bytes_of(&tiles));
        let placeholder = upload_distance(ctx, &DistanceField { dims: [1, 1, 1], texels: vec![0] });
        let array =
            wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() };
        let views = Views {
            heightmap: heightmap.create_view(&array),
            color: color.create_view(&array),
            facade: facade.create_view(&Default::default()),
            facade_map: facade_map.create_view(&array),
            tiles: tiles_buffer,
        };
        let bind_group = bind_group(ctx, layout, sampler, &uniforms, &views, &placeholder);
        let failed = |e: wgpu::Error| GpuError::Wgpu { doing: "uploading the scene", message: e.to_string() };
        if let Some(e) = pollster::block_on(invalid.pop()) {
            return Err(failed(e));
        }
        if let Some(e) = pollster::block_on(out_of_memory.pop()) {
            return Err(failed(e));
        }
        Ok(GpuScene { uniforms, bind_group, distance_bind_group: Mutex::new(None), views, grids })
    }

    /// The ground's tiles: the heightmap's grid, one base polygon per tile.
    pub fn ground_tiles(&self) -> &TileGrid {
        &self.grids.height
    }

    /// The colour texture's tile grid.
    pub fn color_tiles(&self) -> &TileGrid {
        &self.grids.color
    }

    /// The facade map's tile grid (one 1x1 tile where the scene has no map).
    pub fn facade_tiles(&self) -> &TileGrid {
        &self.grids.facade
    }

    /// The bytes the scene's tiled textures hold on the GPU (heightmap, colour
    /// texture and facade map, layers padded to whole tiles, aprons included).
    pub fn tiled_texture_bytes(&self) -> u64 {
        let bytes = |grid: &TileGrid, texel: u64| {
            let [w, h] = grid.layer_size();
            u64::from(grid.tile_count()) * u64::from(w) * u64::from(h) * texel
        };
        bytes(&self.grids.height, 4) + bytes(&self.grids.color, 4) + bytes(&self.grids.facade, 4)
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
            wgpu::BindGroupEntry { binding: 7, resource: views.tiles.as_entire_binding() },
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

/// Uploads a tiled texture: one layer of a 2D array texture per tile of `grid`, each
/// with its apron, written layer by layer so no copy of the whole texture is made.
fn upload_tiles<T: bytemuck::Pod>(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    grid: &TileGrid,
    texels: &[T],
) -> wgpu::Texture {
    let [width, height] = grid.layer_size();
    let layers = grid.tile_count();
    // GL makes a one-layer 2D texture a plain 2D texture, which cannot be bound as an
    // array; give it a second (unused) layer there.
    let min_layers = if ctx.backend() == wgpu::Backend::Gl { 2 } else { 1 };
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: layers.max(min_layers) };
    let texture = create_texture(ctx, label, format, wgpu::TextureDimension::D2, size);
    let bytes_per_texel = std::mem::size_of::<T>() as u32;
    for layer in 0..layers {
        let data = grid.layer_texels(texels, layer);
        let one = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        write(
            ctx,
            &texture,
            wgpu::Origin3d { x: 0, y: 0, z: layer },
            bytemuck::cast_slice(&data),
            one,
            bytes_per_texel,
        );
    }
    texture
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
    let texture = create_texture(ctx, label, format, dimension, size);
    write(ctx, &texture, wgpu::Origin3d::ZERO, bytes, size, bytes_per_texel);
    texture
}

/// Creates a texture the shaders sample and the queue writes.
fn create_texture(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    dimension: wgpu::TextureDimension,
    size: wgpu::Extent3d,
) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Writes tightly packed texels into `size` texels of `texture` from `origin`.
fn write(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    origin: wgpu::Origin3d,
    bytes: &[u8],
    size: wgpu::Extent3d,
    bytes_per_texel: u32,
) {
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo { texture, mip_level: 0, origin, aspect: wgpu::TextureAspect::All },
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.width * bytes_per_texel),
            rows_per_image: Some(size.height),
        },
        size,
    );
}
