// relief.wgsl: relief mapping as Policarpo, Oliveira & Comba publish it
// ("Real-Time Relief Mapping on Arbitrary Polygonal Surfaces", I3D 2005).
//
// The polygon is the TOP of the virtual volume and the heightmap is read as depth,
// depth = 1 - height. The view ray enters at the polygon point A (depth 0) and is
// followed into the surface until depth 1, i.e. one height scale below the
// polygon; a linear search then a binary search find the first point whose depth
// reaches the depth map. In heights: the volume's floor is at h = -1 and its
// surface at h = height - 1.
//
// Fed a heightmap of protrusions, this is the failure the paper's Fig. 3 shows:
// the tops sit on the polygon and the ground sinks a whole height scale below
// it, so the ground moves (and its grid with it) whenever the height scale
// changes, and rays near the border leave the texture (holes; Fig. 3b, 3c).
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
    // ray(1) = A at depth 0; the ray reaches depth 1 (h = -1) at t = (eye.z + 1) / eye.z.
    let t_floor = (eye.z + 1.0) / eye.z;
    let hit = march(eye, dir, 1.0, t_floor, -1.0);
    let p = eye + hit.t * dir;
    // Outside the texture the published method has nothing to show: a hole (unless
    // the textures repeat, Fig. 3d).
    if !shows_texture(p.xy) {
        discard;
    }
    let world = frame.eye.xyz + hit.t * (v.world - frame.eye.xyz);
    return shade_hit(world, p.xy, class_of_height(height_at(p.xy)));
}
