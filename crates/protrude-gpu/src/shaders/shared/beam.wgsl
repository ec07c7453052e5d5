// beam.wgsl: protruded-exact's beams, a pass before the pixels' walks (issue 21). The
// rays of a block of BEAM_BLOCK x BEAM_BLOCK pixels leave the same eye in nearly the
// same direction, and until the first of them comes near a column they cross the
// same empty cells: a street's length, the air above the roofs, the sky. One walk per
// block (a beam: every ray of the block at once, conservatively) finds how far all of
// them are certainly free, and each pixel's own walk (protruded_exact.wgsl's fs_beam)
// starts there rather than at the eye or the box's face. Where the whole beam leaves
// the volume without coming near a column, its pixels discard without a step.
//
// Exact, because the beam only ever proves emptiness: the block's directions lie in
// the box [lo, hi] of its corner rays' directions (a pixel's direction is affine in
// its position), so every point its rays reach for t in [ta, tb] lies in the box from
// o + min(ta lo, tb lo) to o + max(ta hi, tb hi), and a step passes over that box only
// where its lowest point is above the tallest column of every pyramid cell under it.
// The pixel's walk from the certified t is then the exact walk it would have been:
// the same cells from there on, the same first hit.
//
// The walk keeps its boxes at most one cell of its level across, so that each step
// reads at most 2 x 2 cells (any pyramid level: they are one read each); it climbs
// a level after a few steps passed over (coarse cells pass open ground fastest; see
// beam_start for how many), descends where a box may meet a column, and stops at the
// finest level the beam still fits: where its box may meet a texel's column, or it
// is wider than the cells that would tell it apart. The pixels start at that level.
//
// (Issue 21, on lavapipe: Helsinki's street view 11.2 steps a pixel to 4.2, 249 M
// instructions a frame to 206 M, the pass about 15 M of them. From an eye outside
// the volume's box the beams saved a fifth of the steps and as many instructions as
// they cost, so the renderer runs the pass only for an eye inside it: src/beams.rs.)
// #import shared/exact_walk.wgsl

// Pixels a block is across and down (keep in sync with `BEAM_BLOCK` in src/beams.rs).
const BEAM_BLOCK: u32 = 8u;
// The most steps a beam takes: past it, it stops where it is (a valid, if early, start).
const BEAM_STEP_CAP: u32 = 256u;
// Rounding's allowance: a box is grown by BEAM_MARGIN texels on each side, and its
// lowest point lowered by a hair, before it is compared with the cells.
const BEAM_MARGIN: f32 = 1.0e-2;

// Where a block's pixels may start their walks: t along their rays (none of them
// meets a column before it; NEVER where none meets one at all) and the pyramid level
// the beam stopped at, there.
struct BeamStart {
    t: f32,
    level: i32,
}

// Each block's start, written by cs_beam and read by the pixels (two bindings: one
// module holds both entry points; hybrid.wgsl's group 1 binding 0 is its own).
@group(1) @binding(1) var<storage, read_write> beam_starts_out: array<BeamStart>;
@group(1) @binding(2) var<storage, read> beam_starts: array<BeamStart>;

// The blocks across and down the viewport.
fn beam_blocks() -> vec2<u32> {
    return (vec2<u32>(frame.viewport) + BEAM_BLOCK - 1u) / BEAM_BLOCK;
}

// The start the beam of the pixel at `pixel` (framebuffer coordinates) certified.
fn beam_start_of(pixel: vec2<f32>) -> BeamStart {
    let blocks = beam_blocks();
    let block = min(vec2<u32>(pixel) / BEAM_BLOCK, blocks - 1u);
    return beam_starts[block.y * blocks.x + block.x];
}

// A block's rays in grid space: the eye `o` and the per-axis least and greatest of
// their directions (grid_direction's, so t is every pixel ray's own t).
struct Beam {
    o: vec3<f32>,
    lo: vec3<f32>,
    hi: vec3<f32>,
}

fn block_beam(block: vec2<u32>) -> Beam {
    // The block's pixel centres lie half a pixel inside its corners; half a pixel more
    // on every side keeps rounding and the jitter of a viewer's frames inside too.
    let p0 = vec2<f32>(block * BEAM_BLOCK) - 0.5;
    let p1 = vec2<f32>((block + 1u) * BEAM_BLOCK) + 0.5;
    let d00 = grid_direction(pixel_ray_direction(p0));
    let d11 = grid_direction(pixel_ray_direction(p1));
    let d01 = grid_direction(pixel_ray_direction(vec2<f32>(p0.x, p1.y)));
    let d10 = grid_direction(pixel_ray_direction(vec2<f32>(p1.x, p0.y)));
    var b: Beam;
    b.o = to_grid(frame.eye.xyz);
    b.lo = min(min(d00, d01), min(d10, d11));
    b.hi = max(max(d00, d01), max(d10, d11));
    return b;
}

// The last tb >= ta for which the beam's box over [ta, tb] is at most `side` across
// in x and y (NEVER where it does not widen); at most ta where it is wider at ta.
fn beam_reach(b: Beam, ta: f32, side: f32) -> f32 {
    // Across an axis the box spans tb max(hi, 0) + ta min(hi, 0) - tb min(lo, 0) -
    // ta max(lo, 0): growing with tb at `grow`, from ta's width.
    let grow = max(b.hi.xy, vec2<f32>(0.0)) - min(b.lo.xy, vec2<f32>(0.0));
    let fixed = ta * (min(b.hi.xy, vec2<f32>(0.0)) - max(b.lo.xy, vec2<f32>(0.0)));
    let reach = select(vec2<f32>(NEVER), (side - fixed) / grow, grow > vec2<f32>(0.0));
    return min(reach.x, reach.y);
}

