// march.wgsl: the linear-then-binary ray search of Yoo & Han 2006 §3.1 (Fig. 5),
// which they take from relief mapping (Policarpo et al. 2005). Shared by
// `protruded` and `relief`: the two differ only in where the volume sits and
// which segment of the view ray they search.
// #import shared/common.wgsl

// The result of a search along ray(t) = origin + t * dir (texture space).
struct MarchHit {
    // Parameter of the found point: the first point found inside the volume.
    t: f32,
    // Parameter of the last point known to be outside, just before `t` after the
    // binary search (equal to `t` when the ray starts inside).
    t_out: f32,
    // The heightmap value read at the last linear step before the search stopped:
    // the paper's `a` (§4.2, Fig. 13).
    a: f32,
    // The height of the found point: the paper's `b`. `b - a > delta` marks a
    // steep (wall) pixel.
    b: f32,
}

// Is texture-space point `p` inside the volume whose floor is at height `floor_h`
// (0 for protrusions standing on the polygon, -1 for relief mapping's volume
// hanging below it)? Inside means at or below the heightmap surface.
fn inside_volume(p: vec3<f32>, floor_h: f32) -> bool {
    return p.z <= height_at(p.xy) + floor_h;
}

// Searches ray(t) for t in [t_start, t_end] for the first point inside the volume,
// knowing that none lies before t_first (t_start where nothing is known; see
// shared/tile_bounds.wgsl): the samples before it are skipped, not changed, so the
// result is what the search from t_start finds.
// Linear steps first: the samples are t_start itself (the paper's B, Fig. 5) and
// `frame.linear_steps` equal steps in t (hence in height) after it, stopping at the
// first sample inside; then `frame.binary_steps` bisections of the last interval,
// keeping the inside end. The segment must end inside the volume (on its floor),
// so the linear search always stops by its last sample.
//
// Testing B itself matters for flat tops at height 1, such as the box's: a ray
// that enters the volume through such a top does so at B, and its next sample may
// already lie beyond the top's far edge.
fn march(origin: vec3<f32>, dir: vec3<f32>, t_start: f32, t_end: f32, floor_h: f32, t_first: f32) -> MarchHit {
    let n = max(frame.linear_steps, 1u);
    let dt = (t_end - t_start) / f32(n);
    var t_out = t_start;
    var t_in = t_end;
    var a = 0.0;
    // The first sample searched: the last one before t_first (it sets the paper's `a`
    // and the binary search's outside end as the full search would), one earlier
    // still for rounding.
    var first = 0u;
    if t_first > t_start && dt > 0.0 {
        first = u32(max(floor((t_first - t_start) / dt) - 1.0, 0.0));
    }
    // Linear search (the upper half of Fig. 5). A loop bound from a uniform keeps
    // the step count a run-time setting; textureLoad has no derivative, so it is
    // legal in this non-uniform loop.
    for (var i = min(first, n); i <= n; i = i + 1u) {
        iterations += 1u;
        let t = t_start + dt * f32(i);
        let p = origin + t * dir;
        let h = height_at(p.xy);
        if p.z <= h + floor_h {
            t_in = t;
            if i == 0u {
                // Inside from the start: no step before it, and nothing to bisect.
                a = h;
            }
            break;
        }
        t_out = t;
        a = h;
    }
    // Binary search between the last outside and the first inside sample (the
    // lower half of Fig. 5).
    for (var i = 0u; i < frame.binary_steps; i = i + 1u) {
        iterations += 1u;
        let t = 0.5 * (t_out + t_in);
        if inside_volume(origin + t * dir, floor_h) {
            t_in = t;
        } else {
            t_out = t;
        }
    }
    var hit: MarchHit;
    hit.t = t_in;
    hit.t_out = t_out;
    hit.a = a;
    hit.b = (origin + t_in * dir).z - floor_h;
    return hit;
}
