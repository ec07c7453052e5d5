//! The content of a scene at another heightmap resolution, for measuring how a method's
//! cost grows with the heightmap alone: the scene sampled down to
//! [`UPSAMPLED_COARSE_SIDE`]² texels, then each of those blown up to a square block of
//! texels, so every size holds the very same columns over the same ground.

use crate::error::{Error, Result};
use crate::scene::{ColorTexture, Heightfield, Scene};

/// The side, in texels, every upsampled scene is sampled down to first.
pub const UPSAMPLED_COARSE_SIDE: u32 = 256;

/// The side of an upsampled scene's colour texture: four texels per coarse cell.
const COLOR_SIDE: u32 = 4 * UPSAMPLED_COARSE_SIDE;

/// `scene`'s columns at `side`² heightmap texels: sampled down to
/// [`UPSAMPLED_COARSE_SIDE`]² (nearest texel), then each coarse texel blown up to a
/// block of `side / UPSAMPLED_COARSE_SIDE` texels a side. The colour texture is 1024²,
/// each coarse cell's 4x4 texels the colour of the texel at the cell's corner in the
/// scene's texture; the facade map is dropped. Named `<scene>-<side>`, same base and
/// height scale.
///
/// Fails unless `side` is a positive multiple of [`UPSAMPLED_COARSE_SIDE`] and the
/// scene's heightmap and texture are at least that many texels on each side.
pub fn upsampled(scene: &Scene, side: u32) -> Result<Scene> {
    let coarse = UPSAMPLED_COARSE_SIDE;
    if side == 0 || !side.is_multiple_of(coarse) {
        return Err(Error::invalid("upsampled side", side, format!("must be a positive multiple of {coarse}")));
    }
    let hf = &scene.heightfield;
    let tex = &scene.texture;
    if hf.width().min(hf.height()) < coarse || tex.width().min(tex.height()) < coarse {
        return Err(Error::invalid(
            "scene to upsample",
            &scene.name,
            format!("its heightmap and texture must be at least {coarse} texels a side"),
        ));
    }
    let k = side / coarse;
    let (sx, sy) = (hf.width() / coarse, hf.height() / coarse);
    let heightfield = Heightfield::from_fn(side, side, |i, j| hf.at((i / k) * sx, (j / k) * sy))?;
    let per_cell = COLOR_SIDE / coarse;
    let (tx, ty) = (tex.width() / coarse, tex.height() / coarse);
    let texels = tex.texels();
    let texture = ColorTexture::from_fn(COLOR_SIDE, COLOR_SIDE, |i, j| {
        let (ci, cj) = (i / per_cell, j / per_cell);
        texels[(cj * ty * tex.width() + ci * tx) as usize]
    })?;
    Scene::new(format!("{}-{side}", scene.name), scene.base, heightfield, texture, scene.height_scale())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::block_scene;

    #[test]
    fn every_size_holds_the_same_columns() {
        let block = block_scene(0.6).unwrap();
        let small = upsampled(&block, 256).unwrap();
        let big = upsampled(&block, 1024).unwrap();
        assert_eq!(big.name, "block-1024");
        assert_eq!((big.heightfield.width(), big.heightfield.height()), (1024, 1024));
        for (i, j) in [(0, 0), (17, 200), (255, 255), (90, 40)] {
            let v = small.heightfield.at(i, j);
            for (di, dj) in [(0, 0), (3, 0), (0, 3), (3, 3)] {
                assert_eq!(big.heightfield.at(4 * i + di, 4 * j + dj), v, "texel {i},{j}");
            }
        }
        assert_eq!(big.texture.texels(), small.texture.texels());
        assert_eq!(big.base, block.base);
        assert_eq!(big.height_scale(), block.height_scale());
    }

    #[test]
    fn sides_that_do_not_divide_are_refused() {
        let block = block_scene(0.6).unwrap();
        for side in [0, 100, 300] {
            assert!(upsampled(&block, side).is_err(), "{side}");
        }
    }
}
