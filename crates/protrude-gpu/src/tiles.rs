//! Tiled ground: a scene's textures split into equal tiles, each one layer of a 2D
//! array texture, and the base polygon split along the heightmap's tiles.
//!
//! A large city does not fit one texture (devices cap a 2D texture's side, WebGPU's
//! default at 8192 texels, WebGL2's often at 4096), and drawing it as one polygon
//! gives nothing to cull or stream. So the ground is drawn as many base polygons,
//! one quad per heightmap tile, each with its part of the heightmap in its own layer.
//!
//! Seams are avoided by construction rather than patched: every method's ray search
//! addresses the textures in the *whole* scene's uv space and the shader turns a
//! whole-texture texel into (layer, texel in layer) with [`TileGrid`]'s rule. A ray
//! that enters one tile's quad but meets a building standing in the next tile reads
//! that tile's heights, exactly as it would in one big texture; so a building across a
//! tile border is found whole from whichever tile's pixels see it, and the tiles'
//! quads share their edges exactly, so every pixel is drawn by one tile. The colour
//! texture's layers carry an apron of one texel copied from their neighbours (clamped
//! at the scene's border), so bilinear filtering across a tile border reads the same
//! four texels one big texture would.

use crate::error::GpuError;
use bytemuck::{Pod, Zeroable};

/// The side, in heightmap texels, of a ground tile unless asked otherwise: small
/// enough that the built-in city (1024x1024) and Helsinki are drawn as several tiles,
/// large enough that a tile is a few hundred metres of city and the draw count stays
/// small.
pub const DEFAULT_TILE_TEXELS: u32 = 512;

/// How a scene is split into tiles when it is uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiling {
    /// The side of a tile, in texels, before the device's limits are applied: tiles
    /// grow when the scene would need more layers than the device has, and shrink
    /// when a layer would be wider than its largest 2D texture.
    pub tile_texels: u32,
}

impl Default for Tiling {
    fn default() -> Self {
        Tiling { tile_texels: DEFAULT_TILE_TEXELS }
    }
}

impl Tiling {
    /// One tile per texture wherever the device allows it (tiles only where a texture
    /// is larger than the device's limit).
    pub const WHOLE: Tiling = Tiling { tile_texels: u32::MAX };
}

/// The device limits that shape a tile grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileLimits {
    /// The largest side of a 2D texture (`max_texture_dimension_2d`).
    pub max_side: u32,
    /// The most layers of an array texture (`max_texture_array_layers`).
    pub max_layers: u32,
}

impl TileLimits {
    /// The limits of a wgpu device.
    pub fn of(limits: &wgpu::Limits) -> Self {
        TileLimits { max_side: limits.max_texture_dimension_2d, max_layers: limits.max_texture_array_layers }
    }

    /// The error for texture `what` of `size` texels that no tiling fits into these limits.
    fn too_large(&self, what: &'static str, size: [u32; 2]) -> GpuError {
        let [width, height] = size;
        GpuError::TextureTooLarge { what, width, height, max_side: self.max_side, max_layers: self.max_layers }
    }
}

/// One texture split into a grid of equal tiles, tile `(i, j)` (column `i`, row `j`,
/// rows in the texture's row order) being layer `j * columns + i`. The last column
/// and row hold what is left and may be narrower; their layers are padded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileGrid {
    /// The whole texture's width and height, in texels.
    pub size: [u32; 2],
    /// One tile's width and height, in texels.
    pub tile: [u32; 2],
    /// Texels copied from the neighbouring tiles (clamped at the texture's edge) on
    /// every side of every layer: 1 for a bilinearly filtered texture, 0 for one read
    /// texel by texel.
    pub apron: u32,
}

impl TileGrid {
    /// Plans the grid of a `size` texture with tiles of about `tile_texels` a side and
    /// `apron` texels of border, within `limits`. Tiles shrink to fit the device's
    /// largest texture side and grow until the layers fit its layer count; only a
    /// texture that cannot fit even then (it would need gigabytes) is an error, named
    /// `what`.
    pub fn plan(
        what: &'static str,
        size: [u32; 2],
        tile_texels: u32,
        apron: u32,
        limits: TileLimits,
    ) -> Result<Self, GpuError> {
        let [width, height] = size;
        let largest = limits.max_side.saturating_sub(2 * apron).max(1);
        let max_layers = u64::from(limits.max_layers.max(1));
        let layers = |side: u32| u64::from(width.div_ceil(side)) * u64::from(height.div_ceil(side));
        let mut side = tile_texels.clamp(1, largest);
        if layers(side) > max_layers {
            // The smallest side whose layer count fits: start from the area bound and
            // step up (a handful of steps: the count falls fast as the side grows).
            let area = (u64::from(width) * u64::from(height)) as f64 / max_layers as f64;
            side = side.max(area.sqrt().floor() as u32).min(largest);
            while layers(side) > max_layers && side < largest {
                side += 1;
            }
            if layers(side) > max_layers {
                return Err(limits.too_large(what, size));
            }
        }
        Ok(TileGrid { size, tile: [side.min(width.max(1)), side.min(height.max(1))], apron })
    }

