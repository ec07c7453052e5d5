// models.wgsl: ordinary triangle meshes standing in the scene (issue 11: a car, a tree,
// a marker), not a displacement method. They are drawn in the same pass as the method,
// into the same targets, with the same camera and depth buffer: every method writes the
// depth of the point it shows (frag_depth, reverse depth), so the depth test composites
// the two both ways: a model behind a building is hidden by it, a building behind a
// model is hidden by the model. Their pixels are of class CLASS_MESH, so the exact
// tracer (protrude-truth's `models`) measures the occlusion.
//
// Lit frames shade them like the volume (common.wgsl's `shade_surface`) from the
// triangle's normal, and the buildings shadow them: the same shadow walk through the
// maximum pyramid as protruded-exact's (shared/shadow.wgsl), from the model's point
// toward the sun. Models cast no shadows (onto the buildings or each other): a
// displacement method's volume has no way to learn about triangles, and no shadow
// map is drawn; the truth leaves them out the same way.
// #import shared/common.wgsl
// #import shared/shadow.wgsl

// Keep in sync with `ModelVertex` and its layout in src/models.rs.
struct ModelVertex {
    // World position.
    @location(0) position: vec3<f32>,
    // The triangle's colour, as displayed (sRGB-encoded, like the colour texture).
    @location(1) color: vec4<f32>,
}

struct ModelFragment {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
}

@vertex
fn vs_model(v: ModelVertex) -> ModelFragment {
    var out: ModelFragment;
    out.world = v.position;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

// Whether the point `world` of a model, on a face of unit normal `normal`, sees the
// sun past the buildings. The shadow walk starts inside the scene's grid, so a ray
// from a point beyond the base polygon's edge or above the tallest column starts
// where it enters that box (a slab clip), and one that never enters it is lit. It
// starts SHADOW_OFFSET_HEIGHT up, as protruded-exact's rays do, so a model standing
// on the ground is not shadowed by the ground it stands on.
fn model_reaches_sun(world: vec3<f32>, normal: vec3<f32>) -> bool {
    if !casts_shadows() || !faces_sun(normal) {
        return true;
    }
    let d = grid_direction(frame.sun.xyz);
    let o = to_grid(world) + vec3<f32>(0.0, 0.0, SHADOW_OFFSET_HEIGHT);
    let hi = vec3<f32>(vec2<f32>(tiles.height.size), frame.volume_top);
    // Per axis, the times the ray is between the box's two planes (all of time on
    // an axis it does not move along, if it is between them).
    var t0 = 0.0;
    var t1 = NEVER;
    for (var axis = 0; axis < 3; axis += 1) {
        if d[axis] == 0.0 {
            if o[axis] < 0.0 || o[axis] > hi[axis] {
                return true;
            }
        } else {
            let a = (0.0 - o[axis]) / d[axis];
            let b = (hi[axis] - o[axis]) / d[axis];
            t0 = max(t0, min(a, b));
            t1 = min(t1, max(a, b));
        }
    }
    if t0 >= t1 {
        return true;
    }
    var start = o + t0 * d;
    start = vec3<f32>(clamp(start.xy, vec2<f32>(0.0), hi.xy - 1e-3), start.z);
    return !shadowed(start, d);
}

// It writes TargetOutput (shared/targets.wgsl), MethodOutput without frag_depth: the
// rasterised depth is the triangle's own.
@fragment
fn fs_model(v: ModelFragment) -> TargetOutput {
    // The triangle's plane from the screen-space derivatives of the world point (the
    // same triangle on every lane of the 2x2 quad), turned toward the eye: the models
    // are drawn two-sided.
    let n = cross(dpdx(v.world), dpdy(v.world));
    let len = length(n);
    var normal = select(vec3<f32>(0.0, 0.0, 1.0), n / len, len > 0.0);
    if dot(normal, frame.eye.xyz - v.world) < 0.0 {
        normal = -normal;
    }
    var reaches_sun = true;
    if is_lit() {
        reaches_sun = model_reaches_sun(v.world, normal);
    }
    return targets_of(shade_surface(v.world, v.color.rgb, CLASS_MESH, normal, reaches_sun));
}
