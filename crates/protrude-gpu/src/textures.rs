//! Texture uploads: the textures of an [`UploadPlan`](crate::upload_plan::UploadPlan)
//! created and written, one layer at a time (no copy of a whole tiled texture is ever
//! made), mip chains built on the CPU ([`crate::mips`]).

use crate::context::GpuContext;
use crate::distance_field::DistanceField;
use crate::mips::{box_chain, level_size};
use crate::pyramid;
use crate::tiles::TileGrid;
use crate::upload_plan::{TexturePlan, DISTANCE_FORMAT};

/// Uploads a distance field as a 3D texture ([`DISTANCE_FORMAT`]).
pub(crate) fn upload_distance(ctx: &GpuContext, field: &DistanceField) -> wgpu::TextureView {
    let [width, height, depth] = field.dims;
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: depth };
    let texture = create_texture(ctx, "distance field", DISTANCE_FORMAT, wgpu::TextureDimension::D3, size, 1);
    write(ctx, &texture, wgpu::Origin3d::ZERO, &field.texels, size, 1, 0);
    texture.create_view(&Default::default())
}

/// Uploads the heightmap (`plan`): one layer per ground tile of `grid`, its heights
/// with its maximum pyramid beside them ([`pyramid::tile_layer`]).
pub(crate) fn upload_heightmap(
    ctx: &GpuContext,
    plan: &TexturePlan,
    grid: &TileGrid,
    heights: &[f32],
) -> wgpu::Texture {
    upload_layers(ctx, plan, |layer| pyramid::tile_layer(grid, heights, layer))
}

/// Uploads a tiled texture (`plan`): one layer of a 2D array texture per tile of
/// `grid`, each with its apron.
pub(crate) fn upload_tiles<T: bytemuck::Pod>(
    ctx: &GpuContext,
    plan: &TexturePlan,
    grid: &TileGrid,
    texels: &[T],
) -> wgpu::Texture {
    upload_layers(ctx, plan, |layer| grid.layer_texels(texels, layer))
}

/// Uploads an RGBA8 tiled texture (`plan`, with its mip levels), each layer's levels
/// built from the layer, apron included ([`crate::mips`]).
pub(crate) fn upload_mipped_tiles(
    ctx: &GpuContext,
    plan: &TexturePlan,
    grid: &TileGrid,
    texels: &[[u8; 4]],
) -> wgpu::Texture {
    let texture = create_layers(ctx, plan);
    for layer in 0..plan.layers {
        write_mip_chain(ctx, &texture, layer, &grid.layer_texels(texels, layer), plan.layer_size, plan.mip_levels);
    }
    texture
}

/// Uploads an RGBA8 2D texture (`plan`) with its box-filtered mip levels
/// ([`crate::mips`]).
pub(crate) fn upload_mipped(ctx: &GpuContext, plan: &TexturePlan, texels: &[[u8; 4]]) -> wgpu::Texture {
    let [width, height] = plan.layer_size;
    let extent = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    let texture = create_texture(ctx, plan.label, plan.format, wgpu::TextureDimension::D2, extent, plan.mip_levels);
    write_mip_chain(ctx, &texture, 0, texels, plan.layer_size, plan.mip_levels);
    texture
}

/// Creates the textures of `plan` with nothing written yet: a streamed tileset's layers,
/// filled as tiles arrive ([`crate::stream`]).
pub(crate) fn create_empty(ctx: &GpuContext, plan: &TexturePlan) -> wgpu::Texture {
    create_layers(ctx, plan)
}

/// Writes layer `layer` of `texture` (level 0, `size` texels) with tightly packed `texels`.
pub(crate) fn write_layer<T: bytemuck::Pod>(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    layer: u32,
    texels: &[T],
    size: [u32; 2],
) {
    let extent = wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 };
    let origin = wgpu::Origin3d { x: 0, y: 0, z: layer };
    write(ctx, texture, origin, bytemuck::cast_slice(texels), extent, std::mem::size_of::<T>() as u32, 0);
}

/// Writes the RGBA8 image `level0` (`size` texels) into layer `layer` of `texture`, and
/// below it its `levels - 1` box-filtered levels ([`crate::mips::box_chain`]).
pub(crate) fn write_mip_chain(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    layer: u32,
    level0: &[[u8; 4]],
    size: [u32; 2],
    levels: u32,
) {
    let [width, height] = size;
    let origin = wgpu::Origin3d { x: 0, y: 0, z: layer };
    let put = |level: u32, data: &[[u8; 4]]| {
        let [w, h] = level_size(width, height, level);
        let extent = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        write(ctx, texture, origin, bytemuck::cast_slice(data), extent, 4, level);
    };
    put(0, level0);
    for (level, data) in (1..).zip(box_chain(level0, width, height, levels)) {
        put(level, &data);
    }
}

