//! The GPU scene: a [`Scene`]'s heightfield, colour texture and facade map uploaded
//! once, split into tiles ([`crate::tiles`]), with the bind group every method reads.
//!
//! A [`GpuScene`] is self-sufficient: it holds what rendering needs besides its
//! textures (the base quad, the height scale, the tallest column), so
//! [`crate::Renderer::render`] takes it alone and cannot be handed a mismatched
//! [`Scene`]. The resources it builds lazily (the `distance` method's field) are
//! keyed by what they were built from; the `mesh` method's triangles, also built
//! lazily, depend on nothing that can change after upload ([`crate::mesh`]).

use crate::bindings::{BoundResources, SceneBindings};
use crate::context::GpuContext;
use crate::culling::Aabb;
use crate::distance_field::DistanceField;
use crate::error::GpuError;
use crate::mesh::{GpuMesh, MeshStats};
use crate::models::GpuModels;
use crate::pyramid;
use crate::textures::{
    create_empty, upload_distance, upload_heightmap, upload_mipped, upload_mipped_tiles, upload_tiles, write_chain,
    write_layer,
};
use crate::tile_shapes::TileShapes;
use crate::tiles::{TileGrid, TileLimits, Tiling};
use crate::uniforms::{FrameUniforms, SceneTiles, UniformScene};
use crate::upload_plan::{facade_map_of, StreamShape, UploadPlan};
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
    views: TextureViews,
    /// How the textures were split and uploaded, and the ground's tile table (each
    /// tile's tallest column: the tiles' boxes for culling, [`crate::culling`]).
    plan: UploadPlan,
    base: BaseQuad,
    height_scale: f32,
    /// The heightfield, kept on the CPU for the distance field and the mesh (the
    /// resources built after upload from the scene's contents); `None` for a streamed
    /// tileset, which no memory holds whole.
    heightfield: Option<Heightfield>,
    /// The largest heightfield value.
    max_value: f32,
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

/// The scene's textures, as bound.
struct TextureViews {
    /// The heightmap with its pyramid, kept to read it back
    /// ([`GpuScene::read_height_level`]).
    heightmap_texture: wgpu::Texture,
    heightmap: wgpu::TextureView,
    color: wgpu::TextureView,
    facade: wgpu::TextureView,
    facade_map: wgpu::TextureView,
    tiles: wgpu::Buffer,
    /// The tile table of a streamed tileset (1x1, never read, for a scene uploaded
    /// whole), and its texture, written each streamed frame.
    tile_table_texture: wgpu::Texture,
    tile_table: wgpu::TextureView,
    /// The textures a streamed tileset's tiles are written into.
    color_texture: wgpu::Texture,
    facade_map_texture: wgpu::Texture,
}

impl GpuScene {
    pub(crate) fn new(
        ctx: &GpuContext,
        bindings: &SceneBindings,
        scene: &Scene,
        tiling: Tiling,
    ) -> Result<Self, GpuError> {
        let plan = UploadPlan::new(scene, tiling, TileLimits::of(&ctx.device.limits()))?;
        let hf = &scene.heightfield;
        let map = facade_map_of(scene);
        // A scene too large for the GPU's memory is an error to report, not a panic.
        let out_of_memory = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let heightmap = upload_heightmap(ctx, &plan.heightmap(), &plan.height, hf.values());
        let color = upload_mipped_tiles(ctx, &plan.color_texture(), &plan.color, scene.texture.texels());
        let facade_map = upload_tiles(ctx, &plan.facade_map(), &plan.facade, map.texels());
        let facade = upload_mipped(ctx, &plan.facade_atlas(), facade_atlas().texels());
        let table = create_table(ctx, [1, 1]);
        let textures = Uploaded { heightmap, color, facade, facade_map, table };
        let heightfield = Some(scene.heightfield.clone());
        let max_value = hf.max_value();
        let parts = Parts { plan, base: scene.base, height_scale: scene.height_scale(), heightfield, max_value };
        let mut gpu_scene = Self::assemble(ctx, bindings, textures, parts);
        check_upload(invalid, out_of_memory)?;
        gpu_scene.models = GpuModels::upload(ctx, scene.models())?;
        Ok(gpu_scene)
    }

