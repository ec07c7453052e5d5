//! The renderer: draws an uploaded scene with any method into a frame's targets
//! ([`crate::targets`]), with the pipelines of [`crate::pipelines`], and reads it back
//! as a [`Frame`].

use crate::bindings::SceneBindings;
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gpu_scene::GpuScene;
use crate::hybrid;
use crate::pipelines::{FramePipelines, Specialisation};
use crate::shaders;
use crate::stream::{StreamOptions, TileStream};
use crate::targets::{FrameTargets, PassPart};
use crate::tiles::Tiling;
use crate::uniforms::FrameUniforms;
use crate::visible_tiles::visible_tiles;
use protrude::{Camera, Frame, ImageSize, Method, RenderSettings, Scene};

/// Draws scenes with any [`Method`] on one GPU context.
pub struct Renderer {
    ctx: GpuContext,
    bindings: SceneBindings,
    pipelines: FramePipelines,
}

impl Renderer {
    /// Builds the renderer on `ctx`; each method's pipelines are built the first time
    /// a frame draws with it (for the frame's light and filter, see
    /// [`crate::pipelines::Specialisation`]). Shader or pipeline errors are returned,
    /// not panicked on.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let bindings = SceneBindings::new(&ctx.device);
        let pipelines = FramePipelines::new(&ctx, &bindings)?;
        Ok(Renderer { ctx, bindings, pipelines })
    }

    /// The GPU context this renderer draws on.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Uploads a scene's textures, in tiles of the default size
    /// ([`crate::tiles::DEFAULT_TILE_TEXELS`]).
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene, GpuError> {
        self.upload_tiled(scene, Tiling::default())
    }

    /// Uploads a scene's textures in tiles of about `tiling.tile_texels` a side
    /// (within the device's limits: textures larger than it allows are always tiled).
    pub fn upload_tiled(&self, scene: &Scene, tiling: Tiling) -> Result<GpuScene, GpuError> {
        GpuScene::new(&self.ctx, &self.bindings, scene, tiling)
    }

    /// Opens a tileset for streaming (`--stream`): a scene of fixed-size tile cache,
    /// its root levels loaded; call [`TileStream::prepare`] before each frame and draw
    /// [`TileStream::scene`] with `protruded-exact`.
    pub fn open_stream(&self, path: &std::path::Path, options: StreamOptions) -> Result<TileStream, GpuError> {
        TileStream::open(&self.ctx, &self.bindings, path, options)
    }

    /// Renders one frame of an uploaded scene and reads it back. The frame's `gpu_ms`
    /// is the render pass's GPU time where the adapter has timestamp queries.
    pub fn render(
        &self,
        gpu_scene: &GpuScene,
        camera: &Camera,
        method: Method,
        settings: &RenderSettings,
        size: ImageSize,
    ) -> Result<Frame, GpuError> {
        let targets = FrameTargets::new(&self.ctx, size);
        // A target the device cannot allocate, or a device already lost, is reported as
        // that fault (see `GpuContext::fault`), not as what it breaks downstream.
        self.ctx.check()?;
        self.draw(&targets, gpu_scene, camera, method, settings).map_err(|e| self.ctx.check().err().unwrap_or(e))?;
        self.read_back(&targets)
    }

    /// Draws one frame into `targets` and submits it, without reading anything back:
    /// the path of an interactive viewer, which shows `targets.color` itself.
    pub fn draw(
        &self,
        targets: &FrameTargets,
        gpu_scene: &GpuScene,
        camera: &Camera,
        method: Method,
        settings: &RenderSettings,
    ) -> Result<(), GpuError> {
        self.draw_jittered(targets, gpu_scene, camera, glam::Vec2::ZERO, method, settings)
    }

    /// As [`Renderer::draw`], the image of `camera` shifted by `jitter` pixels (see
    /// [`FrameUniforms::jittered`]): a viewer averages such frames for anti-aliasing.
    pub fn draw_jittered(
        &self,
        targets: &FrameTargets,
        gpu_scene: &GpuScene,
        camera: &Camera,
        jitter: glam::Vec2,
        method: Method,
        settings: &RenderSettings,
    ) -> Result<(), GpuError> {
        if gpu_scene.is_streamed() && method != Method::ProtrudedExact {
            return Err(GpuError::NotStreamable { method: method.name().to_owned() });
        }
        if method == Method::Hybrid {
            return self.draw_hybrid(targets, gpu_scene, camera, jitter, settings);
        }
        let device = &self.ctx.device;
        let uniforms = FrameUniforms::jittered(gpu_scene, camera, targets.size, method, settings, jitter);
        let beams = method == Method::ProtrudedExact
            && settings.beams
            && crate::beams::pays(&uniforms)
            && crate::beams::supported(&self.ctx);
        let specialisation = Specialisation::of(settings).streamed(gpu_scene.is_streamed()).beams(beams);
        let pipelines = self.pipelines.method(&self.ctx, method, specialisation)?;
        // The mesh is built the first time a scene is drawn with it.
        let mesh = match pipelines.geometry {
            shaders::Geometry::Mesh => Some(gpu_scene.mesh(&self.ctx)?),
            _ => None,
        };
        let bind_group = gpu_scene.bind_group_for(&self.ctx, &self.bindings, method, settings);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.ctx.queue.write_buffer(&gpu_scene.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        // protruded-exact's beams first, where built: each block's rays walked together
        // to where the pixels' walks start (crate::beams).
        let beam_groups = pipelines.beams.as_ref().map(|beams| {
            let groups = targets.beam_groups(&self.ctx, &self.bindings);
            crate::beams::record(
                &mut encoder,
                beams,
                [&bind_group, &groups[0]],
                targets.size,
                targets.beams_timestamps(),
            );
            groups
        });
        {
            let part = if beam_groups.is_some() { PassPart::AfterBeams } else { PassPart::Whole };
            let mut pass = targets.begin_pass_part(&mut encoder, method.name(), settings.light.lit, part);
            pass.set_bind_group(0, &bind_group, &[]);
            if let Some(groups) = &beam_groups {
                pass.set_bind_group(1, &groups[1], &[]);
            }
            pass.set_pipeline(&pipelines.base);
            // One instance per ground tile in view: its base polygon (see `tiles`), or
            // the tile's chunk of the mesh; or one box for the whole volume.
            let vertices = match pipelines.geometry {
                shaders::Geometry::BasePolygon => 4,
                shaders::Geometry::VolumeBox => 36,
                shaders::Geometry::Mesh => 0,
            };
            let runs = if pipelines.geometry == shaders::Geometry::VolumeBox {
                // One box around the whole volume, walked across the tiles.
                std::iter::once(0..1).collect()
            } else if settings.cull_tiles {
                visible_tiles(gpu_scene, camera, targets.size, method, pipelines.geometry)
            } else {
                std::iter::once(0..gpu_scene.ground_tiles().tile_count()).collect()
            };
            for run in runs {
                match &mesh {
                    Some(mesh) => mesh.draw(&mut pass, run),
                    None => pass.draw(0..vertices, run),
                }
            }
            if let Some(aux) = &pipelines.aux {
                // One instance per border edge; the vertex stage drops the unchosen ones.
                pass.set_pipeline(aux);
                pass.draw(0..4, 0..4);
            }
            if let Some(models) = gpu_scene.models() {
                // The scene's models, composited with the method by depth.
                pass.set_pipeline(&self.pipelines.models);
                models.draw(&mut pass);
            }
            if settings.light.lit {
                // The sky last, where nothing was drawn (depth still the cleared 0), so
                // only background pixels shade it; unlit frames keep their black.
                pass.set_pipeline(&self.pipelines.sky);
                pass.draw(0..3, 0..1);
            }
        }
        self.submit_frame(targets, encoder, scope)
    }

    /// `hybrid`'s frame ([`crate::hybrid`]): the mesh chunks of the tiles the cost
    /// model gives the mesh, and the scene's models, in a first pass; the walk over
    /// the rest, stopping where the first pass met each ray, in a second.
    fn draw_hybrid(
        &self,
        targets: &FrameTargets,
        gpu_scene: &GpuScene,
        camera: &Camera,
        jitter: glam::Vec2,
        settings: &RenderSettings,
    ) -> Result<(), GpuError> {
        let ctx = &self.ctx;
        let device = &ctx.device;
        let specialisation = Specialisation::of(settings);
        let mesh_pipelines = self.pipelines.method(ctx, Method::Mesh, specialisation)?;
        let walk_pipelines = self.pipelines.method(ctx, Method::Hybrid, specialisation)?;
        let mesh = gpu_scene.mesh(ctx)?;
        let ways = hybrid::tile_ways(gpu_scene, camera, targets.size, &mesh.shape(), &settings.hybrid);
        // One way for every tile in view: that method's frame, one pass.
        if !ways.is_mixed() {
            let method = if ways.all_mesh() { Method::Mesh } else { Method::ProtrudedExact };
            return self.draw_jittered(targets, gpu_scene, camera, jitter, method, settings);
        }
        let bind_group = gpu_scene.bind_group_for(ctx, &self.bindings, Method::Hybrid, settings);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut uniforms = FrameUniforms::jittered(gpu_scene, camera, targets.size, Method::Hybrid, settings, jitter);
        uniforms.set_mesh_tiles(&ways.mesh);
        if let Some((walk_box, walk_top)) = ways.walk_box(gpu_scene) {
            uniforms.walk_box = walk_box;
            uniforms.walk_top = walk_top;
        }
        ctx.queue.write_buffer(&gpu_scene.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let lit = settings.light.lit;
        {
            let mut pass = targets.begin_pass_part(&mut encoder, "hybrid: mesh", lit, PassPart::First);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_pipeline(&mesh_pipelines.base);
            for run in hybrid::runs(&ways.mesh) {
                mesh.draw(&mut pass, run);
            }
            if let Some(models) = gpu_scene.models() {
                pass.set_pipeline(&self.pipelines.models);
                models.draw(&mut pass);
            }
        }
        let hits = self.bindings.mesh_hits_group(device, targets.copy_hits(ctx, &mut encoder));
        {
            let mut pass = targets.begin_pass_part(&mut encoder, "hybrid: walk", lit, PassPart::Last);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_bind_group(1, &hits, &[]);
            pass.set_pipeline(&walk_pipelines.base);
            pass.draw(0..36, 0..1);
            if lit {
                pass.set_pipeline(&self.pipelines.sky);
                pass.draw(0..3, 0..1);
            }
        }
        self.submit_frame(targets, encoder, scope)
    }

    /// Submits a frame's commands with its timer's resolve, and reports a validation
    /// error the frame's error `scope` caught.
    fn submit_frame(
        &self,
        targets: &FrameTargets,
        mut encoder: wgpu::CommandEncoder,
        scope: wgpu::ErrorScopeGuard,
    ) -> Result<(), GpuError> {
        targets.resolve_timer(&mut encoder);
        self.ctx.queue.submit([encoder.finish()]);
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(GpuError::Wgpu { doing: "rendering a frame", message: e.to_string() }),
            None => Ok(()),
        }
    }

    /// Reads a drawn frame back: colour, classes, hit points, fetch counts and the
    /// GPU time ([`FrameTargets::read`]).
    pub fn read_back(&self, targets: &FrameTargets) -> Result<Frame, GpuError> {
        targets.read(&self.ctx)
    }
}
