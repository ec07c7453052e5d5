// fullscreen.wgsl: one triangle that covers the whole viewport, its corners at
// (-1, -1), (3, -1) and (-1, 3) in clip space: no vertex buffer and no diagonal
// seam. The lit frames' sky (sky.wgsl) and the viewer's compose and blit passes draw
// it (three vertices).

// Vertex `index` (0, 1, 2) of the triangle in the unit square's coordinates: (0, 0),
// (2, 0), (0, 2).
fn fullscreen_corner(index: u32) -> vec2<f32> {
    return vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
}

// Vertex `index` of the triangle in clip space, at depth 0.
fn fullscreen_position(index: u32) -> vec4<f32> {
    return vec4<f32>(fullscreen_corner(index) * 2.0 - 1.0, 0.0, 1.0);
}
