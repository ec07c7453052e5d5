//! The layout the page must build, exported from the Rust renderer so the two cannot
//! drift: every field of the uniform blocks (name, byte offset, WGSL type, read by
//! naga from the same `shared/common.wgsl` the renderer compiles), the bind group
//! layout's entries ([`protrude_gpu::bindings::bind_group_layout_entries`]), the
//! render targets' formats (the frame contract, [`protrude_gpu::targets`]), each
//! geometry's primitive state ([`protrude_gpu::pipelines::primitive_state`]) and the
//! mesh's vertex layout, all in WebGPU's own spelling.
//!
//! The page packs uniforms generically from [`UniformBlock::fields`]: a field added to
//! `FrameUniforms` (and to the WGSL) reaches the page with no change to its code;
//! its value comes from [`UniformBlock::defaults`] unless the page computes it.

use crate::error::WebError;
use protrude_gpu::shaders::{self, Geometry};
use protrude_gpu::{bindings, pipelines, targets};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Everything layout-like the page needs.
#[derive(Clone, Debug, Serialize)]
pub struct Layout {
    /// `FrameUniforms`, binding 0.
    pub frame: UniformBlock,
    /// `SceneTiles`, binding 7.
    pub tiles: UniformBlock,
    /// Group 0's entries, in binding order.
    pub bindings: Vec<Binding>,
    /// The colour targets' formats, by `@location`.
    pub targets: Vec<String>,
    /// Bytes a pixel of all colour targets takes by WebGPU's rule (each target's
    /// byte cost, aligned to its alignment): what `maxColorAttachmentBytesPerSample`
    /// must allow. WebGPU's default is 32.
    pub color_bytes_per_sample: u32,
    /// The depth buffer's format.
    pub depth_format: String,
    /// The primitive state of each [`Geometry`], by its name in [`geometry_name`].
    pub primitives: BTreeMap<String, Primitive>,
    /// The `mesh` method's vertex buffer layout.
    pub mesh_vertex: VertexLayout,
    /// The models' vertex buffer layout (`protrude_gpu::models`).
    pub model_vertex: VertexLayout,
}

/// A uniform struct as WGSL lays it out.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UniformBlock {
    /// The WGSL struct's name.
    pub name: String,
    /// Its size in bytes.
    pub size: u32,
    /// Its scalar, vector and matrix fields, nested structs flattened with dotted
    /// names (`height.counts`), in offset order.
    pub fields: Vec<Field>,
    /// A value for every field (numbers, flattened column-major for matrices), decoded
    /// from bytes Rust packed: what the page uses for fields it does not compute.
    pub defaults: BTreeMap<String, Vec<f64>>,
}

/// One field of a uniform block.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct Field {
    /// Its name (dotted for nested structs).
    pub name: String,
    /// Byte offset from the start of the block.
    pub offset: u32,
    /// Scalar kind: `f32`, `u32` or `i32`.
    pub scalar: String,
    /// Number of scalars (1 for a scalar, 2-4 for vectors, 16 for a mat4x4, ...).
    pub count: u32,
    /// For matrices, the byte stride between columns; else 4 (the scalars' stride).
    pub column_stride: u32,
    /// Scalars per column (rows of a matrix; `count` for a vector or scalar).
    pub rows: u32,
}

/// One entry of the bind group layout, in WebGPU's terms.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct Binding {
    /// The binding number.
    pub binding: u32,
    /// The WGSL variable bound there (`frame`, `heightmap`, ...): how the page picks
    /// the resource for it.
    pub name: String,
    /// Stages that read it: `vertex`, `fragment`, `compute`.
    pub visibility: Vec<String>,
    /// `buffer`, `texture` or `sampler`.
    pub kind: String,
    /// For a buffer, its type (`uniform`); for a texture, the sample type (`float`,
    /// `unfilterable-float`, `uint`, ...); for a sampler, its type (`filtering`).
    #[serde(rename = "type")]
    pub ty: String,
    /// For a texture, the view dimension (`2d`, `2d-array`, `3d`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view_dimension: Option<String>,
}

/// A primitive state in WebGPU's spelling.
#[derive(Clone, Debug, Serialize)]
pub struct Primitive {
    /// `triangle-strip` or `triangle-list`.
    pub topology: String,
    /// `ccw` or `cw`.
    pub front_face: String,
    /// `none`, `front` or `back`.
    pub cull_mode: String,
}

