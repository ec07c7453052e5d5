// exact_walk.wgsl: protruded-exact's walk of one pixel's ray (protruded_exact.wgsl
// shades what it finds): the ray in grid space, its segment in a box (the volume's, or
// hybrid's walk box), and the walk through the ground tiles' maximum pyramids, as one
// pyramid whose top level has a cell per tile. Its steps (leaving a cell, its height
// for the ray, skip, climb, descend) are shared/pyramid_walk.wgsl's; this file adds
// what only the primary ray needs: exact heights at both ends of its segment, the
// crossing from tile to tile, hybrid's tiles passed over, and the texel met.
// #import shared/volume_proxy.wgsl
// #import shared/pyramid_walk.wgsl

// Built for hybrid (hybrid.wgsl): the tiles drawn as mesh this frame are passed over.
override HYBRID: bool = false;

// ---- The ray, in grid space -----------------------------------------------------
// ray(t) = o + t d, t = 0 at the eye. Crossing times are taken in the scene's grid
// (o_scene, see below); which cell a point lies in, in the tile's (o, with texel
// (0, 0) the tile's first), so the walk's cells are the layer's own texels and
// points near them keep their precision.
struct PixelRay {
    dir_world: vec3<f32>,
    o_scene: vec3<f32>,
    o: vec3<f32>,
    d: vec3<f32>,
    // The walk's constants (shared/pyramid_walk.wgsl).
    walk: WalkRay,
    // The ground's tiles across (tile_counts), taken once a pixel (ground_slot_across).
    columns: u32,
}

// The ray of the pixel at `pixel` (framebuffer coordinates). Its walk counts cells
// scene-wide (origin 0) and climbs to the tiles' top cells, one cell per tile, so it
// crosses from tile to tile as it crosses any cell boundary (fs_main).
fn pixel_ray(pixel: vec2<f32>) -> PixelRay {
    var r: PixelRay;
    r.dir_world = pixel_ray_direction(pixel);
    r.o_scene = to_grid(frame.eye.xyz);
    r.d = grid_direction(r.dir_world);
    r.o = r.o_scene;
    r.walk.o = r.o_scene.xy;
    r.walk.d = r.d.xy;
    r.walk.local = r.o.xy;
    r.walk.shift = vec2<f32>(0.0);
    r.walk.moving = r.d.xy != vec2<f32>(0.0);
    // The divisor of crossing times: d on the axes the ray moves along, 1 (never
    // used) where it does not.
    r.walk.d_xy = select(vec2<f32>(1.0), r.d.xy, r.walk.moving);
    r.walk.step = select(vec2<i32>(-1), vec2<i32>(1), r.d.xy > vec2<f32>(0.0));
    r.walk.origin = vec2<i32>(0);
    r.walk.extent = vec2<i32>(tiles.height.size);
    r.walk.levels = i32(tiles.height_levels);
    r.walk.top_level = r.walk.levels - 1;
    r.walk.base = vec2<i32>(0);
    r.columns = tile_counts(tiles.height).x;
    return r;
}

// The pixel's ray `r` seen from ground tile `tile`: points measured from the tile's
// first texel (the hit's computations keep the tile's precision).
fn in_tile(r_in: PixelRay, tile: GroundTile) -> PixelRay {
    var r = r_in;
    let origin = vec2<f32>(tile.origin);
    r.o = r.o_scene - vec3<f32>(origin, 0.0);
    r.walk.local = r.o.xy;
    r.walk.origin = vec2<i32>(tile.origin);
    r.walk.extent = vec2<i32>(tile.extent);
    return r;
}

