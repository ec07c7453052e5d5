// common.wgsl: what every method shares: the frame uniforms, the scene's
// textures, the mapping between world and texture space, and the outputs.
//
// Texture space (the paper's tangent space, scaled): a point is (u, v, h) with
// u, v the base quad's texture coordinates (u with +x, v with -y) and h the
// height in heightmap units (0 = the polygon, 1 = a heightmap value of 1).
// Because our base polygon is an axis-aligned quad, world -> texture space is a
// per-axis scale and offset, so a straight world ray is a straight texture-space
// ray with the same parameter t. For an arbitrary polygon this map is the
// tangent frame (T, B, N) scaled by the texture density; nothing else changes.
// #import shared/targets.wgsl
// #import shared/light.wgsl

// Keep in sync with `FrameUniforms` in `src/uniforms.rs` (a test compares the
// layouts through naga).
struct FrameUniforms {
    view_proj: mat4x4<f32>,
    // The pixel rays of the methods that start from the eye (protruded-exact): the
    // direction through the point (x, y) of normalised device coordinates is
    // ray_x * x + ray_y * y + ray_0 (w unused), derived on the CPU in f64.
    ray_x: vec4<f32>,
    ray_y: vec4<f32>,
    ray_0: vec4<f32>,
    // World-space eye position (w unused).
    eye: vec4<f32>,
    // The base quad's corners in world x, y: where the textures lie.
    base_min: vec2<f32>,
    base_max: vec2<f32>,
    // The polygon actually drawn: the base quad, or the enlarged one of
    // protruded-extended (§3.2.1).
    draw_min: vec2<f32>,
    draw_max: vec2<f32>,
    // World size of one facade panel: along the wall, up the wall (one storey).
    facade_panel: vec2<f32>,
    // The render target's size in pixels.
    viewport: vec2<f32>,
    // World height of a heightmap value of 1.
    height_scale: f32,
    linear_steps: u32,
    binary_steps: u32,
    // Steep-wall threshold on b - a (§4.2), heightmap units.
    delta: f32,
    // Border edges with an auxiliary face (§3.2.2): bit 0 -x, 1 +x, 2 -y, 3 +y.
    aux_edges: u32,
    // Number of styles in the facade atlas.
    facade_styles: u32,
    // 1: read the textures as repeating beyond the quad (depth-based methods, Fig. 3d).
    repeat_textures: u32,
    // The smallest height step, in heightmap units, whose vertical face is a wall
    // (protrude::MIN_WALL_STEP, the exact tracer's rule).
    min_wall_step: f32,
    // The most traversal iterations a pixel of protruded-exact may take (a safety
    // cap; a pixel that reaches it is reported).
    iteration_cap: u32,
    // 1: paint each pixel's search iterations as a heat map instead of its colour.
    debug_iterations: u32,
    // The iteration count painted hottest in that view.
    debug_scale: f32,
    // 1: the protruded searches start at the first block top the ray comes down to
    // (shared/tile_bounds.wgsl); 0: at the top plane, as published.
    tile_bounds: u32,
    // ---- Light (issue 11; protrude::light) ----
    // The unit world direction toward the sun (w unused).
    sun: vec4<f32>,
    // Bit 0 (LIGHT_LIT): lit; bit 1 (LIGHT_SHADOWS): cast shadows.
    light: u32,
    // The tallest column of the whole scene, heightmap units: a shadow ray that rises
    // above it has left the volume and reaches the sun.
    volume_top: f32,
    // The texture filter of the found point's colour (issue 11; surface_color below):
    // FILTER_NEAREST or FILTER_MIP.
    texture_filter: u32,
    // 1: tint each pixel by the way it was drawn, mesh or walk (MESH_TINT, WALK_TINT).
    debug_method: u32,
    // hybrid's walk's box (hybrid.wgsl): the texels [x0, y0, x1, y1) of the tiles it
    // walks this frame, and their tallest column, heightmap units.
    walk_box: vec4<u32>,
    walk_top: f32,
    _walk_pad0: u32,
    _walk_pad1: u32,
    _walk_pad2: u32,
    // hybrid's ground tiles drawn as mesh this frame, a bit each (drawn_as_mesh).
    mesh_tiles: array<vec4<u32>, 64>,
}

