// volume_proxy.wgsl: the proxy geometry of protruded-exact: the box of the whole
// volume, from height 0 to the scene's tallest column, so that every pixel whose ray
// meets the volume gets one fragment, wherever the eye is; and the ground tiles
// (src/tiles.rs) that fragment walks across.
//
// The paper rasterises the base polygon (and, for what overflows its border, two
// auxiliary faces, §3.2.2): a pixel is drawn only where the ray reaches the polygon
// or a face, so an eye below the rooftops (looking up at a facade, or along a street)
// sees nothing above the horizon of the polygon. A box around the volume has no such
// blind spot: we draw its BACK faces (front faces culled), which lie behind the eye
// even when the eye is inside the box. The box is convex, so each pixel gets exactly
// one fragment, and that fragment walks its ray across the tiles front to back and
// stops at the first hit (protruded_exact.wgsl's vs_volume and fs_main): no tile is
// walked by a fragment of its own, so no walk is wasted behind a nearer hit. This
// file holds the grid space, the ground tiles and the box's corners.
// #import shared/pyramid.wgsl

// Grid space: the whole heightmap's texel grid. x and y count texels (texel (i, j) is
// the unit square [i, i+1] x [j, j+1]; y runs with v, i.e. with -world y), z is in
// heightmap units (a texel of value h is a column from z = 0 to z = h). World -> grid
// is a per-axis scale and offset, so a ray keeps its parameter t.
fn to_grid(p: vec3<f32>) -> vec3<f32> {
    let ts = to_texture_space(p);
    return vec3<f32>(ts.xy * vec2<f32>(tiles.height.size), ts.z);
}

// A world direction in grid space (the linear part of to_grid).
fn grid_direction(d: vec3<f32>) -> vec3<f32> {
    let texels = vec2<f32>(tiles.height.size) / (frame.base_max - frame.base_min);
    return vec3<f32>(d.x * texels.x, -d.y * texels.y, d.z / frame.height_scale);
}

// Grid -> world; the inverse of to_grid.
fn grid_to_world(g: vec3<f32>) -> vec3<f32> {
    return to_world(vec3<f32>(g.xy / vec2<f32>(tiles.height.size), g.z));
}

// One ground tile: where its texels lie in the whole heightmap, what it is drawn
// from (common.wgsl's GroundSlot: its array layer and level), and its tallest column
// (the top of its pyramid).
struct GroundTile {
    // The grid coordinates of its first texel.
    origin: vec2<u32>,
    // Its texels across and down (the last column and row of tiles may be short).
    extent: vec2<u32>,
    slot: GroundSlot,
    // The largest height in the tile, heightmap units.
    top: f32,
}

// Level-0 ground tile `tile` (its column and row), its top read from its pyramid.
fn ground_tile(tile: vec2<i32>) -> GroundTile {
    var t = ground_tile_with_top(tile, 0.0);
    t.top = ground_cell(t.slot, tile, i32(tiles.height_levels) - 1).max;
    return t;
}

// Level-0 ground tile `tile` with its top already known.
fn ground_tile_with_top(tile: vec2<i32>, top: f32) -> GroundTile {
    let grid = tiles.height;
    var t: GroundTile;
    t.origin = vec2<u32>(tile) * grid.tile;
    t.extent = min(t.origin + grid.tile, grid.size) - t.origin;
    t.slot = ground_slot(tile);
    t.top = top;
    return t;
}

// A box that is no one ground tile (the whole volume's, hybrid's walk box): texels
// [origin, origin + extent), `top` high.
fn volume_box(origin: vec2<u32>, extent: vec2<u32>, top: f32) -> GroundTile {
    return GroundTile(origin, extent, GroundSlot(0u, 0u, vec2<i32>(0)), top);
}

// The box's corners, three per triangle, two triangles per face, counter-clockwise
// seen from outside. Corner c is (x, y, z) = (bit 0, bit 1, bit 2) of c in WORLD
// axes: 0 the minimum, 1 the maximum.
const BOX_CORNERS = array<u32, 36>(
    0u, 4u, 6u, 0u, 6u, 2u, // -x
    1u, 3u, 7u, 1u, 7u, 5u, // +x
    0u, 1u, 5u, 0u, 5u, 4u, // -y
    2u, 6u, 7u, 2u, 7u, 3u, // +y
    0u, 2u, 3u, 0u, 3u, 1u, // -z (the base polygon's underside)
    4u, 5u, 7u, 4u, 7u, 6u, // +z
);

// The direction of the view ray through the centre of the pixel at framebuffer
// position `pixel` (@builtin(position).xy), in world space: the ray the rasteriser
// and the exact tracer use for that pixel. Every fragment of a pixel computes the
// same ray from the same inputs, so neighbouring boxes agree exactly on where the
// ray crosses their shared face.
fn pixel_ray_direction(pixel: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(pixel.x / frame.viewport.x * 2.0 - 1.0, 1.0 - pixel.y / frame.viewport.y * 2.0);
    return (frame.ray_x * ndc.x + frame.ray_y * ndc.y + frame.ray_0).xyz;
}
