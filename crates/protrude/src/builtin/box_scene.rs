//! The paper's Fig. 6 set-up: a box on a plate.
//!
//! A 512x512 colour texture (yellow with a black grid, a blue square in the middle)
//! and a 256x256 heightmap that raises exactly the blue square to height 1, on the
//! base quad `[-1, 1] x [-1, 1]`.

use crate::error::Result;
use crate::scene::{BaseQuad, ColorTexture, Heightfield, Scene};

/// The height scale used when none is given: a box half as tall as the quad's half-width.
pub const DEFAULT_HEIGHT_SCALE: f32 = 0.5;

/// The raised square, in heightmap texels: `[start, end)` on both axes.
pub const BOX_SQUARE_TEXELS: (u32, u32) = (80, 176);

const HEIGHT_SIDE: u32 = 256;
const COLOR_SIDE: u32 = 512;
/// Grid pitch and line width in colour texels; the pitch divides the square's edges
/// (160 and 352 colour texels), so the box's outline is a grid line.
const GRID_PITCH: u32 = 32;
const GRID_LINE: u32 = 3;

const YELLOW: [u8; 4] = [240, 200, 40, 255];
const BLACK: [u8; 4] = [20, 20, 20, 255];
const BLUE: [u8; 4] = [40, 80, 220, 255];

/// Builds the box scene with the given height scale.
pub fn box_scene(height_scale: f32) -> Result<Scene> {
    let (lo, hi) = BOX_SQUARE_TEXELS;
    let inside = |i: u32, j: u32| (lo..hi).contains(&i) && (lo..hi).contains(&j);
    let heightfield = Heightfield::from_fn(HEIGHT_SIDE, HEIGHT_SIDE, |i, j| if inside(i, j) { 1.0 } else { 0.0 })?;
    let ratio = COLOR_SIDE / HEIGHT_SIDE;
    let texture = ColorTexture::from_fn(COLOR_SIDE, COLOR_SIDE, |i, j| {
        let on_line = |c: u32| {
            let m = (c + GRID_LINE / 2) % GRID_PITCH;
            m < GRID_LINE
        };
        if on_line(i) || on_line(j) {
            BLACK
        } else if inside(i / ratio, j / ratio) {
            BLUE
        } else {
            YELLOW
        }
    })?;
    Scene::new("box", BaseQuad::UNIT, heightfield, texture, height_scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blue_square_is_exactly_the_raised_square() {
        let scene = box_scene(DEFAULT_HEIGHT_SCALE).unwrap();
        let (h, t) = (&scene.heightfield, &scene.texture);
        assert_eq!((h.width(), t.width()), (256, 512));
        for j in 0..512 {
            for i in 0..512 {
                let c = t.texels()[(j * 512 + i) as usize];
                if c == BLUE {
                    assert_eq!(h.at(i / 2, j / 2), 1.0, "blue texel ({i},{j}) is not raised");
                }
            }
        }
        assert_eq!(h.values().iter().filter(|&&v| v == 1.0).count(), 96 * 96);
    }
}
