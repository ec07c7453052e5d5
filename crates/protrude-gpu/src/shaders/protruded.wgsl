// protruded.wgsl: protruded displacement mapping, Yoo & Han 2006: §3.1 (Fig. 4,
// 5), with the overflow remedies of §3.2 and the steep-wall detection of §4.2. Four
// methods are this one file, specialised by pipeline constants and entry points:
//   protruded           fs_main                              (§3.1)
//   protruded-extended  fs_main on the enlarged polygon, RESAMPLE_OVER_DRAWN (§3.2.1)
//   protruded-aux       fs_main + fs_aux on the auxiliary faces          (§3.2.2)
//   protruded-steep     fs_main + fs_aux, STEEP                          (§4.2)
//
// §3.1: height 0 is the polygon itself and height 1 the top of the protrusions: the
// volume stands ON the polygon. For the rasterised polygon point A, walk the view
// ray back toward the eye to B, where it crosses the top plane h = 1, and search
// from B to A: linear steps, stopping at the first sample below the heightmap, then
// a binary search in the last interval. Searching from the top down finds the
// highest crossing, the one the eye sees. The found point P is what the pixel
// shows: colour from the texture at P's uv, depth from P itself. The ground
// (height 0) is found exactly at A whatever the height scale: doubling the scale
// doubles the box and leaves the ground where it was (Fig. 6b, 6c).
// Lit frames: shadows by relief mapping's own light-ray search (relief_shadowed).
// #import shared/base_polygon.wgsl
// #import shared/aux_faces.wgsl
// #import shared/march.wgsl
// #import shared/tile_bounds.wgsl
// #import shared/facade.wgsl

// protruded-steep: mark pixels with b - a > delta as walls and give them the facade.
override STEEP: bool = false;

// What one protruded ray found.
struct Protruded {
    out: MethodOutput,
    // Whether the found point is on a protrusion (not the ground, not outside the
    // base quad): what the auxiliary faces and the extension keep.
    on_protrusion: bool,
}

// ---- Shadows (issue 11), as relief mapping casts them ---------------------------------
// Policarpo et al. 2005 (§ "self-shadowing"): the light ray that reaches the found
// point P enters the volume through its top plane at L; the same linear-then-binary
// search, run from L toward P, finds the first point of that ray inside the volume.
// If that point lies before P (by more than half a linear step, the search's own
// resolution), something stands between P and the sun. It inherits the search's
// limits: an occluder thinner than a step can be stepped over, as a feature can be
// in the view ray's search.
fn relief_shadowed(p: vec3<f32>) -> bool {
    let size = frame.base_max - frame.base_min;
    let sun = vec3<f32>(frame.sun.x / size.x, -frame.sun.y / size.y, frame.sun.z / frame.height_scale);
    if p.z >= 1.0 {
        // On the top plane: nothing above it.
        return false;
    }
    let l = p + sun * ((1.0 - p.z) / sun.z);
    let hit = march(l, p - l, 0.0, 1.0, 0.0, 0.0);
    return hit.t < 1.0 - 0.5 / f32(max(frame.linear_steps, 1u));
}