// Whether ground tile `layer` was drawn as mesh this frame (hybrid.wgsl): bit layer % 32
// of word layer / 32 of frame.mesh_tiles; tiles past its 8192 bits never are.
fn drawn_as_mesh(layer: u32) -> bool {
    if layer >= 8192u {
        return false;
    }
    let word = frame.mesh_tiles[layer / 128u][(layer / 32u) % 4u];
    return ((word >> (layer % 32u)) & 1u) != 0u;
}

// The tints of the method view (protrude::DebugView::Method): what a tile's mesh
// drew, and what the exact walk drew.
const MESH_TINT: vec3<f32> = vec3<f32>(1.0, 0.55, 0.1);
const WALK_TINT: vec3<f32> = vec3<f32>(0.15, 0.45, 1.0);

// `color`, tinted by `tint` in the method view.
fn method_tint(color: vec4<f32>, tint: vec3<f32>) -> vec4<f32> {
    if frame.debug_method == 0u {
        return color;
    }
    return vec4<f32>(mix(color.rgb, tint, 0.6), color.a);
}

// Tiled ground (src/tiles.rs): the heightmap, the colour texture and the facade map
// are each split into a grid of equal tiles, one layer of an array texture per tile.
// Tile (i, j) is layer j * columns + i; the last column and row may hold fewer texels.
struct TileLayout {
    // The whole texture's size in texels.
    size: vec2<u32>,
    // One tile's size in texels.
    tile: vec2<u32>,
}

