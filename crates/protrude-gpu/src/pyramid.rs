//! The maximum pyramid of the heightmap: what `protruded-exact` walks.
//!
//! Level 0 is the heightmap; the texel `(i, j)` of level `k + 1` holds the largest of
//! the 2x2 texels `(2i..2i+2, 2j..2j+2)` of level `k` (Tevs, Ihrke & Seidel, "Maximum
//! Mipmaps for Fast, Accurate, and Scalable Dynamic Height Field Rendering", I3D
//! 2008), so it bounds every column of the `2^k`-texel block under it. A ray that
//! stays above a cell's maximum misses everything in it and skips it whole.
//!
//! Each cell also says whether it is **flat**: every texel under it of the same
//! height (its minimum equals its maximum). A flat cell is one block of the column
//! surface, so a ray that reaches it is intersected right there, at whatever level,
//! without descending: a roof, a wall or open ground ends the walk in a few steps
//! however finely it is sampled.
//!
//! There is one pyramid per ground tile ([`crate::tiles`]). Heightmap tiles are square
//! and a power of two a side ([`TileGrid::plan_pow2`]), so each cell's block lies in one
//! tile and the pyramid of a tile of `2^n` texels ends in one texel: the tile's
//! maximum, the height of its box in the volume proxy. Texels past the scene's edge
//! (the padding of a short last tile) count as height 0, so they never raise a cell.
//!
//! ## Storage: beside the heights, not in mip levels
//! Levels 1 and up are packed beside level 0 in the heightmap's own layer
//! ([`LayerLayout`]: level 1 to the right of the heights, the later ones in a row below
//! it), read with `textureLoad` at mip level 0, rather than kept in mip levels. A walk
//! reads a different level in each pixel, and llvmpipe's GL driver (Mesa 22) fetches
//! every pixel of a SIMD group from one pixel's mip level when the level varies across
//! the group; coordinates may vary freely everywhere. And one texture for every level
//! makes a step of the walk one read, whatever its level: a GPU's lockstep lanes and a
//! software rasteriser's masked SIMD pay every read a step could take, so a walk whose
//! level 0 and higher levels lay in two textures, and which read a flat cell's exact
//! height from the heightmap again, paid three reads a step (issue 21).
//!
//! Each cell is an f32 ([`PyramidCell::encode`]): its maximum, exactly, with the flat
//! flag in the sign bit, which a maximum of heights in 0..=1 (a heightfield's, checked
//! when it is made) never needs (flat open ground is `-0.0`). So a flat cell's height is read with the cell, at full precision,
//! at any level. The pyramid adds half a tile's width to each layer: the heightmap's
//! layers are 1.5 times as large.

use crate::tiles::TileGrid;

/// The levels of a tile of `side` texels (a power of two), level 0 included:
/// `log2(side) + 1`, from the tile itself down to its single maximum.
pub fn level_count(side: u32) -> u32 {
    side.max(1).ilog2() + 1
}

/// Where each level of a tile's pyramid lies in its heightmap layer: level 0 (the
/// tile's `side` square of heights) at the origin, level 1 (`side / 2` square) to its
/// right, levels 2 and up in a row below level 1, each right after the one before. Keep
/// in sync with `pyramid_cell` in `shaders/shared/pyramid.wgsl` and the page's
/// `tile.js`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerLayout {
    /// The tile's side in texels, a power of two.
    pub side: u32,
}

impl LayerLayout {
    /// A layer's width and height: `side + side / 2` by `side` (a tile of one texel has
    /// no level above 0: 1x1).
    pub fn layer_size(&self) -> [u32; 2] {
        let side = self.side.max(1);
        [side + side / 2, side]
    }

    /// The first texel of level `level` in the layer.
    pub fn origin(&self, level: u32) -> [u32; 2] {
        let (side, half) = (self.side, self.side / 2);
        match level {
            0 => [0, 0],
            1 => [side, 0],
            _ => [side + half - (side >> (level - 1)), half],
        }
    }
}

/// One cell of the pyramid: the largest and smallest height of the texels under it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyramidCell {
    /// The largest height under the cell.
    pub max: f32,
    /// The smallest.
    pub min: f32,
}

/// The sign bit of a stored cell: set where the cell is flat.
const FLAT_BIT: u32 = 0x8000_0000;

impl PyramidCell {
    /// A single texel of height `h`.
    pub fn texel(h: f32) -> Self {
        PyramidCell { max: h, min: h }
    }

