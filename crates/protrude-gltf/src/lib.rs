//! glTF 2.0 files (`.glb` or `.gltf`) as [`protrude::Model`]s: every triangle of the
//! file's default scene, in world space, with its material's base colour.
//!
//! What is read: the default scene (or the first, or, in a file without scenes, every
//! mesh), its node hierarchy's transforms, primitives of the modes `TRIANGLES`,
//! `TRIANGLE_STRIP` and `TRIANGLE_FAN`, their `POSITION`s (floats, or the integers of
//! `KHR_mesh_quantization`, as gltfpack writes them) and indices, and each triangle's
//! colour: the material's `baseColorFactor`, times the mean of its `COLOR_0` vertex
//! colours where present, times the mean of its `baseColorTexture` over the triangle
//! where there is one (PNG or JPEG, in the file, in a data URI or beside it; with
//! `KHR_texture_transform`; see [`texture`]). Skins, morph targets and animations are
//! not read: a model is drawn in its rest pose with one colour a triangle.
//!
//! Axes: glTF is +Y up, metres; a protrude world is +Z up. A file's point `(x, y, z)`
//! goes to `(x, -z, y)`, scaled and moved to the placement's position, so a model built
//! standing on its origin stands on that point, its front (+Z in glTF) facing -y
//! (south).
//!
//! Every failure is one [`protrude::Error::Model`] naming the file: a missing or
//! unreadable file, a malformed document, a buffer or accessor that points outside its
//! data, an index past the last vertex, a primitive mode that is not triangles, a
//! required extension (Draco, meshopt compression) this reader does not decode, a URI
//! it does not follow, a texture image that cannot be read or decoded, or no triangle
//! at all. The reader checks every accessor's byte range before reading it,
//! so no malformed file reaches a slice out of bounds.

mod accessor;
pub mod texture;
mod uri;

