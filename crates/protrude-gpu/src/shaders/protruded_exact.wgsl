// protruded_exact.wgsl: protruded displacement mapping made exact, past Yoo & Han 2006.
//
// The volume is the paper's (§3.1): height 0 is the polygon, the columns of the
// heightmap stand on it. Its §6 names where the paper's linear-then-binary search
// falls short: a feature narrower than a linear step is stepped over, and an eye
// below the rooftops gets no polygon pixel under the rays that rise. This method
// removes both, and the `delta` heuristic of §4.2 with them:
//
// 1. Exact traversal. The surface is intersected exactly, texel by texel, as the CPU
//    truth does (protrude-truth's tracer), but without visiting every texel: a
//    maximum-height pyramid of the heightmap (each level the maximum of the 2x2
//    texels below; Tevs, Ihrke & Seidel, "Maximum Mipmaps for Fast, Accurate, and
//    Scalable Dynamic Height Field Rendering", I3D 2008) lets the walk skip a whole
//    cell wherever the ray stays above its maximum, and descend only where it may
//    not. At the finest level the column is intersected in closed form; so is a
//    flat cell (every texel under it of one height: a roof, open ground) at any
//    level, which is one block of the same surface. Crossing
//    times come from boundary coordinates (never accumulated), and cells are
//    integers, so long rays keep their precision in f32 and the walk always advances.
// 2. A volume proxy (shared/volume_proxy.wgsl): each ground tile's box is drawn, back
//    faces, so the eye may be anywhere: above, beside (the silhouettes the auxiliary
//    faces of §3.2.2 gave), in a street, inside a courtyard, inside a column, below
//    the base plane. Each fragment walks its ray inside its own box only.
// 3. Classes from the geometry: a ray that enters a column through its side hits a
//    wall, through its top a roof. Walls get the facade (§4.2's texture) with storeys
//    at their true heights. As in the truth, a step lower than min_wall_step (roof
//    roughness) is part of the roof it belongs to.
// 4. Sunlight (issue 11): the found point's face normal (up, or the wall's, along x or
//    y) and a shadow ray toward the sun through the same pyramid (shared/shadow.wgsl),
//    from a small offset off the surface, as the truth casts it.
//
// Global addressing as everywhere (src/tiles.rs): a tile's pyramid spans exactly that
// tile, and the walk of one box never leaves it, so no level above a tile is needed;
// the tiles' maxima, the pyramid's last level, are the boxes' heights.
// #import shared/volume_proxy.wgsl
// #import shared/facade.wgsl
// #import shared/shadow.wgsl

// Larger than any crossing time of a ray with the scene (t is about the distance along
// the view axis, the ray's direction being of unit length there).
const NEVER: f32 = 3.0e38;

// How the walk came to the current cell: the axes whose cell boundary the ray lies on
// at the current t, having crossed it (a side entry), or none (it started there).
struct Entry {
    x: bool,
    y: bool,
}

// The height of whole-heightmap texel `cell`, 0 outside the scene (where there is no
// volume): the column a ray came from when it enters another through its side.
fn neighbour_height(cell: vec2<i32>) -> f32 {
    if any(cell < vec2<i32>(0)) || any(cell >= vec2<i32>(tiles.height.size)) {
        return 0.0;
    }
    let at = tile_texel(tiles.height, vec2<u32>(cell));
    fetches += 1u;
    return textureLoad(heightmap, at.texel, at.layer, 0).r;
}

