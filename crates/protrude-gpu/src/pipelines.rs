//! Pipeline construction, in one place: the one descriptor builder
//! ([`build_pipeline`]) every render pipeline of the renderer comes from (each
//! method's, the models', the sky's; the viewer's compose and blit through
//! [`fullscreen_pipeline`]), and the frame's pipelines (`FramePipelines`), which
//! draw into the frame contract's targets ([`crate::targets`]).

use crate::bindings::SceneBindings;
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::shaders::{self, Geometry};
use crate::targets::{color_target_states, COLOR, DEPTH_FORMAT};
use protrude::Method;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// One render pipeline to build: its shader module and entry points, what it
/// rasterises, its depth test and its colour targets.
pub struct PipelineSpec<'a> {
    /// The pipeline's label.
    pub label: &'a str,
    /// The shader module ([`shader_module`]).
    pub module: &'a wgpu::ShaderModule,
    /// The pipeline layout.
    pub layout: &'a wgpu::PipelineLayout,
    /// The vertex stage's entry point.
    pub vertex: &'a str,
    /// The fragment stage's entry point.
    pub fragment: &'a str,
    /// Pipeline-overridable constants (WGSL `override`) and their values, both stages.
    pub constants: &'a [(&'a str, f64)],
    /// The vertex buffers (none for the geometry a vertex stage makes itself).
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    /// Topology and face culling.
    pub primitive: wgpu::PrimitiveState,
    /// The depth test, if the pass has a depth buffer ([`depth_test`]).
    pub depth_stencil: Option<wgpu::DepthStencilState>,
    /// The colour targets, by `@location`.
    pub targets: &'a [Option<wgpu::ColorTargetState>],
}

/// A shader module of WGSL `source` (already resolved, [`shaders::resolve`]).
pub fn shader_module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// Builds the render pipeline `spec` describes (inside an error scope: see
/// [`checked`]).
pub fn build_pipeline(device: &wgpu::Device, spec: &PipelineSpec) -> wgpu::RenderPipeline {
    let options = wgpu::PipelineCompilationOptions { constants: spec.constants, ..Default::default() };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(spec.layout),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vertex),
            compilation_options: options.clone(),
            buffers: spec.buffers,
        },
        primitive: spec.primitive,
        depth_stencil: spec.depth_stencil.clone(),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(spec.fragment),
            compilation_options: options,
            targets: spec.targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Runs `build` inside a validation error scope: a shader or pipeline error is
/// returned as [`GpuError::Wgpu`] (`doing`, the message prefixed with `what` where
/// given), not panicked on.
pub fn checked<T>(
    device: &wgpu::Device,
    doing: &'static str,
    what: Option<&str>,
    build: impl FnOnce() -> T,
) -> Result<T, GpuError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let built = build();
    match pollster::block_on(scope.pop()) {
        Some(e) => {
            let message = what.map_or_else(|| e.to_string(), |w| format!("{w}: {e}"));
            Err(GpuError::Wgpu { doing, message })
        }
        None => Ok(built),
    }
}

/// A pipeline layout of `groups`, no immediates.
pub fn pipeline_layout(device: &wgpu::Device, label: &str, groups: &[&wgpu::BindGroupLayout]) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().map(|g| Some(*g)).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// A reverse-depth test on the frame's depth buffer ([`DEPTH_FORMAT`]).
pub fn depth_test(write: bool, compare: wgpu::CompareFunction) -> Option<wgpu::DepthStencilState> {
    Some(wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias: Default::default(),
    })
}