/// Writes a mip chain built already (`chain[0]` level 0, `size` texels) into layer
/// `layer` of `texture`.
pub(crate) fn write_chain(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    layer: u32,
    chain: &[Vec<[u8; 4]>],
    size: [u32; 2],
) {
    let origin = wgpu::Origin3d { x: 0, y: 0, z: layer };
    for (level, data) in (0..).zip(chain) {
        let [w, h] = level_size(size[0], size[1], level);
        let extent = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        write(ctx, texture, origin, bytemuck::cast_slice(data), extent, 4, level);
    }
}

/// Creates the 2D array texture of `plan` (more layers on GL, see
/// [`gl_array_layers`]).
fn create_layers(ctx: &GpuContext, plan: &TexturePlan) -> wgpu::Texture {
    let [width, height] = plan.layer_size;
    let layers = plan.layers;
    let allocated = if ctx.backend() == wgpu::Backend::Gl { gl_array_layers(layers, width, height) } else { layers };
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: allocated };
    create_texture(ctx, plan.label, plan.format, wgpu::TextureDimension::D2, size, plan.mip_levels)
}

/// Creates the 2D array texture of `plan` (one mip level) and writes layer `i` with
/// `texels_of(i)`, one layer at a time so no copy of the whole texture is ever made.
fn upload_layers<T: bytemuck::Pod>(
    ctx: &GpuContext,
    plan: &TexturePlan,
    texels_of: impl Fn(u32) -> Vec<T>,
) -> wgpu::Texture {
    let texture = create_layers(ctx, plan);
    let [width, height] = plan.layer_size;
    let one = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    for layer in 0..plan.layers {
        let data = texels_of(layer);
        let origin = wgpu::Origin3d { x: 0, y: 0, z: layer };
        write(ctx, &texture, origin, bytemuck::cast_slice(&data), one, std::mem::size_of::<T>() as u32, 0);
    }
    texture
}

/// The layers to allocate on GL for an array texture of `layers` layers of
/// `width` x `height`, so that wgpu's GL backend makes it a `TEXTURE_2D_ARRAY`.
///
/// GL textures have a fixed target, and wgpu-hal infers it from the descriptor alone:
/// one layer becomes a plain `TEXTURE_2D`, and a square texture whose layer count is
/// a multiple of 6 a cube map (array), neither of which can be bound as a 2D array.
/// Extra layers are allocated, never written and never read.
pub(crate) fn gl_array_layers(layers: u32, width: u32, height: u32) -> u32 {
    let mut n = layers.max(2);
    if width == height && n.is_multiple_of(6) {
        n += 1;
    }
    n
}

/// Creates a texture of `mip_levels` levels the shaders sample and the queue writes.
fn create_texture(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    dimension: wgpu::TextureDimension,
    size: wgpu::Extent3d,
    mip_levels: u32,
) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: mip_levels,
        sample_count: 1,
        dimension,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Writes tightly packed texels into `size` texels of level `mip_level` of `texture`
/// from `origin`.
fn write(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    origin: wgpu::Origin3d,
    bytes: &[u8],
    size: wgpu::Extent3d,
    bytes_per_texel: u32,
    mip_level: u32,
) {
    ctx.queue.write_texture(
        wgpu::TexelCopyTextureInfo { texture, mip_level, origin, aspect: wgpu::TextureAspect::All },
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.width * bytes_per_texel),
            rows_per_image: Some(size.height),
        },
        size,
    );
}

#[cfg(test)]
mod tests {
    use super::gl_array_layers;

    #[test]
    fn gl_array_textures_never_look_like_plain_or_cube_textures() {
        for layers in 1..=200 {
            for (w, h) in [(512, 512), (512, 256), (66, 66)] {
                let n = gl_array_layers(layers, w, h);
                assert!(n >= layers && n >= 2, "{layers} -> {n}");
                assert!(!(w == h && n.is_multiple_of(6)), "{layers} layers of {w}x{h} -> {n}, cube-compatible");
                assert!(n <= layers + 1 || layers == 1, "{layers} -> {n}");
            }
        }
        assert_eq!(gl_array_layers(12, 512, 256), 12, "non-square layers are never cube maps");
    }
}
