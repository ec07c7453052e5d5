// texture.wgsl: plain texture mapping (the paper's Fig. 6a and 3a): the pixel
// shows the polygon point A under it, whatever the heightmap says.
// #import shared/base_polygon.wgsl

@fragment
fn fs_main(v: BaseVertex) -> MethodOutput {
    let uv = to_texture_space(v.world).xy;
    return shade_hit(v.world, uv, class_of_height(height_at(uv)));
}
