// base_polygon.wgsl: the vertex stage shared by every method: the base polygon,
// an axis-aligned quad at z = 0, drawn as a two-triangle strip from vertex_index.
// It spans frame.draw_min..draw_max: the base quad itself, or for
// protruded-extended the enlarged polygon of §3.2.1.
// #import common.wgsl

struct BaseVertex {
    @builtin(position) clip: vec4<f32>,
    // The world point of the polygon under this fragment: the paper's A.
    @location(0) world: vec3<f32>,
}

@vertex
fn vs_base(@builtin(vertex_index) index: u32) -> BaseVertex {
    // Strip order: (min,min) (max,min) (min,max) (max,max).
    let corner = vec2<f32>(f32(index & 1u), f32(index >> 1u));
    let xy = mix(frame.draw_min, frame.draw_max, corner);
    var out: BaseVertex;
    out.world = vec3<f32>(xy, 0.0);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    return out;
}
