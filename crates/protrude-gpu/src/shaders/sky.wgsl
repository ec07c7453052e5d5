// sky.wgsl: the sky behind a lit frame (issue 11): one triangle over the whole
// target at depth 0 (infinitely far), drawn after the method's geometry with an
// equal depth test, so only the pixels nothing covered shade it. Unlit frames do
// not draw it and keep their black background.
// #import shared/common.wgsl

struct SkyVertex {
    @builtin(position) clip: vec4<f32>,
}

// What the sky writes to the frame's targets: its colour, and background everywhere
// else (class 0, no hit, no reads, no iterations), as the cleared targets hold (the
// pipeline masks those writes off; they are here so every target has an output).
struct SkyOutput {
    @location(0) color: vec4<f32>,
    @location(1) pixel_class: u32,
    @location(2) hit: vec4<u32>,
    @location(3) fetches: u32,
    @location(4) iterations: u32,
}

// A triangle that covers the viewport: (-1, -1), (3, -1), (-1, 3).
@vertex
fn vs_sky(@builtin(vertex_index) index: u32) -> SkyVertex {
    let xy = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u)) * 2.0 - 1.0;
    var out: SkyVertex;
    out.clip = vec4<f32>(xy, 0.0, 1.0);
    return out;
}

// The sky along the pixel's view ray (the ray basis of FrameUniforms, as
// volume_proxy.wgsl's pixel_ray_direction and the truth's PixelRays compute it).
@fragment
fn fs_sky(v: SkyVertex) -> SkyOutput {
    let ndc = vec2<f32>(v.clip.x / frame.viewport.x * 2.0 - 1.0, 1.0 - v.clip.y / frame.viewport.y * 2.0);
    let dir = normalize((frame.ray_x * ndc.x + frame.ray_y * ndc.y + frame.ray_0).xyz);
    var out: SkyOutput;
    out.color = vec4<f32>(sky(dir), 1.0);
    out.pixel_class = CLASS_BACKGROUND;
    out.hit = vec4<u32>(0u);
    out.fetches = 0u;
    out.iterations = 0u;
    return out;
}
