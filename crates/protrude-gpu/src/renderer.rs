//! The renderer: one pipeline per method, drawing the base polygon (or the tiles'
//! boxes, or the mesh) offscreen and reading back a [`Frame`].

use crate::context::GpuContext;
use crate::culling;
use crate::error::GpuError;
use crate::gpu_scene::GpuScene;
use crate::readback::{map_read, Readback};
use crate::shaders;
use crate::tiles::Tiling;
use crate::uniforms::FrameUniforms;
use protrude::{Camera, Frame, ImageSize, Method, PixelClass, RenderSettings, Scene};
use std::collections::HashMap;

/// The colour target's format. Unorm, not sRGB: colours are compared with the CPU
/// tracer's, which samples the texture's stored values unconverted.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The class target's format: one [`PixelClass`] value per pixel.
pub const CLASS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Uint;
/// The bit of the class target that marks a lit frame's pixel as out of the sun (in a
/// shadow, or on a face turned away from it): the lit/shadow state the truth's is
/// compared with, at no extra target. Keep in sync with `SHADOW_BIT` in
/// `shaders/shared/common.wgsl`.
pub const SHADOW_BIT: u8 = 0x80;
/// The hit target's format: the bits of world xyz and distance from the eye as four
/// f32 (integer, because 32-bit float targets are not renderable on GL).
pub const HIT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The fetch-count target's format: texture reads made by each pixel.
pub const FETCH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The iteration-count target's format: search iterations made by each pixel.
pub const ITERATION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The depth buffer's format; methods write the depth of the point they show, reverse
/// depth (see [`protrude::Camera`]): cleared to 0 (infinitely far), greater is nearer.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A method's pipelines: its main draw's (the base polygon, or the tile boxes), and
/// the auxiliary faces' where it has them.
struct MethodPipelines {
    geometry: shaders::Geometry,
    base: wgpu::RenderPipeline,
    aux: Option<wgpu::RenderPipeline>,
}

/// Draws scenes with any [`Method`] on one GPU context.
pub struct Renderer {
    ctx: GpuContext,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    pipelines: HashMap<Method, MethodPipelines>,
    /// Draws the scene's models beside every method.
    models: wgpu::RenderPipeline,
    /// The sky behind lit frames (`shaders/sky.wgsl`).
    sky: wgpu::RenderPipeline,
}

