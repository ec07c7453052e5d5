//! The GPU scene: a [`Scene`]'s heightfield, colour texture and facade map uploaded
//! once, split into tiles ([`crate::tiles`]), with the bind group every method reads.
//!
//! A [`GpuScene`] is self-sufficient: it holds what rendering needs besides its
//! textures (the base quad, the height scale, the tallest column), so
//! [`crate::Renderer::render`] takes it alone and cannot be handed a mismatched
//! [`Scene`]. The resources it builds lazily (the `distance` method's field) are
//! keyed by what they were built from; the `mesh` method's triangles, also built
//! lazily, depend on nothing that can change after upload ([`crate::mesh`]).

use crate::context::GpuContext;
use crate::culling::Aabb;
use crate::distance_field::DistanceField;
use crate::error::GpuError;
use crate::mesh::{GpuMesh, MeshStats};
use crate::mips::{box_chain, level_size, COLOR_MIP_LEVELS};
use crate::models::GpuModels;
use crate::pyramid;
use crate::tiles::{TileGrid, TileLimits, Tiling};
use crate::uniforms::{FrameUniforms, SceneTiles};
use protrude::facade::facade_atlas;
use protrude::{BaseQuad, Heightfield, Scene};
use std::sync::{Arc, Mutex};

/// A scene's textures on the GPU, the uniform buffer and bind group that go with
/// them, and the scene's geometry. Build it with [`crate::Renderer::upload`].
pub struct GpuScene {
    pub(crate) uniforms: wgpu::Buffer,
    /// The bind group every method but `distance` uses (with a 1x1x1 placeholder
    /// distance texture).
    bind_group: wgpu::BindGroup,
    /// The bind group with the real distance texture, built the first time the
    /// `distance` method draws this scene (it costs CPU time and memory that no
    /// other method needs), and rebuilt when what it was built from changes.
    distance_bind_group: Mutex<Option<(DistanceKey, wgpu::BindGroup)>>,
    /// The column surface as triangles, built the first time the `mesh` method draws
    /// this scene (like the distance field, a cost no other method needs).
    mesh: Mutex<Option<Arc<GpuMesh>>>,
    views: Views,
    grids: SceneGrids,
    base: BaseQuad,
    height_scale: f32,
    /// The heightfield, kept on the CPU for the distance field and the mesh (the
    /// resources built after upload from the scene's contents).
    heightfield: Heightfield,
    /// Each ground tile's tallest column, heightmap units, by layer: the tiles' boxes
    /// for culling ([`crate::culling`]).
    tile_tops: Vec<f32>,
    /// The scene's models, drawn with every method (`None`: the scene has none).
    models: Option<GpuModels>,
}

/// What a distance field depends on besides the heightfield uploaded with the scene:
/// its metric is in world units, and it wraps when the textures repeat.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct DistanceKey {
    height_scale_bits: u32,
    periodic: bool,
}

/// How each tiled texture is split.
struct SceneGrids {
    height: TileGrid,
    color: TileGrid,
    facade: TileGrid,
}

/// Texels of apron around each colour layer: the bilinear filter's reach at the
/// coarsest mip level, `2^(COLOR_MIP_LEVELS - 1)` texels of level 0, so that every
/// level is seamless at tile borders (see [`crate::tiles`] and [`crate::mips`]). Keep
/// in sync with `COLOR_APRON` in `shaders/common.wgsl`.
pub(crate) const COLOR_APRON: u32 = 1 << (crate::mips::COLOR_MIP_LEVELS - 1);

/// The facade atlas's mip levels, level 0 included: down to one texel a panel, so no
/// level's texel straddles two panels (the panels are `FACADE_PANEL_TEXELS`, a power
/// of two, square, at multiples of their side).
pub(crate) const FACADE_MIP_LEVELS: u32 = protrude::facade::FACADE_PANEL_TEXELS.trailing_zeros() + 1;

