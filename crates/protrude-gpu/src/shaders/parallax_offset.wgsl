// parallax_offset.wgsl: parallax mapping with offset limiting, as Terry Welsh
// publishes it ("Parallax Mapping with Offset Limiting: A Per-Pixel Approximation
// of Uneven Surfaces", Infiscape Corporation, 2004), after Kaneko et al. 2001.
//
// One heightmap read at the pixel's own texture coordinate T, scaled and biased,
// h_sb = h * s + b, then one shift of the texture coordinate toward (or away from)
// the eye: T' = T + h_sb * V.xy, with V the unit tangent-space vector from the
// surface point to the eye. Kaneko's parallax mapping divides by V.z, which is the
// exact shift for a surface at height h_sb but grows without bound as the view
// grazes ("texture swim"); Welsh drops the division, so the shift can never be
// longer than the height itself: that is the offset limiting. There is no search:
// the method cannot see occlusion, and the ray is never followed.
//
// Depth-based, like every method of the paper's Table 2 here (see relief.wgsl):
// the polygon is the TOP of the volume and the heightmap is read as depth below
// it. Fed protrusions, the tops stay on the polygon and the ground is shifted as if
// it lay one height scale below it.
// #import shared/depth_ray.wgsl

// The bias, as a multiple of the height scale: h_sb = (h + BIAS) * s. Welsh suggests
// b = -s/2, which centres the relief on the polygon (half of it above, half below).
// We pick b = -s: h_sb = -(1 - h) * s = -depth * s, so height 1 (depth 0) is the
// polygon itself and height 0 lies one height scale below it, the same volume that
// relief, steep-parallax, pom and distance search. With -s/2 even a heightmap of all
// 1 (nothing carved) would shift the whole texture by s/2 * V.xy, and the method
// would not be comparable with the others. The formula is Welsh's unchanged; only the
// free parameter b is fixed.
const BIAS: f32 = -1.0;

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    if seen_from_below() {
        return polygon_underside(v);
    }
    let a_ts = depth_ray(v).a;

    // ---- The eye vector ------------------------------------------------------
    // The base polygon is an axis-aligned quad, so its tangent frame (T, B, N) is
    // world (+x, +y, +z) and the tangent-space eye vector is the world one. Welsh
    // interpolates V from the vertices and renormalises it per pixel; computing it
    // per pixel from the interpolated position is the same vector.
    let view = normalize(frame.eye.xyz - v.world);

    // ---- Scale and bias: one heightmap read -----------------------------------
    // s is the height scale. Welsh states it in texture-space units; we apply the
    // shift in world units (where V is a unit vector) and convert the result to uv,
    // which is the same thing for a square texture on a square quad and keeps the
    // shift isotropic in the world when the quad is not square.
    let h = height_at(a_ts.xy);
    let s = frame.height_scale;
    let h_sb = (h + BIAS) * s;

    // ---- Offset limiting -------------------------------------------------------
    // T' = T + h_sb * V.xy: no division by V.z, so |T' - T| <= |h_sb| at any angle.
    // h_sb <= 0 (depth), so the shift points away from the eye.
    let shifted = vec3<f32>(v.world.xy + h_sb * view.xy, h_sb);
    let uv = to_texture_space(shifted).xy;

    // ---- What the pixel shows --------------------------------------------------
    // Offset limiting moves the texture coordinate, not a point on the view ray, so
    // there is no exact hit to report. We report the point the method implies: the
    // surface point over T' at the depth that was read at T (z = h_sb, below the
    // polygon), so depth tests and hit distances see where the method put the
    // surface. The class is that of the heightmap at T', the texel whose colour the
    // pixel shows. Outside the texture (unless it repeats) the method has nothing to
    // show: a hole, as relief mapping leaves.
    if !shows_texture(uv) {
        discard;
    }
    let pixel_class = class_of_height(height_at(uv));
    return shade_hit(shifted, uv, pixel_class);
}