    /// Plans the heightmap's grid: like [`TileGrid::plan`] with no apron, but tiles
    /// are square and a power of two texels a side, the largest power of two not above
    /// `tile_texels` (and no larger than the texture needs), so that the cells of the
    /// maximum pyramid ([`crate::pyramid`]) nest in them: cell `(i, j)` of level `k`
    /// covers texels `2^k i ..` of one tile only. Tiles shrink to the device's largest
    /// side and double until the layers fit its layer count.
    pub fn plan_pow2(
        what: &'static str,
        size: [u32; 2],
        tile_texels: u32,
        limits: TileLimits,
    ) -> Result<Self, GpuError> {
        let [width, height] = size;
        let floor_pow2 = |v: u32| if v == 0 { 1 } else { 1u32 << (31 - v.leading_zeros()) };
        let largest = floor_pow2(limits.max_side.max(1));
        let needed = width.max(height).max(1).next_power_of_two();
        let max_layers = u64::from(limits.max_layers.max(1));
        let layers = |side: u32| u64::from(width.div_ceil(side)) * u64::from(height.div_ceil(side));
        let mut side = floor_pow2(tile_texels.max(1)).min(needed).min(largest);
        while layers(side) > max_layers {
            if side >= largest {
                return Err(limits.too_large(what, size));
            }
            side *= 2;
        }
        Ok(TileGrid { size, tile: [side, side], apron: 0 })
    }

    /// Tiles across and down.
    pub fn counts(&self) -> [u32; 2] {
        [self.size[0].div_ceil(self.tile[0]), self.size[1].div_ceil(self.tile[1])]
    }

    /// The number of tiles (layers in use).
    pub fn tile_count(&self) -> u32 {
        let [x, y] = self.counts();
        x * y
    }

    /// One layer's width and height: a tile and its apron.
    pub fn layer_size(&self) -> [u32; 2] {
        [self.tile[0] + 2 * self.apron, self.tile[1] + 2 * self.apron]
    }

    /// The layer and the texel within it (apron included) that hold whole-texture
    /// texel `texel`: the rule the shaders' `tile_texel` implements.
    pub fn locate(&self, texel: [u32; 2]) -> (u32, [u32; 2]) {
        let [cx, _] = self.counts();
        let (i, j) = (texel[0] / self.tile[0], texel[1] / self.tile[1]);
        let local = [texel[0] - i * self.tile[0] + self.apron, texel[1] - j * self.tile[1] + self.apron];
        (j * cx + i, local)
    }

    /// The whole-texture texels of tile `layer`: its first texel and one past its last.
    pub fn texel_range(&self, layer: u32) -> ([u32; 2], [u32; 2]) {
        let [cx, _] = self.counts();
        let (i, j) = (layer % cx, layer / cx);
        let start = [i * self.tile[0], j * self.tile[1]];
        let end = [(start[0] + self.tile[0]).min(self.size[0]), (start[1] + self.tile[1]).min(self.size[1])];
        (start, end)
    }

    /// The texels of layer `layer`, row by row, from the whole texture's `texels`
    /// (row-major, `size` texels): the tile, its apron from the neighbouring tiles,
    /// clamped to the texture's edge where there is no neighbour, and the padding of a
    /// short last column or row filled the same way.
    pub fn layer_texels<T: Copy>(&self, texels: &[T], layer: u32) -> Vec<T> {
        let ([x0, y0], _) = self.texel_range(layer);
        let [lw, lh] = self.layer_size();
        let [w, h] = self.size;
        let clamp = |v: i64, n: u32| v.clamp(0, i64::from(n) - 1) as usize;
        let mut out = Vec::with_capacity(lw as usize * lh as usize);
        for ly in 0..lh {
            let y = clamp(i64::from(y0) + i64::from(ly) - i64::from(self.apron), h);
            let row = &texels[y * w as usize..(y + 1) * w as usize];
            for lx in 0..lw {
                out.push(row[clamp(i64::from(x0) + i64::from(lx) - i64::from(self.apron), w)]);
            }
        }
        out
    }

    /// The grid as the shaders read it.
    pub fn layout(&self) -> TileLayout {
        TileLayout { size: self.size, tile: self.tile }
    }
}

