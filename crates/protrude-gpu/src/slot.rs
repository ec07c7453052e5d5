//! One cache slot's layers: what a streamed tile ([`crate::stream`]) becomes on a
//! loader thread before it is written into the GPU's array layers (heights, maximum
//! pyramid, colour mip chain with its apron, facade map), laid out as a whole upload
//! lays out a tile of the same texels.
//!
//! The web page builds the same layers in `crates/protrude-web/web/tile.js`
//! (`slotLayers`), bit for bit (its browser test holds them against these): keep the two
//! in sync.

use crate::mips::{box_chain, COLOR_APRON, COLOR_MIP_LEVELS};
use crate::pyramid;
use crate::tiles::TileGrid;
use protrude::region::height_value;
use protrude::tileset::TileData;

/// One tile's layers as a cache slot holds them, made on a loader thread.
#[derive(Clone, Debug)]
pub struct SlotLayers {
    /// The heightmap layer ([`pyramid::tile_layer`]): heights, heightmap units, the
    /// tile's side squared (a short tile's padding repeats its last column and row, as
    /// in a scene uploaded whole), with the tile's maximum pyramid beside them.
    pub heights: Vec<f32>,
    /// The colour layer, apron included (edges repeated), and its mip levels below it.
    pub colour: Vec<Vec<[u8; 4]>>,
    /// The facade map, the tile's side squared, where the tileset has one.
    pub facade: Option<Vec<[u8; 4]>>,
    /// The tile's tallest quantised height (its box, for the next selections).
    pub tallest: u16,
}

/// The layers of decoded `tile` in a tileset of tiles `side` texels a side with
/// `colour_ratio` colour texels per height texel: what `GpuScene::write_slot` writes.
/// A tile whose sizes disagree with the tileset's is an error saying so.
pub fn slot_layers(tile: &TileData, side: u32, colour_ratio: u32) -> Result<SlotLayers, String> {
    let (vw, vh) = (tile.valid_width, tile.valid_height);
    if tile.side != side || tile.colour_ratio != colour_ratio || vw == 0 || vh == 0 || vw > side || vh > side {
        return Err(format!(
            "a {}x{} texel tile ({} valid, colour ratio {}) in a tileset of {side}-texel tiles, ratio {colour_ratio}",
            tile.side,
            tile.side,
            format_args!("{vw}x{vh}"),
            tile.colour_ratio
        ));
    }
    // The tile's valid part as its own small texture, laid out in one tile of the
    // tileset's side: the same layers a whole upload makes of its last (short) tiles.
    let valid = |n: usize| -> (usize, usize) { (vw as usize * n, vh as usize * n) };
    let crop = |values: &[u16]| -> Vec<f32> {
        let (w, h) = valid(1);
        (0..h).flat_map(|j| values[j * side as usize..][..w].iter().map(|&q| height_value(q))).collect()
    };
    let heights = crop(&tile.heights);
    let grid = TileGrid { size: [vw, vh], tile: [side, side], apron: 0 };
    let heights = pyramid::tile_layer(&grid, &heights, 0);
    let cs = (side * colour_ratio) as usize;
    let (cw, ch) = valid(colour_ratio as usize);
    let colour: Vec<[u8; 4]> =
        (0..ch).flat_map(|j| tile.colour[j * cs..][..cw].iter().map(|c| [c[0], c[1], c[2], 255])).collect();
    let colour_grid = TileGrid { size: [cw as u32, ch as u32], tile: [cs as u32, cs as u32], apron: COLOR_APRON };
    let layer = colour_grid.layer_texels(&colour, 0);
    let [lw, lh] = colour_grid.layer_size();
    let mut chain = vec![layer];
    chain.extend(box_chain(&chain[0], lw, lh, COLOR_MIP_LEVELS));
    let facade = tile.facade.as_ref().map(|f| {
        let texels: Vec<[u8; 4]> =
            (0..vh as usize).flat_map(|j| f[j * side as usize..][..vw as usize].iter().copied()).collect();
        grid.layer_texels(&texels, 0)
    });
    Ok(SlotLayers { heights, colour: chain, facade, tallest: tile.tallest() })
}
