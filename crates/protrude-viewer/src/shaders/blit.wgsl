// Blit: stretches the scene's colour target over the window.
//
// One triangle covers the whole viewport (protrude-gpu's shared/fullscreen.wgsl), so
// no vertex buffer and no diagonal seam. The colour target is Rgba8Unorm holding the
// texture's stored bytes unconverted (what the CPU tracer compares against). When
// the window's surface is an sRGB format the hardware encodes what we write, so we
// decode first: the bytes on screen are then the stored bytes either way.
// #import shared/fullscreen.wgsl

// Set by the viewer when the surface format is *Srgb.
override SRGB_TARGET: bool = false;

@group(0) @binding(0) var scene_color: texture_2d<f32>;
@group(0) @binding(1) var scene_sampler: sampler;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VertexOut {
    let corner = fullscreen_corner(index);
    var out: VertexOut;
    out.position = fullscreen_position(index);
    // Texture rows run down the screen; clip-space y runs up.
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    return out;
}

// The sRGB decoding curve (IEC 61966-2-1), per channel.
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let c = textureSampleLevel(scene_color, scene_sampler, in.uv, 0.0).rgb;
    if SRGB_TARGET {
        return vec4<f32>(srgb_to_linear(c), 1.0);
    }
    return vec4<f32>(c, 1.0);
}
