//! The `mesh` method's geometry on the GPU: the column surface as triangles
//! ([`protrude::mesh`]), one vertex and one index buffer per ground tile, built once
//! per [`crate::GpuScene`] the first time the method draws it.
//!
//! The mesh is in grid coordinates and heightmap units (the vertex stage applies the
//! base quad and the height scale), so it depends only on the heightfield and the
//! ground's tile grid, both fixed when the scene is uploaded: nothing can pair it with
//! the wrong scene, and changing the height scale keeps it.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::tile_shapes::TileShapes;
use crate::tiles::TileGrid;
use protrude::mesh::{ColumnMesh, MeshLimits, MeshVertex};
use protrude::Heightfield;
use std::sync::Arc;
use std::time::Instant;
use wgpu::util::DeviceExt;

/// The most bytes of vertices and indices a scene's mesh may take, in all: 2 GiB
/// ([`MeshLimits::DEFAULT_MAX_BYTES`]). Each chunk's buffers must also fit the
/// device's largest buffer.
pub const MESH_BYTE_BUDGET: u64 = MeshLimits::DEFAULT_MAX_BYTES;

/// The vertex layout of [`MeshVertex`]: grid position (3 x f32) and face code (u32).
/// Keep in sync with `MeshVertex` in `shaders/mesh.wgsl`.
pub const VERTEX_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<MeshVertex>() as wgpu::BufferAddress,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32],
};

/// What a scene's mesh holds and what it cost to build.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshStats {
    /// Faces after greedy merging (rectangles), before splitting at T-junctions.
    pub quads: u64,
    /// Triangles drawn when the whole scene is in view.
    pub triangles: u64,
    /// Bytes of the vertex buffers (16 per vertex).
    pub vertex_bytes: u64,
    /// Bytes of the index buffers (u32 indices).
    pub index_bytes: u64,
    /// Chunks: one per ground tile.
    pub chunks: u32,
    /// The most triangles of one chunk.
    pub largest_chunk_triangles: u64,
    /// Wall-clock time of the build, meshing on the CPU and buffer creation, in ms.
    pub build_ms: f64,
}

/// One ground tile's triangles.
struct Chunk {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// A scene's mesh on the GPU, chunk `i` being ground tile (layer) `i`'s.
pub(crate) struct GpuMesh {
    chunks: Vec<Chunk>,
    shape: Arc<TileShapes>,
    stats: MeshStats,
}

impl GpuMesh {
    /// Meshes `hf` in the tiles of `ground` and uploads it. A mesh over
    /// [`MESH_BYTE_BUDGET`] or with a chunk over the device's largest buffer is an
    /// error saying so, found before the memory is spent.
    pub(crate) fn build(ctx: &GpuContext, hf: &Heightfield, ground: &TileGrid) -> Result<Self, GpuError> {
        let start = Instant::now();
        let limits = MeshLimits { max_bytes: MESH_BYTE_BUDGET, max_buffer_bytes: ctx.device.limits().max_buffer_size };
        let mesh = ColumnMesh::build(hf, ground.tile, limits)?;
        let out_of_memory = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let invalid = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let buffer = |label, contents: &[u8], usage| {
            ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let chunks = mesh
            .chunks
            .iter()
            .map(|c| Chunk {
                vertices: buffer("mesh vertices", bytemuck::cast_slice(&c.vertices), wgpu::BufferUsages::VERTEX),
                indices: buffer("mesh indices", bytemuck::cast_slice(&c.indices), wgpu::BufferUsages::INDEX),
                index_count: c.indices.len() as u32,
            })
            .collect();
        let failed = |e: wgpu::Error| GpuError::Wgpu { doing: "uploading the mesh", message: e.to_string() };
        if let Some(e) = pollster::block_on(invalid.pop()) {
            return Err(failed(e));
        }
        if let Some(e) = pollster::block_on(out_of_memory.pop()) {
            return Err(failed(e));
        }
        let stats = MeshStats {
            quads: mesh.quads(),
            triangles: mesh.triangles(),
            vertex_bytes: mesh.vertex_bytes(),
            index_bytes: mesh.index_bytes(),
            chunks: mesh.chunks.len() as u32,
            largest_chunk_triangles: mesh.chunks.iter().map(|c| c.triangles()).max().unwrap_or(0),
            build_ms: start.elapsed().as_secs_f64() * 1e3,
        };
        Ok(GpuMesh { chunks, shape: Arc::new(TileShapes::of(hf, &mesh, ground)), stats })
    }

    /// What it holds and cost.
    pub(crate) fn stats(&self) -> MeshStats {
        self.stats
    }

    /// What `hybrid`'s cost model reads of it.
    pub(crate) fn shape(&self) -> Arc<TileShapes> {
        self.shape.clone()
    }

    /// Each chunk's triangles, by ground tile.
    pub(crate) fn chunk_triangles(&self) -> Vec<u64> {
        self.chunks.iter().map(|c| u64::from(c.index_count / 3)).collect()
    }

    /// Draws the chunks of ground tiles `layers`.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, layers: std::ops::Range<u32>) {
        for chunk in &self.chunks[layers.start as usize..layers.end as usize] {
            pass.set_vertex_buffer(0, chunk.vertices.slice(..));
            pass.set_index_buffer(chunk.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..chunk.index_count, 0, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::mesh::{face_code, Facing, FACE_CLASS_BITS};
    use protrude::PixelClass;

    #[test]
    fn the_shader_reads_vertices_and_face_codes_as_the_mesher_writes_them() {
        // The value of a `u32` constant of the resolved `mesh.wgsl`.
        let wgsl_const = |name: &str| crate::shaders::validation::const_u32("mesh.wgsl", name);
        assert_eq!(wgsl_const("FACE_CLASS_BITS"), FACE_CLASS_BITS);
        for (name, facing) in [
            ("FACING_UP", Facing::Up),
            ("FACING_DOWN", Facing::Down),
            ("FACING_MINUS_X", Facing::MinusX),
            ("FACING_PLUS_X", Facing::PlusX),
            ("FACING_MINUS_Y", Facing::MinusY),
            ("FACING_PLUS_Y", Facing::PlusY),
        ] {
            assert_eq!(wgsl_const(name), facing as u32, "{name}");
            let code = face_code(PixelClass::Wall, facing);
            assert_eq!((code & 3, code >> FACE_CLASS_BITS), (PixelClass::Wall as u32, facing as u32));
        }
        // The layout: position at 0, face code at 12, 16 bytes a vertex.
        assert_eq!(std::mem::offset_of!(MeshVertex, grid), 0);
        assert_eq!(std::mem::offset_of!(MeshVertex, face), 12);
        assert_eq!(VERTEX_LAYOUT.array_stride, 16);
        let offsets: Vec<_> = VERTEX_LAYOUT.attributes.iter().map(|a| (a.shader_location, a.offset)).collect();
        assert_eq!(offsets, [(0, 0), (1, 12)]);
    }
}
