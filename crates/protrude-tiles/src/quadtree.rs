//! The quadtree of a tileset: tiles in id order, subtree sizes, children, valid parts
//! (which tiles exist: [`TilesetMeta::has_tile`]).

use protrude::tileset::{tile_id, TilesetMeta};

/// The tiles of `level` in tile-id order.
pub fn tiles_in_id_order(meta: &TilesetMeta, level: u8) -> Vec<(u32, u32)> {
    let (tx, ty) = meta.level_tiles(level);
    let mut tiles: Vec<(u32, u32)> = (0..ty).flat_map(|y| (0..tx).map(move |x| (x, y))).collect();
    let z = meta.zoom(level);
    tiles.sort_by_key(|&(x, y)| tile_id(z, x, y));
    tiles
}

/// The tiles under (and including) tile `(level, x, y)` that lie in the area.
pub fn subtree_tiles(meta: &TilesetMeta, level: u8, x: u32, y: u32) -> u64 {
    (0..=level)
        .map(|l| {
            let (tx, ty) = meta.level_tiles(l);
            let d = 1u32 << (level - l);
            let (x0, y0) = (x * d, y * d);
            ((x0 + d).min(tx).saturating_sub(x0) as u64) * ((y0 + d).min(ty).saturating_sub(y0) as u64)
        })
        .sum()
}

/// The valid part of tile `(level, x, y)`.
pub fn valid_part(meta: &TilesetMeta, level: u8, x: u32, y: u32) -> (u32, u32) {
    let (w, h) = meta.level_size(level);
    let s = meta.tile_side;
    ((w - x * s).min(s), (h - y * s).min(s))
}

/// The four children of a tile, in [`crate::levels::assemble`]'s order.
pub fn children(x: u32, y: u32) -> [(u32, u32); 4] {
    [(2 * x, 2 * y), (2 * x + 1, 2 * y), (2 * x, 2 * y + 1), (2 * x + 1, 2 * y + 1)]
}