// Keep in sync with `SceneTiles` in `src/uniforms.rs`.
struct SceneTiles {
    // The heightmap's grid, also the ground's: one base polygon per tile. Its tiles
    // are square, a power of two texels a side, so the maximum pyramid's cells nest
    // in them (src/pyramid.rs).
    height: TileLayout,
    color: TileLayout,
    facade: TileLayout,
    // The levels of each tile's maximum pyramid, level 0 (the heightmap) included:
    // log2 of the tile's side + 1; level `height_levels - 1` is the tile's maximum.
    height_levels: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
// R32Float heights in 0..1, one layer per ground tile, each tile's heights at texels
// (0, 0) to (side, side) and its maximum pyramid beside them (src/pyramid.rs; read by
// pyramid.wgsl's pyramid_cell). Read with textureLoad (nearest texel): the surface is
// nearest-texel columns with vertical walls, the same surface the exact CPU tracer
// intersects. textureLoad also needs no sampler, so R32Float (not filterable on GL)
// works on every backend.
@group(0) @binding(1) var heightmap: texture_2d_array<f32>;
// The colour texture, one layer per tile, each with an apron of COLOR_APRON texels
// copied from its neighbours so bilinear filtering is seamless across tiles.
@group(0) @binding(2) var color_map: texture_2d_array<f32>;
@group(0) @binding(3) var color_sampler: sampler;
// Donnelly's 3D distance texture of the depth volume (the `distance` method only;
// a 1x1x1 placeholder otherwise). R8Unorm: filterable on every backend.
@group(0) @binding(4) var distance_map: texture_3d<f32>;
// The facade atlas (scenes::facade): styles stacked vertically, two tiles each.
@group(0) @binding(5) var facade_atlas: texture_2d<f32>;
// The scene's facade map, heightmap-sized (1x1 of zeros when it has none): per
// texel R = facade style s in 1..=FACADE_STYLES (0 = none), G = storey height in
// decimetres, B = levels (protrude's facade map encoding).
@group(0) @binding(6) var facade_map: texture_2d_array<f32>;
@group(0) @binding(7) var<uniform> tiles: SceneTiles;
// The tile table of a streamed tileset (issue 23; protrude::tileset::table, src/stream.rs):
// one texel per level-0 ground tile, saying which array layer (cache slot) holds the
// tile drawn over it this frame and at what level of detail. A 1x1 placeholder for a
// scene uploaded whole, whose pipelines never read it (STREAMED is false).
@group(0) @binding(9) var tile_table: texture_2d<u32>;

// Set for a streamed tileset (issue 23): the ground's array layers are a tile cache's
// slots, and the tile table says what each level-0 tile is drawn from. A pipeline
// constant, so a scene uploaded whole compiles the fixed layout below and nothing else.
override STREAMED: bool = false;

// Keep in sync with `COLOR_APRON` in `src/mips.rs`: 2^(COLOR_MIP_LEVELS - 1)
// texels, so every mip level keeps an apron (src/mips.rs).
const COLOR_APRON: f32 = 16.0;

// Tiles across and down.
fn tile_counts(grid: TileLayout) -> vec2<u32> {
    return (grid.size + grid.tile - 1u) / grid.tile;
}

// The column and row of tile `layer` in `grid` (tile (i, j) is layer j * columns + i).
fn tile_cell(grid: TileLayout, layer: u32) -> vec2<u32> {
    let columns = tile_counts(grid).x;
    return vec2<u32>(layer % columns, layer / columns);
}

// Where a whole-texture texel lives in a tiled texture read texel by texel.
struct TileTexel {
    layer: u32,
    texel: vec2<u32>,
}

// The layer and the texel within it that hold whole-texture texel `texel` (in range).
// Every method addresses the textures in the whole scene's uv space and comes here
// for each read, so a ray that crosses from one tile into the next reads the next
// tile's heights: a building across a tile border is found whole, from either side.
fn tile_texel(grid: TileLayout, texel: vec2<u32>) -> TileTexel {
    let cell = texel / grid.tile;
    var out: TileTexel;
    out.layer = cell.y * tile_counts(grid).x + cell.x;
    out.texel = texel - cell * grid.tile;
    return out;
}

// The nearest texel of `uv` (clamped to the texture) in a tiled texture.
fn tile_texel_at(grid: TileLayout, uv: vec2<f32>) -> TileTexel {
    let dims = vec2<i32>(grid.size);
    let texel = clamp(vec2<i32>(floor(uv * vec2<f32>(dims))), vec2<i32>(0), dims - 1);
    return tile_texel(grid, vec2<u32>(texel));
}

// ---- What a ground tile is drawn from -----------------------------------------------
// Every read of the ground (heights, pyramid, colour, facade map) goes through the
// level-0 ground tile that holds the point: which array layer holds it, and at which
// level of detail. Uploaded whole, level-0 tile (i, j) is layer j * columns + i, at
// level 0. Streamed (STREAMED), the tile table says: a tile of level L covers 2^L x 2^L
// level-0 tiles with texels 2^L level-0 texels wide, so its texel under level-0 texel
// `x` is (x - origin) >> L, origin being the coarse tile's first level-0 texel. Walks
// and lookups stay in level-0 coordinates whatever the level, so tiles of two levels
// meet on their common border with no crack and no pixel drawn twice.
struct GroundSlot {
    // The array layer that holds the tile drawn.
    layer: u32,
    // Its level: 0 full resolution, L texels 2^L level-0 texels wide.
    level: u32,
    // Its first texel, in level-0 grid coordinates.
    origin: vec2<i32>,
}

// What level-0 ground tile `tile` (its column and row) is drawn from.
fn ground_slot(tile: vec2<i32>) -> GroundSlot {
    return ground_slot_across(tile, tile_counts(tiles.height).x);
}

// ground_slot, the ground's tiles across (`columns`, tile_counts) already known: a walk
// takes them once a pixel rather than at every step.
fn ground_slot_across(tile: vec2<i32>, columns: u32) -> GroundSlot {
    let side = vec2<i32>(tiles.height.tile);
    if STREAMED {
        // Bit 31 set, the level in bits 24-28, the slot in bits 0-23; the table is
        // never empty (every cell falls back to a resident ancestor, the root at worst).
        fetches += 1u;
        let entry = textureLoad(tile_table, tile, 0).r;
        let level = (entry >> 24u) & 31u;
        return GroundSlot(entry & 0xffffffu, level, ((tile >> vec2<u32>(level)) << vec2<u32>(level)) * side);
    }
    return GroundSlot(u32(tile.y) * columns + u32(tile.x), 0u, tile * side);
}

// The level-0 ground tile that holds level-0 texel `texel` (in range).
fn ground_tile_of(texel: vec2<i32>) -> vec2<i32> {
    return texel / vec2<i32>(tiles.height.tile);
}

// The texel of the tile drawn at `slot` under level-0 texel `texel`.
fn slot_texel(slot: GroundSlot, texel: vec2<i32>) -> vec2<i32> {
    return (texel - slot.origin) >> vec2<u32>(slot.level);
}

// Pixel classes; keep in sync with `PixelClass` in the `protrude` crate.
const CLASS_BACKGROUND: u32 = 0u;
const CLASS_GROUND: u32 = 1u;
const CLASS_PROTRUSION: u32 = 2u;
const CLASS_WALL: u32 = 3u;
const CLASS_MESH: u32 = 4u;

// What every method's fragment shader writes (MethodOutput) and what each target
// holds: shared/targets.wgsl, the frame contract.

// Texture reads made so far by this invocation (see MethodOutput).
var<private> fetches: u32 = 0u;
// Search iterations made so far by this invocation (see MethodOutput).
var<private> iterations: u32 = 0u;

// World position -> texture space (u, v, h).
fn to_texture_space(p: vec3<f32>) -> vec3<f32> {
    let size = frame.base_max - frame.base_min;
    return vec3<f32>(
        (p.x - frame.base_min.x) / size.x,
        (frame.base_max.y - p.y) / size.y,
        p.z / frame.height_scale,
    );
}

// Texture space (u, v, h) -> world position; the inverse of to_texture_space.
fn to_world(p: vec3<f32>) -> vec3<f32> {
    let size = frame.base_max - frame.base_min;
    return vec3<f32>(frame.base_min.x + p.x * size.x, frame.base_max.y - p.y * size.y, p.z * frame.height_scale);
}

fn in_unit_square(uv: vec2<f32>) -> bool {
    return all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
}

// Set for protruded-extended only (§3.2.1): the textures are read as if they had
// been resampled, at their own texel count, over the enlarged polygon, which is
// what extending the polygon costs: the texel density drops by the enlargement.
// A pipeline constant, so every other method compiles it away.
override RESAMPLE_OVER_DRAWN: bool = false;

// The drawn polygon's extent in the base quad's uv space.
fn drawn_uv_rect() -> vec4<f32> {
    let size = frame.base_max - frame.base_min;
    let lo = vec2<f32>((frame.draw_min.x - frame.base_min.x) / size.x, (frame.base_max.y - frame.draw_max.y) / size.y);
    let hi = vec2<f32>((frame.draw_max.x - frame.base_min.x) / size.x, (frame.base_max.y - frame.draw_min.y) / size.y);
    return vec4<f32>(lo, hi);
}

// `uv` snapped to the centre of its cell in a `dims` grid laid over the drawn
// polygon (see RESAMPLE_OVER_DRAWN).
fn resampled_uv(uv: vec2<f32>, dims: vec2<f32>) -> vec2<f32> {
    let r = drawn_uv_rect();
    let cell = floor((uv - r.xy) / (r.zw - r.xy) * dims);
    return r.xy + (cell + 0.5) / dims * (r.zw - r.xy);
}

// The heightmap value of the texel that holds `uv`; 0 outside the base quad,
// where there is no volume.
fn height_at(uv_in: vec2<f32>) -> f32 {
    var uv = uv_in;
    if RESAMPLE_OVER_DRAWN {
        uv = resampled_uv(uv_in, vec2<f32>(tiles.height.size));
    }
    if frame.repeat_textures != 0u {
        uv = fract(uv);
    }
    if !in_unit_square(uv) {
        return 0.0;
    }
    let at = tile_texel_at(tiles.height, uv);
    fetches += 1u;
    return textureLoad(heightmap, at.texel, at.layer, 0).r;
}

// The colour at `uv`, unfiltered: level 0, bilinear (see color_at_level).
fn color_at(uv: vec2<f32>) -> vec4<f32> {
    return color_at_level(uv, 0.0);
}

// The colour at `uv` from mip level `lod` (fractional: trilinear between two levels;
// clamped to the COLOR_MIP_LEVELS uploaded). textureSampleLevel, not textureSample:
// the uv found by a ray search varies non-uniformly between neighbouring pixels, so
// implicit derivatives (and the mip level they pick) would be meaningless, and the
// methods return from inside their search loops, where derivatives are not allowed;
// surface_color computes the level from ray differentials instead. Level 0 is
// bilinear and clamped to the edge: the CPU tracer samples the same way.
fn color_at_level(uv_in: vec2<f32>, lod: f32) -> vec4<f32> {
    var uv = uv_in;
    if RESAMPLE_OVER_DRAWN {
        uv = resampled_uv(uv_in, vec2<f32>(tiles.color.size));
    }
    if frame.repeat_textures != 0u {
        uv = fract(uv);
    }
    // The tile that holds the point (in whole-texture texels, clamped: the edge of
    // the texture repeats its last texel), and the point within that tile's layer.
    // The layer's apron holds the neighbours' texels, so the texels the filter reads,
    // at every level, are those one big texture would give (src/mips.rs).
    let size = vec2<f32>(tiles.color.size);
    let tile = vec2<f32>(tiles.color.tile);
    let x = clamp(uv * size, vec2<f32>(0.0), size);
    let cell = min(floor(x / tile), vec2<f32>(tile_counts(tiles.color)) - 1.0);
    // The layer's first texel in whole-texture texels, and how many of those one of
    // its texels spans.
    var first = cell * tile;
    var span = 1.0;
    var layer = u32(cell.y) * tile_counts(tiles.color).x + u32(cell.x);
    var level = lod;
    if STREAMED {
        // Streamed colour tiles are the ground tiles (tiles.color.tile is the ground
        // tile's side times the colour's ratio); a tile drawn at level L holds colour
        // 2^L times coarser, so its level 0 is the whole texture's level L.
        let slot = ground_slot(vec2<i32>(cell));
        first = vec2<f32>(slot.origin) * (tile.x / f32(tiles.height.tile.x));
        span = f32(1u << slot.level);
        layer = slot.layer;
        level = max(lod - f32(slot.level), 0.0);
    }
    let at = ((x - first) / span + COLOR_APRON) / (tile + 2.0 * COLOR_APRON);
    fetches += 1u;
    return textureSampleLevel(color_map, color_sampler, at, layer, level);
}

// ---- Filtered texture lookups (issue 11) -------------------------------------------
// A distant roof or facade covers many texels per pixel; one sample of level 0 picks
// one of them by the pixel's position, and the image aliases (shimmering, moire).
// Filtered, a pixel shows the mean of the texture over its footprint on the surface
// the method found: the footprint comes from ray differentials, the mean from the
// mip chains built at upload (src/mips.rs), read at the footprint's short axis with
// several probes along its long one.

// Keep in sync with protrude::TextureFilter (mapped in src/uniforms.rs).
const FILTER_NEAREST: u32 = 0u;
const FILTER_MIP: u32 = 1u;
// The most probes along a long, thin footprint.
const MAX_PROBES: f32 = 8.0;

// A pixel's footprint on a face: the world offsets from the point the pixel shows to
// where the rays of its right-hand (dx) and lower (dy) neighbours meet the face's
// plane.
struct Footprint {
    dx: vec3<f32>,
    dy: vec3<f32>,
}

// Ray differentials (Igehy 1999, "Tracing Ray Differentials"), in closed form for
// the primary rays of our pinhole camera. The pixel's ray is the eye's ray through
// the found point `p` (for the searching methods this is the ray they searched along;
// for the others the ray through the point they show); its neighbours' directions
// differ by one pixel's step of the pixel-ray basis (FrameUniforms.ray_x, ray_y).
// Each neighbour is intersected with the plane of the found face, through `p` with
// unit normal `normal` (a top looks up, a wall along x or y), and the offsets of the
// intersections are the footprint. These are the derivatives of the *found* point,
// not of the drawn polygon (what dpdx would give, besides needing uniform control
// flow, which the searches' early returns break).
fn pixel_footprint(p: vec3<f32>, normal: vec3<f32>) -> Footprint {
    var f: Footprint;
    f.dx = vec3<f32>(0.0);
    f.dy = vec3<f32>(0.0);
    let clip = frame.view_proj * vec4<f32>(p, 1.0);
    let d = frame.ray_x.xyz * (clip.x / clip.w) + frame.ray_y.xyz * (clip.y / clip.w) + frame.ray_0.xyz;
    // The plane is dot(x - eye, normal) = dist; the pixel's ray meets it at
    // eye + d * dist / dn.
    let dist = dot(p - frame.eye.xyz, normal);
    let dn = dot(d, normal);
    if clip.w <= 0.0 || dn == 0.0 {
        return f;
    }
    // One pixel is 2 / viewport in normalised device coordinates; y runs up there and
    // down the image.
    let step = 2.0 / frame.viewport;
    f.dx = neighbour_offset(d, frame.ray_x.xyz * step.x, normal, dist, dn);
    f.dy = neighbour_offset(d, -frame.ray_y.xyz * step.y, normal, dist, dn);
    return f;
}

// Where on the plane dot(x - eye, normal) = dist the ray along d + delta lands,
// relative to where the ray along d does (dn = dot(d, normal)). A neighbour that runs
// parallel to the face or away from it never meets the plane: its footprint is taken
// as a thousand times the centre's reach, which any mip chain clamps to its coarsest
// level.
fn neighbour_offset(d: vec3<f32>, delta: vec3<f32>, normal: vec3<f32>, dist: f32, dn: f32) -> vec3<f32> {
    let d2 = d + delta;
    var dn2 = dot(d2, normal);
    if dn2 * dn <= 0.0 || abs(dn2) < abs(dn) * 1e-3 {
        dn2 = dn * 1e-3;
    }
    return dist * (d2 / dn2 - d / dn);
}

// A world offset as an offset of the base quad's texture coordinates (u with +x, v
// with -y).
fn world_to_uv_delta(o: vec3<f32>) -> vec2<f32> {
    let size = frame.base_max - frame.base_min;
    return vec2<f32>(o.x / size.x, -o.y / size.y);
}

// How to read a footprint of axes `ax`, `ay` (in level-0 texels) from a mip-mapped
// texture: anisotropic filtering by footprint assembly. `count` isotropic probes,
// spaced `step` texels apart along the long axis and centred on the point, each at
// the level `lod` whose texels are as wide as the footprint's short axis (or as the
// long axis split into MAX_PROBES parts, where it is longer still).
struct Probes {
    lod: f32,
    step: vec2<f32>,
    count: u32,
}

fn footprint_probes(ax: vec2<f32>, ay: vec2<f32>) -> Probes {
    let lx = length(ax);
    let ly = length(ay);
    let major = select(ay, ax, lx >= ly);
    let long_side = max(lx, ly);
    let short_side = min(lx, ly);
    // A footprint shorter than a texel (a magnified texture) needs one probe.
    let count = clamp(ceil(long_side / max(short_side, 1.0)), 1.0, MAX_PROBES);
    var p: Probes;
    p.count = u32(count);
    p.step = major / count;
    p.lod = max(log2(max(long_side / count, short_side)), 0.0);
    return p;
}

// The offset of probe `i` of `p` from the footprint's centre, in texels.
fn probe_offset(p: Probes, i: u32) -> vec2<f32> {
    return (f32(i) - 0.5 * f32(p.count - 1u)) * p.step;
}

// The colour texture's colour at the found point `p` (texture coordinates `uv`) on a
// face of unit normal `normal`, as the pixel showing it should see it: the
// unfiltered level-0 lookup (FILTER_NEAREST), or the mean of the texture over the
// pixel's footprint on that face (FILTER_MIP). Every method's final colour lookup.
fn surface_color(p: vec3<f32>, uv: vec2<f32>, normal: vec3<f32>) -> vec4<f32> {
    if texture_filter() != FILTER_MIP {
        return color_at(uv);
    }
    let f = pixel_footprint(p, normal);
    let texels = vec2<f32>(tiles.color.size);
    let probes = footprint_probes(world_to_uv_delta(f.dx) * texels, world_to_uv_delta(f.dy) * texels);
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < probes.count; i += 1u) {
        sum += color_at_level(uv + probe_offset(probes, i) / texels, probes.lod);
    }
    return sum / f32(probes.count);
}

