// protruded.wgsl: protruded displacement mapping, Yoo & Han 2006 §3.1
// (Fig. 4 and 5).
//
// Height 0 is the polygon itself and height 1 the top of the protrusions: the
// volume stands ON the polygon. For the rasterised polygon point A, walk the view
// ray back toward the eye to B, where it crosses the top plane h = 1, and search
// from B to A: linear steps, stopping at the first sample below the heightmap,
// then a binary search in the last interval. Searching from the top down finds
// the highest crossing, the one the eye sees (§3.1). The found point P is what
// the pixel shows: colour from the texture at P's uv, depth from P itself.
//
// The ground (height 0) is found exactly at A, whatever the height scale: doubling
// the scale doubles the box and leaves the ground where it was (Fig. 6b, 6c).
// What this alone cannot draw is a protrusion that overflows the polygon's border
// (§3.2): no polygon pixel is left whose ray would reach it.
// #import base_polygon.wgsl
// #import march.wgsl

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    let eye = to_texture_space(frame.eye.xyz);
    let a_point = to_texture_space(v.world);
    // Seen from below the polygon there is no volume in front of the eye: show the
    // polygon itself, as the exact tracer does.
    if eye.z <= 0.0 {
        return shade_hit(v.world, a_point.xy, CLASS_GROUND);
    }
    let dir = a_point - eye;
    // B: ray(t) reaches h = 1 at t = (eye.z - 1) / eye.z; A is t = 1. An eye below
    // the top plane (the paper leaves this case open, §6) starts at the eye itself.
    let t_top = max((eye.z - 1.0) / eye.z, 0.0);
    let hit = march(eye, dir, t_top, 1.0, 0.0);
    let p = eye + hit.t * dir;
    let world = frame.eye.xyz + hit.t * (v.world - frame.eye.xyz);
    return shade_hit(world, p.xy, class_of_height(height_at(p.xy)));
}
