// aux_faces.wgsl: the vertex stage of the auxiliary faces, Yoo & Han 2006 §3.2.2
// (Fig. 10-12).
//
// One face per border edge in frame.aux_edges, perpendicular to the polygon and
// standing on that edge from height 0 to the top of the volume (h = 1). The draw
// has four instances, one per edge; an instance whose edge is not chosen collapses
// to a point and rasterises nothing. Which edges are chosen is decided per view on
// the CPU (protrude::overflow::aux_face_edges).
// #import shared/common.wgsl

struct AuxVertex {
    @builtin(position) clip: vec4<f32>,
    // The world point C on the face under this fragment.
    @location(0) world: vec3<f32>,
    // Which edge: 0 -x, 1 +x, 2 -y, 3 +y (flat: the same for the whole face).
    @location(1) @interpolate(flat) edge: u32,
}

@vertex
fn vs_aux(@builtin(vertex_index) index: u32, @builtin(instance_index) edge: u32) -> AuxVertex {
    var out: AuxVertex;
    out.edge = edge;
    if (frame.aux_edges & (1u << edge)) == 0u {
        out.clip = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        out.world = vec3<f32>(0.0);
        return out;
    }
    // Strip order: (start, bottom) (end, bottom) (start, top) (end, top).
    let along = f32(index & 1u);
    let up = f32(index >> 1u);
    let lo = frame.base_min;
    let hi = frame.base_max;
    var xy: vec2<f32>;
    switch edge {
        case 0u: { xy = vec2<f32>(lo.x, mix(lo.y, hi.y, along)); }
        case 1u: { xy = vec2<f32>(hi.x, mix(lo.y, hi.y, along)); }
        case 2u: { xy = vec2<f32>(mix(lo.x, hi.x, along), lo.y); }
        default: { xy = vec2<f32>(mix(lo.x, hi.x, along), hi.y); }
    }
    out.world = vec3<f32>(xy, up * frame.height_scale);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    return out;
}