// The class of a surface point given the heightmap value of its texel.
fn class_of_height(h: f32) -> u32 {
    return select(CLASS_GROUND, CLASS_PROTRUSION, h > 0.0);
}

// Fills the outputs for the world point `p` with colour from `uv`, on a face that
// looks up (ground, roofs), lit where lit and unshadowed (the methods that cast no
// shadows). The colour is filtered over the pixel's footprint on that face.
fn shade_hit(p: vec3<f32>, uv: vec2<f32>, pixel_class: u32) -> MethodOutput {
    let up = vec3<f32>(0.0, 0.0, 1.0);
    return shade_hit_colored(p, surface_color(p, uv, up).rgb, pixel_class);
}

// Fills the outputs for the world point `p` shown in `color`, on a face that looks
// up, unshadowed.
fn shade_hit_colored(p: vec3<f32>, color: vec3<f32>, pixel_class: u32) -> MethodOutput {
    return shade_surface(p, color, pixel_class, vec3<f32>(0.0, 0.0, 1.0), true);
}

// The one path from a found surface point to the outputs: the point `p`, its colour
// `albedo` (texture, facade or, later, a mesh's filtered base colour), its unit
// world face normal, and whether its shadow ray reached the sun (`reaches_sun`;
// true where no shadow ray is cast). Unlit frames show the albedo as it is; lit
// ones `shade` it and mark the class with SHADOW_BIT where the point is out of the
// sun.
fn shade_surface(p: vec3<f32>, albedo: vec3<f32>, pixel_class: u32, normal: vec3<f32>, reaches_sun: bool) -> MethodOutput {
    var out: MethodOutput;
    out.color = vec4<f32>(albedo, 1.0);
    out.pixel_class = pixel_class;
    if is_lit() {
        let in_sun = reaches_sun && faces_sun(normal);
        out.color = vec4<f32>(shade(albedo, normal, in_sun), 1.0);
        out.pixel_class = select(pixel_class | SHADOW_BIT, pixel_class, in_sun);
    }
    out.hit = bitcast<vec4<u32>>(vec4<f32>(p, distance(p, frame.eye.xyz)));
    let clip = frame.view_proj * vec4<f32>(p, 1.0);
    // Reverse depth (protrude::Camera): near / distance, greater is nearer. A point at
    // the eye itself (an eye inside a column sees it at distance 0) has w = 0: it is
    // nearer than anything, depth 1.
    out.depth = select(1.0, clamp(clip.z / clip.w, 0.0, 1.0), clip.w > 0.0);
    return finish(out);
}