    /// Whether every texel under the cell has the same height.
    pub fn is_flat(&self) -> bool {
        self.min == self.max
    }

    /// The cell over four: the largest maximum and the smallest minimum.
    fn over(cells: [PyramidCell; 4]) -> Self {
        let max = cells.iter().map(|c| c.max).fold(f32::MIN, f32::max);
        let min = cells.iter().map(|c| c.min).fold(f32::MAX, f32::min);
        PyramidCell { max, min }
    }

    /// The stored cell: the maximum, exactly (never below 0), with the flat flag in the
    /// sign bit. Keep in sync with `pyramid_cell` in `shaders/shared/pyramid.wgsl`.
    pub fn encode(&self) -> f32 {
        let bits = if self.max > 0.0 { self.max.to_bits() } else { 0 };
        f32::from_bits(if self.is_flat() { bits | FLAT_BIT } else { bits })
    }

    /// What a stored cell says: its maximum and whether it is flat.
    pub fn decode(stored: f32) -> (f32, bool) {
        let bits = stored.to_bits();
        (f32::from_bits(bits & !FLAT_BIT), bits & FLAT_BIT != 0)
    }
}

/// Levels `1..level_count` of ground tile `layer`: level `k` is `side >> k` cells
/// square, row-major, each the maximum and minimum of the scene's heights under it
/// (`heights` is the whole heightmap, row-major, `grid.size` texels).
pub fn tile_levels(grid: &TileGrid, heights: &[f32], layer: u32) -> Vec<Vec<PyramidCell>> {
    let side = grid.tile[0] as usize;
    let [w, h] = grid.size.map(|s| s as usize);
    let ([x0, y0], _) = grid.texel_range(layer);
    let (x0, y0) = (x0 as usize, y0 as usize);
    let at = |x: usize, y: usize| PyramidCell::texel(if x < w && y < h { heights[y * w + x] } else { 0.0 });
    let mut levels = Vec::new();
    // Level 1 straight from the heightmap, each later level from the one before.
    let mut n = side / 2;
    if n == 0 {
        return levels;
    }
    let mut first = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (x0 + 2 * i, y0 + 2 * j);
            first.push(PyramidCell::over([at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)]));
        }
    }
    levels.push(first);
    while n > 1 {
        let below = levels.last().expect("one level at least");
        let m = n / 2;
        let mut next = Vec::with_capacity(m * m);
        for j in 0..m {
            for i in 0..m {
                let cell = |di: usize, dj: usize| below[(2 * j + dj) * n + 2 * i + di];
                next.push(PyramidCell::over([cell(0, 0), cell(1, 0), cell(0, 1), cell(1, 1)]));
            }
        }
        levels.push(next);
        n = m;
    }
    levels
}