/// The scene's textures, as bound.
struct Views {
    /// The heightmap and its pyramid's atlas, kept to read them back
    /// ([`GpuScene::read_height_level`]).
    heightmap_texture: wgpu::Texture,
    pyramid_texture: wgpu::Texture,
    heightmap: wgpu::TextureView,
    pyramid: wgpu::TextureView,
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
        let color_tile = (t / COLOR_APRON).max(1) * COLOR_APRON;
        let grids = SceneGrids {
            height: TileGrid::plan_pow2("heightmap", [hf.width(), hf.height()], t, limits)?,
            // Colour tiles a multiple of the apron wide, so the mip levels of every
            // layer line up with those of one big texture (crate::mips).
            color: TileGrid::plan("colour texture", [tex.width(), tex.height()], color_tile, COLOR_APRON, limits)?,
            facade: TileGrid::plan("facade map", [map.width(), map.height()], t, 0, limits)?,
        };
        // A scene too large for the GPU's memory is an error to report, not a panic.
        let out_of_memory = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let heightmap = upload_tiles(ctx, "heightmap", wgpu::TextureFormat::R32Float, &grids.height, hf.values());
        let pyramid = upload_pyramid(ctx, &grids.height, hf.values());
        let color = upload_mipped_tiles(ctx, "colour texture", &grids.color, tex.texels(), COLOR_MIP_LEVELS);
        let facade_map = upload_tiles(ctx, "facade map", wgpu::TextureFormat::Rgba8Unorm, &grids.facade, map.texels());
        let atlas = facade_atlas();
        let facade =
            upload_mipped(ctx, "facade atlas", [atlas.width(), atlas.height()], atlas.texels(), FACADE_MIP_LEVELS);
        let uniforms = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let tiles = SceneTiles {
            height: grids.height.layout(),
            color: grids.color.layout(),
            facade: grids.facade.layout(),
            height_levels: pyramid::level_count(grids.height.tile[0]),
            _pad: [0; 3],
        };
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
            heightmap_texture: heightmap,
            pyramid: pyramid.create_view(&array),
            pyramid_texture: pyramid,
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
        let tile_tops = tile_tops(&grids.height, hf);
        let models = GpuModels::upload(ctx, scene.models())?;
        Ok(GpuScene {
            tile_tops,
            models,
            uniforms,
            bind_group,
            distance_bind_group: Mutex::new(None),
            mesh: Mutex::new(None),
            views,
            grids,
            base: scene.base,
            height_scale: scene.height_scale(),
            heightfield: scene.heightfield.clone(),
        })
    }

    /// The scene's models on the GPU, if it has any.
    pub(crate) fn models(&self) -> Option<&GpuModels> {
        self.models.as_ref()
    }

    /// Ground tile `layer`'s volume in world space: its part of the base quad, from
    /// height 0 to its tallest column.
    pub fn tile_volume(&self, layer: u32) -> Aabb {
        let grid = &self.grids.height;
        let (start, end) = grid.texel_range(layer);
        let [w, h] = grid.size.map(|v| v as f32);
        let (lo, hi) = (self.base.min, self.base.max);
        // u runs with +x, v with -y.
        let x = |t: u32| lo.x + (hi.x - lo.x) * (t as f32 / w);
        let y = |t: u32| hi.y - (hi.y - lo.y) * (t as f32 / h);
        Aabb {
            min: glam::Vec3::new(x(start[0]), y(end[1]), 0.0),
            max: glam::Vec3::new(x(end[0]), y(start[1]), self.tile_tops[layer as usize] * self.height_scale),
        }
    }

    /// The base polygon the textures lie on.
    pub fn base(&self) -> BaseQuad {
        self.base
    }

    /// World height of a heightfield value of 1.
    pub fn height_scale(&self) -> f32 {
        self.height_scale
    }

    /// Changes the height scale, with the checks of [`Scene::set_height_scale`]; the
    /// textures stay (heights are stored in heightmap units), resources built in world
    /// units are rebuilt when next needed.
    pub fn set_height_scale(&mut self, s: f32) -> Result<(), GpuError> {
        protrude::scene::check_height_scale(&self.base, s)?;
        self.height_scale = s;
        Ok(())
    }

    /// The largest heightfield value.
    pub fn max_value(&self) -> f32 {
        self.heightfield.max_value()
    }

    /// The axis-aligned box that holds all of the volume: `(min, max)`, as
    /// [`Scene::bounds`].
    pub fn bounds(&self) -> (glam::Vec3, glam::Vec3) {
        (self.base.min.extend(0.0), self.base.max.extend(self.max_value() * self.height_scale))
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

    /// The bytes the scene's tiled textures hold on the GPU (heightmap with its
    /// pyramid, colour texture and facade map, layers padded to whole tiles, aprons
    /// included).
    pub fn tiled_texture_bytes(&self) -> u64 {
        layer_bytes(&self.grids.height, 4)
            + self.pyramid_bytes()
            + mipped_layer_bytes(&self.grids.color, 4, COLOR_MIP_LEVELS)
            + layer_bytes(&self.grids.facade, 4)
    }

    /// The bytes of the heightmap's level 0 on the GPU (its layers padded to whole
    /// tiles).
    pub fn heightmap_bytes(&self) -> u64 {
        layer_bytes(&self.grids.height, 4)
    }

    /// The bytes the maximum pyramid adds to the heightmap (its atlas, levels 1 and
    /// up, [`crate::pyramid`]): 3/16 of [`GpuScene::heightmap_bytes`].
    pub fn pyramid_bytes(&self) -> u64 {
        let [w, h] = pyramid::AtlasLayout { side: self.grids.height.tile[0] }.layer_size();
        u64::from(self.grids.height.tile_count()) * u64::from(w) * u64::from(h) * 2
    }

    /// Reads level `level` of ground tile `layer`'s maximum pyramid back from the GPU
    /// ([`crate::pyramid`]): the tile's heights at level 0 (every texel flat), the
    /// maxima stored above (rounded up) and their flat flags, `tile >> level` cells
    /// square, row-major. For tests and tools.
    pub fn read_height_level(&self, ctx: &GpuContext, layer: u32, level: u32) -> Result<Vec<(f32, bool)>, GpuError> {
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("pyramid") });
        if level == 0 {
            let rb =
                crate::readback::Readback::record_level(ctx, &mut encoder, &self.views.heightmap_texture, 0, layer, 4);
            ctx.queue.submit([encoder.finish()]);
            return Ok(bytemuck::cast_slice::<u8, f32>(&rb.read(ctx)?).iter().map(|&h| (h, true)).collect());
        }
        let layout = pyramid::AtlasLayout { side: self.grids.height.tile[0] };
        let rb = crate::readback::Readback::record_level(ctx, &mut encoder, &self.views.pyramid_texture, 0, layer, 2);
        ctx.queue.submit([encoder.finish()]);
        let texels: Vec<u16> = bytemuck::cast_slice(&rb.read(ctx)?).to_vec();
        let ([w, _], [ox, oy], n) = (layout.layer_size(), layout.origin(level), layout.side >> level);
        let at = |i: u32, j: u32| pyramid::PyramidCell::decode(texels[((oy + j) * w + ox + i) as usize]);
        Ok((0..n).flat_map(|j| (0..n).map(move |i| (i, j))).map(|(i, j)| at(i, j)).collect())
    }

    /// The traversal cap of `protruded-exact` for this scene: a ray crosses at most a
    /// tile's width plus its height of texels at the finest level, and each crossing
    /// costs at most a climb and a descent per level; four times that is never reached
    /// by a correct walk (the tests require it) and still ends a runaway one.
    pub fn iteration_cap(&self) -> u32 {
        let side = self.grids.height.tile[0];
        4 * (2 * side + 2) * pyramid::level_count(side)
    }

    /// Builds the `mesh` method's triangles if they are not built yet (the method's
    /// first draw does it otherwise), and says what they hold and cost. A scene whose
    /// mesh would exceed [`crate::mesh::MESH_BYTE_BUDGET`], or the device's largest
    /// buffer in a tile, is an error saying so.
    pub fn build_mesh(&self, ctx: &GpuContext) -> Result<MeshStats, GpuError> {
        Ok(self.mesh(ctx)?.stats())
    }

    /// What the `mesh` method's triangles hold and what building them cost, once they
    /// are built (`None` before).
    pub fn mesh_stats(&self) -> Option<MeshStats> {
        self.mesh.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(|m| m.stats())
    }

    /// The triangles of each ground tile's chunk of the `mesh` method's triangles, by
    /// layer, once they are built (`None` before).
    pub fn mesh_chunk_triangles(&self) -> Option<Vec<u64>> {
        self.mesh.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(|m| m.chunk_triangles())
    }

    /// The mesh, built on first use.
    pub(crate) fn mesh(&self, ctx: &GpuContext) -> Result<Arc<GpuMesh>, GpuError> {
        let mut cache = self.mesh.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(mesh) = &*cache {
            return Ok(mesh.clone());
        }
        let mesh = Arc::new(GpuMesh::build(ctx, &self.heightfield, &self.grids.height)?);
        *cache = Some(mesh.clone());
        Ok(mesh)
    }

    /// The bind group for `method` with `settings`.
    pub(crate) fn bind_group_for(
        &self,
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        method: protrude::Method,
        settings: &protrude::RenderSettings,
    ) -> wgpu::BindGroup {
        if method != protrude::Method::Distance {
            return self.bind_group.clone();
        }
        let key = DistanceKey { height_scale_bits: self.height_scale.to_bits(), periodic: settings.repeat_textures };
        let mut cache = self.distance_bind_group.lock().unwrap_or_else(|p| p.into_inner());
        match &*cache {
            Some((k, group)) if *k == key => group.clone(),
            _ => {
                let field = DistanceField::build(&self.heightfield, self.base.size(), self.height_scale, key.periodic);
                let field = upload_distance(ctx, &field);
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
            wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::TextureView(&views.pyramid) },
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

/// The largest height in each ground tile, by layer.
fn tile_tops(grid: &TileGrid, hf: &Heightfield) -> Vec<f32> {
    (0..grid.tile_count())
        .map(|layer| {
            let (start, end) = grid.texel_range(layer);
            (start[1]..end[1])
                .flat_map(|y| (start[0]..end[0]).map(move |x| (x, y)))
                .map(|(x, y)| hf.at(x, y))
                .fold(0.0, f32::max)
        })
        .collect()
}

/// The bytes of a tiled texture's layers with `levels` mip levels.
fn mipped_layer_bytes(grid: &TileGrid, texel: u64, levels: u32) -> u64 {
    let [w, h] = grid.layer_size();
    let per_layer: u64 = (0..levels).map(|l| level_size(w, h, l)).map(|[w, h]| u64::from(w) * u64::from(h)).sum();
    u64::from(grid.tile_count()) * per_layer * texel
}

/// The bytes of a tiled texture's layers.
fn layer_bytes(grid: &TileGrid, texel: u64) -> u64 {
    let [w, h] = grid.layer_size();
    u64::from(grid.tile_count()) * u64::from(w) * u64::from(h) * texel
}

/// Uploads the heightmap's maximum pyramid: one R16Uint atlas layer per ground tile
/// ([`pyramid`]).
fn upload_pyramid(ctx: &GpuContext, grid: &TileGrid, heights: &[f32]) -> wgpu::Texture {
    let layer_size = pyramid::AtlasLayout { side: grid.tile[0] }.layer_size();
    upload_layers(ctx, "height pyramid", wgpu::TextureFormat::R16Uint, layer_size, grid.tile_count(), |layer| {
        pyramid::tile_atlas(grid, heights, layer)
    })
}

/// Uploads a tiled texture: one layer of a 2D array texture per tile of `grid`, each
/// with its apron.
fn upload_tiles<T: bytemuck::Pod>(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    grid: &TileGrid,
    texels: &[T],
) -> wgpu::Texture {
    upload_layers(ctx, label, format, grid.layer_size(), grid.tile_count(), |layer| grid.layer_texels(texels, layer))
}

/// Uploads an RGBA8 tiled texture with `levels` mip levels, each layer's built from
/// the layer, apron included ([`crate::mips`]).
fn upload_mipped_tiles(
    ctx: &GpuContext,
    label: &str,
    grid: &TileGrid,
    texels: &[[u8; 4]],
    levels: u32,
) -> wgpu::Texture {
    let [width, height] = grid.layer_size();
    let layers = grid.tile_count();
    let allocated = if ctx.backend() == wgpu::Backend::Gl { gl_array_layers(layers, width, height) } else { layers };
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: allocated };
    let texture = create_texture(ctx, label, wgpu::TextureFormat::Rgba8Unorm, wgpu::TextureDimension::D2, size, levels);
    for layer in 0..layers {
        write_mip_chain(ctx, &texture, layer, &grid.layer_texels(texels, layer), [width, height], levels);
    }
    texture
}

/// Uploads an RGBA8 2D texture with `levels` box-filtered mip levels ([`crate::mips`]).
fn upload_mipped(ctx: &GpuContext, label: &str, size: [u32; 2], texels: &[[u8; 4]], levels: u32) -> wgpu::Texture {
    let extent = wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 };
    let texture =
        create_texture(ctx, label, wgpu::TextureFormat::Rgba8Unorm, wgpu::TextureDimension::D2, extent, levels);
    write_mip_chain(ctx, &texture, 0, texels, size, levels);
    texture
}

/// Writes the RGBA8 image `level0` (`size` texels) into layer `layer` of `texture`, and
/// below it its `levels - 1` box-filtered levels ([`crate::mips::box_chain`]).
fn write_mip_chain(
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

/// Creates a 2D array texture of `layers` layers of `layer_size` texels (more on GL,
/// see [`gl_array_layers`]) and writes layer `i` with `texels_of(i)`, one layer at a
/// time so no copy of the whole texture is ever made.
fn upload_layers<T: bytemuck::Pod>(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    layer_size: [u32; 2],
    layers: u32,
    texels_of: impl Fn(u32) -> Vec<T>,
) -> wgpu::Texture {
    let [width, height] = layer_size;
    let allocated = if ctx.backend() == wgpu::Backend::Gl { gl_array_layers(layers, width, height) } else { layers };
    let size = wgpu::Extent3d { width, height, depth_or_array_layers: allocated };
    let texture = create_texture(ctx, label, format, wgpu::TextureDimension::D2, size, 1);
    let one = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    for layer in 0..layers {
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
    let texture = create_texture(ctx, label, format, dimension, size, 1);
    write(ctx, &texture, wgpu::Origin3d::ZERO, bytes, size, bytes_per_texel, 0);
    texture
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