// ---- Light (issue 11) ---------------------------------------------------------------
// Sunlight on a surface: Lambert's cosine law from the face normal, an ambient term
// (sky light, more on faces that look up; light bounced off the ground, more on
// walls), and the shadow; the sky behind the scene. The GPU twin of protrude's
// `light.rs` (`shade`, `sky`; its colour constants are shared/light.wgsl's).

// The class target's bit that marks a lit frame's pixel as out of the sun (in a
// shadow, or on a face turned away); keep in sync with protrude_gpu's SHADOW_BIT.
const SHADOW_BIT: u32 = 0x80u;
const LIGHT_LIT: u32 = 1u;
const LIGHT_SHADOWS: u32 = 2u;

fn is_lit() -> bool {
    return (light_bits() & LIGHT_LIT) != 0u;
}

// Lit, and casting shadows.
fn casts_shadows() -> bool {
    return (light_bits() & (LIGHT_LIT | LIGHT_SHADOWS)) == (LIGHT_LIT | LIGHT_SHADOWS);
}

// ---- Specialisation (issue 21) ------------------------------------------------------
// The light and the texture filter are the frame's (FrameUniforms), but a pipeline may
// also be built for one of each (src/pipelines.rs's Specialisation): the settings are
// then constants, and the paths the frame does not take (the shadow ray of an unlit
// frame, the footprint probes of an unfiltered one) are compiled out rather than
// skipped at run time. A GPU runs neighbouring pixels in lockstep, and a software
// rasteriser runs both sides of every branch under a mask, so code a frame never runs
// still costs it registers or time. FROM_FRAME (the default, and what the web page
// builds) reads the uniforms.
const FROM_FRAME: u32 = 255u;
// LIGHT_LIT | LIGHT_SHADOWS bits, or FROM_FRAME.
override LIGHT_OF_PIPELINE: u32 = 255u;
// FILTER_NEAREST, FILTER_MIP, or FROM_FRAME.
override FILTER_OF_PIPELINE: u32 = 255u;