/// A vertex buffer layout in WebGPU's spelling.
#[derive(Clone, Debug, Serialize)]
pub struct VertexLayout {
    /// Bytes per vertex.
    pub array_stride: u64,
    /// Its attributes.
    pub attributes: Vec<VertexAttribute>,
}

/// One vertex attribute.
#[derive(Clone, Debug, Serialize)]
pub struct VertexAttribute {
    /// `@location`.
    pub shader_location: u32,
    /// Byte offset in the vertex.
    pub offset: u64,
    /// WebGPU vertex format (`float32x3`, `uint32`).
    pub format: String,
}

/// The name of a geometry in the exported JSON.
pub fn geometry_name(g: Geometry) -> &'static str {
    match g {
        Geometry::BasePolygon => "base-polygon",
        Geometry::VolumeBox => "volume-box",
        Geometry::Mesh => "mesh",
    }
}

impl Layout {
    /// Reads the layout from the renderer and its shaders; `frame_bytes` and
    /// `tiles_bytes` (a `FrameUniforms` and a `SceneTiles` Rust packed) give the
    /// defaults.
    pub fn new(frame_bytes: &[u8], tiles_bytes: &[u8]) -> Result<Self, WebError> {
        let source = shaders::resolve("shared/common.wgsl")?;
        let module = naga::front::wgsl::parse_str(&source).map_err(|e| WebError::Layout(e.emit_to_string(&source)))?;
        let frame = UniformBlock::read(&module, "FrameUniforms", frame_bytes)?;
        let tiles = UniformBlock::read(&module, "SceneTiles", tiles_bytes)?;
        let bindings =
            bindings::bind_group_layout_entries().iter().map(|e| binding(e, &module)).collect::<Result<_, _>>()?;
        let targets: Vec<String> =
            targets::TARGETS.iter().map(|t| texture_format(t.format)).collect::<Result<_, _>>()?;
        let primitives = [Geometry::BasePolygon, Geometry::VolumeBox, Geometry::Mesh]
            .into_iter()
            .map(|g| (geometry_name(g).to_owned(), primitive(pipelines::primitive_state(g))))
            .collect();
        let color_bytes_per_sample = color_bytes_per_sample(&targets)?;
        Ok(Layout {
            frame,
            tiles,
            bindings,
            targets,
            color_bytes_per_sample,
            depth_format: texture_format(targets::DEPTH_FORMAT)?,
            primitives,
            mesh_vertex: vertex_layout(&protrude_gpu::mesh::VERTEX_LAYOUT)?,
            model_vertex: vertex_layout(&protrude_gpu::models::VERTEX_LAYOUT)?,
        })
    }
}

/// A vertex buffer layout as the page declares it.
fn vertex_layout(v: &wgpu::VertexBufferLayout<'_>) -> Result<VertexLayout, WebError> {
    let attributes = v
        .attributes
        .iter()
        .map(|a| {
            Ok(VertexAttribute {
                shader_location: a.shader_location,
                offset: a.offset,
                format: vertex_format(a.format)?,
            })
        })
        .collect::<Result<_, WebError>>()?;
    Ok(VertexLayout { array_stride: v.array_stride, attributes })
}

