//! Mip chains of the colour texture's layers and of the facade atlas, built on the CPU
//! at upload (issue 11's filtered lookups, `surface_color` in `shaders/shared/common.wgsl`, `facade_surface_color` in `facade.wgsl`).
//!
//! Each level halves the one above with a 2 x 2 box filter. The averages are of the
//! stored 8-bit values, not of linear light: both textures are uploaded as
//! `Rgba8Unorm` holding sRGB-encoded colours, so the sampler's bilinear and trilinear
//! blends are of encoded values too, and so is the supersampled ground truth
//! (`protrude_truth::TraceOptions::samples`). Averaging one step in linear light and
//! the next in encoded values would make the coarse levels brighter than what the
//! filter and the truth compute from level 0.
//!
//! ## Seamless across tiles
//! A colour layer is a tile and an apron of [`COLOR_APRON`] texels
//! of its neighbours. With an apron of `2^k` texels and tiles a multiple of `2^k`
//! texels wide, texel `(i, j)` of level `k` of every layer averages the same `2^k x
//! 2^k` texels as texel `(i, j)` of level `k` of one big texture would, and each
//! level down to `k` keeps an apron of at least one texel for the bilinear filter: so
//! levels `0..=k` are seamless at tile borders. Only those levels are built
//! ([`COLOR_MIP_LEVELS`]).

/// The colour texture's mip levels, level 0 included: with its apron of
/// `2^(COLOR_MIP_LEVELS - 1)` texels every level is seamless at tile borders (see the
/// module's notes). Level 4 is a sixteenth of the texture's resolution.
pub const COLOR_MIP_LEVELS: u32 = 5;

/// Texels of apron around each colour layer: the bilinear filter's reach at the
/// coarsest mip level, `2^(COLOR_MIP_LEVELS - 1)` texels of level 0, so that every
/// level is seamless at tile borders (see [`crate::tiles`] and the module's notes).
/// Keep in sync with `COLOR_APRON` in `shaders/shared/common.wgsl`.
pub const COLOR_APRON: u32 = 1 << (COLOR_MIP_LEVELS - 1);

/// The facade atlas's mip levels, level 0 included: down to one texel a panel, so no
/// level's texel straddles two panels (the panels are `FACADE_PANEL_TEXELS`, a power
/// of two, square, at multiples of their side).
pub const FACADE_MIP_LEVELS: u32 = protrude::facade::FACADE_PANEL_TEXELS.trailing_zeros() + 1;

/// The levels a `width x height` image has down to `1 x 1`.
pub fn full_chain_levels(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// The size of level `level` of a `width x height` image: each side halved, rounded
/// down, at least 1 (wgpu's rule).
pub fn level_size(width: u32, height: u32, level: u32) -> [u32; 2] {
    [(width >> level).max(1), (height >> level).max(1)]
}

/// Levels 1 to `levels - 1` of the RGBA8 image `texels` (`width x height`, row-major):
/// each the 2 x 2 box filter of the level above, rounded to the nearest value. A level
/// whose side is odd above drops the last texel (the halved side is rounded down); a
/// level of side 1 above repeats it.
pub fn box_chain(texels: &[[u8; 4]], width: u32, height: u32, levels: u32) -> Vec<Vec<[u8; 4]>> {
    let mut out: Vec<Vec<[u8; 4]>> = Vec::new();
    for level in 1..levels {
        let next = {
            let above: &[[u8; 4]] = out.last().map_or(texels, |v| v.as_slice());
            let [w, h] = level_size(width, height, level - 1);
            let [nw, nh] = level_size(width, height, level);
            let at = |x: u32, y: u32| above[(y.min(h - 1) * w + x.min(w - 1)) as usize];
            let mut next = Vec::with_capacity((nw * nh) as usize);
            for y in 0..nh {
                for x in 0..nw {
                    let four = [at(2 * x, 2 * y), at(2 * x + 1, 2 * y), at(2 * x, 2 * y + 1), at(2 * x + 1, 2 * y + 1)];
                    next.push(std::array::from_fn(|c| {
                        let sum: u32 = four.iter().map(|t| u32::from(t[c])).sum();
                        ((sum + 2) / 4) as u8
                    }));
                }
            }
            next
        };
        out.push(next);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_level_is_the_box_filter_of_the_one_above() {
        // A 4 x 2 image: level 1 is 2 x 1, level 2 is 1 x 1.
        let texels = [
            [0, 0, 0, 255],
            [4, 8, 0, 255],
            [8, 0, 0, 255],
            [0, 0, 0, 255],
            [2, 0, 0, 255],
            [2, 0, 0, 255],
            [0, 0, 0, 255],
            [0, 0, 0, 255],
        ];
        let chain = box_chain(&texels, 4, 2, 3);
        assert_eq!(chain.len(), 2);
        assert_eq!(chain[0], vec![[2, 2, 0, 255], [2, 0, 0, 255]]);
        assert_eq!(chain[1], vec![[2, 1, 0, 255]]);
        assert_eq!(full_chain_levels(4, 2), 3);
        assert_eq!(full_chain_levels(1, 1), 1);
        assert_eq!(level_size(5, 3, 1), [2, 1]);
    }

    #[test]
    fn tiles_with_an_aligned_apron_build_the_levels_of_the_whole_texture() {
        use crate::tiles::{TileGrid, TileLimits};
        let (w, h) = (96u32, 64u32);
        let texels: Vec<[u8; 4]> =
            (0..w * h).map(|i| [(i * 37 % 256) as u8, (i * 11 % 256) as u8, (i % 7 * 30) as u8, 255]).collect();
        let limits = TileLimits { max_side: 8192, max_layers: 64 };
        let whole = TileGrid::plan("colour texture", [w, h], u32::MAX, COLOR_APRON, limits).unwrap();
        let tiled = TileGrid::plan("colour texture", [w, h], 32, COLOR_APRON, limits).unwrap();
        assert_eq!(tiled.counts(), [3, 2]);
        let [ww, wh] = whole.layer_size();
        let whole_chain = box_chain(&whole.layer_texels(&texels, 0), ww, wh, COLOR_MIP_LEVELS);
        let [lw, lh] = tiled.layer_size();
        for layer in 0..tiled.tile_count() {
            let chain = box_chain(&tiled.layer_texels(&texels, layer), lw, lh, COLOR_MIP_LEVELS);
            let (start, _) = tiled.texel_range(layer);
            for level in 1..COLOR_MIP_LEVELS {
                let k = 1u32 << level;
                let [nw, nh] = level_size(lw, lh, level);
                let [gw, _] = level_size(ww, wh, level);
                for y in 0..nh {
                    for x in 0..nw {
                        // Layer texel (x, y) of this level is whole-layer texel
                        // ((start + x * k) / k, ...), both counted from their aprons.
                        let (gx, gy) = (start[0] / k + x, start[1] / k + y);
                        let got = chain[level as usize - 1][(y * nw + x) as usize];
                        let want = whole_chain[level as usize - 1][(gy * gw + gx) as usize];
                        assert_eq!(got, want, "layer {layer} level {level} texel ({x}, {y})");
                    }
                }
            }
        }
    }
}
