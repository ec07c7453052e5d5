//! The 3D distance texture of Donnelly's per-pixel displacement mapping with distance
//! functions (GPU Gems 2, ch. 8, 2005).
//!
//! Placeholder until the method lands: an empty field.

use protrude::Scene;

/// A 3D grid of distances to the depth volume's surface, as R8Unorm texels.
#[derive(Clone, Debug)]
pub struct DistanceField {
    /// Width, height and depth in voxels.
    pub dims: [u32; 3],
    /// Row-major, slice by slice, slice 0 at the polygon (depth 0).
    pub texels: Vec<u8>,
}

impl DistanceField {
    /// Builds the field of a scene's heightfield.
    pub fn build(_scene: &Scene) -> Self {
        DistanceField { dims: [1, 1, 1], texels: vec![0] }
    }
}