impl Renderer {
    /// Builds the pipelines of every method on `ctx`. Shader or pipeline errors are
    /// returned, not panicked on.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &bind_group_layout_entries(),
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("colour"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            // Trilinear between the mip levels of the filtered lookups (surface_color in shared/common.wgsl);
            // the unfiltered ones ask for level 0 and read it alone.
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("methods"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let mut pipelines = HashMap::new();
        for &method in Method::ALL {
            pipelines.insert(method, build_pipelines(&ctx, &pipeline_layout, method)?);
        }
        let models = crate::models::pipeline(&ctx, &pipeline_layout)?;
        let sky = build_sky_pipeline(&ctx, &pipeline_layout)?;
        Ok(Renderer { ctx, layout, sampler, pipelines, models, sky })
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
        GpuScene::new(&self.ctx, &self.layout, &self.sampler, scene, tiling)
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
        self.draw_jittered(targets, gpu_scene, camera, method, settings, glam::Vec2::ZERO)
    }

    /// As [`Renderer::draw`], the image shifted by `jitter` pixels (see
    /// [`FrameUniforms::jittered`]): a viewer averages such frames for anti-aliasing.
    pub fn draw_jittered(
        &self,
        targets: &FrameTargets,
        gpu_scene: &GpuScene,
        camera: &Camera,
        method: Method,
        settings: &RenderSettings,
        jitter: glam::Vec2,
    ) -> Result<(), GpuError> {
        let device = &self.ctx.device;
        let pipelines = &self.pipelines[&method];
        // The mesh is built the first time a scene is drawn with it.
        let mesh = match pipelines.geometry {
            shaders::Geometry::Mesh => Some(gpu_scene.mesh(&self.ctx)?),
            _ => None,
        };
        let bind_group = gpu_scene.bind_group_for(&self.ctx, &self.layout, &self.sampler, method, settings);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let uniforms = FrameUniforms::jittered(gpu_scene, camera, targets.size, method, settings, jitter);
        self.ctx.queue.write_buffer(&gpu_scene.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let attachment = |view, clear| {
                Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
                })
            };
            let black = wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 };
            let v = &targets.views;
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(method.name()),
                color_attachments: &[
                    attachment(&v.color, black),
                    attachment(&v.class, wgpu::Color::TRANSPARENT),
                    attachment(&v.hit, wgpu::Color::TRANSPARENT),
                    attachment(&v.fetch, wgpu::Color::TRANSPARENT),
                    attachment(&v.iterations, wgpu::Color::TRANSPARENT),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &v.depth,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: targets.timer.as_ref().map(|t| t.writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &bind_group, &[]);
            targets.lit.store(settings.light.lit, std::sync::atomic::Ordering::Relaxed);
            pass.set_pipeline(&pipelines.base);
            // One instance per ground tile in view: its base polygon (see `tiles`), or
            // its box; or the tile's chunk of the mesh.
            let vertices = match pipelines.geometry {
                shaders::Geometry::BasePolygon => 4,
                shaders::Geometry::TileBoxes => 36,
                shaders::Geometry::Mesh => 0,
            };
            let runs = if settings.cull_tiles {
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
                pass.set_pipeline(&self.models);
                models.draw(&mut pass);
            }
            if settings.light.lit {
                // The sky last, where nothing was drawn (depth still the cleared 0), so
                // only background pixels shade it; unlit frames keep their black.
                pass.set_pipeline(&self.sky);
                pass.draw(0..3, 0..1);
            }
        }
        if let Some(t) = &targets.timer {
            t.resolve(&mut encoder);
        }
        self.ctx.queue.submit([encoder.finish()]);
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(GpuError::Wgpu { doing: "rendering a frame", message: e.to_string() }),
            None => Ok(()),
        }
    }

    /// Reads a drawn frame back: colour, classes, hit points, fetch counts and the
    /// GPU time.
    pub fn read_back(&self, targets: &FrameTargets) -> Result<Frame, GpuError> {
        let size = targets.size;
        let mut encoder =
            self.ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        let color_rb = Readback::record(&self.ctx, &mut encoder, &targets.color, 4);
        let class_rb = Readback::record(&self.ctx, &mut encoder, &targets.class, 1);
        let hit_rb = Readback::record(&self.ctx, &mut encoder, &targets.hit, 16);
        let fetch_rb = Readback::record(&self.ctx, &mut encoder, &targets.fetch, 4);
        let iteration_rb = Readback::record(&self.ctx, &mut encoder, &targets.iterations, 4);
        self.ctx.queue.submit([encoder.finish()]);

        let color_bytes = color_rb.read(&self.ctx)?;
        let class_bytes = class_rb.read(&self.ctx)?;
        let hit_bytes = hit_rb.read(&self.ctx)?;
        let fetch_bytes = fetch_rb.read(&self.ctx)?;
        let iteration_bytes = iteration_rb.read(&self.ctx)?;

        let mut frame = Frame::background(size);
        frame.gpu_ms = targets.gpu_ms(&self.ctx)?;
        let lit = targets.lit.load(std::sync::atomic::Ordering::Relaxed);
        if lit {
            frame.shadow = vec![false; size.pixels()];
        }
        let hits: &[[f32; 4]] = bytemuck::cast_slice(&hit_bytes);
        frame.fetches = bytemuck::cast_slice::<u8, u32>(&fetch_bytes).to_vec();
        frame.iterations = bytemuck::cast_slice::<u8, u32>(&iteration_bytes).to_vec();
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

/// The entries of the one bind group layout every method reads (group 0; see
/// `shaders/shared/common.wgsl`). Public so that other front ends (the web page's
/// exporter) build the same layout rather than a copy of it.
pub fn bind_group_layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    let tex_entry = |binding, filterable, view_dimension| wgpu::BindGroupLayoutEntry {
        binding,
        // The heightmap (1) and its pyramid (8) are read by the volume proxy's
        // vertex stage too.
        visibility: if binding == 1 || binding == 8 {
            wgpu::ShaderStages::VERTEX_FRAGMENT
        } else {
            wgpu::ShaderStages::FRAGMENT
        },
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension,
            multisampled: false,
        },
        count: None,
    };
    // The frame's uniforms (0) and the scene's tile grids (7), read by both stages.
    let uniform_entry = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    use wgpu::TextureViewDimension::{D2Array, D2, D3};
    vec![
        uniform_entry(0),
        tex_entry(1, false, D2Array),
        tex_entry(2, true, D2Array),
        wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
        tex_entry(4, true, D3),
        tex_entry(5, true, D2),
        tex_entry(6, false, D2Array),
        uniform_entry(7),
        // The pyramid's cells are 16-bit words (maximum and flat flag).
        wgpu::BindGroupLayoutEntry {
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Uint,
                view_dimension: D2Array,
                multisampled: false,
            },
            ..tex_entry(8, false, D2Array)
        },
    ]
}

