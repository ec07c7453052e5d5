// distance.wgsl: per-pixel displacement mapping with distance functions, as
// William Donnelly publishes it ("Per-Pixel Displacement Mapping with Distance
// Functions", GPU Gems 2, chapter 8, 2005), which applies Hart's sphere tracing
// (1996) to a precomputed 3D distance map.
//
// The volume is sampled on a 3D grid once, on the CPU (src/distance_field.rs): each
// voxel holds a lower bound on the distance from its centre to the nearest solid
// point. The shader starts the ray at the polygon point A and repeatedly moves it
// forward by the distance read where it stands: a sphere of that radius holds no
// solid (up to the filtering slack that distance_field.rs bounds), so no step passes
// through the surface. Far from it the steps are long, so few reads cross empty
// space; near it they shrink geometrically, so a fixed count of iterations ends
// close to it.
//
// Depth-based, like every method of the paper's Table 2 here (see relief.wgsl):
// the polygon is the TOP of the volume and the heightmap is read as depth,
// depth = 1 - height, with everything at depth 1 and below (the volume's floor)
// solid. The volume is the same nearest-texel columns as everywhere else; the
// distance map sees them at its own resolution, conservatively (a voxel is solid if
// any column under it reaches into it).
// #import shared/depth_ray.wgsl

// ---- The distance map --------------------------------------------------------------
// Keep in sync with `DistanceField` in src/distance_field.rs. Texel (i, j, k): u and
// v cell-centred over the base quad, like any texture; slice k's centre at depth
// k / (D - 1), so the first slice lies on the polygon and the last on the floor,
// the two depths every depth-based method must get exactly. Values are world
// distances divided by the height scale (no point of the volume's box is farther
// than that from the floor below it), stored as R8Unorm.

// The distance, in world units, from world point `p` to the depth volume: the
// distance map filtered trilinearly (textureSampleLevel: implicit derivatives are
// meaningless for a point that moves along a ray, and the map has one level), with
// the clamp sampler, so points past the map's edge read its border voxels. When the
// textures repeat (Fig. 3d) the map is built periodic (src/distance_field.rs) and read
// at the wrapped uv.
fn distance_at(p: vec3<f32>) -> f32 {
    var ts = to_texture_space(p);
    if frame.repeat_textures != 0u {
        ts = vec3<f32>(fract(ts.xy), ts.z);
    }
    let slices = f32(textureDimensions(distance_map).z);
    let w = (-ts.z * (slices - 1.0) + 0.5) / slices;
    fetches += 1u;
    return textureSampleLevel(distance_map, color_sampler, vec3<f32>(ts.xy, w), 0.0).r * frame.height_scale;
}

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    if seen_from_below() {
        return polygon_underside(v);
    }

    // ---- The ray ----------------------------------------------------------------------
    // From A (depth 0) away from the eye, as a unit vector in world units: the metric
    // the distance map is built in. Donnelly marches in texture space and rescales
    // the offset by a normalisation factor so that its length is measured in the
    // map's units; a world-space ray with a world-space map is the same walk without
    // the factor, and stays isotropic when the height scale changes.
    let dir = normalize(v.world - frame.eye.xyz);

    // ---- Sphere tracing -----------------------------------------------------------------
    // A fixed number of iterations, frame.linear_steps (Donnelly's demo uses 16), with
    // no early exit, as published: on the hardware of the day a fixed loop was the
    // cheap one, and once the ray is on the surface the reads return 0 and it stays
    // put. The distances are conservative at the voxel centres; between them a step
    // can end inside the volume by at most half a voxel diagonal, in practice under
    // half that (distance_field.rs). So the ray ends just in front of the surface, or
    // just in it: off by the map's margin (half a voxel diagonal) plus what the
    // iterations leave, which is little on open ground (the steps shrink
    // geometrically) and much for a grazing ray crawling along a wall, each of whose
    // steps the wall beside it limits (Donnelly's known weakness at grazing angles).
    var p = v.world;
    for (var i = 0u; i < frame.linear_steps; i = i + 1u) {
        iterations += 1u;
        p = p + distance_at(p) * dir;
    }

    // ---- What the pixel shows --------------------------------------------------------------
    // The point where the iterations left the ray: its uv for colour, the point itself
    // (below the polygon) for depth and hit, the heightmap there for the class, the
    // rule every method here follows. Because the ray ends just in front of the
    // surface, a point in front of a wall lies over the ground texel before it: walls
    // are classed as ground, and coloured from the ground texels at their foot.
    let found = to_texture_space(p);
    if !shows_texture(found.xy) {
        discard;
    }
    let pixel_class = class_of_height(height_at(found.xy));
    return shade_hit(p, found.xy, pixel_class);
}
