//! The uniform block every method reads.

use crate::tiles::TileLayout;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use protrude::facade::FACADE_STYLES;
use protrude::overflow::{aux_face_edges, extended_quad};
use protrude::{Camera, ImageSize, Method, RenderSettings, Scene};

/// Per-frame uniforms. Keep in sync with `FrameUniforms` in `shaders/common.wgsl`;
/// the test `uniform_layout_matches_wgsl` compares both layouts through naga.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position (w unused).
    pub eye: [f32; 4],
    /// Base quad corner with the smallest x, y: where the textures lie.
    pub base_min: [f32; 2],
    /// Base quad corner with the largest x, y.
    pub base_max: [f32; 2],
    /// The polygon actually drawn: the base quad, or the enlarged one of
    /// `protruded-extended` (§3.2.1).
    pub draw_min: [f32; 2],
    /// The drawn polygon's other corner.
    pub draw_max: [f32; 2],
    /// World size of one facade tile: along the wall, up the wall (one storey).
    pub facade_tile: [f32; 2],
    /// World height of a heightmap value of 1.
    pub height_scale: f32,
    /// Linear search steps.
    pub linear_steps: u32,
    /// Binary search steps.
    pub binary_steps: u32,
    /// Steep-wall threshold on `b - a` (§4.2), heightmap units.
    pub delta: f32,
    /// Border edges with an auxiliary face (§3.2.2), bit `Edge as u32`.
    pub aux_edges: u32,
    /// Number of styles in the facade atlas.
    pub facade_styles: u32,
    /// 1: the depth-based methods read the textures as repeating (Fig. 3d).
    pub tiled: u32,
    /// Padding to a 16-byte multiple.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

impl FrameUniforms {
    /// The uniforms for one frame of `method`.
    pub fn new(scene: &Scene, camera: &Camera, size: ImageSize, method: Method, settings: &RenderSettings) -> Self {
        let view_proj: Mat4 = camera.view_proj(size);
        let drawn = if method == Method::ProtrudedExtended { extended_quad(scene, camera) } else { scene.base };
        FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            eye: Vec4::from((camera.eye, 1.0)).to_array(),
            base_min: scene.base.min.to_array(),
            base_max: scene.base.max.to_array(),
            draw_min: drawn.min.to_array(),
            draw_max: drawn.max.to_array(),
            facade_tile: settings.steep.facade_panel.to_array(),
            height_scale: scene.height_scale(),
            linear_steps: settings.march.linear_steps,
            binary_steps: settings.march.binary_steps,
            delta: settings.steep.delta,
            aux_edges: match (method.uses_aux_faces(), settings.aux_edges) {
                (false, _) => 0,
                (true, Some(mask)) => mask & 0b1111,
                (true, None) => aux_face_edges(&scene.base, camera),
            },
            facade_styles: FACADE_STYLES,
            tiled: u32::from(settings.tiled && method.is_depth_based()),
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        }
    }
}

/// The scene's tile grids (see [`crate::tiles`]), written once when the scene is
/// uploaded. Keep in sync with `SceneTiles` in `shaders/common.wgsl`; the test
/// `uniform_layout_matches_wgsl` compares both layouts through naga.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SceneTiles {
    /// The heightmap's grid, which is also the ground's: one base polygon per tile.
    pub height: TileLayout,
    /// The colour texture's grid.
    pub color: TileLayout,
    /// The facade map's grid.
    pub facade: TileLayout,
}