/// The runs of ground tiles a frame of `method` draws: those whose geometry the view
/// frustum may see ([`crate::culling`]). The base polygon of a tile is flat; the box
/// of `protruded-exact` reaches the tile's top, grown by more than the margin its
/// vertex stage adds; a tile's chunk of the mesh lies inside that box.
/// `protruded-extended`'s outer tiles reach out to its enlarged polygon: it draws
/// every tile.
fn visible_tiles(
    gpu_scene: &GpuScene,
    camera: &Camera,
    size: ImageSize,
    method: Method,
    geometry: shaders::Geometry,
) -> Vec<std::ops::Range<u32>> {
    let count = gpu_scene.ground_tiles().tile_count();
    if method == Method::ProtrudedExtended {
        return std::iter::once(0..count).collect();
    }
    let frustum = culling::Frustum::from_view_proj(camera.view_proj(size));
    let boxes: Vec<culling::Aabb> = (0..count)
        .map(|layer| {
            let mut b = gpu_scene.tile_volume(layer);
            if geometry == shaders::Geometry::BasePolygon {
                b.max.z = 0.0;
            }
            let size = (b.max - b.min).max_element();
            let margin = 2e-3 * camera.eye.distance(0.5 * (b.min + b.max)) + 1e-3 * size + 1e-6;
            culling::Aabb { min: b.min - margin, max: b.max + margin }
        })
        .collect();
    culling::visible_runs(&frustum, &boxes)
}

/// The render targets of one frame size, on the GPU; reuse them frame after frame.
pub struct FrameTargets {
    /// Their size.
    pub size: ImageSize,
    /// The colour target ([`COLOR_FORMAT`]); sampleable, so a viewer can show it.
    pub color: wgpu::Texture,
    class: wgpu::Texture,
    hit: wgpu::Texture,
    fetch: wgpu::Texture,
    iterations: wgpu::Texture,
    views: TargetViews,
    timer: Option<Timer>,
    /// Whether the last frame drawn into them was lit (it then has a sky and shadow
    /// bits to read back).
    lit: std::sync::atomic::AtomicBool,
}

/// The views the render pass draws into, one per target.
struct TargetViews {
    color: wgpu::TextureView,
    class: wgpu::TextureView,
    hit: wgpu::TextureView,
    fetch: wgpu::TextureView,
    iterations: wgpu::TextureView,
    depth: wgpu::TextureView,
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
        let color = target("colour", COLOR_FORMAT);
        let class = target("class", CLASS_FORMAT);
        let hit = target("hit", HIT_FORMAT);
        let fetch = target("fetches", FETCH_FORMAT);
        let iterations = target("iterations", ITERATION_FORMAT);
        let depth = target("depth", DEPTH_FORMAT);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let views = TargetViews {
            color: view(&color),
            class: view(&class),
            hit: view(&hit),
            fetch: view(&fetch),
            iterations: view(&iterations),
            depth: view(&depth),
        };
        let timer = ctx.timestamps.then(|| Timer::new(device));
        FrameTargets { size, color, class, hit, fetch, iterations, views, timer, lit: Default::default() }
    }

    /// The per-pixel class target ([`CLASS_FORMAT`], `PixelClass` values); sampleable,
    /// so a viewer can tell the background from the scene.
    pub fn class(&self) -> &wgpu::Texture {
        &self.class
    }

    /// The GPU time of the last frame drawn into these targets, in milliseconds,
    /// where the adapter has timestamp queries. Waits for the GPU.
    pub fn gpu_ms(&self, ctx: &GpuContext) -> Result<Option<f64>, GpuError> {
        self.timer.as_ref().map(|t| t.read_ms(ctx)).transpose()
    }
}