/// A [`TileGrid`] as the shaders read it (`TileLayout` in `shaders/common.wgsl`); the
/// apron is a constant of each texture there.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Pod, Zeroable)]
pub struct TileLayout {
    /// The whole texture's size in texels.
    pub size: [u32; 2],
    /// One tile's size in texels.
    pub tile: [u32; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROOMY: TileLimits = TileLimits { max_side: 8192, max_layers: 256 };

    #[test]
    fn a_texture_splits_into_the_asked_tiles_with_a_short_last_row_and_column() {
        let grid = TileGrid::plan("heightmap", [1000, 600], 256, 0, ROOMY).unwrap();
        assert_eq!(grid.tile, [256, 256]);
        assert_eq!(grid.counts(), [4, 3]);
        assert_eq!(grid.texel_range(3), ([768, 0], [1000, 256]));
        assert_eq!(grid.texel_range(11), ([768, 512], [1000, 600]));
        assert_eq!(grid.locate([999, 599]), (11, [231, 87]));
    }

    #[test]
    fn a_small_texture_is_one_tile_of_its_own_size() {
        let grid = TileGrid::plan("colour texture", [64, 40], 512, 1, ROOMY).unwrap();
        assert_eq!((grid.tile, grid.counts(), grid.layer_size()), ([64, 40], [1, 1], [66, 42]));
        let whole = TileGrid::plan("colour texture", [5000, 3000], Tiling::WHOLE.tile_texels, 0, ROOMY).unwrap();
        assert_eq!(whole.counts(), [1, 1]);
    }

    #[test]
    fn textures_larger_than_the_device_are_tiled_not_refused() {
        let small = TileLimits { max_side: 256, max_layers: 256 };
        let grid = TileGrid::plan("colour texture", [1024, 1024], 512, 1, small).unwrap();
        assert_eq!(grid.layer_size(), [256, 256], "a layer with its apron fits the device");
        assert_eq!(grid.counts(), [5, 5]);
    }

    #[test]
    fn tiles_grow_when_the_layers_would_run_out() {
        let few = TileLimits { max_side: 8192, max_layers: 6 };
        let grid = TileGrid::plan("heightmap", [1000, 1000], 100, 0, few).unwrap();
        assert!(grid.tile_count() <= 6, "{grid:?}");
        // And the side is the smallest that fits: one texel less needs more layers.
        let side = grid.tile[0] - 1;
        assert!(1000u32.div_ceil(side).pow(2) > 6);
        let too_big =
            TileGrid::plan("heightmap", [100_000, 100_000], 512, 0, TileLimits { max_side: 4096, max_layers: 64 });
        let message = too_big.unwrap_err().to_string();
        assert!(message.contains("heightmap") && message.contains("100000x100000"), "{message}");
    }

    #[test]
    fn heightmap_tiles_are_square_powers_of_two() {
        let grid = TileGrid::plan_pow2("heightmap", [1051, 1696], 512, ROOMY).unwrap();
        assert_eq!((grid.tile, grid.counts()), ([512, 512], [3, 4]));
        // Asked for 300: the power of two below; a small scene gets one tile its size.
        assert_eq!(TileGrid::plan_pow2("heightmap", [1000, 1000], 300, ROOMY).unwrap().tile, [256, 256]);
        assert_eq!(TileGrid::plan_pow2("heightmap", [100, 60], 512, ROOMY).unwrap().tile, [128, 128]);
        assert_eq!(TileGrid::plan_pow2("heightmap", [64, 64], u32::MAX, ROOMY).unwrap().tile, [64, 64]);
        // Shrunk to the device, doubled for its layers, refused when neither fits.
        let small = TileLimits { max_side: 300, max_layers: 256 };
        assert_eq!(TileGrid::plan_pow2("heightmap", [1024, 1024], 512, small).unwrap().tile, [256, 256]);
        let few = TileLimits { max_side: 8192, max_layers: 6 };
        let grid = TileGrid::plan_pow2("heightmap", [1000, 1000], 100, few).unwrap();
        assert!(grid.tile_count() <= 6 && grid.tile == [512, 512], "{grid:?}");
        let none = TileLimits { max_side: 256, max_layers: 8 };
        assert!(TileGrid::plan_pow2("heightmap", [1024, 1024], 512, none).is_err());
    }

    #[test]
    fn layers_carry_their_neighbours_texels_as_an_apron() {
        // A 5x3 texture whose texel value is its index, tiles of 2: 3x2 tiles.
        let texels: Vec<u32> = (0..15).collect();
        let grid = TileGrid::plan("colour texture", [5, 3], 2, 1, ROOMY).unwrap();
        assert_eq!(grid.counts(), [3, 2]);
        // Tile (1, 0) covers x 2..4, y 0..2; its apron reaches x 1..5, y -1..3 (clamped).
        let layer = grid.layer_texels(&texels, 1);
        #[rustfmt::skip]
        assert_eq!(layer, [
            1, 2, 3, 4,
            1, 2, 3, 4,
            6, 7, 8, 9,
            11, 12, 13, 14,
        ]);
        // The short last column (x 4) is padded with copies of the edge texel.
        let last = grid.layer_texels(&texels, 5);
        assert_eq!(&last[0..4], &[8, 9, 9, 9]);
        // Every texel lands where locate says it does.
        for y in 0..3 {
            for x in 0..5 {
                let (layer, [lx, ly]) = grid.locate([x, y]);
                let texels_of_layer = grid.layer_texels(&texels, layer);
                assert_eq!(texels_of_layer[(ly * grid.layer_size()[0] + lx) as usize], y * 5 + x);
            }
        }
    }
}
