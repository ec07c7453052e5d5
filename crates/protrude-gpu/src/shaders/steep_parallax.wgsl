// steep_parallax.wgsl: steep parallax mapping, as Morgan McGuire and Max McGuire
// publish it ("Steep Parallax Mapping", I3D 2005 poster, and Brown University
// technical report, 2005).
//
// The view ray enters the volume at the polygon point A (depth 0) and is followed
// into it in equal steps of depth down to depth 1, one height scale below the
// polygon. At each step the heightmap is read under the ray; the search stops at
// the first sample whose ray depth has reached the depth map, and the pixel shows
// that sample. There is no refinement between the last two samples: the found
// point is up to one step (1 / linear_steps of the depth) past the surface, which
// is the staircase the poster accepts in exchange for a short loop, and what relief
// mapping's binary search and parallax occlusion mapping's linear intersection
// later remove.
//
// Depth-based, like every method of the paper's Table 2 here (see relief.wgsl):
// the polygon is the TOP of the volume and the heightmap is read as depth,
// depth = 1 - height. Fed protrusions, the ground sinks one height scale below the
// polygon and the tops stay on it.
//
// Not carried over: the poster picks a MIP level (a LOD bias) for its reads inside
// the loop because their implicit derivatives are meaningless there. Our heightmap
// is read with textureLoad at level 0 (nearest texel), the surface every method and
// the exact tracer share, so there is no level to choose. Its self-shadowing pass
// (a second march toward the light) does not apply either: our frames are unlit.
// #import shared/depth_ray.wgsl

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    if seen_from_below() {
        return polygon_underside(v);
    }
    let ray = depth_ray(v);

    // ---- The ray, parametrised by depth -----------------------------------------
    // In texture space the ray from the eye through A, continued past A, is
    // A + depth * step with step.z = -1: each unit of depth moves the texture
    // coordinate by step.xy = (A - eye).xy / eye.z, the poster's
    // V.xy / V.z * bump scale. Parametrising by depth keeps every sample's depth
    // exact (i / n), so the floor at depth 1 is reached exactly by the last sample.
    let step = (ray.a - ray.eye) / ray.eye.z;
    let n = max(frame.linear_steps, 1u);

    // ---- Linear search in depth ----------------------------------------------
    // Samples at depth i / n for i = 0..n. Sample 0 is A itself: the poster reads
    // the heightmap at the unshifted coordinate first, so a texel of height 1 (depth
    // 0) is found at once, on the polygon. The loop stops at the first sample whose
    // depth has reached the depth map (the poster's `while (height_map < height)`
    // written in depth). The last sample is at depth 1, where every depth map value
    // is reached, so the search always stops by then. A bound from a uniform keeps
    // the step count a run-time setting; textureLoad needs no derivatives, so the
    // non-uniform loop is legal.
    var depth = 1.0;
    var found_h = 0.0;
    for (var i = 0u; i <= n; i = i + 1u) {
        iterations += 1u;
        let d = f32(i) / f32(n);
        let h = height_at(ray.a.xy + d * step.xy);
        if d >= 1.0 - h {
            depth = d;
            found_h = h;
            break;
        }
    }

    // ---- What the pixel shows --------------------------------------------------
    // The sample itself, no refinement: its uv for colour, its point on the view
    // ray (below the polygon, z = -depth * height scale) for depth and hit, and the
    // heightmap value already read there for the class.
    let p = vec3<f32>(ray.a.xy + depth * step.xy, -depth);
    if !shows_texture(p.xy) {
        discard;
    }
    return shade_hit(to_world(p), p.xy, class_of_height(found_h));
}
