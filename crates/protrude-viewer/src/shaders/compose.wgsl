// Compose: the scene's frame as the viewer shows it, into the display texture.
//
// Two jobs, one pass, one fragment per pixel of the frame (the display texture has
// the frame's size, so texels are loaded, not filtered):
// 1. Sky instead of a black void: where the renderer left a background pixel black
//    (class 0, colour 0), paint a gradient from a pale horizon at the bottom of the
//    view to a deeper blue at the top. Where the renderer paints a sky of its own,
//    its colour is not black and is kept: this is only the fallback.
// 2. Refinement when the view is still: frames of sub-pixel jittered cameras are
//    averaged here. The pipeline blends `src * c + dst * (1 - c)` with the blend
//    constant c = 1 / n for the n-th frame, so after n frames the display texture
//    holds their running mean (c = 1 replaces it: a moving frame).

@group(0) @binding(0) var frame_color: texture_2d<f32>;
@group(0) @binding(1) var frame_class: texture_2d<u32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the viewport, as in blit.wgsl.
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

// Stored bytes (not linear light), as the colour target holds them.
const SKY_HORIZON: vec3<f32> = vec3<f32>(0.78, 0.86, 0.94);
const SKY_ZENITH: vec3<f32> = vec3<f32>(0.36, 0.55, 0.80);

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
