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
// 2. A volume proxy (shared/volume_proxy.wgsl): the back faces of the whole volume's
//    box are drawn, so the eye may be anywhere: above, beside (the silhouettes the
//    auxiliary faces of §3.2.2 gave), in a street, inside a courtyard, inside a
//    column, below the base plane. Its one fragment per pixel walks the ray front to
//    back across the ground tiles it crosses and stops at the first hit (issue 21:
//    a box per tile cost a fragment, a set-up and a walk per box crossed, with no
//    early exit, since a shader that writes its depth gets no early depth test).
// 3. Classes from the geometry: a ray that enters a column through its side hits a
//    wall, through its top a roof. Walls get the facade (§4.2's texture) with storeys
//    at their true heights. As in the truth, a step lower than min_wall_step (roof
//    roughness) is part of the roof it belongs to.
// 4. Sunlight (issue 11): the found point's face normal (up, or the wall's, along x or
//    y) and a shadow ray toward the sun through the same pyramid (shared/shadow.wgsl),
//    from a small offset off the surface, as the truth casts it.
//
// Global addressing as everywhere (src/tiles.rs): a tile's pyramid spans exactly that
// tile, and the walk of one tile never leaves it, so no level above a tile is needed;
// the tiles' maxima, the pyramid's last level, are their boxes' heights.
//
// The walk's steps (leaving a cell, its height for the ray, skip, climb, descend) are
// shared/pyramid_walk.wgsl's, the shadow ray's too; this file's loop adds what only
// the primary ray needs: exact heights at both ends of its segment and the hit read
// off the cell it stops in. fs_main runs the steps below in order: the pixel's ray
// (pixel_ray), its segment in the volume's box (clip_to_box), the walk across the
// tiles (walk_start, walk_step), and at the first hit, the texel met (met_texel), the
// column's intersection (column_hit), the surface it shows (column_surface, or the
// underside) and its light (shade_found).
// #import shared/volume_proxy.wgsl
// #import shared/pyramid_walk.wgsl
// #import shared/facade.wgsl
// #import shared/shadow.wgsl

