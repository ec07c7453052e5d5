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
//! ## Storage: an atlas, not mip levels
//! Levels 1 and up are packed side by side into one layer of a second array texture
//! ([`AtlasLayout`]), read with `textureLoad` at mip level 0, rather than kept in the
//! heightmap's own mip levels. A walk reads a different level in each pixel, and
//! llvmpipe's GL driver (Mesa 22) fetches every pixel of a SIMD group from one
//! pixel's mip level when the level varies across the group; coordinates may vary
//! freely everywhere. The atlas stores one 16-bit word per cell ([`PyramidCell::encode`],
//! R16Uint): the maximum as a half float rounded **up** to the next one
//! ([`round_up_f16`]), so a cell's stored maximum is never below the true one and no
//! cell the ray touches is ever skipped, with the flat flag in the sign bit, which a
//! maximum of non-negative heights never needs. Where a hit is found (at level 0, or on
//! a flat cell) the height is read from the heightmap itself, at full f32 precision.
//! The atlas is 3/8 of a tile's texels at half the bytes: 3/16 of the heightmap's size.

use crate::tiles::TileGrid;

/// The levels of a tile of `side` texels (a power of two), level 0 included:
/// `log2(side) + 1`, from the tile itself down to its single maximum.
pub fn level_count(side: u32) -> u32 {
    side.max(1).ilog2() + 1
}

/// Where each level of a tile's pyramid lies in its atlas layer: level 1 (`side / 2`
/// square) at the origin, levels 2 and up in a row below it, each right after the one
/// before. Keep in sync with `max_height` in `shaders/shared/volume_proxy.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AtlasLayout {
    /// The tile's side in texels, a power of two.
    pub side: u32,
}

impl AtlasLayout {
    /// An atlas layer's width and height: `side / 2` by `side / 2 + side / 4` (1x1 for
    /// tiles of one texel, which have no level above 0).
    pub fn layer_size(&self) -> [u32; 2] {
        [(self.side / 2).max(1), (self.side / 2 + self.side / 4).max(1)]
    }

    /// The first texel of level `level` (1 and up) in the layer.
    pub fn origin(&self, level: u32) -> [u32; 2] {
        let half = self.side / 2;
        if level <= 1 {
            [0, 0]
        } else {
            [half - (self.side >> (level - 1)), half]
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
const FLAT_BIT: u16 = 0x8000;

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

    /// The atlas word: the maximum as a half float rounded up, the flat flag in the
    /// sign bit. Keep in sync with `pyramid_cell` in `shaders/shared/volume_proxy.wgsl`.
    pub fn encode(&self) -> u16 {
        let bits = round_up_f16(self.max.max(0.0)).to_bits() & !FLAT_BIT;
        if self.is_flat() {
            bits | FLAT_BIT
        } else {
            bits
        }
    }

    /// What a stored word says: the stored maximum (rounded up) and whether the cell
    /// is flat.
    pub fn decode(word: u16) -> (f32, bool) {
        (half::f16::from_bits(word & !FLAT_BIT).to_f32(), word & FLAT_BIT != 0)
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

/// The atlas layer of ground tile `layer`: its levels 1 and up packed as
/// [`AtlasLayout`] says, each cell as [`PyramidCell::encode`] writes it, row-major;
/// texels no level uses are 0.
pub fn tile_atlas(grid: &TileGrid, heights: &[f32], layer: u32) -> Vec<u16> {
    let layout = AtlasLayout { side: grid.tile[0] };
    let [w, h] = layout.layer_size();
    let mut out = vec![0u16; (w * h) as usize];
    for (k, level) in tile_levels(grid, heights, layer).iter().enumerate() {
        let n = grid.tile[0] >> (k + 1);
        let [ox, oy] = layout.origin(k as u32 + 1);
        for j in 0..n {
            for i in 0..n {
                out[((oy + j) * w + ox + i) as usize] = level[(j * n + i) as usize].encode();
            }
        }
    }
    out
}

/// The smallest half float not below `v` (for `v` in the half floats' range): a
/// stored maximum that never undercuts the true one.
pub fn round_up_f16(v: f32) -> half::f16 {
    let h = half::f16::from_f32(v);
    if h.to_f32() >= v || !v.is_finite() {
        h
    } else if h.to_bits() & 0x8000 == 0 {
        half::f16::from_bits(h.to_bits() + 1)
    } else if h.to_bits() == 0x8001 {
        half::f16::from_bits(0)
    } else {
        half::f16::from_bits(h.to_bits() - 1)
    }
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
    fn the_atlas_packs_every_level_without_overlap() {
        for side in [2u32, 4, 8, 16, 512] {
            let layout = AtlasLayout { side };
            let [w, h] = layout.layer_size();
            let mut used = vec![false; (w * h) as usize];
            for level in 1..level_count(side) {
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
        assert_eq!(AtlasLayout { side: 512 }.layer_size(), [256, 384]);
    }

    #[test]
    fn a_stored_word_keeps_the_flat_flag_and_a_maximum_not_below_the_true_one() {
        for (max, min) in [(0.0, 0.0), (0.37, 0.37), (0.37, 0.1), (1.0, 0.0), (1.0, 1.0), (1e-6, 0.0)] {
            let cell = PyramidCell { max, min };
            let (stored, flat) = PyramidCell::decode(cell.encode());
            assert_eq!(flat, max == min, "{cell:?}");
            assert!(stored >= max && stored - max <= max * 1e-3 + 1e-7, "{cell:?} -> {stored}");
        }
    }

    #[test]
    fn stored_maxima_never_undercut_the_true_ones() {
        for i in 0..=65535u32 {
            let v = i as f32 / 65535.0;
            let h = round_up_f16(v).to_f32();
            assert!(h >= v && h - v <= v * 1e-3 + 1e-7, "{v} -> {h}");
        }
        assert_eq!(round_up_f16(0.0).to_f32(), 0.0);
        assert_eq!(round_up_f16(1.0).to_f32(), 1.0);
    }
}
