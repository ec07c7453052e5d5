//! The uniform block every method reads.

use crate::tiles::TileLayout;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec2, Vec3, Vec4};
use protrude::facade::FACADE_STYLES;
use protrude::overflow::{aux_face_edges, extended_quad};
use protrude::{BaseQuad, Camera, DebugView, ImageSize, Method, RenderSettings};

/// What the frame uniforms need of an uploaded scene, besides the camera and the
/// settings: plain numbers, from a [`crate::GpuScene`] (`(&gpu_scene).into()`) or from
/// an upload plan ([`crate::upload_plan::UploadPlan::uniform_scene`]) where no device
/// is open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformScene {
    /// The base polygon the textures lie on.
    pub base: BaseQuad,
    /// World height of a heightfield value of 1.
    pub height_scale: f32,
    /// The world height of the scene's tallest column.
    pub top: f32,
    /// The exact method's traversal cap ([`crate::GpuScene::iteration_cap`]).
    pub iteration_cap: u32,
}

/// Per-frame uniforms. Keep in sync with `FrameUniforms` in `shaders/common.wgsl`;
/// the test `uniform_layout_matches_wgsl` compares both layouts through naga.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// The pixel rays of the methods that start from the eye (`protruded-exact`):
    /// the direction through the point `(x, y)` of normalised device coordinates is
    /// `ray_x * x + ray_y * y + ray_0` (w unused). Derived in f64 from the inverse of
    /// `view_proj`, so they are the rays the rasteriser and the truth use; a shader
    /// that inverted the projection in f32 would lose a part in 10^4 of direction to
    /// cancellation with a near plane this close.
    pub ray_x: [f32; 4],
    /// See `ray_x`.
    pub ray_y: [f32; 4],
    /// See `ray_x`.
    pub ray_0: [f32; 4],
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
    /// World size of one facade panel: along the wall, up the wall (one storey).
    pub facade_panel: [f32; 2],
    /// The render target's size in pixels.
    pub viewport: [f32; 2],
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
    pub repeat_textures: u32,
    /// The smallest height step, heightmap units, whose face is a wall
    /// ([`protrude::MIN_WALL_STEP`]).
    pub min_wall_step: f32,
    /// The exact method's safety cap on traversal iterations per pixel.
    pub iteration_cap: u32,
    /// 1: paint search iterations as a heat map ([`protrude::DebugView::Iterations`]).
    pub debug_iterations: u32,
    /// The iteration count painted hottest.
    pub debug_scale: f32,
    /// 1: the protruded searches start at the first block top the ray comes down to
    /// ([`protrude::RenderSettings::tile_bounds`]).
    pub tile_bounds: u32,
    /// The unit world direction toward the sun (w unused; [`protrude::Sun::direction`]).
    pub sun: [f32; 4],
    /// Bit 0: lit; bit 1: cast shadows ([`protrude::Lighting`]). 0: unlit, today's image.
    pub light: u32,
    /// The tallest column of the scene, heightmap units: where shadow rays leave the
    /// volume.
    pub volume_top: f32,
    /// The texture filter of the found point's colour: 0 nearest (level 0), 1 mip
    /// ([`protrude::TextureFilter`]; `FILTER_*` in `shaders/shared/common.wgsl`).
    pub texture_filter: u32,
    /// 1: tint each pixel by the way it was drawn, mesh or walk
    /// ([`protrude::DebugView::Method`]).
    pub debug_method: u32,
    /// `hybrid`'s walk's box: the texels `[x0, y0, x1, y1)` of the tiles it walks this
    /// frame, and below, their tallest column, heightmap units (read by `hybrid`'s
    /// pipelines only: `protruded-exact` walks the whole volume).
    pub walk_box: [u32; 4],
    /// See `walk_box`.
    pub walk_top: f32,
    /// Padding to a 16-byte multiple.
    pub _walk_pad: [u32; 3],
    /// `hybrid`'s ground tiles drawn as mesh this frame, one bit per tile (tile `i` is
    /// bit `i % 32` of word `i / 32`, four words a vector): the walk skips them
    /// ([`crate::hybrid`]). Tiles past [`MESH_TILE_BITS`] are always walked.
    pub mesh_tiles: [[u32; 4]; MESH_TILE_WORDS / 4],
}

/// The words of [`FrameUniforms::mesh_tiles`].
pub const MESH_TILE_WORDS: usize = 256;
/// The ground tiles `hybrid` can draw as mesh: the bits of [`FrameUniforms::mesh_tiles`].
pub const MESH_TILE_BITS: usize = MESH_TILE_WORDS * 32;

impl FrameUniforms {
    /// The uniforms for one frame of `method` drawing `scene`.
    pub fn new(
        scene: impl Into<UniformScene>,
        camera: &Camera,
        size: ImageSize,
        method: Method,
        settings: &RenderSettings,
    ) -> Self {
        Self::jittered(scene, camera, size, method, settings, Vec2::ZERO)
    }

