// depth_ray.wgsl: what the depth-based methods of the paper's Table 2 share before
// their own search (parallax-offset, steep-parallax, pom, relief, distance): the view
// ray through the rasterised polygon point A in texture space, the view from below
// the polygon, and whether a found point shows the texture.
//
// These methods read the heightmap as depth below the polygon (relief.wgsl explains
// the volume), so every one of them has nothing in front of an eye that is below the
// polygon: there, the pixel shows the polygon itself, as the exact tracer does.
// #import shared/base_polygon.wgsl

// The view ray of one fragment in texture space: from the eye through A (h = 0).
struct DepthRay {
    eye: vec3<f32>,
    a: vec3<f32>,
}

fn depth_ray(v: BaseVertex) -> DepthRay {
    var ray: DepthRay;
    ray.eye = to_texture_space(frame.eye.xyz);
    ray.a = to_texture_space(v.world);
    return ray;
}

// Whether the eye is at or below the polygon, where a depth volume hanging under it
// cannot be seen. Each method returns `polygon_underside(v)` then.
fn seen_from_below() -> bool {
    return frame.eye.z <= 0.0;
}

// The polygon point A itself, as ground: what the eye below the polygon sees.
fn polygon_underside(v: BaseVertex) -> MethodOutput {
    return shade_hit(v.world, to_texture_space(v.world).xy, CLASS_GROUND);
}

// Whether a found uv shows something: inside the texture, or anywhere when the
// textures repeat beyond the quad (frame.repeat_textures, the paper's Fig. 3d: how
// relief mapping is usually deployed to hide its holes at the border). Outside, the
// published methods have nothing to show: a hole.
fn shows_texture(uv: vec2<f32>) -> bool {
    return frame.repeat_textures != 0u || in_unit_square(uv);
}