fn build_pipelines(
    ctx: &GpuContext,
    layout: &wgpu::PipelineLayout,
    method: Method,
) -> Result<MethodPipelines, GpuError> {
    let device = &ctx.device;
    let shader = shaders::method_shader(method);
    let source = shaders::resolve(shader.file)?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.file),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let build = |vertex: &str, fragment: &str, geometry: shaders::Geometry| {
        let primitive = primitive_state(geometry);
        let buffers: &[Option<wgpu::VertexBufferLayout>] =
            if geometry == shaders::Geometry::Mesh { &[Some(crate::mesh::VERTEX_LAYOUT)] } else { &[] };
        let options = wgpu::PipelineCompilationOptions { constants: shader.constants, ..Default::default() };
        let target = |format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(method.name()),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(vertex),
                compilation_options: options.clone(),
                buffers,
            },
            primitive,
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fragment),
                compilation_options: options,
                targets: &[
                    target(COLOR_FORMAT),
                    target(CLASS_FORMAT),
                    target(HIT_FORMAT),
                    target(FETCH_FORMAT),
                    target(ITERATION_FORMAT),
                ],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let pipelines = MethodPipelines {
        geometry: shader.geometry,
        base: build(shader.vertex, shader.fragment, shader.geometry),
        aux: shader.aux.map(|(vertex, fragment)| build(vertex, fragment, shaders::Geometry::BasePolygon)),
    };
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Wgpu { doing: "building a pipeline", message: format!("{}: {e}", shader.file) }),
        None => Ok(pipelines),
    }
}

/// The sky's pipeline: a triangle over the viewport at depth 0 (infinitely far),
/// drawn last with an equal depth test and no depth write, so it covers only the
/// pixels nothing was drawn in; it writes colour only (the other targets keep the
/// background their clear gave them).
fn build_sky_pipeline(ctx: &GpuContext, layout: &wgpu::PipelineLayout) -> Result<wgpu::RenderPipeline, GpuError> {
    let device = &ctx.device;
    let file = "sky.wgsl";
    let source = shaders::resolve(file)?;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(file),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let target = |format, write_mask| Some(wgpu::ColorTargetState { format, blend: None, write_mask });
    let none = wgpu::ColorWrites::empty();
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("sky"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_sky"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Equal),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_sky"),
            compilation_options: Default::default(),
            targets: &[
                target(COLOR_FORMAT, wgpu::ColorWrites::ALL),
                target(CLASS_FORMAT, none),
                target(HIT_FORMAT, none),
                target(FETCH_FORMAT, none),
                target(ITERATION_FORMAT, none),
            ],
        }),
        multiview_mask: None,
        cache: None,
    });
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Wgpu { doing: "building a pipeline", message: format!("{file}: {e}") }),
        None => Ok(pipeline),
    }
}

/// How a method's draw of `geometry` is rasterised: topology and face culling.
pub fn primitive_state(geometry: shaders::Geometry) -> wgpu::PrimitiveState {
    match geometry {
        shaders::Geometry::BasePolygon => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull_mode: None,
            ..Default::default()
        },
        // Back faces only: they lie behind the eye wherever it is, inside the box too.
        shaders::Geometry::TileBoxes => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: Some(wgpu::Face::Front),
            ..Default::default()
        },
        // The mesh's faces look outward (counter-clockwise seen from outside) and
        // close the volume, ground and underside included: back faces are hidden.
        shaders::Geometry::Mesh => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        },
    }
}

/// Two timestamps around a render pass.
struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
}

impl Timer {
    fn new(device: &wgpu::Device) -> Self {
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass time"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Timer {
            set,
            resolve: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            read: buffer(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
        }
    }

    fn writes(&self) -> wgpu::RenderPassTimestampWrites<'_> {
        wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16);
    }

    fn read_ms(&self, ctx: &GpuContext) -> Result<f64, GpuError> {
        let bytes = map_read(ctx, &self.read)?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        let period_ns = ctx.queue.get_timestamp_period() as f64;
        Ok(ticks[1].saturating_sub(ticks[0]) as f64 * period_ns * 1e-6)
    }
}
