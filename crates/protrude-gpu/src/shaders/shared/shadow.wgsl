// shadow.wgsl: shadow rays through the maximum pyramid (issue 11): whether a point
// sees the sun. protruded-exact's primary walk (protruded_exact.wgsl) finds the FIRST
// surface point and stays inside one tile's box; a shadow ray only needs to know
// whether ANY column stands in its way, anywhere between the point and the sun, so
// it walks from tile to tile:
//
// - Over the ground tiles: a 2D DDA over the tile grid along the ray. The ray rises
//   (the sun is above the horizon), so a tile whose tallest column (its pyramid's top
//   cell) lies below the ray where it enters the tile is skipped whole, and once the
//   ray is above the whole scene's tallest column it has left the volume: lit.
// - Within a tile: the same maximum-pyramid walk as the primary ray (Tevs et al. 2008),
//   its steps shared/pyramid_walk.wgsl's, starting, in the first tile, at the coarsest
//   level the ray can skip at once, skipping every cell whose maximum lies below the
//   ray where it enters the cell (a rising ray is lowest there) and descending where
//   it may not; at the finest level, or in a flat cell, a ray at or below the top has
//   met the column: in shadow. It stops at the first occluder and needs no hit point,
//   class or colour, so its loop is its own (the primary ray's keeps exact heights at
//   both ends of its segment and reads its hit off the cell it stops in).
//
// The columns are closed sets, as in the truth: a ray that touches one is blocked.
// The walk starts a small offset off the surface (see protruded_exact.wgsl), so the
// surface it starts on never blocks it.
// #import shared/volume_proxy.wgsl
// #import shared/pyramid_walk.wgsl

// How far off the surface a shadow ray starts: across a wall, in texels, and up, in
// heightmap units. Keep in sync with protrude::light's SHADOW_OFFSET_TEXELS and
// SHADOW_OFFSET_HEIGHT (the truth's).
const SHADOW_OFFSET_TEXELS: f32 = 2e-3;
const SHADOW_OFFSET_HEIGHT: f32 = 1e-4;

// The shadow ray's constants, in the scene's grid (volume_proxy.wgsl's to_grid).
struct ShadowRay {
    // The start, and the direction (d.z > 0).
    o: vec3<f32>,
    d: vec3<f32>,
    // Whether the ray moves along x, y; the divisor of crossing times (1 where not).
    moving: vec2<bool>,
    d_xy: vec2<f32>,
    step: vec2<i32>,
}

// When a ray along `r` leaves the block of cells [lo, hi) (grid coordinates) in x
// and y, from the boundary coordinates (never accumulated): the crossing time per axis.
fn shadow_exit_times(r: ShadowRay, lo: vec2<i32>, hi: vec2<i32>) -> vec2<f32> {
    let bound = vec2<f32>(select(lo, hi, r.step > vec2<i32>(0)));
    return select(vec2<f32>(NEVER), (bound - r.o.xy) / r.d_xy, r.moving);
}