// The frame's light bits (LIGHT_LIT, LIGHT_SHADOWS).
fn light_bits() -> u32 {
    if LIGHT_OF_PIPELINE != FROM_FRAME {
        return LIGHT_OF_PIPELINE;
    }
    return frame.light;
}

// The frame's texture filter (FILTER_NEAREST, FILTER_MIP).
fn texture_filter() -> u32 {
    if FILTER_OF_PIPELINE != FROM_FRAME {
        return FILTER_OF_PIPELINE;
    }
    return frame.texture_filter;
}

// Whether a face of unit normal `normal` turns toward the sun (one turned away is in
// its own shadow, no ray needed).
fn faces_sun(normal: vec3<f32>) -> bool {
    return dot(normal, frame.sun.xyz) > 0.0;
}

// The lit colour of `albedo` on a face of unit normal `normal`, `in_sun` when it
// receives the sun.
fn shade(albedo: vec3<f32>, normal: vec3<f32>, in_sun: bool) -> vec3<f32> {
    let cosine = select(0.0, max(dot(normal, frame.sun.xyz), 0.0), in_sun);
    let up = 0.5 + 0.5 * normal.z;
    let light = SUN_COLOR * cosine + SKY_AMBIENT * up + BOUNCE_AMBIENT * (1.5 - up);
    return clamp(albedo * light, vec3<f32>(0.0), vec3<f32>(1.0));
}

