// pom.wgsl: placeholder until the method lands: plain texture mapping.
// #import base_polygon.wgsl

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    let uv = to_texture_space(v.world).xy;
    return shade_hit(v.world, uv, class_of_height(height_at(uv)));
}