// ---- Clip to the tile's box ---------------------------------------------------------
// The ray's segment inside the tile's box: [t0, t1], the axes it entered through
// (`entry`, or the top or bottom: `through_z`), whether it leaves through the top or
// bottom (`exit_z`), whether it starts at the eye inside the box (`from_eye`), the
// pyramid level its walk starts at (`start_level`: see walk_start), and its exact
// heights at both ends. `inside` is false where the pixel is not in the box.
struct BoxSegment {
    inside: bool,
    t0: f32,
    t1: f32,
    entry: vec2<bool>,
    through_z: bool,
    exit_z: bool,
    from_eye: bool,
    start_level: i32,
    z_start: f32,
    z_end: f32,
}

fn clip_to_box(r: PixelRay, tile: GroundTile) -> BoxSegment {
    let origin = vec2<f32>(tile.origin);
    let extent = vec2<i32>(tile.extent);
    let o_scene = r.o_scene;
    let d = r.d;
    // Slabs in x, y and z (0..top). Which face the ray enters through decides what a
    // hit right at the entry is; ties go to the top and bottom, as in the truth. In the
    // whole scene's grid coordinates, not the tile's: the fragments of two boxes that
    // share a face then compute the very same crossing time for it, and no ray can slip
    // between them (in tile coordinates each would round its own way).
    let box_lo = vec3<f32>(origin, 0.0);
    let box_hi = vec3<f32>(origin + vec2<f32>(extent), tile.top);
    var s: BoxSegment;
    s.inside = true;
    s.t0 = 0.0;
    s.t1 = NEVER;
    s.entry = vec2<bool>(false);
    s.through_z = false;
    s.exit_z = false;
    for (var axis = 0u; axis < 3u; axis = axis + 1u) {
        let oa = o_scene[axis];
        let da = d[axis];
        if da == 0.0 {
            if oa < box_lo[axis] || oa > box_hi[axis] {
                s.inside = false;
                return s;
            }
            continue;
        }
        let ta = (box_lo[axis] - oa) / da;
        let tb = (box_hi[axis] - oa) / da;
        let near = min(ta, tb);
        let far = max(ta, tb);
        if far <= s.t1 {
            s.t1 = far;
            s.exit_z = axis == 2u;
        }
        if near > s.t0 || (axis == 2u && near >= s.t0 && near > 0.0) {
            s.t0 = near;
            s.entry = vec2<bool>(axis == 0u, axis == 1u);
            s.through_z = axis == 2u;
        }
    }
    if s.t0 > s.t1 {
        // The pixel is in the box's margin, not in the box.
        s.inside = false;
        return s;
    }
    s.from_eye = s.t0 == 0.0;
    s.start_level = select(r.walk.top_level, 0, s.from_eye);
    if s.from_eye {
        s.entry = vec2<bool>(false);
        s.through_z = false;
    }
    // The ray's height at the ends of the segment, exactly: where it enters through the
    // top it is at the top, where it leaves through the bottom it is on the polygon.
    // Computed, either could round to just the wrong side of a column's top (of the
    // ground's 0 in particular), and the walk would skip a cell it touches.
    s.z_start = select(r.o.z + s.t0 * d.z, tile.top, s.through_z && d.z < 0.0);
    s.z_end = select(r.o.z + s.t1 * d.z, 0.0, s.exit_z && d.z < 0.0);
    return s;
}

// ---- The walk -------------------------------------------------------------------------
// One walk per pixel, through the whole volume: the ray's segment in the volume's box
// is walked through the tiles' pyramids as one pyramid whose top level has one cell
// per tile, each cell's maximum the tile's tallest column. A step at that level moves
// from tile to tile, skipping a tile the ray passes over; a cell the ray may reach is
// descended into, within its tile's pyramid, as before. Cells are counted scene-wide,
// so cell boundaries, the tiles' included, are crossed at the times computed from
// their coordinates (never accumulated), and no part of the ray falls between two
// tiles; points are measured from the tile's first texel, so they keep the tile's
// precision. The walk stops at the first column the ray meets: the nearest.
//
// (Issue 21: a box per tile, each walked by a fragment of its own, cost a fragment,
// a set-up and a walk per box crossed, with no early exit, since a shader that writes
// its depth gets no early depth test. And the walk's loop holds its step alone: GPUs
// run neighbouring pixels in lockstep, and a software rasteriser runs both sides of a
// branch under a mask, so any work in the loop besides the step is paid at every
// step.)