/// A pipeline that draws one triangle over the whole viewport (the vertex stage's
/// `fullscreen_corner` from `shaders/shared/fullscreen.wgsl`, three vertices, no
/// buffer) into one colour target, without depth: the viewer's compose and blit.
/// `source` is resolved WGSL with entry points `vs_main` and `fs_main`; errors are
/// reported as `doing`.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    doing: &'static str,
    label: &str,
    source: &str,
    groups: &[&wgpu::BindGroupLayout],
    constants: &[(&str, f64)],
    target: wgpu::ColorTargetState,
) -> Result<wgpu::RenderPipeline, GpuError> {
    checked(device, doing, None, || {
        let module = shader_module(device, label, source);
        let layout = pipeline_layout(device, label, groups);
        build_pipeline(
            device,
            &PipelineSpec {
                label,
                module: &module,
                layout: &layout,
                vertex: "vs_main",
                fragment: "fs_main",
                constants,
                buffers: &[],
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                targets: &[Some(target)],
            },
        )
    })
}

/// How a method's draw of `geometry` is rasterised: topology and face culling.
pub fn primitive_state(geometry: Geometry) -> wgpu::PrimitiveState {
    match geometry {
        Geometry::BasePolygon => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull_mode: None,
            ..Default::default()
        },
        // Back faces only: they lie behind the eye wherever it is, inside the box too.
        Geometry::VolumeBox => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: Some(wgpu::Face::Front),
            ..Default::default()
        },
        // The mesh's faces look outward (counter-clockwise seen from outside) and
        // close the volume, ground and underside included: back faces are hidden.
        Geometry::Mesh => wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: Some(wgpu::Face::Back),
            ..Default::default()
        },
    }
}

/// A method's pipelines: its main draw's (the base polygon, or the tile boxes), and
/// the auxiliary faces' where it has them.
pub(crate) struct MethodPipelines {
    /// What its main draw rasterises.
    pub(crate) geometry: Geometry,
    /// The main draw's pipeline.
    pub(crate) base: wgpu::RenderPipeline,
    /// The auxiliary faces' pipeline (§3.2.2), for the methods that draw them.
    pub(crate) aux: Option<wgpu::RenderPipeline>,
    /// The beams pass before the main draw (`protruded-exact` with
    /// [`Specialisation::beams`]; [`crate::beams`]): its compute pipeline. The main
    /// draw then reads what it wrote (group 1).
    pub(crate) beams: Option<wgpu::ComputePipeline>,
}

/// The frame settings a method's pipeline is built for: its light and texture filter
/// as pipeline constants (`LIGHT_OF_PIPELINE`, `FILTER_OF_PIPELINE` in
/// `shaders/shared/common.wgsl`), so the paths a frame does not take are compiled out
/// (issue 21: on a GPU, and more so on a software rasteriser, code under a branch no
/// pixel takes still costs). The uniforms carry the same settings; a pipeline built
/// without these constants (the web page's) reads them there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Specialisation {
    /// The light bits ([`crate::uniforms::light_bits`]).
    pub light: u32,
    /// The texture filter's code ([`crate::uniforms::filter_code`]).
    pub filter: u32,
    /// Whether the scene is a streamed tileset, its ground read through the tile table
    /// (`STREAMED`; [`crate::stream`]).
    pub streamed: bool,
    /// Whether `protruded-exact`'s pixels start where their block's beam left them
    /// ([`crate::beams`]): a compute pass first, and the pixels' `fs_beam`. Set only
    /// where the settings ask for it and the device has what the pass needs.
    pub beams: bool,
}

impl Specialisation {
    /// The specialisation a frame drawn with `settings` needs, of a scene uploaded whole.
    pub fn of(settings: &protrude::RenderSettings) -> Self {
        Specialisation {
            light: crate::uniforms::light_bits(&settings.light),
            filter: crate::uniforms::filter_code(settings.filter),
            streamed: false,
            beams: false,
        }
    }

    /// The same, with `protruded-exact`'s beams (`true`) or without.
    pub fn beams(self, beams: bool) -> Self {
        Specialisation { beams, ..self }
    }

    /// The same, for a scene streamed (`true`) or uploaded whole.
    pub fn streamed(self, streamed: bool) -> Self {
        Specialisation { streamed, ..self }
    }