// Built for hybrid (hybrid.wgsl): the tiles drawn as mesh this frame are passed over.
override HYBRID: bool = false;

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
// bottom (`exit_z`), whether it starts at the eye inside the box (`from_eye`), and its
// exact heights at both ends. `inside` is false where the pixel is not in the box.
struct BoxSegment {
    inside: bool,
    t0: f32,
    t1: f32,
    entry: vec2<bool>,
    through_z: bool,
    exit_z: bool,
    from_eye: bool,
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

// ---- The surface shown ---------------------------------------------------------
// What the pixel shows, for the one shading path at the end of fs_main: where (in the
// world, and its texture coordinates), the face's normal and class, whether it is a
// wall (then its facade, and the axis it runs along), and where its shadow ray starts
// (`casts`: whether one is cast at all). Every case (a column's top or wall, the
// polygon's underside) fills one, and one texture lookup and one shading follow: a
// GPU runs neighbouring pixels in lockstep and a software rasteriser runs every
// branch under a mask, so a lookup written once per case is paid once per case.
struct Surface {
    world: vec3<f32>,
    uv: vec2<f32>,
    normal: vec3<f32>,
    pixel_class: u32,
    wall: bool,
    along_x: bool,
    uv_cell: vec2<f32>,
    casts: bool,
    shadow_start: vec3<f32>,
}

// Through the bottom face, from below the base plane: the polygon's underside, as
// the truth and every other method show it. It faces down, away from any sun above
// the horizon: in shade, no shadow ray needed.
fn underside(r: PixelRay, s: BoxSegment) -> Surface {
    let g = vec3<f32>(r.o_scene.xy + s.t0 * r.d.xy, 0.0);
    var out: Surface;
    out.world = grid_to_world(g);
    out.uv = g.xy / vec2<f32>(tiles.height.size);
    out.normal = vec3<f32>(0.0, 0.0, -1.0);
    out.pixel_class = CLASS_GROUND;
    out.wall = false;
    out.casts = false;
    return out;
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

// The walk of the ray's segment `s` in the volume, before its first step: at the top
// level, in the tile under the entry point (on an axis the ray entered through the
// scene's side, the first tile on that side).
fn walk_start(r: PixelRay, s: BoxSegment, walked: GroundTile) -> TileWalk {
    var out: TileWalk;
    out.state.level = r.walk.top_level;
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

// The first texel, scene-wide, of the ground tile that holds scene-wide cell `cell`
// of `level`, and that tile's layer.
fn tile_of(r: PixelRay, cell: vec2<i32>, level: i32) -> vec3<i32> {
    let tile = cell >> vec2<u32>(u32(r.walk.top_level - level));
    let layer = tile.y * i32(tile_counts(tiles.height).x) + tile.x;
    return vec3<i32>(tile * vec2<i32>(tiles.height.tile), layer);
}

// One step of the walk `w` of ray `r` through the volume segment `s` (WALK_ON,
// WALK_OUT or WALK_MET, see pyramid_walk.wgsl).
fn walk_step(r: PixelRay, s: BoxSegment, w: ptr<function, TileWalk>) -> u32 {
    let d = r.d;
    var state = (*w).state;
    // The tile the cell lies in: its layer, and the walk measured from its first texel.
    let tile = tile_of(r, state.cell, state.level);
    let layer = u32(tile.z);
    var walk = r.walk;
    walk.base = tile.xy;
    walk.local = r.o_scene.xy - vec2<f32>(tile.xy);
    // When the ray leaves this cell: the nearer of its exit boundaries on x and y.
    let t_axis = walk_exit_times(state, walk);
    let t = state.t;
    let t_exit = max(min(min(t_axis.x, t_axis.y), s.t1), t);
    // The ray's lowest point in the cell, at one end (z is linear in t), exact at the
    // ends of the segment.
    let z_in = select(r.o_scene.z + t * d.z, s.z_start, t == s.t0);
    let z_out = select(r.o_scene.z + t_exit * d.z, s.z_end, t_exit >= s.t1);
    let z_low = min(z_in, z_out);
    var here = pyramid_cell(state.cell - (tile.xy >> vec2<u32>(u32(state.level))), layer, state.level);
    if HYBRID && drawn_as_mesh(layer) {
        // hybrid.wgsl: the tile's mesh drew it, so the walk passes over it; all but
        // the walls on its border that a neighbour's chunk holds (every grid line's
        // walls are one tile's, protrude::mesh), which the walk meets where it enters
        // the tile through a side: the column just inside, if the ray is at or below
        // its top there. (A wall its own chunk holds is met too: the same surface.)
        if any(state.entry) {
            let level = vec2<u32>(u32(state.level));
            let size = vec2<i32>(tiles.height.size);
            var texel = clamp(vec2<i32>(floor(walk.local + t * d.xy)) + tile.xy, state.cell << level, min(((state.cell + 1) << level) - 1, size - 1));
            let first = select(min(((state.cell + 1) << level) - 1, size - 1), state.cell << level, r.walk.step > vec2<i32>(0));
            texel = select(texel, first, state.entry);
            fetches += 1u;
            let h = textureLoad(heightmap, texel - tile.xy, layer, 0).r;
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
    let m = walk_height(state, walk, here, layer, z_low);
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
    let base = tile_of(r, w.state.cell, level).xy;
    var texel = clamp(vec2<i32>(floor(r.o_scene.xy - vec2<f32>(base) + t_hit * d.xy)) + base, lo, hi);
    if side_hit && w.state.entry.x {
        texel.x = select(hi.x, lo.x, step.x > 0);
    }
    if side_hit && w.state.entry.y {
        texel.y = select(hi.y, lo.y, step.y > 0);
    }
    return texel;
}

// Reported, never silently wrong: magenta, as background (the class maps count it as
// a miss), behind anything else (depth 0 is infinitely far).
fn capped_output() -> MethodOutput {
    var out: MethodOutput;
    out.color = vec4<f32>(1.0, 0.0, 1.0, 1.0);
    out.pixel_class = CLASS_BACKGROUND;
    out.hit = bitcast<vec4<u32>>(vec4<f32>(0.0, 0.0, 0.0, 3.0e38));
    out.depth = 0.0;
    return finish(out);
}

// ---- The column: intersected exactly ---------------------------------------------
// The point the ray meets on the column the walk found: in the tile's grid (`g`, its
// xy then moved to the scene's), in the world, whether on a wall, and the column's
// texel (scene-wide) and height.
struct ColumnHit {
    g: vec3<f32>,
    world: vec3<f32>,
    wall: bool,
    pixel_class: u32,
    global_cell: vec2<i32>,
    uv_cell: vec2<f32>,
    h: f32,
}

fn column_hit(r: PixelRay, tile: GroundTile, s: BoxSegment, walk: TileWalk) -> ColumnHit {
    let o = r.o;
    let d = r.d;
    let step = r.walk.step;
    let cell = walk.state.cell;
    let entry = walk.state.entry;
    let t = walk.state.t;
    // The ray is at or below the column's top somewhere in [t, t_exit]: at t itself (it
    // came in through a wall, or started inside), or where it comes down to the top.
    var c: ColumnHit;
    let h = walk.m;
    c.h = h;
    c.global_cell = vec2<i32>(tile.origin) + cell;
    c.uv_cell = (vec2<f32>(c.global_cell) + 0.5) / vec2<f32>(tiles.height.size);
    let z_t = select(o.z + t * d.z, s.z_start, t == s.t0);
    var g: vec3<f32>;
    c.pixel_class = class_of_height(h);
    c.wall = false;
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
                h_before = min(h_before, neighbour_height(c.global_cell - vec2<i32>(step.x, 0)));
            }
            if came_across.y {
                h_before = min(h_before, neighbour_height(c.global_cell - vec2<i32>(0, step.y)));
            }
            c.wall = z_t < h && h - h_before >= frame.min_wall_step;
        } else if s.from_eye {
            // The eye is inside this column: it sees the column, at the eye (`world`
            // below is the eye itself, not its grid round trip).
            g = o;
        } else {
            // Came in through the box's top, exactly on this column's top.
            g.z = h;
        }
    } else {
        // Coming down onto the top (z falls from above h at t to at most h by t_exit).
        let t_top = clamp((h - o.z) / d.z, t, walk.t_exit);
        g = o + t_top * d;
        g.z = h;
    }
    g = vec3<f32>(g.xy + vec2<f32>(tile.origin), g.z);
    c.g = g;
    c.world = grid_to_world(g);
    if s.from_eye && !(entry.x || entry.y) && z_t <= h {
        c.world = frame.eye.xyz;
    }
    return c;
}

// ---- Light: the face normal and the shadow ray's start (issue 11) ----------------
// The ray starts a small offset off the surface (protrude::light's SHADOW_OFFSET_*,
// the truth's): up from a top, so the top it starts on cannot block it, and out of
// a wall into the street (and up, off the ground at a wall's foot). A top's start
// is kept inside the hit texel, so rounding at a roof's edge or a wall's foot
// cannot put it in the neighbouring column; on the side of a step too low to be a
// wall (roof roughness, part of the roof) it starts from the column's top.
fn column_surface(r: PixelRay, entry: vec2<bool>, c: ColumnHit) -> Surface {
    let g = c.g;
    let step = r.walk.step;
    var out: Surface;
    out.world = c.world;
    out.uv = g.xy / vec2<f32>(tiles.height.size);
    out.normal = vec3<f32>(0.0, 0.0, 1.0);
    out.pixel_class = c.pixel_class;
    out.wall = c.wall;
    // A wall crossed in x runs along y.
    out.along_x = !entry.x;
    out.uv_cell = c.uv_cell;
    out.casts = true;
    if c.wall {
        out.normal = wall_normal(entry.x, r.dir_world);
        out.pixel_class = CLASS_WALL;
        let out_grid = select(vec2<f32>(0.0, -f32(step.y)), vec2<f32>(-f32(step.x), 0.0), entry.x);
        out.shadow_start = vec3<f32>(g.xy + out_grid * SHADOW_OFFSET_TEXELS, g.z + SHADOW_OFFSET_HEIGHT);
    } else {
        let lo = vec2<f32>(c.global_cell) + SHADOW_OFFSET_TEXELS;
        out.shadow_start = vec3<f32>(clamp(g.xy, lo, lo + 1.0 - 2.0 * SHADOW_OFFSET_TEXELS), max(g.z, c.h) + SHADOW_OFFSET_HEIGHT);
    }
    return out;
}

// The one shading path: the surface's colour (the facade on a wall, the colour
// texture elsewhere), its shadow ray, and the outputs.
fn shade_found(f: Surface) -> MethodOutput {
    var albedo: vec3<f32>;
    if f.wall {
        albedo = facade_surface_color(f.world, f.along_x, facade_at(f.uv_cell), f.normal).rgb;
    } else {
        albedo = surface_color(f.world, f.uv, f.normal).rgb;
    }
    var reaches_sun = true;
    if f.casts && casts_shadows() && faces_sun(f.normal) {
        reaches_sun = !shadowed(f.shadow_start, grid_direction(frame.sun.xyz));
    }
    return shade_surface(f.world, albedo, f.pixel_class, f.normal, reaches_sun);
}

// ---- The pixel ---------------------------------------------------------------------
@fragment
fn fs_main(v: VolumeVertex) -> MethodOutput {
    return exact_pixel(v.clip.xy, NEVER);
}

struct VolumeVertex {
    @builtin(position) clip: vec4<f32>,
}

// The box the walk runs in (walked_box: the whole volume's, the scene's base polygon
// from height 0 to its tallest column), 36 vertices, one instance, grown by a margin so that rasterisation,
// which snaps vertices to a sub-pixel grid, never misses a pixel whose ray grazes it;
// the fragment clips its ray against the exact box, so the margin adds no surface,
// only fragments that discard at once. This is protruded-exact's one fragment per
// pixel, which walks every tile its ray crosses.
@vertex
fn vs_volume(@builtin(vertex_index) index: u32) -> VolumeVertex {
    let walked = walked_box();
    let first = vec2<f32>(walked.origin);
    let last = first + vec2<f32>(walked.extent);
    let lo = grid_to_world(vec3<f32>(first.x, last.y, 0.0));
    let hi = grid_to_world(vec3<f32>(last.x, first.y, walked.top));
    let extent = max(max(hi.x - lo.x, hi.y - lo.y), hi.z - lo.z);
    // A thousandth of the distance to the box's farthest corner: at least a pixel's
    // angle wherever a ray grazes the box.
    let far = select(lo, hi, frame.eye.xyz < 0.5 * (lo + hi));
    let margin = 1e-3 * distance(frame.eye.xyz, far) + 1e-4 * extent + 1e-6;
    let corner = BOX_CORNERS[index];
    let bits = vec3<bool>((corner & 1u) != 0u, (corner & 2u) != 0u, (corner & 4u) != 0u);
    var out: VolumeVertex;
    out.clip = frame.view_proj * vec4<f32>(select(lo - margin, hi + margin, bits), 1.0);
    return out;
}

// The box the walk runs in, as a GroundTile: the whole volume, or with HYBRID the
// frame's walk box (the tiles the walk was given; frame.walk_box, walk_top).
fn walked_box() -> GroundTile {
    if HYBRID {
        let lo = frame.walk_box.xy;
        return GroundTile(lo, frame.walk_box.zw - lo, 0u, frame.walk_top);
    }
    return GroundTile(vec2<u32>(0u), tiles.height.size, 0u, frame.volume_top);
}

// The pixel at `pixel` (framebuffer coordinates), its ray walked no farther than
// `limit` (a distance from the eye, in world units: where hybrid.wgsl's mesh already
// met it; NEVER for no limit).
fn exact_pixel(pixel: vec2<f32>, limit: f32) -> MethodOutput {
    let ray = pixel_ray(pixel);
    let walked = walked_box();
    var span = clip_to_box(ray, walked);
    // A hair past the limit, so that rounding cannot end the walk before a surface the
    // limit's own lies on (the depth test then keeps the nearer of the two).
    let t_limit = limit / length(ray.dir_world) * (1.0 + 1e-5);
    if t_limit < span.t1 {
        span.t1 = t_limit;
        span.exit_z = false;
        span.z_end = ray.o.z + t_limit * ray.d.z;
    }
    if !span.inside || span.t0 > span.t1 {
        discard;
    }
    // From below the base plane, through the bottom face: the underside, no walk.
    let from_below = span.through_z && ray.d.z > 0.0;
    var w = walk_start(ray, span, walked);
    var found = false;
    var capped = false;
    if !from_below {
        loop {
            if iterations >= frame.iteration_cap {
                capped = true;
                break;
            }
            iterations += 1u;
            let outcome = walk_step(ray, span, &w);
            if outcome != WALK_ON {
                found = outcome == WALK_MET;
                break;
            }
        }
        if !found && !capped {
            discard;
        }
    }
    // The hit, in its tile: its point, then its shading, once.
    let texel = met_texel(ray, w);
    let tile = ground_tile(u32(tile_of(ray, texel, 0).z));
    let r = in_tile(ray, tile);
    w.state.cell = texel - vec2<i32>(tile.origin);
    var surface = column_surface(r, w.state.entry, column_hit(r, tile, span, w));
    if from_below {
        surface = underside(ray, span);
    }
    var out = shade_found(surface);
    out.color = method_tint(out.color, WALK_TINT);
    if capped {
        return capped_output();
    }
    return out;
}