// Where the walk is after a step: the state (on WALK_MET, the cell met: at level 0, or
// a flat cell of a higher level), the cell's height for the ray `m` and when the ray
// leaves the cell, `t_exit` (the column is met in [state.t, t_exit]), and the ray's
// height where it entered the cell, `z_in`.
struct TileWalk {
    state: WalkState,
    m: f32,
    t_exit: f32,
    z_in: f32,
}

// The walk of the ray's segment `s` in the volume, before its first step: in the tile
// under the entry point (on an axis the ray entered through the scene's side, the first
// tile on that side), at the top level, or at level 0 where the segment starts at an
// eye inside the volume. An eye in a street is below most tops around it: a walk from
// the top level would first descend a level a step to the eye's texel, and one from
// the texel climbs as it skips (walk_advance), so it starts there (issue 21: 11-16 %
// fewer steps a pixel on the street views). A ray that enters from outside starts high:
// at the top, or beside the box at a height most of it lies below (clip_to_box sets
// `start_level` so). A ray its beam brought close to a column (shared/beam.wgsl)
// starts at the level where the beam stopped.
fn walk_start(r: PixelRay, s: BoxSegment, walked: GroundTile) -> TileWalk {
    var out: TileWalk;
    out.state.level = s.start_level;
    out.state.t = s.t0;
    out.state.entry = s.entry;
    // The first texel within the walked box, as walk_first_texel finds it in a tile.
    var first = r.walk;
    first.extent = vec2<i32>(walked.extent);
    let lo = vec2<i32>(walked.origin);
    let c0 = lo + walk_first_texel(first, r.o_scene.xy - vec2<f32>(lo) + s.t0 * r.d.xy, s.entry);
    out.state.cell = c0 >> vec2<u32>(u32(out.state.level));
    out.m = 0.0;
    out.t_exit = s.t1;
    out.z_in = s.z_start;
    return out;
}

// The level-0 ground tile that holds scene-wide cell `cell` of `level`.
fn tile_of(r: PixelRay, cell: vec2<i32>, level: i32) -> vec2<i32> {
    return cell >> vec2<u32>(u32(r.walk.top_level - level));
}

// The walk's state `state` in a tile drawn at level `level` or coarser: where the walk
// came in from a finer tile (it climbs one level a step), the cell of `level` that holds
// its cell. The ray lies on that cell's boundary only on the axes where it lay on its
// cell's and that boundary is one of the coarser cell's too (a tile border always is).
fn at_least_level(r: PixelRay, state: WalkState, level: i32) -> WalkState {
    if state.level >= level {
        return state;
    }
    var out = state;
    out.level = level;
    out.cell = state.cell >> vec2<u32>(u32(level - state.level));
    let crossed = select(state.cell + 1, state.cell, r.walk.step > vec2<i32>(0)) << vec2<u32>(u32(state.level));
    let coarse = vec2<i32>((1 << u32(level)) - 1);
    out.entry = state.entry & ((crossed & coarse) == vec2<i32>(0));
    return out;
}