// The sky seen along the unit world direction `dir`: pale at the horizon, deeper
// blue up to the zenith, a haze below the horizon, a warm glow around the sun.
fn sky(dir: vec3<f32>) -> vec3<f32> {
    var base: vec3<f32>;
    if dir.z >= 0.0 {
        base = mix(SKY_HORIZON, SKY_ZENITH, sqrt(min(dir.z, 1.0)));
    } else {
        base = mix(SKY_HORIZON, SKY_BELOW, min(-dir.z * 3.0, 1.0));
    }
    // cos^32 by five squarings (pow of 0 is not defined everywhere).
    var glow = max(dot(dir, frame.sun.xyz), 0.0);
    for (var i = 0; i < 5; i += 1) {
        glow *= glow;
    }
    return clamp(base + SUN_GLOW * glow, vec3<f32>(0.0), vec3<f32>(1.0));
}

// The outward unit world normal of a wall the view ray `dir` (world) met: a wall
// crossed in x (running along y) faces back along x, one crossed in y along y.
fn wall_normal(crossed_x: bool, dir: vec3<f32>) -> vec3<f32> {
    if crossed_x {
        return vec3<f32>(-sign(dir.x), 0.0, 0.0);
    }
    return vec3<f32>(0.0, -sign(dir.y), 0.0);
}