// The tallest column under the cells of `level` that scene-wide texels [lo, hi] (in
// range, at most two cells across) touch; -1 where they touch none.
fn beam_cells_max(r: PixelRay, lo: vec2<i32>, hi: vec2<i32>, level: i32) -> f32 {
    let c0 = lo >> vec2<u32>(u32(level));
    let c1 = hi >> vec2<u32>(u32(level));
    var m = -1.0;
    for (var y = c0.y; y <= c1.y; y += 1) {
        for (var x = c0.x; x <= c1.x; x += 1) {
            let cell = vec2<i32>(x, y);
            let slot = ground_slot_across(tile_of(r, cell, level), r.columns);
            // A tile streamed at a coarser level has no finer cells: the coarser cell
            // that holds this one bounds it.
            let read = max(level, i32(slot.level));
            m = max(m, ground_cell(slot, cell >> vec2<u32>(u32(read - level)), read).max);
        }
    }
    return m;
}

// How far along the rays of block `block` none of them meets a column: the t each
// pixel's walk may start at (0 where the beam proves nothing, NEVER where no ray of
// the block meets the volume), and the level it stopped at.
fn beam_start(block: vec2<u32>) -> BeamStart {
    let b = block_beam(block);
    // A pixel ray of the block, for the walk's constants (its levels, the tiles across).
    let r = pixel_ray(vec2<f32>(block * BEAM_BLOCK));
    let size = vec2<f32>(tiles.height.size);
    let top = frame.volume_top;
    if b.o.z < 0.0 {
        // Below the base: its rays see the underside first, without a walk.
        return BeamStart(0.0, 0);
    }
    // Before any ray of the beam can be in the volume's box: on each axis, the
    // earliest any ray crosses into the box's slab.
    var t = 0.0;
    if b.o.z > top {
        if b.lo.z >= 0.0 {
            return BeamStart(NEVER, 0);
        }
        t = max(t, (top - b.o.z) / b.lo.z);
    }
    for (var axis = 0u; axis < 2u; axis += 1u) {
        if b.o[axis] < 0.0 {
            if b.hi[axis] <= 0.0 {
                return BeamStart(NEVER, 0);
            }
            t = max(t, -b.o[axis] / b.hi[axis]);
        } else if b.o[axis] > size[axis] {
            if b.lo[axis] >= 0.0 {
                return BeamStart(NEVER, 0);
            }
            t = max(t, (size[axis] - b.o[axis]) / b.lo[axis]);
        }
    }
    let top_level = r.walk.top_level;
    let last = vec2<i32>(tiles.height.size) - 1;
    var level = top_level;
    // Steps passed over since the last change of level, and how many it takes to try
    // the next level up: two, doubled each time a level just climbed to fails at once
    // (a street's walls: the coarser cells hold them, the finer ones pass between).
    var passed = 0u;
    var climb_after = 2u;
    var climbed = false;
    for (var i = 0u; i < BEAM_STEP_CAP; i += 1u) {
        let at_lo = b.o + t * b.lo;
        let at_hi = b.o + t * b.hi;
        // Every ray has left the box for good: above the tallest column and rising,
        // or past a side and moving away from it.
        let past_far = (at_lo.xy > size) & (b.lo.xy >= vec2<f32>(0.0));
        let past_near = (at_hi.xy < vec2<f32>(0.0)) & (b.hi.xy <= vec2<f32>(0.0));
        if (at_lo.z > top && b.lo.z >= 0.0) || any(past_far) || any(past_near) {
            return BeamStart(NEVER, 0);
        }
        let side = f32(1 << u32(level));
        let tb = beam_reach(b, t, side - 2.0 * BEAM_MARGIN);
        if tb <= t {
            // Wider than this level's cells: up a level, or stop at the top.
            if level >= top_level {
                return BeamStart(t, level);
            }
            level += 1;
            passed = 0u;
            climbed = false;
            continue;
        }
        let box_lo = b.o + min(t * b.lo, tb * b.lo);
        let box_hi = b.o + max(t * b.hi, tb * b.hi);
        let z_low = box_lo.z - 1.0e-4 * (1.0 + abs(box_lo.z));
        let lo = vec2<i32>(floor(box_lo.xy - BEAM_MARGIN));
        let hi = vec2<i32>(floor(box_hi.xy + BEAM_MARGIN));
        var m = -1.0;
        if all(hi >= vec2<i32>(0)) && all(lo <= last) {
            m = beam_cells_max(r, max(lo, vec2<i32>(0)), min(hi, last), level);
        }
        if z_low > m {
            // ---- Every ray passes over the box: on to its end. ----
            t = tb;
            passed += 1u;
            if climbed {
                climb_after = 2u;
                climbed = false;
            }
            if passed >= climb_after && level < top_level {
                level += 1;
                passed = 0u;
                climbed = true;
            }
            continue;
        }
        // ---- Some ray may meet a column in the box: look closer, or stop here. ----
        if climbed {
            climb_after = min(2u * climb_after, 32u);
            climbed = false;
        }
        passed = 0u;
        if level == 0 || beam_reach(b, t, 0.5 * side - 2.0 * BEAM_MARGIN) <= t {
            return BeamStart(t, level);
        }
        level -= 1;
    }
    return BeamStart(t, level);
}

// The beams' pass: one invocation a block.
@compute @workgroup_size(8, 8)
fn cs_beam(@builtin(global_invocation_id) id: vec3<u32>) {
    let blocks = beam_blocks();
    if any(id.xy >= blocks) {
        return;
    }
    beam_starts_out[id.y * blocks.x + id.x] = beam_start(id.xy);
}
