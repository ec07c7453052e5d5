//! The scene's models ([`protrude::model`]) on the GPU: one vertex buffer of every
//! triangle, uploaded with the scene, drawn into a frame beside any method
//! (`shaders/models.wgsl`; its pipeline is in [`crate::pipelines`]).

use crate::context::GpuContext;
use crate::error::GpuError;
use bytemuck::{Pod, Zeroable};
use protrude::Model;
use wgpu::util::DeviceExt;

/// One corner of a model triangle. Keep in sync with `ModelVertex` in
/// `shaders/models.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ModelVertex {
    /// World position.
    position: [f32; 3],
    /// The triangle's display colour, RGBA8.
    color: [u8; 4],
}

/// The vertex layout of [`ModelVertex`]: position (3 x f32) and colour (4 x unorm8).
pub const VERTEX_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<ModelVertex>() as wgpu::BufferAddress,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Unorm8x4],
};

/// The vertices of every triangle of `models`, three a triangle, in order: what the
/// renderer uploads (and the web export writes).
pub fn vertices(models: &[Model]) -> Vec<ModelVertex> {
    models
        .iter()
        .flat_map(|m| {
            m.positions()
                .iter()
                .enumerate()
                .map(|(i, p)| ModelVertex { position: p.to_array(), color: m.colors()[i / 3] })
        })
        .collect()
}

/// Every model triangle of a scene, three vertices each.
pub(crate) struct GpuModels {
    vertices: wgpu::Buffer,
    count: u32,
}

impl GpuModels {
    /// Uploads `models`; `None` when there are none. Fails, saying so, when the
    /// triangles do not fit the device's largest buffer.
    pub(crate) fn upload(ctx: &GpuContext, models: &[Model]) -> Result<Option<Self>, GpuError> {
        let vertices = vertices(models);
        if vertices.is_empty() {
            return Ok(None);
        }
        let bytes = (vertices.len() * std::mem::size_of::<ModelVertex>()) as u64;
        let limit = ctx.device.limits().max_buffer_size;
        if bytes > limit {
            return Err(GpuError::Wgpu {
                doing: "uploading the scene's models",
                message: format!(
                    "{} triangles need {bytes} bytes of vertices, more than the device's largest buffer ({limit} bytes)",
                    vertices.len() / 3
                ),
            });
        }
        let buffer = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("model vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        Ok(Some(GpuModels { vertices: buffer, count: vertices.len() as u32 }))
    }

    /// Draws every triangle (the models' pipeline and the scene's bind group set).
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.count, 0..1);
    }
}