impl UniformBlock {
    /// The struct `name` of `module`, its defaults decoded from `bytes`.
    fn read(module: &naga::Module, name: &str, bytes: &[u8]) -> Result<Self, WebError> {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).map_err(|e| WebError::Layout(e.to_string()))?;
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .ok_or_else(|| WebError::Layout(format!("no struct {name} in shared/common.wgsl")))?;
        let size = layouter[handle].size;
        let mut fields = Vec::new();
        flatten(module, &ty.inner, "", 0, &mut fields)?;
        if bytes.len() != size as usize {
            return Err(WebError::Layout(format!("{name} is {size} bytes in WGSL, {} in Rust", bytes.len())));
        }
        let defaults = fields.iter().map(|f| (f.name.clone(), decode(f, bytes))).collect();
        Ok(UniformBlock { name: name.to_owned(), size, fields, defaults })
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&Field> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// Appends the leaves of a struct type to `out`.
fn flatten(
    module: &naga::Module,
    inner: &naga::TypeInner,
    prefix: &str,
    base: u32,
    out: &mut Vec<Field>,
) -> Result<(), WebError> {
    let naga::TypeInner::Struct { members, .. } = inner else {
        return Err(WebError::Layout(format!("{prefix} is not a struct")));
    };
    for m in members {
        let name = match (prefix, m.name.as_deref()) {
            ("", Some(n)) => n.to_owned(),
            (p, Some(n)) => format!("{p}.{n}"),
            (_, None) => return Err(WebError::Layout("a struct member has no name".into())),
        };
        let offset = base + m.offset;
        let leaf = |scalar: &naga::Scalar, count: u32, rows: u32, column_stride: u32| -> Result<Field, WebError> {
            let scalar = match (scalar.kind, scalar.width) {
                (naga::ScalarKind::Float, 4) => "f32",
                (naga::ScalarKind::Uint, 4) => "u32",
                (naga::ScalarKind::Sint, 4) => "i32",
                _ => return Err(WebError::Layout(format!("{name}: a scalar the page cannot pack"))),
            };
            Ok(Field { name: name.clone(), offset, scalar: scalar.into(), count, column_stride, rows })
        };
        match &module.types[m.ty].inner {
            naga::TypeInner::Scalar(s) => out.push(leaf(s, 1, 1, 4)?),
            naga::TypeInner::Vector { size, scalar } => {
                let n = *size as u32;
                out.push(leaf(scalar, n, n, 4)?)
            }
            naga::TypeInner::Matrix { columns, rows, scalar } => {
                let (c, r) = (*columns as u32, *rows as u32);
                // Columns are aligned to a vec4 for 3 and 4 rows, a vec2 for 2.
                let stride = if r == 2 { 8 } else { 16 };
                out.push(leaf(scalar, c * r, r, stride)?)
            }
            naga::TypeInner::Array { base: elem, size: naga::ArraySize::Constant(n), stride } => {
                for i in 0..n.get() {
                    let sub = format!("{name}.{i}");
                    match &module.types[*elem].inner {
                        naga::TypeInner::Scalar(s) => {
                            out.push(Field { name: sub, offset: offset + i * stride, ..leaf(s, 1, 1, 4)? })
                        }
                        naga::TypeInner::Vector { size, scalar } => {
                            let n = *size as u32;
                            out.push(Field { name: sub, offset: offset + i * stride, ..leaf(scalar, n, n, 4)? })
                        }
                        _ => return Err(WebError::Layout(format!("{name}: an array the page cannot pack"))),
                    }
                }
            }
            s @ naga::TypeInner::Struct { .. } => flatten(module, s, &name, offset, out)?,
            _ => return Err(WebError::Layout(format!("{name}: a type the page cannot pack"))),
        }
    }
    Ok(())
}

/// Byte offset of scalar `i` of a field.
pub fn scalar_offset(f: &Field, i: u32) -> u32 {
    f.offset + (i / f.rows) * f.column_stride + (i % f.rows) * 4
}

/// The scalars of field `f` in `bytes`, as numbers.
pub fn decode(f: &Field, bytes: &[u8]) -> Vec<f64> {
    (0..f.count)
        .map(|i| {
            let at = scalar_offset(f, i) as usize;
            let word = [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]];
            match f.scalar.as_str() {
                "f32" => f64::from(f32::from_le_bytes(word)),
                "i32" => f64::from(i32::from_le_bytes(word)),
                _ => f64::from(u32::from_le_bytes(word)),
            }
        })
        .collect()
}