    /// Its pipeline constants.
    pub fn constants(&self) -> [(&'static str, f64); 3] {
        [
            ("LIGHT_OF_PIPELINE", f64::from(self.light)),
            ("FILTER_OF_PIPELINE", f64::from(self.filter)),
            ("STREAMED", f64::from(u8::from(self.streamed))),
        ]
    }
}

/// Every pipeline a frame may draw with: each method's, built the first time a frame
/// needs it for its [`Specialisation`] and kept, the models' and the sky's, all with
/// the scene's bind group layout and the frame contract's targets.
pub(crate) struct FramePipelines {
    /// The methods' pipeline layout: group 0, the scene's.
    layout: wgpu::PipelineLayout,
    /// `hybrid`'s walk's: group 0 and the mesh pass's hits (group 1).
    hybrid_layout: wgpu::PipelineLayout,
    /// `protruded-exact`'s after its beams: group 0 and the beams' starts (group 1).
    beams_layout: wgpu::PipelineLayout,
    /// The beams pass's: group 0 and the starts it writes (group 1).
    beams_pass_layout: wgpu::PipelineLayout,
    /// By method and specialisation, as built so far.
    methods: Mutex<HashMap<(Method, Specialisation), Arc<MethodPipelines>>>,
    /// Draws the scene's models beside every method.
    pub(crate) models: wgpu::RenderPipeline,
    /// The sky behind lit frames (`shaders/sky.wgsl`).
    pub(crate) sky: wgpu::RenderPipeline,
}

impl FramePipelines {
    /// Builds the models' and the sky's pipelines on `ctx` for the scene bind group
    /// layout `scene`; the methods' are built when first drawn.
    pub(crate) fn new(ctx: &GpuContext, bindings: &SceneBindings) -> Result<Self, GpuError> {
        let layout = pipeline_layout(&ctx.device, "methods", &[&bindings.layout]);
        Ok(FramePipelines {
            hybrid_layout: pipeline_layout(&ctx.device, "hybrid", &[&bindings.layout, &bindings.mesh_hits]),
            beams_layout: pipeline_layout(&ctx.device, "after beams", &[&bindings.layout, &bindings.beams_read]),
            beams_pass_layout: pipeline_layout(&ctx.device, "beams", &[&bindings.layout, &bindings.beams_write]),
            models: overlay_pipeline(ctx, &layout, false)?,
            sky: overlay_pipeline(ctx, &layout, true)?,
            layout,
            methods: Mutex::new(HashMap::new()),
        })
    }