    /// The GPU scene of a streamed tileset (`shape`, on `base` with `height_scale`):
    /// its ground textures `shape.slots` layers deep, nothing in them yet, and a tile
    /// table of one texel per level-0 tile ([`crate::stream`] fills both).
    pub(crate) fn streamed(
        ctx: &GpuContext,
        bindings: &SceneBindings,
        base: BaseQuad,
        height_scale: f32,
        shape: &StreamShape,
    ) -> Result<Self, GpuError> {
        let plan = UploadPlan::streamed(shape);
        let out_of_memory = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let facade_map = create_empty(ctx, &plan.facade_map());
        if !shape.has_facade {
            write_layer(ctx, &facade_map, 0, &[[0u8; 4]], [1, 1]);
        }
        let textures = Uploaded {
            heightmap: create_empty(ctx, &plan.heightmap()),
            color: create_empty(ctx, &plan.color_texture()),
            facade: upload_mipped(ctx, &plan.facade_atlas(), facade_atlas().texels()),
            facade_map,
            table: create_table(ctx, plan.height.counts()),
        };
        let parts = Parts { plan, base, height_scale, heightfield: None, max_value: shape.top };
        let scene = Self::assemble(ctx, bindings, textures, parts);
        check_upload(invalid, out_of_memory)?;
        Ok(scene)
    }

