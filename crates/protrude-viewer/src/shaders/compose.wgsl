// Compose: the scene's frame as the viewer shows it, into the display texture.
//
// Two jobs, one pass, one fragment per pixel of the frame (the display texture has
// the frame's size, so texels are loaded, not filtered):
// 1. Sky instead of a black void: where the renderer left a background pixel black
//    (class 0, colour 0), paint a gradient from the sky's horizon colour at the
//    bottom of the view to its zenith colour at the top: the colours of the lit
//    frames' sky and of the truth's (protrude-gpu's shared/light.wgsl, protrude's
//    `light`). Where the renderer paints a sky of its own, its colour is not black
//    and is kept: this is only the fallback.
// 2. Refinement when the view is still: frames of sub-pixel jittered cameras are
//    averaged here. The pipeline blends `src * c + dst * (1 - c)` with the blend
//    constant c = 1 / n for the n-th frame, so after n frames the display texture
//    holds their running mean (c = 1 replaces it: a moving frame).
// #import shared/fullscreen.wgsl
// #import shared/light.wgsl

@group(0) @binding(0) var frame_color: texture_2d<f32>;
@group(0) @binding(1) var frame_class: texture_2d<u32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the viewport, as in blit.wgsl.
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(position.xy);
    let color = textureLoad(frame_color, pixel, 0).rgb;
    let kind = textureLoad(frame_class, pixel, 0).r;
    if kind == 0u && all(color == vec3<f32>(0.0)) {
        let height = f32(textureDimensions(frame_color).y);
        let up = 1.0 - position.y / height;
        return vec4<f32>(mix(SKY_HORIZON, SKY_ZENITH, clamp(up, 0.0, 1.0)), 1.0);
    }
    return vec4<f32>(color, 1.0);
}
