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
// #import shared/depth_ray.wgsl
// #import shared/march.wgsl

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    if seen_from_below() {
        return polygon_underside(v);
    }
    let ray = depth_ray(v);
    let dir = ray.a - ray.eye;
    // ray(1) = A at depth 0; the ray reaches depth 1 (h = -1) at t = (eye.z + 1) / eye.z.
    let t_floor = (ray.eye.z + 1.0) / ray.eye.z;
    let hit = march(ray.eye, dir, 1.0, t_floor, -1.0, 1.0);
    let p = ray.eye + hit.t * dir;
    if !shows_texture(p.xy) {
        discard;
    }
    let world = frame.eye.xyz + hit.t * (v.world - frame.eye.xyz);
    return shade_hit(world, p.xy, class_of_height(height_at(p.xy)));
}