// Whether the ray `r` meets a column of ground tile `tile` while it is inside the
// tile, between t = t_in (where it entered the tile: through a side on the axes in
// `entered`) and t_out; `from_start`: t_in is the shadow ray's start, inside the
// tile. Counts its steps in `*steps`, at most `cap`; a walk that reaches the cap
// reports no occluder.
fn shadow_in_tile(r: ShadowRay, tile: GroundTile, t_in: f32, t_out: f32, entered: vec2<bool>, from_start: bool, steps: ptr<function, u32>, cap: u32) -> bool {
    let origin = vec2<i32>(tile.origin);
    let levels = i32(tiles.height_levels);
    let walk = WalkRay(r.o.xy, r.d.xy, r.o.xy, vec2<f32>(origin), r.moving, r.d_xy, r.step, origin, vec2<i32>(tile.extent), levels, levels - 2, vec2<i32>(0));
    // Cells are tile-local; a streamed tile drawn at level L has none finer than L.
    let slot = tile.slot;
    let finest = i32(slot.level);
    var w: WalkState;
    w.level = max(walk.levels - 2, finest);
    w.t = t_in;
    w.entry = entered;
    // The first texel: the one under the point at t_in; on an axis entered through the
    // tile's side, the first texel on that side, whatever rounding says.
    let c0 = walk_first_texel(walk, r.o.xy + t_in * r.d.xy - vec2<f32>(origin), entered);
    if from_start {
        // From the start point, the walk starts at the coarsest level whose cell
        // under it lies wholly below it: the ray rises, so that cell is skipped at
        // once. Found by bisection over the levels (a cell's maximum never falls as
        // the level rises), a few reads instead of a step per level, whether the walk
        // would descend to the start from the tile's top or climb from its texel. A
        // point on the ground or at a wall's foot starts low, one on open ground or a
        // roof above its surroundings high.
        let z0 = r.o.z + t_in * r.d.z;
        var lo = finest;
        var hi = w.level;
        while lo < hi {
            let mid = (lo + hi + 1) / 2;
            if z0 > ground_cell(slot, (c0 + origin) >> vec2<u32>(u32(mid)), mid).max {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        w.level = lo;
    }
    w.cell = c0 >> vec2<u32>(u32(w.level));
    loop {
        if *steps >= cap {
            return false;
        }
        *steps += 1u;
        let t_axis = walk_exit_times(w, walk);
        let t_exit = max(min(min(t_axis.x, t_axis.y), t_out), w.t);
        // A rising ray is lowest where it enters the cell.
        let z_low = r.o.z + w.t * r.d.z;
        let here = ground_cell(slot, w.cell + (origin >> vec2<u32>(u32(w.level))), w.level);
        let outcome = walk_advance(&w, walk, here, here.max, z_low, t_axis, t_exit, t_out);
        if outcome != WALK_ON {
            // WALK_MET: at or below a column's top inside its footprint: blocked.
            return outcome == WALK_MET;
        }
    }
    return false;
}

// Whether the ray from grid point `o` along grid direction `d` (d.z > 0: toward a sun
// above the horizon) meets a column before it leaves the volume. Its steps are added
// to `iterations` (what the iteration view and the reports count).
fn shadowed(o: vec3<f32>, d: vec3<f32>) -> bool {
    var r: ShadowRay;
    r.o = o;
    r.d = d;
    r.moving = d.xy != vec2<f32>(0.0);
    r.d_xy = select(vec2<f32>(1.0), d.xy, r.moving);
    r.step = select(vec2<i32>(-1), vec2<i32>(1), d.xy > vec2<f32>(0.0));
    let size = vec2<i32>(tiles.height.size);
    let side = vec2<i32>(tiles.height.tile);
    let counts = vec2<i32>(tile_counts(tiles.height));
    // Where the ray leaves the volume: through the scene's side, or above its tallest
    // column.
    let t_scene = shadow_exit_times(r, vec2<i32>(0), size);
    let t_top = (frame.volume_top - o.z) / d.z;
    let t_end = min(min(t_scene.x, t_scene.y), t_top);
    var tile = clamp(vec2<i32>(floor(o.xy / vec2<f32>(side))), vec2<i32>(0), counts - 1);
    var t = 0.0;
    var entered = vec2<bool>(false);
    var steps = 0u;
    let cap = frame.iteration_cap;
    loop {
        if t >= t_end || steps >= cap {
            break;
        }
        steps += 1u;
        let ground = ground_tile(tile);
        let lo = vec2<i32>(ground.origin);
        let t_axis = shadow_exit_times(r, lo, lo + vec2<i32>(ground.extent));
        let t_leave = min(min(t_axis.x, t_axis.y), t_end);
        // Within this tile only while the ray is not above its tallest column.
        if r.o.z + t * d.z <= ground.top {
            let t_above = (ground.top - o.z) / d.z;
            // A tile entered later is entered from its side: its walk starts at the
            // tile's top cell's children, as the primary walk's does.
            if shadow_in_tile(r, ground, t, min(t_leave, max(t_above, t)), entered, t == 0.0, &steps, cap) {
                iterations += steps;
                return true;
            }
        }
        if t_leave >= t_end {
            break;
        }
        let cross = vec2<bool>(t_axis.x <= t_axis.y, t_axis.y <= t_axis.x);
        tile += select(vec2<i32>(0), r.step, cross);
        if any(tile < vec2<i32>(0)) || any(tile >= counts) {
            break;
        }
        t = t_leave;
        entered = cross;
    }
    iterations += steps;
    return false;
}
