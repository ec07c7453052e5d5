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
// tile; the walk crosses tiles as the cells of one more level above them, each cell's
// maximum the tile's tallest column (the last level of its pyramid).
//
// The walk is shared/exact_walk.wgsl's (its steps shared/pyramid_walk.wgsl's, the
// shadow ray's too); this file draws the proxy and shades what the walk finds.
// exact_pixel runs the steps in order: the pixel's ray (pixel_ray), its segment in the
// volume's box (clip_to_box), the walk across the tiles (walk_start, walk_step), and at
// the first hit, the texel met (met_texel), the column's intersection (column_hit), the
// surface it shows (column_surface, or the underside) and its light (shade_found).
// #import shared/beam.wgsl
// #import shared/facade.wgsl
// #import shared/shadow.wgsl

// The height of whole-heightmap texel `cell`, 0 outside the scene (where there is no
// volume): the column a ray came from when it enters another through its side.
fn neighbour_height(cell: vec2<i32>) -> f32 {
    if any(cell < vec2<i32>(0)) || any(cell >= vec2<i32>(tiles.height.size)) {
        return 0.0;
    }
    return ground_height(cell);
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
struct VolumeVertex {
    @builtin(position) clip: vec4<f32>,
}

// The box the walk runs in (walked_box: the whole volume's, the scene's base polygon
// from height 0 to its tallest column), 36 vertices, one instance, grown by a margin
// so that rasterisation, which snaps vertices to a sub-pixel grid, never misses a
// pixel whose ray grazes it; the fragment clips its ray against the exact box, so the
// margin adds no surface, only fragments that discard at once. This is protruded-exact's one fragment per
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
        return volume_box(lo, frame.walk_box.zw - lo, frame.walk_top);
    }
    return volume_box(vec2<u32>(0u), tiles.height.size, frame.volume_top);
}

// The pixel, walked from the eye or the box's face (a device without compute
// shaders, the web page).
@fragment
fn fs_main(v: VolumeVertex) -> MethodOutput {
    return exact_pixel(v.clip.xy, NEVER, BeamStart(0.0, 0));
}

// The pixel, walked from where its block's beam (shared/beam.wgsl, the pass before)
// left it: the same first hit, fewer steps.
@fragment
fn fs_beam(v: VolumeVertex) -> MethodOutput {
    return exact_pixel(v.clip.xy, NEVER, beam_start_of(v.clip.xy));
}

// The pixel at `pixel` (framebuffer coordinates), its ray walked no farther than
// `limit` (a distance from the eye, in world units: where hybrid.wgsl's mesh already
// met it; NEVER for no limit), and from no nearer than its beam's start `beam` (no
// column is met before it; t 0 for none).
fn exact_pixel(pixel: vec2<f32>, limit: f32, beam: BeamStart) -> MethodOutput {
    let ray = pixel_ray(pixel);
    let walked = walked_box();
    var span = clip_to_box(ray, walked);
    // Past the eye or the box's face to where its beam left it (a ray that leaves the
    // box before then, the sky, is discarded below with those that miss the box).
    let t_free = beam.t;
    if t_free > span.t0 {
        span.t0 = t_free;
        span.entry = vec2<bool>(false);
        span.through_z = false;
        span.from_eye = false;
        span.start_level = min(beam.level, ray.walk.top_level);
        span.z_start = ray.o.z + t_free * ray.d.z;
    }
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
    // The surface shown (the underside, or the column met, in its tile: its top is
    // not needed, so not read), then its shading, once.
    var surface: Surface;
    if from_below {
        surface = underside(ray, span);
    } else {
        let texel = met_texel(ray, w);
        let tile = ground_tile_with_top(ground_tile_of(texel), 0.0);
        let r = in_tile(ray, tile);
        w.state.cell = texel - vec2<i32>(tile.origin);
        surface = column_surface(r, w.state.entry, column_hit(r, tile, span, w));
    }
    var out = shade_found(surface);
    out.color = method_tint(out.color, WALK_TINT);
    if capped {
        return capped_output();
    }
    return out;
}
