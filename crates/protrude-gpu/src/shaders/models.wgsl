// models.wgsl: ordinary triangle meshes standing in the scene (issue 11: a car, a tree,
// a marker), not a displacement method. They are drawn in the same pass as the method,
// into the same targets, with the same camera and depth buffer: every method writes the
// depth of the point it shows (frag_depth, reverse depth), so the depth test composites
// the two both ways: a model behind a building is hidden by it, a building behind a
// model is hidden by the model. Their pixels are of class CLASS_MESH, so the exact
// tracer (protrude-truth's `models`) measures the occlusion.
// #import shared/common.wgsl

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

// MethodOutput without frag_depth: the rasterised depth is the triangle's own.
struct ModelOutput {
    @location(0) color: vec4<f32>,
    @location(1) pixel_class: u32,
    @location(2) hit: vec4<u32>,
    @location(3) fetches: u32,
    @location(4) iterations: u32,
}

@vertex
fn vs_model(v: ModelVertex) -> ModelFragment {
    var out: ModelFragment;
    out.world = v.position;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_model(v: ModelFragment) -> ModelOutput {
    let shaded = shade_hit_colored(v.world, v.color.rgb, CLASS_MESH);
    var out: ModelOutput;
    out.color = shaded.color;
    out.pixel_class = shaded.pixel_class;
    out.hit = shaded.hit;
    out.fetches = shaded.fetches;
    out.iterations = shaded.iterations;
    return out;
}