    /// The scene of uploaded `textures` and its other `parts`: the uniform buffers and
    /// the bind group.
    fn assemble(ctx: &GpuContext, bindings: &SceneBindings, textures: Uploaded, parts: Parts) -> Self {
        let uniform_buffer = |label, size: usize| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let uniforms = uniform_buffer("frame uniforms", std::mem::size_of::<FrameUniforms>());
        let tiles_buffer = uniform_buffer("scene tiles", std::mem::size_of::<SceneTiles>());
        ctx.queue.write_buffer(&tiles_buffer, 0, bytemuck::bytes_of(&parts.plan.tiles));
        let placeholder = upload_distance(ctx, &DistanceField { dims: [1, 1, 1], texels: vec![0] });
        let array =
            wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() };
        let Uploaded { heightmap, color, facade, facade_map, table } = textures;
        let views = TextureViews {
            heightmap: heightmap.create_view(&array),
            heightmap_texture: heightmap,
            color: color.create_view(&array),
            color_texture: color,
            facade: facade.create_view(&Default::default()),
            facade_map: facade_map.create_view(&array),
            facade_map_texture: facade_map,
            tiles: tiles_buffer,
            tile_table: table.create_view(&Default::default()),
            tile_table_texture: table,
        };
        let bind_group = bindings.bind_group(&ctx.device, &views.bound(&uniforms, &placeholder));
        let Parts { plan, base, height_scale, heightfield, max_value } = parts;
        GpuScene {
            models: None,
            uniforms,
            bind_group,
            distance_bind_group: Mutex::new(None),
            mesh: Mutex::new(None),
            views,
            plan,
            base,
            height_scale,
            heightfield,
            max_value,
        }
    }

    /// Whether this is a streamed tileset's scene ([`crate::stream`]): only
    /// `protruded-exact` draws it.
    pub fn is_streamed(&self) -> bool {
        self.plan.slots.is_some()
    }

    /// Writes a streamed tile's layers into slot `slot` (see [`crate::stream`]).
    pub(crate) fn write_slot(&self, ctx: &GpuContext, slot: u32, layers: &crate::slot::SlotLayers) {
        let side = self.plan.height.tile;
        let layer = pyramid::LayerLayout { side: side[0] }.layer_size();
        write_layer(ctx, &self.views.heightmap_texture, slot, &layers.heights, layer);
        write_chain(ctx, &self.views.color_texture, slot, &layers.colour, self.plan.color.layer_size());
        if let Some(facade) = &layers.facade {
            write_layer(ctx, &self.views.facade_map_texture, slot, facade, side);
        }
    }

    /// Writes a streamed frame's tile table (one word per level-0 tile, row-major:
    /// [`protrude::tileset::table`]).
    pub(crate) fn write_table(&self, ctx: &GpuContext, words: &[u32]) {
        write_layer(ctx, &self.views.tile_table_texture, 0, words, self.plan.height.counts());
    }

    /// The colour layers (for the aprons streamed tiles share, [`crate::stream`]).
    pub(crate) fn color_layers(&self) -> &wgpu::Texture {
        &self.views.color_texture
    }

    /// The scene's models on the GPU, if it has any.
    pub(crate) fn models(&self) -> Option<&GpuModels> {
        self.models.as_ref()
    }

    /// Ground tile `layer`'s volume in world space: its part of the base quad, from
    /// height 0 to its tallest column.
    pub fn tile_volume(&self, layer: u32) -> Aabb {
        let grid = &self.plan.height;
        let (start, end) = grid.texel_range(layer);
        let [w, h] = grid.size.map(|v| v as f32);
        let (lo, hi) = (self.base.min, self.base.max);
        // u runs with +x, v with -y.
        let x = |t: u32| lo.x + (hi.x - lo.x) * (t as f32 / w);
        let y = |t: u32| hi.y - (hi.y - lo.y) * (t as f32 / h);
        Aabb {
            min: glam::Vec3::new(x(start[0]), y(end[1]), 0.0),
            max: glam::Vec3::new(x(end[0]), y(start[1]), self.plan.ground[layer as usize].top * self.height_scale),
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
        self.max_value
    }

    /// The axis-aligned box that holds all of the volume: `(min, max)`, as
    /// [`Scene::bounds`].
    pub fn bounds(&self) -> (glam::Vec3, glam::Vec3) {
        (self.base.min.extend(0.0), self.base.max.extend(self.max_value() * self.height_scale))
    }

    /// The ground's tiles: the heightmap's grid, one base polygon per tile.
    pub fn ground_tiles(&self) -> &TileGrid {
        &self.plan.height
    }

    /// The colour texture's tile grid.
    pub fn color_tiles(&self) -> &TileGrid {
        &self.plan.color
    }

    /// The facade map's tile grid (one 1x1 tile where the scene has no map).
    pub fn facade_tiles(&self) -> &TileGrid {
        &self.plan.facade
    }

    /// The bytes the scene's tiled textures hold on the GPU (heightmap with its
    /// pyramid, colour texture and facade map, layers padded to whole tiles, aprons
    /// included).
    pub fn tiled_texture_bytes(&self) -> u64 {
        self.plan.tiled_texture_bytes()
    }

    /// The bytes of the heightmap on the GPU, its pyramid included (its layers padded
    /// to whole tiles, [`crate::pyramid::LayerLayout`]).
    pub fn heightmap_bytes(&self) -> u64 {
        self.plan.heightmap().bytes()
    }

    /// The bytes of the heights alone, level 0 of the pyramid (the layers' tiles
    /// without the pyramid beside them): 2/3 of [`GpuScene::heightmap_bytes`].
    pub fn height_level0_bytes(&self) -> u64 {
        let [w, h] = self.plan.height.tile;
        u64::from(self.plan.heightmap().layers) * u64::from(w) * u64::from(h) * 4
    }

    /// Reads level `level` of ground tile `layer`'s maximum pyramid back from the GPU
    /// ([`crate::pyramid`]): the tile's heights at level 0 (every texel flat), the
    /// maxima stored above and their flat flags, `tile >> level` cells square,
    /// row-major. For tests and tools.
    pub fn read_height_level(&self, ctx: &GpuContext, layer: u32, level: u32) -> Result<Vec<(f32, bool)>, GpuError> {
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("pyramid") });
        let rb = crate::readback::Readback::record_level(ctx, &mut encoder, &self.views.heightmap_texture, 0, layer, 4);
        ctx.queue.submit([encoder.finish()]);
        let texels: Vec<f32> = bytemuck::cast_slice(&rb.read(ctx)?).to_vec();
        let layout = pyramid::LayerLayout { side: self.plan.height.tile[0] };
        let ([w, _], [ox, oy], n) = (layout.layer_size(), layout.origin(level), layout.side >> level);
        let at = |i: u32, j: u32| {
            let stored = texels[((oy + j) * w + ox + i) as usize];
            if level == 0 {
                (stored, true)
            } else {
                pyramid::PyramidCell::decode(stored)
            }
        };
        Ok((0..n).flat_map(|j| (0..n).map(move |i| (i, j))).map(|(i, j)| at(i, j)).collect())
    }

    /// The traversal cap of `protruded-exact` for this scene
    /// ([`UploadPlan::iteration_cap`]).
    pub fn iteration_cap(&self) -> u32 {
        self.plan.iteration_cap()
    }

    /// How the scene's textures were split and uploaded.
    pub fn plan(&self) -> &UploadPlan {
        &self.plan
    }

    /// The `SceneTiles` block the shaders read (binding 7).
    pub fn scene_tiles(&self) -> SceneTiles {
        self.plan.tiles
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

    /// The `mesh` method's triangles as `hybrid`'s cost model reads them, once they
    /// are built (`None` before).
    pub fn mesh_shape(&self) -> Option<Arc<TileShapes>> {
        self.mesh.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(|m| m.shape())
    }

    /// The mesh, built on first use.
    pub(crate) fn mesh(&self, ctx: &GpuContext) -> Result<Arc<GpuMesh>, GpuError> {
        let mut cache = self.mesh.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(mesh) = &*cache {
            return Ok(mesh.clone());
        }
        let heightfield = self.whole_heightfield("mesh")?;
        let mesh = Arc::new(GpuMesh::build(ctx, heightfield, &self.plan.height)?);
        *cache = Some(mesh.clone());
        Ok(mesh)
    }

    /// The bind group for `method` with `settings`.
    pub(crate) fn bind_group_for(
        &self,
        ctx: &GpuContext,
        bindings: &SceneBindings,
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
                // A streamed tileset is refused the method before it gets here
                // (Renderer::draw); its placeholder keeps the frame drawable anyway.
                let Ok(heightfield) = self.whole_heightfield("distance") else { return self.bind_group.clone() };
                let field = DistanceField::build(heightfield, self.base.size(), self.height_scale, key.periodic);
                let field = upload_distance(ctx, &field);
                let group = bindings.bind_group(&ctx.device, &self.views.bound(&self.uniforms, &field));
                *cache = Some((key, group.clone()));
                group
            }
        }
    }
}

