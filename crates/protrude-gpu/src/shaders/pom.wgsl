// pom.wgsl: parallax occlusion mapping, as Natalya Tatarchuk publishes it
// ("Dynamic Parallax Occlusion Mapping with Approximate Soft Shadows", I3D 2006;
// first as "Practical Dynamic Parallax Occlusion Mapping", SIGGRAPH 2005 sketch,
// after Brawley & Tatarchuk, ShaderX3, 2004).
//
// Three steps, each a section below: the parallax offset vector (how far the
// texture coordinate moves when the ray goes from the polygon to the bottom of the
// volume), a linear search along it whose sample count depends on the view angle,
// and the intersection of the view ray with the straight segment joining the
// heightmap values of the last two samples, in place of a binary search.
//
// Depth-based, like every method of the paper's Table 2 here (see relief.wgsl):
// the polygon is the TOP of the volume, height 1 lies on it, height 0 one height
// scale below it. Fed protrusions, the ground sinks below the polygon.
//
// Not carried over: the reads use textureLoad (nearest texel, level 0), the surface
// every method and the exact tracer share, so neither tex2Dgrad's explicit
// derivatives nor the paper's level-of-detail switch to plain bump mapping beyond a
// MIP threshold apply; the soft shadows (a second march toward the light) do not
// apply to our unlit frames.
// #import shared/depth_ray.wgsl

// The fewest samples, as a fraction of frame.linear_steps (the most): n_min =
// max(n_max / MIN_DIVISOR, MIN_SAMPLES), never more than n_max. The paper leaves
// both to the application; its demo's 8..50 is about this ratio, and with the
// default 32 linear steps this gives 8..32.
const MIN_DIVISOR: u32 = 4u;
const MIN_SAMPLES: u32 = 4u;

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    if seen_from_below() {
        return polygon_underside(v);
    }
    let ray = depth_ray(v);

    // ---- The parallax offset vector ----------------------------------------------
    // Where the ray through A reaches the bottom of the volume, relative to A: in
    // the paper, V.xy / |V.xy| * sqrt(|V|^2 - V.z^2) / V.z * height scale, that is
    // V.xy / V.z * height scale in polygon (tangent) space. Unlike Welsh's offset
    // limiting this is the true ray: the search below walks exactly along the view
    // ray. In texture space, with the height scale as the unit of depth, it is
    // (A - eye).xy / eye.z.
    let offset = (ray.a.xy - ray.eye.xy) / ray.eye.z;

    // ---- A view-dependent sample count ---------------------------------------------
    // n = mix(n_max, n_min, dot(N, V)) with V the unit vector to the eye: many samples
    // at grazing angles, where the offset vector is long, few head-on, where it is
    // short. Truncated to an integer, as the paper's `(int) lerp(...)`. The polygon's
    // normal is world +z, so dot(N, V) is V.z.
    let n_max = max(frame.linear_steps, 1u);
    let n_min = min(max(n_max / MIN_DIVISOR, MIN_SAMPLES), n_max);
    let view_z = normalize(frame.eye.xyz - v.world).z;
    let n = max(u32(mix(f32(n_max), f32(n_min), clamp(view_z, 0.0, 1.0))), 1u);

    // ---- Linear search -------------------------------------------------------------
    // Samples at ray depths i / n for i = 1..n: the paper's loop lowers its bound
    // before its first read, so A itself (depth 0) is never read; its "previous
    // height" starts at 1, i.e. the sample before the first is taken to be A with a
    // depth map of 0 (r0 = m0 = 0 below). That is how a height-1 texel under A ends
    // at A exactly (see the intersection). A sample is inside when the heightmap
    // rises above the ray: the paper's strict `height > bound`, here depth map <
    // ray depth. The loop bound comes from a uniform and the view angle; textureLoad
    // needs no derivatives, so the non-uniform loop is legal.
    let step = 1.0 / f32(n);
    var found = false;
    // The last sample outside (depth r0, depth map m0) and the first inside (r1, m1).
    var r0 = 0.0;
    var m0 = 0.0;
    var r1 = 0.0;
    var m1 = 0.0;
    for (var i = 1u; i <= n; i = i + 1u) {
        iterations += 1u;
        let r = f32(i) * step;
        let m = 1.0 - height_at(ray.a.xy + r * offset);
        if m < r {
            r1 = r;
            m1 = m;
            found = true;
            break;
        }
        r0 = r;
        m0 = m;
    }

    // ---- Linear intersection -------------------------------------------------------
    // Between the last two samples the ray's depth and the depth map are both taken
    // as linear; the found depth is where the two segments cross. With e = m - r
    // (>= 0 outside, < 0 inside) this is the paper's
    // (pt1.x * delta2 - pt2.x * delta1) / (delta2 - delta1) written in depth:
    // (r1 * e0 - r0 * e1) / (e0 - e1). If no sample was inside, the paper's points
    // stay zero, its denominator is zero and it takes the whole offset: depth 1, the
    // bottom of the volume, where a depth map of 1 (height 0) indeed is.
    var depth = 1.0;
    if found {
        let e0 = m0 - r0;
        let e1 = m1 - r1;
        depth = (r1 * e0 - r0 * e1) / (e0 - e1);
    }

    // ---- What the pixel shows --------------------------------------------------------
    // The point on the view ray at that depth (below the polygon, z = -depth * height
    // scale) for depth and hit, its uv for colour, and the heightmap there (one more
    // read: the crossing lies between samples) for the class.
    let p = vec3<f32>(ray.a.xy + depth * offset, -depth);
    if !shows_texture(p.xy) {
        discard;
    }
    let pixel_class = class_of_height(height_at(p.xy));
    return shade_hit(to_world(p), p.xy, pixel_class);
}
