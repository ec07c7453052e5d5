// tile_bounds.wgsl: where the search of the paper's methods may begin. Past the paper
// (issue 10): §3.1 searches from B, where the ray crosses the top plane h = 1, down to
// the polygon point A; but over a low part of the scene the ray spends most of that
// segment above everything under it. The maximum pyramid (shared/pyramid.wgsl) bounds
// the volume over each of its cells, each ground tile's tallest column over the tile,
// so no point of the ray is inside the volume before the first point where it is at or
// below the maximum of the cell under it. The linear search skips the samples before
// that point, which cannot be inside: it finds exactly what it found from B, in fewer
// steps, and a ray that never comes down to a raised cell is the plain texture.
//
// The cells walked are of the pyramid level whose cells are about an eighth of the
// segment's length across (whole tiles at most): the walk costs a few steps whatever
// the heightmap's resolution and the view, and a tall building raises the bound over
// its own block only, not over its whole tile.
// #import shared/pyramid.wgsl

// About how many cells the walk crosses along a whole segment.
const BOUND_CELLS: f32 = 8.0;

// The first t in [t_start, t_end] at which texture-space ray(t) = origin + t dir can
// be inside the volume standing on the polygon: the first point at or below the
// maximum of the bounding cell under it. t_end where there is none (over the polygon's
// extension, where the auxiliary faces search, heights are 0). The ray must descend
// (dir.z < 0). The walk visits the cells under the segment in order, one iteration
// each.
fn first_reachable(origin: vec3<f32>, dir: vec3<f32>, t_start: f32, t_end: f32) -> f32 {
    let grid = tiles.height;
    let texels = length(dir.xy * vec2<f32>(grid.size)) * (t_end - t_start);
    let wanted = u32(clamp(ceil(log2(max(texels / BOUND_CELLS, 1.0))), 0.0, 31.0));
    let level = min(wanted, tiles.height_levels - 1u);
    let side = 1u << level;
    // The cells' grid: tiles are square powers of two, so cells nest in them.
    let per_tile = grid.tile.x / side;
    // The ray's xy in cell units: cell (i, j) is the square [i, i+1] x [j, j+1].
    let per_uv = vec2<f32>(grid.size) / f32(side);
    let o = origin.xy * per_uv;
    let d = dir.xy * per_uv;
    // Clip the segment to the scene (uv in the unit square).
    var ta = t_start;
    var tb = t_end;
    for (var axis = 0u; axis < 2u; axis = axis + 1u) {
        if d[axis] == 0.0 {
            if o[axis] < 0.0 || o[axis] > per_uv[axis] {
                return t_end;
            }
            continue;
        }
        let t0 = (0.0 - o[axis]) / d[axis];
        let t1 = (per_uv[axis] - o[axis]) / d[axis];
        ta = max(ta, min(t0, t1));
        tb = min(tb, max(t0, t1));
    }
    if ta > tb {
        return t_end;
    }
    let counts = vec2<i32>((grid.size + side - 1u) / side);
    let tiles_across = tile_counts(grid).x;
    let step = select(vec2<i32>(-1), vec2<i32>(1), d > vec2<f32>(0.0));
    let moving = d != vec2<f32>(0.0);
    var cell = clamp(vec2<i32>(floor(o + ta * d)), vec2<i32>(0), counts - 1);
    var t = ta;
    for (var n = 0; n < counts.x + counts.y; n = n + 1) {
        iterations += 1u;
        // Where the ray leaves this cell.
        let bound = vec2<f32>(cell + select(vec2<i32>(0), vec2<i32>(1), step > vec2<i32>(0)));
        let t_axis = select(vec2<f32>(3.0e38), (bound - o) / select(vec2<f32>(1.0), d, moving), moving);
        let t_leave = min(min(t_axis.x, t_axis.y), tb);
        let tile = vec2<u32>(cell) / per_tile;
        let top = max_height(vec2<i32>(vec2<u32>(cell) - tile * per_tile), tile.y * tiles_across + tile.x, i32(level));
        if origin.z + t_leave * dir.z <= top {
            // The ray comes down to this cell's maximum here (or is below it on entry).
            return clamp((top - origin.z) / dir.z, t, t_leave);
        }
        if t_leave >= tb {
            break;
        }
        t = t_leave;
        cell += select(vec2<i32>(0), step, vec2<bool>(t_axis.x <= t_axis.y, t_axis.y <= t_axis.x));
        if any(cell < vec2<i32>(0)) || any(cell >= counts) {
            break;
        }
    }
    return t_end;
}