@fragment
fn fs_main(v: ProxyVertex) -> MethodOutput {
    let tile = ground_tile_with_top(v.tile, v.top);
    let origin = vec2<f32>(tile.origin);
    let extent = vec2<i32>(tile.extent);

    // ---- The ray, in grid space -----------------------------------------------------
    // ray(t) = o + t d, t = 0 at the eye. Crossing times are taken in the scene's grid
    // (o_scene, see below); which cell a point lies in, in the tile's (o, with texel
    // (0, 0) the tile's first), so the walk's cells are the layer's own texels and
    // points near them keep their precision.
    let dir_world = pixel_ray_direction(v.clip.xy);
    let o_scene = to_grid(frame.eye.xyz);
    let o = o_scene - vec3<f32>(origin, 0.0);
    let d = grid_direction(dir_world);
    let moving = d.xy != vec2<f32>(0.0);
    // The divisor of crossing times: d on the axes the ray moves along, 1 (never
    // used) where it does not.
    let d_xy = select(vec2<f32>(1.0), d.xy, moving);
    let step = select(vec2<i32>(-1), vec2<i32>(1), d.xy > vec2<f32>(0.0));

    // ---- Clip to the tile's box ---------------------------------------------------------
    // Slabs in x, y and z (0..top). Which face the ray enters through decides what a
    // hit right at the entry is; ties go to the top and bottom, as in the truth. In the
    // whole scene's grid coordinates, not the tile's: the fragments of two boxes that
    // share a face then compute the very same crossing time for it, and no ray can slip
    // between them (in tile coordinates each would round its own way).
    let box_lo = vec3<f32>(origin, 0.0);
    let box_hi = vec3<f32>(origin + vec2<f32>(extent), tile.top);
    var t0 = 0.0;
    var t1 = NEVER;
    var entry = Entry(false, false);
    var through_z = false;
    var exit_z = false;
    for (var axis = 0u; axis < 3u; axis = axis + 1u) {
        let oa = o_scene[axis];
        let da = d[axis];
        if da == 0.0 {
            if oa < box_lo[axis] || oa > box_hi[axis] {
                discard;
            }
            continue;
        }
        let ta = (box_lo[axis] - oa) / da;
        let tb = (box_hi[axis] - oa) / da;
        let near = min(ta, tb);
        let far = max(ta, tb);
        if far <= t1 {
            t1 = far;
            exit_z = axis == 2u;
        }
        if near > t0 || (axis == 2u && near >= t0 && near > 0.0) {
            t0 = near;
            entry = Entry(axis == 0u, axis == 1u);
            through_z = axis == 2u;
        }
    }
    if t0 > t1 {
        // The pixel is in the box's margin, not in the box.
        discard;
    }
    let from_eye = t0 == 0.0;
    if from_eye {
        entry = Entry(false, false);
        through_z = false;
    }
    // The ray's height at the ends of the segment, exactly: where it enters through the
    // top it is at the top, where it leaves through the bottom it is on the polygon.
    // Computed, either could round to just the wrong side of a column's top (of the
    // ground's 0 in particular), and the walk would skip a cell it touches.
    let z_start = select(o.z + t0 * d.z, tile.top, through_z && d.z < 0.0);
    let z_end = select(o.z + t1 * d.z, 0.0, exit_z && d.z < 0.0);
    // Through the bottom face, from below the base plane: the polygon's underside, as
    // the truth and every other method show it.
    if through_z && d.z > 0.0 {
        let g = vec3<f32>(o_scene.xy + t0 * d.xy, 0.0);
        // It faces down, away from any sun above the horizon: in shade.
        let below = grid_to_world(g);
        let down = vec3<f32>(0.0, 0.0, -1.0);
        let albedo = surface_color(below, g.xy / vec2<f32>(tiles.height.size), down).rgb;
        return shade_surface(below, albedo, CLASS_GROUND, down, true);
    }

    // ---- The walk -------------------------------------------------------------------------
    let levels = i32(tiles.height_levels);
    var level = max(levels - 2, 0);
    var t = t0;
    // The first cell at level 0: on an axis the ray entered through the box's side,
    // the first texel on that side; otherwise the texel under the entry point.
    let p0 = o.xy + t0 * d.xy;
    var c0 = clamp(vec2<i32>(floor(p0)), vec2<i32>(0), extent - 1);
    if entry.x {
        c0.x = select(extent.x - 1, 0, step.x > 0);
    }
    if entry.y {
        c0.y = select(extent.y - 1, 0, step.y > 0);
    }
    var cell = c0 >> vec2<u32>(u32(level));
    var found = false;
    var capped = false;
    var m = 0.0;
    var t_exit = t1;
    loop {
        if iterations >= frame.iteration_cap {
            capped = true;
            break;
        }
        iterations += 1u;
        // When the ray leaves this cell: the nearer of its exit boundaries on x and y,
        // computed from their coordinates, in the scene's grid and by the same
        // expression as the box's faces above, so a cell boundary on the tile's border
        // is crossed at exactly the time the neighbouring box enters.
        let exit_side = (cell + select(vec2<i32>(0), vec2<i32>(1), step > vec2<i32>(0))) << vec2<u32>(u32(level));
        let bound = vec2<f32>(vec2<i32>(tile.origin) + exit_side);
        let t_axis = select(vec2<f32>(NEVER), (bound - o_scene.xy) / d_xy, moving);
        t_exit = max(min(min(t_axis.x, t_axis.y), t1), t);
        // The ray's lowest point in the cell, at one end (z is linear in t).
        let z_in = select(o.z + t * d.z, z_start, t == t0);
        let z_out = select(o.z + t_exit * d.z, z_end, t_exit >= t1);
        let z_low = min(z_in, z_out);
        let here = pyramid_cell(cell, tile.layer, level);
        m = here.max;
        if here.flat && level > 0 && z_low <= m {
            // A flat cell the ray may reach: its exact height, from any texel under it
            // (the stored maximum is rounded up).
            fetches += 1u;
            m = textureLoad(heightmap, cell << vec2<u32>(u32(level)), tile.layer, 0).r;
        }
        if z_low > m {
            // ---- Skip the cell: the ray stays above everything in it. ----
            if t_exit >= t1 {
                break;
            }
            let cross = vec2<bool>(t_axis.x <= t_axis.y, t_axis.y <= t_axis.x);
            let next = cell + select(vec2<i32>(0), step, cross);
            let last = (extent - 1) >> vec2<u32>(u32(level));
            if any(next < vec2<i32>(0)) || any(next > last) {
                break;
            }
            t = t_exit;
            entry = Entry(cross.x, cross.y);
            // Climb one level when the step left the parent block (a new parent may be
            // skippable whole); the tile's top cell never is, so stop below it.
            let parent_changed = (next >> vec2<u32>(1u)) != (cell >> vec2<u32>(1u));
            if level + 2 < levels && any(parent_changed) {
                level += 1;
                cell = next >> vec2<u32>(1u);
                // The ray lies on the parent's boundary only where it crossed one.
                entry = Entry(entry.x && parent_changed.x, entry.y && parent_changed.y);
            } else {
                cell = next;
            }
        } else if level > 0 && !here.flat {
            // ---- Descend into the child the ray is in at t. ----
            level -= 1;
            let half = f32(1 << u32(level));
            let last = (extent - 1) >> vec2<u32>(u32(level));
            var child = clamp(vec2<i32>(floor((o.xy + t * d.xy) / half)), cell * 2, min(cell * 2 + 1, last));
            // On an axis whose boundary the ray has just crossed, the child on the side
            // it came in through, whatever rounding says (the last one that holds
            // texels, where the tile ends inside the cell).
            if entry.x {
                child.x = min(cell.x * 2 + select(1, 0, step.x > 0), last.x);
            }
            if entry.y {
                child.y = min(cell.y * 2 + select(1, 0, step.y > 0), last.y);
            }
            cell = child;
        } else {
            // ---- A column, or a flat block of them, that the ray reaches. ----
            if level > 0 {
                // Every texel of a flat cell is the same column: the one the ray meets
                // first is the texel it is in where it reaches the block, at t (through
                // a side: the first texel on that side) or where it comes down to the
                // top, within the cell's texels.
                let lo = cell << vec2<u32>(u32(level));
                let hi = min(((cell + 1) << vec2<u32>(u32(level))) - 1, extent - 1);
                let side_hit = z_in <= m;
                let t_hit = select(clamp((m - o.z) / d.z, t, t_exit), t, side_hit);
                var texel = clamp(vec2<i32>(floor(o.xy + t_hit * d.xy)), lo, hi);
                if side_hit && entry.x {
                    texel.x = select(hi.x, lo.x, step.x > 0);
                }
                if side_hit && entry.y {
                    texel.y = select(hi.y, lo.y, step.y > 0);
                }
                cell = texel;
            }
            found = true;
            break;
        }
    }
    if capped {
        // Reported, never silently wrong: magenta, as background (the class maps
        // count it as a miss), behind anything else (depth 0 is infinitely far).
        var out: MethodOutput;
        out.color = vec4<f32>(1.0, 0.0, 1.0, 1.0);
        out.pixel_class = CLASS_BACKGROUND;
        out.hit = bitcast<vec4<u32>>(vec4<f32>(0.0, 0.0, 0.0, 3.0e38));
        out.depth = 0.0;
        return finish(out);
    }
    if !found {
        discard;
    }

    // ---- The column: intersected exactly ---------------------------------------------
    // The ray is at or below the column's top somewhere in [t, t_exit]: at t itself (it
    // came in through a wall, or started inside), or where it comes down to the top.
    let h = m;
    let global_cell = vec2<i32>(tile.origin) + cell;
    let uv_cell = (vec2<f32>(global_cell) + 0.5) / vec2<f32>(tiles.height.size);
    let z_t = select(o.z + t * d.z, z_start, t == t0);
    var g: vec3<f32>;
    let pixel_class = class_of_height(h);
    var wall = false;
    if z_t <= h {
        g = o + t * d;
        if entry.x || entry.y {
            // Through a side: on the boundary crossed, exactly.
            let bound = vec2<f32>(cell + select(vec2<i32>(0), vec2<i32>(1), step < vec2<i32>(0)));
            if entry.x {
                g.x = bound.x;
            }
            if entry.y {
                g.y = bound.y;
            }
            // A wall, unless the ray only touches the top edge, or the step from the
            // column it came from is roof roughness (the truth's MIN_WALL_STEP rule).
            // The column it came from lies across each entry side the point is on; a
            // ray entering within a hair of the column's corner may have come from
            // either side of it (which one is rounding's choice), so both count there:
            // the lower of the two neighbours. (On a side just crossed, g was snapped
            // onto it above.)
            let came_across = abs(g.xy - bound) < vec2<f32>(1e-3);
            var h_before = 1e30;
            if came_across.x {
                h_before = min(h_before, neighbour_height(global_cell - vec2<i32>(step.x, 0)));
            }
            if came_across.y {
                h_before = min(h_before, neighbour_height(global_cell - vec2<i32>(0, step.y)));
            }
            wall = z_t < h && h - h_before >= frame.min_wall_step;
        } else if from_eye {
            // The eye is inside this column: it sees the column, at the eye (`world`
            // below is the eye itself, not its grid round trip).
            g = o;
        } else {
            // Came in through the box's top, exactly on this column's top.
            g.z = h;
        }
    } else {
        // Coming down onto the top (z falls from above h at t to at most h by t_exit).
        let t_top = clamp((h - o.z) / d.z, t, t_exit);
        g = o + t_top * d;
        g.z = h;
    }
    g = vec3<f32>(g.xy + origin, g.z);
    var world = grid_to_world(g);
    if from_eye && !(entry.x || entry.y) && z_t <= h {
        world = frame.eye.xyz;
    }
    // ---- Light: the face normal and the shadow ray (issue 11) -----------------------
    // The ray starts a small offset off the surface (protrude::light's SHADOW_OFFSET_*,
    // the truth's): up from a top, so the top it starts on cannot block it, and out of
    // a wall into the street (and up, off the ground at a wall's foot). A top's start
    // is kept inside the hit texel, so rounding at a roof's edge or a wall's foot
    // cannot put it in the neighbouring column; on the side of a step too low to be a
    // wall (roof roughness, part of the roof) it starts from the column's top.
    var normal = vec3<f32>(0.0, 0.0, 1.0);
    var start = vec3<f32>(g.xy, g.z + SHADOW_OFFSET_HEIGHT);
    if wall {
        normal = wall_normal(entry.x, dir_world);
        let out_grid = select(vec2<f32>(0.0, -f32(step.y)), vec2<f32>(-f32(step.x), 0.0), entry.x);
        start = vec3<f32>(g.xy + out_grid * SHADOW_OFFSET_TEXELS, g.z + SHADOW_OFFSET_HEIGHT);
    } else {
        let lo = vec2<f32>(global_cell) + SHADOW_OFFSET_TEXELS;
        start = vec3<f32>(clamp(g.xy, lo, lo + 1.0 - 2.0 * SHADOW_OFFSET_TEXELS), max(g.z, h) + SHADOW_OFFSET_HEIGHT);
    }
    var reaches_sun = true;
    if casts_shadows() && faces_sun(normal) {
        reaches_sun = !shadowed(start, grid_direction(frame.sun.xyz));
    }
    if wall {
        // A wall crossed in x runs along y.
        let albedo = facade_surface_color(world, !entry.x, facade_at(uv_cell), normal).rgb;
        return shade_surface(world, albedo, CLASS_WALL, normal, reaches_sun);
    }
    let albedo = surface_color(world, g.xy / vec2<f32>(tiles.height.size), normal).rgb;
    return shade_surface(world, albedo, pixel_class, normal, reaches_sun);
}