    /// `method`'s pipelines for `specialisation`, built on first use. A shader or
    /// pipeline error is returned, and the next call tries again.
    pub(crate) fn method(
        &self,
        ctx: &GpuContext,
        method: Method,
        specialisation: Specialisation,
    ) -> Result<Arc<MethodPipelines>, GpuError> {
        let key = (method, specialisation);
        if let Some(built) = self.methods.lock().unwrap_or_else(|p| p.into_inner()).get(&key) {
            return Ok(built.clone());
        }
        let beams = specialisation.beams && method == Method::ProtrudedExact;
        let layout = match method {
            Method::Hybrid => &self.hybrid_layout,
            _ if beams => &self.beams_layout,
            _ => &self.layout,
        };
        let beams_pass = beams.then_some(&self.beams_pass_layout);
        let built = Arc::new(method_pipelines(ctx, layout, beams_pass, method, specialisation)?);
        self.methods.lock().unwrap_or_else(|p| p.into_inner()).insert(key, built.clone());
        Ok(built)
    }
}

/// Every target written.
const ALL_TARGETS: fn(usize) -> bool = |_| true;

/// `method`'s pipelines with `layout`; with `beams_pass` (the beams pass's layout),
/// the beams' compute pipeline too, and the main draw's fragment stage the one that
/// reads what it wrote (`fs_beam`).
fn method_pipelines(
    ctx: &GpuContext,
    layout: &wgpu::PipelineLayout,
    beams_pass: Option<&wgpu::PipelineLayout>,
    method: Method,
    specialisation: Specialisation,
) -> Result<MethodPipelines, GpuError> {
    let device = &ctx.device;
    let shader = shaders::method_shader(method);
    let source = shaders::resolve(shader.file)?;
    let mut constants = shader.constants.to_vec();
    constants.extend(specialisation.constants());
    checked(device, "building a pipeline", Some(shader.file), || {
        let module = shader_module(device, shader.file, &source);
        let targets = color_target_states(ALL_TARGETS);
        let build = |vertex: &str, fragment: &str, geometry: Geometry| {
            let buffers: &[Option<wgpu::VertexBufferLayout>] =
                if geometry == Geometry::Mesh { &[Some(crate::mesh::VERTEX_LAYOUT)] } else { &[] };
            build_pipeline(
                device,
                &PipelineSpec {
                    label: method.name(),
                    module: &module,
                    layout,
                    vertex,
                    fragment,
                    constants: &constants,
                    buffers,
                    primitive: primitive_state(geometry),
                    depth_stencil: depth_test(true, wgpu::CompareFunction::Greater),
                    targets: &targets,
                },
            )
        };
        let fragment = if beams_pass.is_some() { crate::beams::FRAGMENT } else { shader.fragment };
        MethodPipelines {
            geometry: shader.geometry,
            base: build(shader.vertex, fragment, shader.geometry),
            aux: shader.aux.map(|(vertex, fragment)| build(vertex, fragment, Geometry::BasePolygon)),
            beams: beams_pass.map(|layout| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("beams"),
                    layout: Some(layout),
                    module: &module,
                    entry_point: Some(crate::beams::ENTRY_POINT),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    cache: None,
                })
            }),
        }
    })
}

/// The two pipelines drawn beside a method, one triangle list each: the scene's
/// models (`shaders/models.wgsl`), two-sided as the exact tracer takes them (a model
/// file's winding is not relied on), with the methods' depth test and every target;
/// and the sky behind lit frames (`shaders/sky.wgsl`), a triangle over the viewport at
/// depth 0 (infinitely far) drawn last with an equal depth test and no depth write, so
/// it covers only the pixels nothing was drawn in, writing colour only (the other
/// targets keep the background their clear gave them).
fn overlay_pipeline(
    ctx: &GpuContext,
    layout: &wgpu::PipelineLayout,
    sky: bool,
) -> Result<wgpu::RenderPipeline, GpuError> {
    let (file, label, vertex, fragment) =
        if sky { ("sky.wgsl", "sky", "vs_sky", "fs_sky") } else { ("models.wgsl", "models", "vs_model", "fs_model") };
    let buffers: &[Option<wgpu::VertexBufferLayout>] = if sky { &[] } else { &[Some(crate::models::VERTEX_LAYOUT)] };
    let depth_stencil = if sky {
        depth_test(false, wgpu::CompareFunction::Equal)
    } else {
        depth_test(true, wgpu::CompareFunction::Greater)
    };
    let source = shaders::resolve(file)?;
    let device = &ctx.device;
    checked(device, "building a pipeline", Some(file), || {
        let module = shader_module(device, file, &source);
        let targets = color_target_states(|i| !sky || i == COLOR);
        let primitive = wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() };
        let spec = PipelineSpec {
            label,
            module: &module,
            layout,
            vertex,
            fragment,
            constants: &[],
            buffers,
            primitive,
            depth_stencil,
            targets: &targets,
        };
        build_pipeline(device, &spec)
    })
}

/// Draws the one triangle of a [`fullscreen_pipeline`] with `bind_group` as group 0.
pub fn draw_fullscreen(pass: &mut wgpu::RenderPass<'_>, pipeline: &wgpu::RenderPipeline, bind_group: &wgpu::BindGroup) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.draw(0..3, 0..1);
}
