// pyramid.wgsl: reading the maximum pyramid of each ground tile (src/pyramid.rs):
// the cells protruded-exact walks, and each tile's tallest column, which bounds the
// volume over the tile for every method that stands it on the polygon.
// #import shared/common.wgsl

// A cell of the maximum pyramid: the largest height under it (never below the true
// one) and whether every texel under it has that height.
struct PyramidCell {
    max: f32,
    flat: bool,
}

// The maximum pyramid (src/pyramid.rs): cell `cell` of level `level` of ground tile
// `layer`, tile-local. Level 0 is the heightmap itself (every texel flat); levels 1
// and up lie in the tile's atlas layer, level 1 at the origin and each later one in a
// row below it (keep in sync with `AtlasLayout`), each a 16-bit word: half-float bits
// of the maximum, the flat flag in bit 15 (keep in sync with `PyramidCell::encode`).
// Both are read at mip level 0: the level varies from pixel to pixel, and a texture's
// mip level must not (see src/pyramid.rs).
fn pyramid_cell(cell: vec2<i32>, layer: u32, level: i32) -> PyramidCell {
    fetches += 1u;
    if level == 0 {
        return PyramidCell(textureLoad(heightmap, cell, layer, 0).r, true);
    }
    let half = i32(tiles.height.tile.x) >> 1u;
    var origin = vec2<i32>(0);
    if level >= 2 {
        origin = vec2<i32>(half - (i32(tiles.height.tile.x) >> u32(level - 1)), half);
    }
    let word = textureLoad(height_pyramid, origin + cell, layer, 0).r;
    return PyramidCell(half_to_f32(word & 0x7fffu), (word & 0x8000u) != 0u);
}

// The value of the non-negative half float with bits `bits` (exact: every half float
// is an f32). By hand rather than unpack2x16float, which not every shader target
// accepts on an integer texel.
fn half_to_f32(bits: u32) -> f32 {
    let exponent = (bits >> 10u) & 0x1fu;
    let mantissa = bits & 0x3ffu;
    if exponent == 0u {
        // Subnormal: mantissa x 2^-24.
        return f32(mantissa) * 5.9604645e-8;
    }
    return bitcast<f32>(((exponent + 112u) << 23u) | (mantissa << 13u));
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