use accessor::Integers;
use glam::{Mat4, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use protrude::model::{Model, ModelPlacement, MAX_TRIANGLES};
use protrude::Error;
use std::path::Path;

/// The largest model file read (bytes): far above any model that belongs in a street.
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// The deepest node hierarchy followed (a hierarchy deeper than this is malformed or
/// hostile; real files are a few levels deep).
pub const MAX_NODE_DEPTH: usize = 64;

/// Reads the model `placement` names and puts it where it says, at `default_position`
/// where it gives none.
pub fn load_placed(placement: &ModelPlacement, default_position: Vec3) -> Result<Model, Error> {
    let position = placement.position.unwrap_or(default_position);
    let to_world = Mat4::from_translation(position)
        * Mat4::from_scale(Vec3::splat(placement.scale))
        // glTF's +Y up, +Z toward the viewer, to protrude's +Z up: (x, y, z) -> (x, -z, y).
        * Mat4::from_cols(Vec4::X, Vec4::Z, -Vec4::Y, Vec4::W);
    load(&placement.path, to_world)
}

/// Reads every triangle of the glTF file at `path`, each corner taken through its node
/// transforms and then `to_world`.
pub fn load(path: &Path, to_world: Mat4) -> Result<Model, Error> {
    let bad = |reason: String| Error::Model { path: path.to_path_buf(), reason };
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > MAX_FILE_BYTES {
        return Err(bad(format!("{len} bytes, more than the {MAX_FILE_BYTES} a model file may have")));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    let invalid = |e: gltf::Error| bad(format!("not a valid glTF 2.0 file: {e}"));
    // A binary glTF's header gives the file's length, its own 12 bytes included; the
    // gltf crate subtracts those 12 unchecked.
    if let Some(header) = bytes.strip_prefix(b"glTF").and_then(|rest| rest.get(4..8)) {
        let length = u32::from_le_bytes(header.try_into().expect("4 bytes"));
        if length < 12 {
            return Err(bad(format!(
                "not a valid glTF 2.0 file: its GLB header gives a length of {length} bytes, less than the header itself"
            )));
        }
    }
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(&bytes).map_err(invalid)?;
    // gltf-json's own validation indexes the accessors with each POSITION's index
    // before checking it (and panics on a bad one): check that first.
    let json = document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) =
                primitive.attributes.get(&gltf::json::validation::Checked::Valid(gltf::Semantic::Positions))
            {
                if index.value() >= json.accessors.len() {
                    return Err(bad(format!(
                        "not a valid glTF 2.0 file: mesh {m} primitive {p}: POSITION names accessor {}, of {}",
                        index.value(),
                        json.accessors.len()
                    )));
                }
            }
        }
    }
    let mut root = document.into_json();
    if let Some(ext) = root.extensions_required.iter().find(|e| !SUPPORTED_EXTENSIONS.contains(&e.as_str())) {
        return Err(bad(format!("requires the extension {ext}, which this reader does not decode")));
    }
    // gltf-json refuses every required extension it does not implement itself
    // (KHR_mesh_quantization among them); the ones this reader handles are checked above.
    root.extensions_required.clear();
    let document = gltf::Document::from_json(root).map_err(invalid)?;
    let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // The gltf crate reads external buffers whole and panics on a path that does not
    // percent-decode: check them first.
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            uri::check(uri, base).map_err(|e| bad(format!("buffer {} {e}", buffer.index())))?;
        }
    }
    let buffers =
        gltf::import_buffers(&document, Some(base), blob).map_err(|e| bad(format!("cannot load its buffers: {e}")))?;
    let buffers: Vec<&[u8]> = buffers.iter().map(|b| &b.0[..]).collect();
    let mut images = texture::Images::new(&document, base, &buffers);

    let mut out = Triangles::default();
    let roots: Vec<(gltf::Node, Mat4)> = match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => scene.nodes().map(|n| (n, to_world)).collect(),
        None => Vec::new(),
    };
    if roots.is_empty() && document.scenes().len() == 0 {
        // No scene: every mesh where it is defined.
        for mesh in document.meshes() {
            read_mesh(&mesh, to_world, &buffers, &mut images, &mut out).map_err(bad)?;
        }
    }
    // Depth-first over the hierarchy, with the depth guarded (a malformed file may
    // make a node its own ancestor).
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots.into_iter().map(|(n, m)| (n, m, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth >= MAX_NODE_DEPTH {
            return Err(bad(format!("its node hierarchy is deeper than {MAX_NODE_DEPTH} levels (a cycle?)")));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let transform = parent * local;
        if !transform.is_finite() {
            return Err(bad(format!("node {} has a transform that is not finite", node.index())));
        }
        if let Some(mesh) = node.mesh() {
            read_mesh(&mesh, transform, &buffers, &mut images, &mut out).map_err(bad)?;
        }
        stack.extend(node.children().map(|c| (c, transform, depth + 1)));
    }
    if out.colors.is_empty() {
        return Err(bad(
            "holds no triangles (no mesh with a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive in its scene)"
                .into(),
        ));
    }
    Model::new(path, out.positions, out.colors)
}

/// Required extensions that change nothing this reader reads.
const SUPPORTED_EXTENSIONS: &[&str] = &["KHR_materials_unlit", "KHR_texture_transform", "KHR_mesh_quantization"];

/// The triangles read so far.
#[derive(Default)]
struct Triangles {
    positions: Vec<Vec3>,
    colors: Vec<[u8; 4]>,
}

/// Reads the triangles of every primitive of `mesh`, corners through `transform`.
fn read_mesh(
    mesh: &gltf::Mesh,
    transform: Mat4,
    buffers: &[&[u8]],
    images: &mut texture::Images,
    out: &mut Triangles,
) -> Result<(), String> {
    for primitive in mesh.primitives() {
        let at = || format!("mesh {} primitive {}", mesh.index(), primitive.index());
        let mode = primitive.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Err(format!("{}: the primitive mode {mode:?} is not supported (only triangles)", at()));
        }
        let position = primitive.get(&gltf::Semantic::Positions).ok_or_else(|| format!("{} has no POSITION", at()))?;
        // Floats, or KHR_mesh_quantization's integers (normalised or not).
        accessor::check(
            &position,
            &[Dimensions::Vec3],
            &[DataType::F32, DataType::I8, DataType::U8, DataType::I16, DataType::U16],
            buffers,
        )
        .map_err(|e| format!("{}: POSITION {e}", at()))?;
        let index = primitive.indices();
        if let Some(a) = &index {
            accessor::check(a, &[Dimensions::Scalar], &[DataType::U8, DataType::U16, DataType::U32], buffers)
                .map_err(|e| format!("{}: indices {e}", at()))?;
        }
        let color = primitive.get(&gltf::Semantic::Colors(0));
        if let Some(a) = &color {
            accessor::check(
                a,
                &[Dimensions::Vec3, Dimensions::Vec4],
                &[DataType::F32, DataType::U8, DataType::U16],
                buffers,
            )
            .map_err(|e| format!("{}: COLOR_0 {e}", at()))?;
        }
        let corners: Vec<Vec3> = accessor::read_floats::<3>(&position, buffers, Integers::AsDeclared)
            .into_iter()
            .map(|p| transform.transform_point3(Vec3::from(p)))
            .collect();
        let vertex_colors: Option<Vec<[f32; 4]>> =
            color.map(|a| accessor::read_floats::<4>(&a, buffers, Integers::Normalized));
        let texture = texture::lookup(&primitive, images, buffers).map_err(|e| format!("{}: {e}", at()))?;
        let reader = primitive.reader(|b| buffers.get(b.index()).copied());
        let indices: Vec<u32> = match index {
            Some(_) => {
                reader.read_indices().ok_or_else(|| format!("{}: indices cannot be read", at()))?.into_u32().collect()
            }
            None => (0..corners.len() as u32).collect(),
        };
        // Every per-vertex array must cover every index.
        let vertices = corners
            .len()
            .min(vertex_colors.as_ref().map_or(usize::MAX, Vec::len))
            .min(texture.as_ref().map_or(usize::MAX, texture::Lookup::len));
        if let Some(i) = indices.iter().find(|&&i| i as usize >= vertices) {
            return Err(format!("{}: index {i} is out of range ({vertices} vertices)", at()));
        }
        let triangles = match mode {
            Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect::<Vec<_>>(),
            // Strips alternate their winding so every triangle faces the same way.
            Mode::TriangleStrip => (2..indices.len())
                .map(|k| {
                    if k % 2 == 0 {
                        [indices[k - 2], indices[k - 1], indices[k]]
                    } else {
                        [indices[k - 1], indices[k - 2], indices[k]]
                    }
                })
                .collect(),
            _ => (2..indices.len()).map(|k| [indices[0], indices[k - 1], indices[k]]).collect(),
        };
        if out.colors.len() + triangles.len() > MAX_TRIANGLES {
            return Err(format!("more than the {MAX_TRIANGLES} triangles a model may have"));
        }
        let factor = Vec4::from(primitive.material().pbr_metallic_roughness().base_color_factor());
        for t in triangles {
            let mut linear = factor;
            if let Some(vc) = &vertex_colors {
                let mean = t.iter().map(|&i| Vec4::from(vc[i as usize])).sum::<Vec4>() / 3.0;
                linear *= mean;
            }
            if let Some(texture) = &texture {
                linear *= texture.mean(t).extend(1.0);
            }
            out.positions.extend(t.iter().map(|&i| corners[i as usize]));
            out.colors.push(display_color(linear));
        }
    }
    Ok(())
}

/// A linear RGBA colour as the 8-bit, sRGB-encoded value images store.
fn display_color(linear: Vec4) -> [u8; 4] {
    let encode = |c: f32| {
        let c = c.clamp(0.0, 1.0);
        let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0).round() as u8
    };
    [encode(linear.x), encode(linear.y), encode(linear.z), 255]
}
