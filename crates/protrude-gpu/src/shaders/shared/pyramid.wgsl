// pyramid.wgsl: reading the maximum pyramid of each ground tile (src/pyramid.rs):
// the cells protruded-exact walks, and each tile's tallest column, which bounds the
// volume over the tile for every method that stands it on the polygon.
// #import shared/common.wgsl

// A cell of the maximum pyramid: the largest height under it and whether every texel
// under it has that height.
struct PyramidCell {
    max: f32,
    flat: bool,
}

// The maximum pyramid (src/pyramid.rs): cell `cell` of level `level` of ground tile
// `layer`, tile-local. Every level lies in the tile's heightmap layer (keep in sync
// with `LayerLayout`): level 0, the heights themselves (every texel flat), at the
// origin; level 1 to its right; each later one in a row below level 1. Above level 0 a
// cell is its maximum, exactly, with the flat flag in the sign bit (keep in sync with
// `PyramidCell::encode`). All are read at mip level 0: the level varies from pixel to
// pixel, and a texture's mip level must not (see src/pyramid.rs). One read, whatever
// the level, so a step of the walk is one read on lockstep lanes too (issue 21).
fn pyramid_cell(cell: vec2<i32>, layer: u32, level: i32) -> PyramidCell {
    fetches += 1u;
    let side = i32(tiles.height.tile.x);
    let half = side >> 1u;
    let row = vec2<i32>(side + half - (side >> u32(max(level - 1, 0))), half);
    let origin = select(select(row, vec2<i32>(side, 0), level == 1), vec2<i32>(0), level == 0);
    let bits = bitcast<u32>(textureLoad(heightmap, origin + cell, layer, 0).r);
    return PyramidCell(bitcast<f32>(bits & 0x7fffffffu), level == 0 || bits >= 0x80000000u);
}

// Cell `cell` of level `level` (both in level-0 grid terms: the cell covers texels
// [cell << level, (cell + 1) << level)) of the pyramid of the ground tile drawn at
// `slot` (common.wgsl's GroundSlot). `level` is at least the slot's: a tile drawn at
// level L has no finer cells, and its cells of level L are its own texels, each a
// column (flat).
fn ground_cell(slot: GroundSlot, cell: vec2<i32>, level: i32) -> PyramidCell {
    return pyramid_cell(cell - (slot.origin >> vec2<u32>(u32(level))), slot.layer, level - i32(slot.level));
}

// The height of the column at level-0 texel `texel` (in range), as drawn this frame.
fn ground_height(texel: vec2<i32>) -> f32 {
    let slot = ground_slot(ground_tile_of(texel));
    fetches += 1u;
    return textureLoad(heightmap, slot_texel(slot, texel), slot.layer, 0).r;
}

// The largest height under a cell (see pyramid_cell).
fn max_height(cell: vec2<i32>, layer: u32, level: i32) -> f32 {
    return pyramid_cell(cell, layer, level).max;
}