// One step of the walk `w` of ray `r` through the volume segment `s` (WALK_ON,
// WALK_OUT or WALK_MET, see pyramid_walk.wgsl).
fn walk_step(r: PixelRay, s: BoxSegment, w: ptr<function, TileWalk>) -> u32 {
    let d = r.d;
    var state = (*w).state;
    // The level-0 tile the cell lies in, what it is drawn from, and the walk measured
    // from the tile's first texel.
    let tile = tile_of(r, state.cell, state.level);
    let slot = ground_slot_across(tile, r.columns);
    if STREAMED {
        state = at_least_level(r, state, i32(slot.level));
    }
    let first = tile * vec2<i32>(tiles.height.tile);
    var walk = r.walk;
    walk.base = first;
    walk.local = r.o_scene.xy - vec2<f32>(first);
    // When the ray leaves this cell: the nearer of its exit boundaries on x and y.
    let t_axis = walk_exit_times(state, walk);
    let t = state.t;
    let t_exit = max(min(min(t_axis.x, t_axis.y), s.t1), t);
    // The ray's lowest point in the cell, at one end (z is linear in t), exact at the
    // ends of the segment.
    let z_in = select(r.o_scene.z + t * d.z, s.z_start, t == s.t0);
    let z_out = select(r.o_scene.z + t_exit * d.z, s.z_end, t_exit >= s.t1);
    let z_low = min(z_in, z_out);
    var here = ground_cell(slot, state.cell, state.level);
    if HYBRID && drawn_as_mesh(slot.layer) {
        // hybrid.wgsl: the tile's mesh drew it, so the walk passes over it; all but
        // the walls on its border that a neighbour's chunk holds (every grid line's
        // walls are one tile's, protrude::mesh), which the walk meets where it enters
        // the tile through a side: the column just inside, if the ray is at or below
        // its top there. (A wall its own chunk holds is met too: the same surface.)
        if any(state.entry) {
            let level = vec2<u32>(u32(state.level));
            let size = vec2<i32>(tiles.height.size);
            var texel = clamp(vec2<i32>(floor(walk.local + t * d.xy)) + first, state.cell << level, min(((state.cell + 1) << level) - 1, size - 1));
            let first_texel = select(min(((state.cell + 1) << level) - 1, size - 1), state.cell << level, r.walk.step > vec2<i32>(0));
            texel = select(texel, first_texel, state.entry);
            fetches += 1u;
            let h = textureLoad(heightmap, texel - first, slot.layer, 0).r;
            if z_in <= h {
                (*w).state = WalkState(texel, 0, state.entry, t);
                (*w).m = h;
                (*w).t_exit = t;
                (*w).z_in = z_in;
                return WALK_MET;
            }
        }
        here = PyramidCell(-1.0, false);
    }
    let m = here.max;
    (*w).m = m;
    (*w).t_exit = t_exit;
    (*w).z_in = z_in;
    let outcome = walk_advance(&state, walk, here, m, z_low, t_axis, t_exit, s.t1);
    (*w).state = state;
    return outcome;
}

// The texel (scene-wide) the ray meets first in the cell the walk met: a cell of
// level 0 is its texel; every texel of a flat cell is the same column, so it is the
// texel the ray is in where it reaches the block, at t (through a side: the first
// texel on that side) or where it comes down to the top, within the cell's texels.
fn met_texel(r: PixelRay, w: TileWalk) -> vec2<i32> {
    let level = w.state.level;
    if level == 0 {
        return w.state.cell;
    }
    let d = r.d;
    let step = r.walk.step;
    let lo = w.state.cell << vec2<u32>(u32(level));
    let hi = min(((w.state.cell + 1) << vec2<u32>(u32(level))) - 1, r.walk.extent - 1);
    let side_hit = w.z_in <= w.m;
    let t_hit = select(clamp((w.m - r.o_scene.z) / d.z, w.state.t, w.t_exit), w.state.t, side_hit);
    let base = tile_of(r, w.state.cell, level) * vec2<i32>(tiles.height.tile);
    var texel = clamp(vec2<i32>(floor(r.o_scene.xy - vec2<f32>(base) + t_hit * d.xy)) + base, lo, hi);
    if side_hit && w.state.entry.x {
        texel.x = select(hi.x, lo.x, step.x > 0);
    }
    if side_hit && w.state.entry.y {
        texel.y = select(hi.y, lo.y, step.y > 0);
    }
    return texel;
}

