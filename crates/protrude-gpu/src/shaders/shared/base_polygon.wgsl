// base_polygon.wgsl: the vertex stage shared by every method: the base polygon,
// an axis-aligned quad at z = 0, drawn as tiles (src/tiles.rs): one instance per
// heightmap tile, each its own quad over its part of the heightmap, as a
// two-triangle strip from vertex_index. Neighbouring tiles compute their shared edge
// from the same texel index, so they meet exactly and every pixel is drawn once.
// The tiles together span frame.draw_min..draw_max: the base quad itself, or for
// protruded-extended the enlarged polygon of §3.2.1 (the outer tiles reach out to it).
// #import shared/common.wgsl

struct BaseVertex {
    @builtin(position) clip: vec4<f32>,
    // The world point of the polygon under this fragment: the paper's A.
    @location(0) world: vec3<f32>,
}

@vertex
fn vs_base(@builtin(vertex_index) index: u32, @builtin(instance_index) tile: u32) -> BaseVertex {
    let grid = tiles.height;
    let cell = tile_cell(grid, tile);
    // Strip order: (min,min) (max,min) (min,max) (max,max) in texel space.
    let corner = vec2<u32>(index & 1u, index >> 1u);
    let texel = min((cell + corner) * grid.tile, grid.size);
    let uv = vec2<f32>(texel) / vec2<f32>(grid.size);
    // uv runs with +x and -y (common.wgsl).
    var xy = vec2<f32>(mix(frame.base_min.x, frame.base_max.x, uv.x), mix(frame.base_max.y, frame.base_min.y, uv.y));
    // The ground's outer border is the drawn polygon's.
    if texel.x == 0u {
        xy.x = frame.draw_min.x;
    }
    if texel.x == grid.size.x {
        xy.x = frame.draw_max.x;
    }
    if texel.y == 0u {
        xy.y = frame.draw_max.y;
    }
    if texel.y == grid.size.y {
        xy.y = frame.draw_min.y;
    }
    var out: BaseVertex;
    out.world = vec3<f32>(xy, 0.0);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    return out;
}
