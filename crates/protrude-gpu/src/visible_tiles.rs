//! The ground tiles a frame draws: those whose geometry the view frustum may see
//! ([`crate::culling`]).

use crate::culling;
use crate::gpu_scene::GpuScene;
use crate::shaders::Geometry;
use protrude::{Camera, ImageSize, Method};

/// The runs of ground tiles a frame of `method` draws: those whose geometry the view
/// frustum may see ([`crate::culling`]). The base polygon of a tile is flat; the box
/// of `protruded-exact` reaches the tile's top, grown by more than the margin its
/// vertex stage adds; a tile's chunk of the mesh lies inside that box.
/// `protruded-extended`'s outer tiles reach out to its enlarged polygon: it draws
/// every tile.
pub(crate) fn visible_tiles(
    gpu_scene: &GpuScene,
    camera: &Camera,
    size: ImageSize,
    method: Method,
    geometry: Geometry,
) -> Vec<std::ops::Range<u32>> {
    let count = gpu_scene.ground_tiles().tile_count();
    if method == Method::ProtrudedExtended {
        return std::iter::once(0..count).collect();
    }
    let frustum = culling::Frustum::from_view_proj(camera.view_proj(size));
    let boxes: Vec<culling::Aabb> = (0..count)
        .map(|layer| {
            let mut b = gpu_scene.tile_volume(layer);
            if geometry == Geometry::BasePolygon {
                b.max.z = 0.0;
            }
            let size = (b.max - b.min).max_element();
            let margin = 2e-3 * camera.eye.distance(0.5 * (b.min + b.max)) + 1e-3 * size + 1e-6;
            culling::Aabb { min: b.min - margin, max: b.max + margin }
        })
        .collect();
    culling::visible_runs(&frustum, &boxes)
}