// Copies the counters into the outputs, and in the iteration view replaces the
// colour with the heat map. Call it last, after the final texture read.
fn finish(out_in: MethodOutput) -> MethodOutput {
    var out = out_in;
    out.fetches = fetches;
    out.iterations = iterations;
    if frame.debug_iterations != 0u {
        out.color = vec4<f32>(heat(f32(iterations) / frame.debug_scale), 1.0);
    }
    return out;
}

// The heat map of the iteration view: 0 dark blue, 1/4 cyan, 1/2 green, 3/4 yellow,
// 1 red, 1.25 and past it white. Keep in sync with `heat` in protrude's `debug_view.rs`.
fn heat(x: f32) -> vec3<f32> {
    let stops = array<vec3<f32>, 6>(
        vec3<f32>(0.05, 0.05, 0.35),
        vec3<f32>(0.0, 0.75, 0.85),
        vec3<f32>(0.1, 0.8, 0.2),
        vec3<f32>(0.95, 0.85, 0.1),
        vec3<f32>(0.85, 0.1, 0.05),
        vec3<f32>(1.0, 1.0, 1.0),
    );
    let s = clamp(x, 0.0, 1.25) * 4.0;
    let i = min(u32(floor(s)), 4u);
    return mix(stops[i], stops[i + 1u], s - f32(i));
}
