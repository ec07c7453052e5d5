// hybrid.wgsl: each ground tile drawn the cheaper way, as its chunk of the mesh or by
// protruded-exact's walk. The idea is Dick, Kruger & Westermann's (2010) for terrain:
// rasterise a tile where its triangles are few for the pixels it covers, cast rays
// where they are many, chosen per tile and frame.
//
// The renderer (src/hybrid.rs) picks each visible tile's way per frame from a cost
// model, draws the mesh chunks of the tiles it gave the mesh (mesh.wgsl, whose depth
// test runs before shading), copies the hit target that pass left, and then draws
// this file's walk: protruded-exact's one walk per pixel (protruded_exact.wgsl,
// specialised with HYBRID), which passes over the mesh's tiles (drawn_as_mesh) and
// goes no farther than the point the mesh drew at its pixel. So a pixel pays for the
// walk only through the tiles the walk was given, and only up to the mesh's surface.
// Both ways are exact, so the image is the truth's wherever either is.
// #import protruded_exact.wgsl

// The hit target as the mesh pass left it (shared/targets.wgsl's `hit`): world xyz and
// the distance from the eye, as f32 bits; all zero where the mesh drew nothing (no
// rasterised surface lies at the eye).
@group(1) @binding(0) var mesh_hits: texture_2d<u32>;

@fragment
fn fs_hybrid(v: VolumeVertex) -> MethodOutput {
    let distance = bitcast<f32>(textureLoad(mesh_hits, vec2<i32>(v.clip.xy), 0).w);
    return exact_pixel(v.clip.xy, select(NEVER, distance, distance > 0.0), BeamStart(0.0, 0));
}
