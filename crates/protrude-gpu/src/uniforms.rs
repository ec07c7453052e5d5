//! The uniform block every method reads.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use protrude::{Camera, ImageSize, MarchSettings, Scene};

/// Per-frame uniforms. Keep in sync with `FrameUniforms` in `shaders/common.wgsl`;
/// the test `uniform_layout_matches_wgsl` compares both layouts through naga.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (w unused).
    pub eye: [f32; 4],
    /// Base quad corner with the smallest x, y.
    pub base_min: [f32; 2],
    /// Base quad corner with the largest x, y.
    pub base_max: [f32; 2],
    /// World height of a heightmap value of 1.
    pub height_scale: f32,
    /// Linear search steps.
    pub linear_steps: u32,
    /// Binary search steps.
    pub binary_steps: u32,
    /// Padding to a 16-byte multiple.
    pub _pad: u32,
}

impl FrameUniforms {
    /// The uniforms for one frame.
    pub fn new(scene: &Scene, camera: &Camera, size: ImageSize, march: MarchSettings) -> Self {
        let view_proj: Mat4 = camera.view_proj(size);
        FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            eye: Vec4::from((camera.eye, 1.0)).to_array(),
            base_min: scene.base.min.to_array(),
            base_max: scene.base.max.to_array(),
            height_scale: scene.height_scale(),
            linear_steps: march.linear_steps,
            binary_steps: march.binary_steps,
            _pad: 0,
        }
    }
}