fn binding(e: &wgpu::BindGroupLayoutEntry, module: &naga::Module) -> Result<Binding, WebError> {
    let name = module
        .global_variables
        .iter()
        .find(|(_, g)| g.binding.as_ref().is_some_and(|b| b.group == 0 && b.binding == e.binding))
        .and_then(|(_, g)| g.name.clone())
        .ok_or_else(|| WebError::Layout(format!("binding {} is declared in Rust but not in common.wgsl", e.binding)))?;
    let mut visibility = Vec::new();
    if e.visibility.contains(wgpu::ShaderStages::VERTEX) {
        visibility.push("vertex".to_owned());
    }
    if e.visibility.contains(wgpu::ShaderStages::FRAGMENT) {
        visibility.push("fragment".to_owned());
    }
    if e.visibility.contains(wgpu::ShaderStages::COMPUTE) {
        visibility.push("compute".to_owned());
    }
    let unsupported = || WebError::Layout(format!("binding {}: a type the page does not build", e.binding));
    let (kind, ty, view_dimension) = match e.ty {
        wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, .. } => {
            ("buffer", "uniform".to_owned(), None)
        }
        wgpu::BindingType::Texture { sample_type, view_dimension, multisampled: false } => {
            let sample = match sample_type {
                wgpu::TextureSampleType::Float { filterable: true } => "float",
                wgpu::TextureSampleType::Float { filterable: false } => "unfilterable-float",
                wgpu::TextureSampleType::Uint => "uint",
                wgpu::TextureSampleType::Sint => "sint",
                wgpu::TextureSampleType::Depth => "depth",
            };
            let dim = match view_dimension {
                wgpu::TextureViewDimension::D1 => "1d",
                wgpu::TextureViewDimension::D2 => "2d",
                wgpu::TextureViewDimension::D2Array => "2d-array",
                wgpu::TextureViewDimension::Cube => "cube",
                wgpu::TextureViewDimension::CubeArray => "cube-array",
                wgpu::TextureViewDimension::D3 => "3d",
            };
            ("texture", sample.to_owned(), Some(dim.to_owned()))
        }
        wgpu::BindingType::Sampler(s) => {
            let ty = match s {
                wgpu::SamplerBindingType::Filtering => "filtering",
                wgpu::SamplerBindingType::NonFiltering => "non-filtering",
                wgpu::SamplerBindingType::Comparison => "comparison",
            };
            ("sampler", ty.to_owned(), None)
        }
        _ => return Err(unsupported()),
    };
    if e.count.is_some() {
        return Err(unsupported());
    }
    Ok(Binding { binding: e.binding, name, visibility, kind: kind.to_owned(), ty, view_dimension })
}

/// A texture format's WebGPU name; an error for one WebGPU does not have.
pub fn texture_format(f: wgpu::TextureFormat) -> Result<String, WebError> {
    use wgpu::TextureFormat as F;
    let name = match f {
        F::R8Unorm => "r8unorm",
        F::R8Uint => "r8uint",
        F::R16Uint => "r16uint",
        F::R32Uint => "r32uint",
        F::R32Float => "r32float",
        F::Rgba8Unorm => "rgba8unorm",
        F::Rgba8UnormSrgb => "rgba8unorm-srgb",
        F::Bgra8Unorm => "bgra8unorm",
        F::Rgba16Float => "rgba16float",
        F::Rgba32Uint => "rgba32uint",
        F::Rgba32Float => "rgba32float",
        F::Depth32Float => "depth32float",
        F::Depth24Plus => "depth24plus",
        other => return Err(WebError::Layout(format!("{other:?} has no WebGPU name the page knows"))),
    };
    Ok(name.to_owned())
}

/// WebGPU's render target pixel byte cost and alignment of the colour formats the
/// page may be asked to render to (the spec's texture format capabilities table).
fn target_cost(format: &str) -> Option<(u32, u32)> {
    Some(match format {
        "r8unorm" | "r8uint" | "r8sint" => (1, 1),
        "r16uint" | "r16sint" | "r16float" => (2, 2),
        "r32uint" | "r32sint" | "r32float" => (4, 4),
        "rgba8unorm" | "rgba8unorm-srgb" | "bgra8unorm" | "bgra8unorm-srgb" => (8, 1),
        "rgba16float" => (8, 2),
        "rgba32uint" | "rgba32float" => (16, 4),
        _ => return None,
    })
}

/// The bytes per sample of a set of colour targets, by WebGPU's rule; an error for a
/// format WebGPU cannot render to.
pub fn color_bytes_per_sample(targets: &[String]) -> Result<u32, WebError> {
    targets.iter().try_fold(0u32, |total, f| {
        let (cost, align) =
            target_cost(f).ok_or_else(|| WebError::Layout(format!("{f} is not a colour target WebGPU renders to")))?;
        Ok(total.next_multiple_of(align) + cost)
    })
}