    /// As [`FrameUniforms::new`], with the image shifted by `jitter` pixels (right and
    /// down): the sub-pixel offsets a viewer averages over for anti-aliasing. The
    /// projection and the pixel rays move together, so every method samples the
    /// shifted pixel centres; a zero jitter leaves the matrix untouched (bit-identical
    /// to `new`).
    pub fn jittered(
        scene: impl Into<UniformScene>,
        camera: &Camera,
        size: ImageSize,
        method: Method,
        settings: &RenderSettings,
        jitter: Vec2,
    ) -> Self {
        let mut view_proj: Mat4 = camera.view_proj(size);
        if jitter != Vec2::ZERO {
            // Clip x runs right and y up; a shift of one pixel is 2 / side in NDC.
            let ndc = Vec3::new(2.0 * jitter.x / size.width as f32, -2.0 * jitter.y / size.height as f32, 0.0);
            view_proj = Mat4::from_translation(ndc) * view_proj;
        }
        let rays = PixelRayBasis::new(view_proj);
        let scene: UniformScene = scene.into();
        let base = scene.base;
        let top = scene.top;
        let drawn = if method == Method::ProtrudedExtended { extended_quad(base, top, camera) } else { base };
        FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            ray_x: rays.x,
            ray_y: rays.y,
            ray_0: rays.origin,
            eye: Vec4::from((camera.eye, 1.0)).to_array(),
            base_min: base.min.to_array(),
            base_max: base.max.to_array(),
            draw_min: drawn.min.to_array(),
            draw_max: drawn.max.to_array(),
            facade_panel: settings.steep.facade_panel.to_array(),
            viewport: [size.width as f32, size.height as f32],
            height_scale: scene.height_scale,
            linear_steps: settings.march.linear_steps,
            binary_steps: settings.march.binary_steps,
            delta: settings.steep.delta,
            aux_edges: match (method.uses_aux_faces(), settings.aux_edges) {
                (false, _) => 0,
                (true, Some(mask)) => mask & 0b1111,
                (true, None) => aux_face_edges(&base, camera),
            },
            facade_styles: FACADE_STYLES,
            repeat_textures: u32::from(settings.repeat_textures && method.is_depth_based()),
            min_wall_step: protrude::MIN_WALL_STEP,
            iteration_cap: scene.iteration_cap,
            debug_iterations: u32::from(settings.debug == DebugView::Iterations),
            debug_scale: settings.debug_scale.max(1.0),
            tile_bounds: u32::from(settings.tile_bounds),
            sun: settings.light.sun.direction().extend(0.0).to_array(),
            light: light_bits(&settings.light),
            volume_top: top / scene.height_scale,
            texture_filter: filter_code(settings.filter),
            debug_method: u32::from(settings.debug == DebugView::Method),
            walk_box: [0; 4],
            walk_top: 0.0,
            _walk_pad: [0; 3],
            mesh_tiles: [[0; 4]; MESH_TILE_WORDS / 4],
        }
    }
}

/// The shaders' light bits of `light` (`LIGHT_LIT`, `LIGHT_SHADOWS` in
/// `shaders/shared/common.wgsl`): the uniform's value, and a pipeline's constant
/// ([`crate::pipelines::Specialisation`]).
pub fn light_bits(light: &protrude::Lighting) -> u32 {
    u32::from(light.lit) | (u32::from(light.shadows) << 1)
}

/// The shaders' code of `filter` (`FILTER_NEAREST`, `FILTER_MIP`).
pub fn filter_code(filter: protrude::TextureFilter) -> u32 {
    match filter {
        protrude::TextureFilter::Nearest => 0,
        protrude::TextureFilter::Mip => 1,
    }
}

/// The direction of the ray through normalised device coordinates `(x, y)` is
/// `x * self.x + y * self.y + self.origin`.
struct PixelRayBasis {
    x: [f32; 4],
    y: [f32; 4],
    origin: [f32; 4],
}

impl PixelRayBasis {
    /// The basis of `view_proj`'s rays: the point `(x, y, 0, 1)` of clip space (depth
    /// 0, infinitely far in the reverse, infinite projection) is the homogeneous world
    /// point `c0 x + c1 y + c3` (columns of the inverse) with w = 0, a direction: the
    /// pixel's line's, linear in x and y, and free of the eye (see `Camera::ray`).
    fn new(view_proj: Mat4) -> Self {
        let inv = view_proj.as_dmat4().inverse();
        let (x, y, origin) = (inv.x_axis.truncate(), inv.y_axis.truncate(), inv.w_axis.truncate());
        let scale = 1.0 / origin.length();
        let out = |v: glam::DVec3| (v * scale).as_vec3().extend(0.0).to_array();
        PixelRayBasis { x: out(x), y: out(y), origin: out(origin) }
    }
}

/// The scene's tile grids (see [`crate::tiles`]), written once when the scene is
/// uploaded. Keep in sync with `SceneTiles` in `shaders/common.wgsl`; the test
/// `uniform_layout_matches_wgsl` compares both layouts through naga.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SceneTiles {
    /// The heightmap's grid, which is also the ground's: one base polygon per tile.
    pub height: TileLayout,
    /// The colour texture's grid.
    pub color: TileLayout,
    /// The facade map's grid.
    pub facade: TileLayout,
    /// The heightmap's mip levels: its maximum pyramid (see [`crate::pyramid`]).
    pub height_levels: u32,
    /// Padding to a 16-byte multiple.
    pub _pad: [u32; 3],
}
