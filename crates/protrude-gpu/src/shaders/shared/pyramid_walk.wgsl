// pyramid_walk.wgsl: the steps of a walk through one ground tile's maximum pyramid
// (Tevs, Ihrke & Seidel, "Maximum Mipmaps for Fast, Accurate, and Scalable Dynamic
// Height Field Rendering", I3D 2008), defined once for the two walks that take them:
// protruded-exact's primary ray (protruded_exact.wgsl), which finds the first surface
// point, and the shadow ray (shared/shadow.wgsl), which only asks whether any column
// stands in its way. Each walk keeps its own loop around these steps, because what
// it does at a step's ends differs: the primary ray is exact at both ends of its
// segment (z_start, z_end) and reads its hit off the cell it stops in, the shadow ray
// rises, so it is lowest where it enters a cell, and walks on from tile to tile.
//
// A step: where the ray leaves the current cell (walk_exit_times, from boundary
// coordinates, never accumulated), the height it is compared with there (the
// cell's maximum, exact: a flat cell's is its columns' height), and the move
// (walk_advance): past a cell the ray stays above, one
// level up where the step leaves the parent block; into the child the ray is in,
// where it may not; or the end of the walk.
// #import shared/pyramid.wgsl

// Larger than any crossing time of a ray with the scene (t is about the distance along
// the view axis, the ray's direction being of unit length there).
const NEVER: f32 = 3.0e38;

// What walk_advance did.
// Moved to the next cell (skipped the current one, or descended into a child).
const WALK_ON: u32 = 0u;
// Left the segment or the tile: no column met.
const WALK_OUT: u32 = 1u;
// The ray reaches the column of the current cell (or, in a flat cell, the block).
const WALK_MET: u32 = 2u;

// A walk's constants, in the scene's grid (volume_proxy.wgsl's to_grid).
struct WalkRay {
    // The ray's start in the scene's grid (crossing times are taken there) and its
    // direction's x, y.
    o: vec2<f32>,
    d: vec2<f32>,
    // Where the ray is at t in the tile's own texels (texel (0, 0) the tile's first):
    // local + t d - shift (`shift` is 0 where `local` is already the tile's).
    local: vec2<f32>,
    shift: vec2<f32>,
    // Whether the ray moves along x, y; the divisor of crossing times (1 where not).
    moving: vec2<bool>,
    d_xy: vec2<f32>,
    // The direction the ray steps in, per axis.
    step: vec2<i32>,
    // The grid coordinates of cell (0, 0)'s first texel (cells are then counted from
    // there: tile-local where `origin` is the tile's first texel, scene-wide where it
    // is 0), the texels across and down that cells cover, and the levels of a tile's
    // pyramid.
    origin: vec2<i32>,
    extent: vec2<i32>,
    levels: i32,
    // The highest level the walk climbs to: below a tile's top cell for a walk inside
    // one tile, the tile's top cell (one cell per tile) for a walk across tiles.
    top_level: i32,
    // The first texel, in the walk's cells' coordinates, of the tile the walk is in:
    // what `local` is measured from (0 for a walk inside one tile).
    base: vec2<i32>,
}

// Where a walk is: a cell of a level, tile-local; the axes whose cell boundary the ray
// lies on at t, having crossed it (a side entry), or none; and t.
struct WalkState {
    cell: vec2<i32>,
    level: i32,
    entry: vec2<bool>,
    t: f32,
}

// The first texel of a walk: the one under the ray's point `p0` (tile-local); on an
// axis entered through the tile's side, the first texel on that side, whatever
// rounding says.
fn walk_first_texel(r: WalkRay, p0: vec2<f32>, entry: vec2<bool>) -> vec2<i32> {
    var c0 = clamp(vec2<i32>(floor(p0)), vec2<i32>(0), r.extent - 1);
    if entry.x {
        c0.x = select(r.extent.x - 1, 0, r.step.x > 0);
    }
    if entry.y {
        c0.y = select(r.extent.y - 1, 0, r.step.y > 0);
    }
    return c0;
}