impl GpuScene {
    /// The whole heightfield `method` builds from, or the error saying a streamed
    /// tileset has none.
    pub(crate) fn whole_heightfield(&self, method: &str) -> Result<&Heightfield, GpuError> {
        self.heightfield.as_ref().ok_or_else(|| GpuError::NotStreamable { method: method.to_owned() })
    }
}

/// A scene's textures, uploaded.
struct Uploaded {
    heightmap: wgpu::Texture,
    color: wgpu::Texture,
    facade: wgpu::Texture,
    facade_map: wgpu::Texture,
    table: wgpu::Texture,
}

/// The rest of a scene besides its textures.
struct Parts {
    plan: UploadPlan,
    base: BaseQuad,
    height_scale: f32,
    heightfield: Option<Heightfield>,
    max_value: f32,
}

/// A tile table texture of `size` words (R32Uint), all 0.
fn create_table(ctx: &GpuContext, size: [u32; 2]) -> wgpu::Texture {
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("tile table"),
        size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R32Uint,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    write_layer(ctx, &texture, 0, &vec![0u32; size[0] as usize * size[1] as usize], size);
    texture
}

/// The errors an upload's scopes caught (validation inside, out of memory outside), as
/// the error reported.
fn check_upload(invalid: wgpu::ErrorScopeGuard, out_of_memory: wgpu::ErrorScopeGuard) -> Result<(), GpuError> {
    let failed = |e: wgpu::Error| GpuError::Wgpu { doing: "uploading the scene", message: e.to_string() };
    if let Some(e) = pollster::block_on(invalid.pop()) {
        return Err(failed(e));
    }
    if let Some(e) = pollster::block_on(out_of_memory.pop()) {
        return Err(failed(e));
    }
    Ok(())
}

impl TextureViews {
    /// What the scene binds, with the frame's `uniforms` and the distance field
    /// `distance`.
    fn bound<'a>(&'a self, uniforms: &'a wgpu::Buffer, distance: &'a wgpu::TextureView) -> BoundResources<'a> {
        BoundResources {
            uniforms,
            heightmap: &self.heightmap,
            color: &self.color,
            distance,
            facade: &self.facade,
            facade_map: &self.facade_map,
            tiles: &self.tiles,
            tile_table: &self.tile_table,
        }
    }
}

impl From<&GpuScene> for UniformScene {
    fn from(scene: &GpuScene) -> Self {
        UniformScene {
            base: scene.base,
            height_scale: scene.height_scale,
            top: scene.bounds().1.z,
            iteration_cap: scene.iteration_cap(),
        }
    }
}
