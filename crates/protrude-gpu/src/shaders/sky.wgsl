// sky.wgsl: the sky behind a lit frame (issue 11): one triangle over the whole
// target at depth 0 (infinitely far), drawn after the method's geometry with an
// equal depth test, so only the pixels nothing covered shade it. Unlit frames do
// not draw it and keep their black background.
// #import shared/common.wgsl
// #import shared/fullscreen.wgsl

struct SkyVertex {
    @builtin(position) clip: vec4<f32>,
}

// A triangle that covers the viewport (shared/fullscreen.wgsl).
@vertex
fn vs_sky(@builtin(vertex_index) index: u32) -> SkyVertex {
    var out: SkyVertex;
    out.clip = fullscreen_position(index);
    return out;
}

// The sky along the pixel's view ray (the ray basis of FrameUniforms, as
// volume_proxy.wgsl's pixel_ray_direction and the truth's PixelRays compute it).
// What it writes to the frame's targets (shared/targets.wgsl): its colour, and
// background everywhere else (class CLASS_BACKGROUND, no hit, no reads, no
// iterations: the zeros `out` starts with), as the cleared targets hold (the pipeline
// masks those writes off; they are here so every target has an output).
@fragment
fn fs_sky(v: SkyVertex) -> TargetOutput {
    let ndc = vec2<f32>(v.clip.x / frame.viewport.x * 2.0 - 1.0, 1.0 - v.clip.y / frame.viewport.y * 2.0);
    let dir = normalize((frame.ray_x * ndc.x + frame.ray_y * ndc.y + frame.ray_0).xyz);
    var out: TargetOutput;
    out.color = vec4<f32>(sky(dir), 1.0);
    return out;
}