// When the ray leaves the walk's cell on x and on y: from the coordinates of the
// cell's exit boundaries in the scene's grid (so a cell boundary on the tile's border
// is crossed at exactly the time the neighbouring box enters); NEVER on an axis it
// does not move along.
fn walk_exit_times(w: WalkState, r: WalkRay) -> vec2<f32> {
    let exit_side = (w.cell + select(vec2<i32>(0), vec2<i32>(1), r.step > vec2<i32>(0))) << vec2<u32>(u32(w.level));
    let bound = vec2<f32>(r.origin + exit_side);
    return select(vec2<f32>(NEVER), (bound - r.o) / r.d_xy, r.moving);
}

// One step of the walk `w` of ray `r` from its cell, whose pyramid cell is `here` and
// whose height for the ray is `m` (its maximum), the ray at most `z_low` high there;
// it leaves the cell at `t_exit` (t_axis per axis, walk_exit_times) and its segment at
// `t_end`. Returns what it did (WALK_*); `w` moves only on WALK_ON.
fn walk_advance(w: ptr<function, WalkState>, r: WalkRay, here: PyramidCell, m: f32, z_low: f32, t_axis: vec2<f32>, t_exit: f32, t_end: f32) -> u32 {
    let cell = (*w).cell;
    let level = (*w).level;
    if z_low > m {
        // ---- Skip the cell: the ray stays above everything in it. ----
        if t_exit >= t_end {
            return WALK_OUT;
        }
        let cross = vec2<bool>(t_axis.x <= t_axis.y, t_axis.y <= t_axis.x);
        let next = cell + select(vec2<i32>(0), r.step, cross);
        let last = (r.extent - 1) >> vec2<u32>(u32(level));
        if any(next < vec2<i32>(0)) || any(next > last) {
            return WALK_OUT;
        }
        (*w).t = t_exit;
        (*w).entry = cross;
        // Climb one level when the step left the parent block (a new parent may be
        // skippable whole), up to the walk's top level.
        let parent_changed = (next >> vec2<u32>(1u)) != (cell >> vec2<u32>(1u));
        if level < r.top_level && any(parent_changed) {
            (*w).level = level + 1;
            (*w).cell = next >> vec2<u32>(1u);
            // The ray lies on the parent's boundary only where it crossed one.
            (*w).entry = cross & parent_changed;
        } else {
            (*w).cell = next;
        }
        return WALK_ON;
    }
    if level > 0 && !here.flat {
        // ---- Descend into the child the ray is in at t. ----
        let child_level = level - 1;
        // 1 / 2^child_level, exactly (the exponent's bits): the child's side divides p.
        let inv_side = bitcast<f32>(u32(127 - child_level) << 23u);
        let last = (r.extent - 1) >> vec2<u32>(u32(child_level));
        // Where the ray is, measured from the tile's first texel (`base`), so that its
        // precision is the tile's, not the scene's.
        let p = r.local + (*w).t * r.d - r.shift;
        let from_base = vec2<i32>(floor(p * inv_side)) + (r.base >> vec2<u32>(u32(child_level)));
        var child = clamp(from_base, cell * 2, min(cell * 2 + 1, last));
        // On an axis whose boundary the ray has just crossed, the child on the side
        // it came in through, whatever rounding says (the last one that holds
        // texels, where the tile ends inside the cell).
        if (*w).entry.x {
            child.x = min(cell.x * 2 + select(1, 0, r.step.x > 0), last.x);
        }
        if (*w).entry.y {
            child.y = min(cell.y * 2 + select(1, 0, r.step.y > 0), last.y);
        }
        (*w).level = child_level;
        (*w).cell = child;
        return WALK_ON;
    }
    // ---- A column, or a flat block of them, that the ray reaches. ----
    return WALK_MET;
}