/// The heightmap layer of ground tile `layer`: its heights (level 0, as
/// [`TileGrid::layer_texels`] cuts them) and its levels 1 and up, placed as
/// [`LayerLayout`] says, each cell as [`PyramidCell::encode`] writes it; row-major,
/// texels no level uses 0.
pub fn tile_layer(grid: &TileGrid, heights: &[f32], layer: u32) -> Vec<f32> {
    let side = grid.tile[0];
    let layout = LayerLayout { side };
    let [w, h] = layout.layer_size();
    let mut out = vec![0.0f32; (w * h) as usize];
    let level0 = grid.layer_texels(heights, layer);
    for (row, texels) in level0.chunks(side as usize).enumerate() {
        let at = row * w as usize;
        out[at..at + texels.len()].copy_from_slice(texels);
    }
    for (k, level) in tile_levels(grid, heights, layer).iter().enumerate() {
        let n = side >> (k + 1);
        let [ox, oy] = layout.origin(k as u32 + 1);
        for j in 0..n {
            for i in 0..n {
                out[((oy + j) * w + ox + i) as usize] = level[(j * n + i) as usize].encode();
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tiles::TileLimits;

    #[test]
    fn every_cell_is_the_maximum_of_the_texels_under_it() {
        // A 37x21 heightmap of pseudo-random heights in tiles of 16: short last tiles.
        let (w, h) = (37usize, 21usize);
        // Pseudo-random heights, with flat blocks of 4x4 where a quarter of them are 0.
        let heights: Vec<f32> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (x / 4 + y / 4) % 4 == 0 {
                    0.0
                } else {
                    ((i * 7919) % 1000) as f32 / 1000.0
                }
            })
            .collect();
        let limits = TileLimits { max_side: 8192, max_layers: 256 };
        let grid = TileGrid::plan_pow2("heightmap", [w as u32, h as u32], 16, limits).unwrap();
        assert_eq!(grid.counts(), [3, 2]);
        for layer in 0..grid.tile_count() {
            let levels = tile_levels(&grid, &heights, layer);
            assert_eq!(levels.len() as u32, level_count(16) - 1);
            let ([x0, y0], _) = grid.texel_range(layer);
            for (k, level) in levels.iter().enumerate() {
                let span = 2usize << k;
                let n = 16 / span;
                for j in 0..n {
                    for i in 0..n {
                        let (mut max, mut min) = (f32::MIN, f32::MAX);
                        for y in y0 as usize + j * span..y0 as usize + (j + 1) * span {
                            for x in x0 as usize + i * span..x0 as usize + (i + 1) * span {
                                let v = if x < w && y < h { heights[y * w + x] } else { 0.0 };
                                (max, min) = (max.max(v), min.min(v));
                            }
                        }
                        let got = level[j * n + i];
                        assert_eq!((got.max, got.min), (max, min), "layer {layer} level {} cell ({i}, {j})", k + 1);
                    }
                }
            }
        }
        assert_eq!((level_count(1), level_count(512)), (1, 10));
    }

    #[test]
    fn the_layer_packs_every_level_without_overlap() {
        for side in [1u32, 2, 4, 8, 16, 512] {
            let layout = LayerLayout { side };
            let [w, h] = layout.layer_size();
            let mut used = vec![false; (w * h) as usize];
            for level in 0..level_count(side) {
                let n = side >> level;
                let [ox, oy] = layout.origin(level);
                for j in 0..n {
                    for i in 0..n {
                        let (x, y) = (ox + i, oy + j);
                        assert!(x < w && y < h, "side {side} level {level} leaves the layer");
                        assert!(!std::mem::replace(&mut used[(y * w + x) as usize], true), "overlap");
                    }
                }
            }
        }
        assert_eq!(LayerLayout { side: 512 }.layer_size(), [768, 512]);
        assert_eq!(LayerLayout { side: 1 }.layer_size(), [1, 1]);
    }

    #[test]
    fn a_stored_cell_keeps_the_flat_flag_and_the_exact_maximum() {
        for (max, min) in [(0.0, 0.0), (0.37, 0.37), (0.37, 0.1), (1.0, 0.0), (1.0, 1.0), (1e-6, 0.0), (1e-40, 1e-40)] {
            let cell = PyramidCell { max, min };
            let stored = cell.encode();
            assert_eq!(PyramidCell::decode(stored), (max, max == min), "{cell:?}");
            assert_eq!(stored.is_sign_negative(), max == min, "{cell:?}");
        }
    }

    #[test]
    fn a_layer_holds_the_heights_and_every_level_where_the_layout_says() {
        let (w, h) = (21usize, 13usize);
        let heights: Vec<f32> = (0..w * h).map(|i| if i % 5 == 0 { 0.0 } else { (i % 17) as f32 * 0.125 }).collect();
        let limits = TileLimits { max_side: 8192, max_layers: 256 };
        let grid = TileGrid::plan_pow2("heightmap", [w as u32, h as u32], 8, limits).unwrap();
        let layout = LayerLayout { side: 8 };
        let [lw, _] = layout.layer_size();
        for layer in 0..grid.tile_count() {
            let stored = tile_layer(&grid, &heights, layer);
            let texels = grid.layer_texels(&heights, layer);
            for j in 0..8 {
                for i in 0..8 {
                    assert_eq!(stored[(j * lw + i) as usize], texels[(j * 8 + i) as usize]);
                }
            }
            for (k, level) in tile_levels(&grid, &heights, layer).iter().enumerate() {
                let n = 8 >> (k + 1);
                let [ox, oy] = layout.origin(k as u32 + 1);
                for j in 0..n {
                    for i in 0..n {
                        let cell = level[(j * n + i) as usize];
                        let got = PyramidCell::decode(stored[((oy + j) * lw + ox + i) as usize]);
                        assert_eq!(got, (cell.max, cell.is_flat()), "layer {layer} level {} ({i}, {j})", k + 1);
                    }
                }
            }
        }
    }
}