fn vertex_format(f: wgpu::VertexFormat) -> Result<String, WebError> {
    let name = match f {
        wgpu::VertexFormat::Float32 => "float32",
        wgpu::VertexFormat::Float32x2 => "float32x2",
        wgpu::VertexFormat::Float32x3 => "float32x3",
        wgpu::VertexFormat::Float32x4 => "float32x4",
        wgpu::VertexFormat::Uint32 => "uint32",
        wgpu::VertexFormat::Unorm8x4 => "unorm8x4",
        other => return Err(WebError::Layout(format!("vertex format {other:?} has no WebGPU name the page knows"))),
    };
    Ok(name.to_owned())
}

fn primitive(p: wgpu::PrimitiveState) -> Primitive {
    Primitive {
        topology: match p.topology {
            wgpu::PrimitiveTopology::TriangleStrip => "triangle-strip",
            wgpu::PrimitiveTopology::TriangleList => "triangle-list",
            wgpu::PrimitiveTopology::LineList => "line-list",
            wgpu::PrimitiveTopology::LineStrip => "line-strip",
            wgpu::PrimitiveTopology::PointList => "point-list",
        }
        .to_owned(),
        front_face: match p.front_face {
            wgpu::FrontFace::Ccw => "ccw",
            wgpu::FrontFace::Cw => "cw",
        }
        .to_owned(),
        cull_mode: match p.cull_mode {
            None => "none",
            Some(wgpu::Face::Front) => "front",
            Some(wgpu::Face::Back) => "back",
        }
        .to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude_gpu::uniforms::{FrameUniforms, SceneTiles};

    #[test]
    fn the_exported_frame_block_is_the_rust_struct() {
        let frame: FrameUniforms = bytemuck::Zeroable::zeroed();
        let layout = Layout::new(bytemuck::bytes_of(&frame), &[0; std::mem::size_of::<SceneTiles>()]).unwrap();
        assert_eq!(layout.frame.size as usize, std::mem::size_of::<FrameUniforms>());
        let f = |n: &str| layout.frame.field(n).unwrap_or_else(|| panic!("no field {n}")).clone();
        assert_eq!(f("view_proj").offset as usize, std::mem::offset_of!(FrameUniforms, view_proj));
        assert_eq!((f("view_proj").count, f("view_proj").column_stride), (16, 16));
        assert_eq!(f("eye").offset as usize, std::mem::offset_of!(FrameUniforms, eye));
        assert_eq!(f("height_scale").offset as usize, std::mem::offset_of!(FrameUniforms, height_scale));
        assert_eq!(f("tile_bounds").scalar, "u32");
        assert_eq!(layout.tiles.size as usize, std::mem::size_of::<SceneTiles>());
        // Every binding the renderer declares is exported (the heightmap holds the
        // pyramid: no binding 8).
        assert_eq!(layout.bindings.len(), 9);
        assert!(layout.bindings.iter().all(|b| b.name != "height_pyramid"));
        // The tile table of a streamed tileset: a placeholder the page binds, never reads.
        assert_eq!((layout.bindings[8].name.as_str(), layout.bindings[8].ty.as_str()), ("tile_table", "uint"));
        assert_eq!(layout.bindings[0].name, "frame");
        assert_eq!(layout.targets[0], "rgba8unorm");
    }

    #[test]
    fn every_format_and_binding_is_one_webgpu_has() {
        let frame: FrameUniforms = bytemuck::Zeroable::zeroed();
        let layout = Layout::new(bytemuck::bytes_of(&frame), &[0; std::mem::size_of::<SceneTiles>()]).unwrap();
        // Textures: r32float is sampled as unfilterable-float (no float32-filterable
        // needed), the tile table's r32uint as uint; every view dimension is core.
        for b in layout.bindings.iter().filter(|b| b.kind == "texture") {
            assert!(["float", "unfilterable-float", "uint"].contains(&b.ty.as_str()), "{b:?}");
            assert!(["2d", "2d-array", "3d"].contains(&b.view_dimension.as_deref().unwrap()), "{b:?}");
        }
        // The five targets: 8 + 1, aligned to 4, + 16 + 4 + 4 = 36 bytes a pixel, over
        // WebGPU's default of 32, so the page asks for the adapter's limit (and says so
        // where it is lower).
        assert_eq!(layout.color_bytes_per_sample, 36);
        assert!(color_bytes_per_sample(&["rgb9e5ufloat".into()]).is_err());
        assert_eq!(layout.depth_format, "depth32float");
    }
}