// Searches the ray from the eye (texture space) toward the polygon-plane point
// `a_ts` (h = 0) and shades what it finds.
fn protrude_ray(eye: vec3<f32>, a_ts: vec3<f32>) -> Protruded {
    let dir = a_ts - eye;
    // B: ray(t) reaches h = 1 at t = (eye.z - 1) / eye.z; A is t = 1. An eye below
    // the top plane (the paper leaves this case open, §6) starts at the eye itself.
    let t_top = max((eye.z - 1.0) / eye.z, 0.0);
    // Past the paper: the search skips what lies above every block under the ray
    // (shared/tile_bounds.wgsl); where the ray never comes down to a raised block's
    // top, A itself is what it finds. Not over repeated or resampled textures, whose
    // heights the pyramid does not bound.
    var t_first = t_top;
    if frame.tile_bounds != 0u && frame.repeat_textures == 0u && !RESAMPLE_OVER_DRAWN {
        t_first = first_reachable(eye, dir, t_top, 1.0);
    }
    var hit: MarchHit;
    if t_first >= 1.0 {
        hit = MarchHit(1.0, 1.0, 0.0, 0.0);
    } else {
        hit = march(eye, dir, t_top, 1.0, 0.0, t_first);
    }
    let p = eye + hit.t * dir;
    let world = to_world(p);
    let inside_quad = in_unit_square(p.xy);
    let h = height_at(p.xy);
    var result: Protruded;
    result.on_protrusion = inside_quad && h > 0.0;
    var reaches_sun = true;
    if casts_shadows() {
        reaches_sun = !relief_shadowed(p);
    }
    let up = vec3<f32>(0.0, 0.0, 1.0);
    result.out = shade_surface(world, surface_color(world, p.xy, up).rgb, class_of_height(h), up, reaches_sun);
    // §4.2, steep displacement detection: a = the heightmap value at the last linear
    // step before the search stopped, b = the height found by the binary search. On a
    // gentle slope they agree; on a wall the last step was still over the ground in
    // front of it, so b - a is large.
    if STEEP && result.on_protrusion && hit.b - hit.a > frame.delta {
        // Which wall: the binary search converged across a texel boundary between its
        // outside end and the found point; if the boundary is across x, the wall runs
        // along y, and the other way round.
        let dims = vec2<f32>(tiles.height.size);
        let before = floor((eye + hit.t_out * dir).xy * dims);
        let after = floor(p.xy * dims);
        let along_x = before.x == after.x;
        // Lit frames: the wall's normal faces back along the axis crossed (a wall
        // along x was crossed in y); the paper's search casts no shadows here.
        let view = to_world(eye + dir) - to_world(eye);
        let normal = wall_normal(!along_x, view);
        let albedo = facade_surface_color(world, along_x, facade_at(p.xy), normal).rgb;
        result.out = shade_surface(world, albedo, CLASS_WALL, normal, reaches_sun);
    }
    return result;
}

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    let eye = to_texture_space(frame.eye.xyz);
    let a_ts = to_texture_space(v.world);
    // Seen from below the polygon there is no volume in front of the eye: show the
    // polygon itself, as the exact tracer does.
    if eye.z <= 0.0 {
        if !in_unit_square(a_ts.xy) {
            discard;
        }
        return shade_hit(v.world, a_ts.xy, CLASS_GROUND);
    }
    let found = protrude_ray(eye, a_ts);
    // Only the extended polygon reaches past the base quad; there, like the
    // auxiliary faces, it shows protrusions and nothing else.
    if !in_unit_square(a_ts.xy) && !found.on_protrusion {
        discard;
    }
    return found.out;
}

// §3.2.2, the auxiliary faces. A face pixel C is mapped to the point A where the
// same view ray meets the virtual extension of the polygon beyond the border, then
// the ray is searched exactly as in §3.1. With (vx, vy, vz) the view vector (toward
// the eye) in the polygon's tangent space and (dx, dy) C's coordinates on the face
// (dx up from the border, dy along it), the paper writes A's coordinates in the uv
// space warped about the border as x' = dx vx / vz, y' = dx vy / vz + dy; that is
// A = C - dx V / vz below, with the signs of our tangent frame (the face's frame is
// the polygon's turned about the edge, Fig. 11: normal = -tangent, tangent = normal).
// Only pixels whose ray really hits a protrusion are kept (the paper blends them in
// with alpha; we discard the others, which also keeps depth exact).
@fragment
fn fs_aux(f: AuxVertex) -> MethodOutput {
    let eye = to_texture_space(frame.eye.xyz);
    let c = to_texture_space(f.world);
    let view = eye - c;
    if view.z <= 0.0 {
        // The eye is not above C: this ray never comes down to the extension.
        discard;
    }
    let dx = c.z;
    let a_ts = vec3<f32>(c.xy - dx * view.xy / view.z, 0.0);
    let found = protrude_ray(eye, a_ts);
    if !found.on_protrusion {
        discard;
    }
    return found.out;
}
