// targets.wgsl: the frame's render targets as a fragment stage writes them: the frame
// contract of src/targets.rs (keep the locations in the order of its TARGETS). Every
// fragment stage that draws into a frame returns one of the two structs below.
//
// What each target holds: an unlit (or lit) colour, the class of what the pixel
// shows, the world point it shows (xyz) with its distance from the eye (w), and that
// point's depth, so protrusions occlude and are occluded correctly. The hit is stored
// as the bits of four f32 in an Rgba32Uint target: 32-bit float targets are not
// renderable on every backend (GL), 32-bit integer ones are.
// `fetches` is the number of texture reads this pixel made (the instrumented count
// behind the reports' "fetches per pixel"): every read goes through height_at,
// color_at or the other fetch helpers, which count into the private `fetches`, and
// shade_hit copies the count out, so call it after the last read (or copy again).
//
// `iterations` counts the search's steps the same way (linear and binary steps,
// sphere-tracing steps, traversal steps): what `--debug iterations` paints.

// What a method's fragment stage writes: the five targets and the depth of the point
// it shows (not of the polygon it was drawn on).
struct MethodOutput {
    @location(0) color: vec4<f32>,
    @location(1) pixel_class: u32,
    @builtin(frag_depth) depth: f32,
    @location(2) hit: vec4<u32>,
    @location(3) fetches: u32,
    @location(4) iterations: u32,
}

// The five targets without frag_depth: what the stages whose rasterised depth is the
// surface's own write (the column mesh, the models, the sky), so the depth test can
// run before the fragment stage.
struct TargetOutput {
    @location(0) color: vec4<f32>,
    @location(1) pixel_class: u32,
    @location(2) hit: vec4<u32>,
    @location(3) fetches: u32,
    @location(4) iterations: u32,
}

// The targets of a method's output, its depth left to the rasteriser.
fn targets_of(m: MethodOutput) -> TargetOutput {
    return TargetOutput(m.color, m.pixel_class, m.hit, m.fetches, m.iterations);
}
