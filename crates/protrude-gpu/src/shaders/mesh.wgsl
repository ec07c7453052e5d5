// mesh.wgsl: the explicit-geometry baseline (issue 10), not a displacement method.
//
// The column surface that every method searches for per pixel (nearest-texel columns
// with vertical walls, the paper's volume of §3.1 on the polygon) is here given to the
// rasteriser as triangles: protrude's `mesh` module builds it, tops merged into
// rectangles and walls into runs, split wherever faces meet so no pixel falls between
// them, one chunk per ground tile. The depth buffer does what the searches do: the
// nearest surface wins. Everything else is the exact method's: the same pixel
// classes (a step lower than min_wall_step is the roof's roughness, not a wall), the
// same colours, and on walls the facades of §4.2 at their true heights, so it can be
// compared with protruded-exact and the truth pixel for pixel.
//
// Vertices are in grid space (volume_proxy.wgsl: x, y in texels, y with -world y, z
// in heightmap units) and all go to the world through grid_to_world: one expression,
// so corners shared by faces land on bit-identical points, and the height scale can
// change without rebuilding the mesh.
// #import shared/volume_proxy.wgsl
// #import shared/facade.wgsl

// A vertex's face code: the pixel class in the low FACE_CLASS_BITS bits, the facing
// above them. Keep in sync with protrude::mesh::{face_code, FACE_CLASS_BITS, Facing}.
const FACE_CLASS_BITS: u32 = 2u;
const FACING_UP: u32 = 0u;
const FACING_DOWN: u32 = 1u;
const FACING_MINUS_X: u32 = 2u;
const FACING_PLUS_X: u32 = 3u;
const FACING_MINUS_Y: u32 = 4u;
const FACING_PLUS_Y: u32 = 5u;

// Keep in sync with protrude::mesh::MeshVertex and the vertex layout in src/mesh.rs.
struct MeshVertex {
    // Grid x, grid y, height in heightmap units.
    @location(0) grid: vec3<f32>,
    @location(1) face: u32,
}

struct MeshFragment {
    @builtin(position) clip: vec4<f32>,
    // The surface point, interpolated (perspective-correct) over the triangle.
    @location(0) world: vec3<f32>,
    // Every vertex of a face carries its code, so flat interpolation may take any.
    @location(1) @interpolate(flat) face: u32,
}

// Back faces are culled by the rasteriser, in its own rounded screen space, not here
// by the eye's side of each face's plane. The rounded mesh is as closed as the exact
// one (shared corners are bit-identical), so its front faces cover every pixel whose
// ray meets it; a face seen almost edge-on whose rounding flips its winding is one of
// them. Culled exactly instead, such a face leaves a gap (found: a roof step of 1.6 cm
// seen from behind, in the city at 240x180) that shows what lies beyond. The price:
// the rasteriser interpolates such a sliver's attributes far beyond its corners (one
// pixel of the city at 640x480, from an eye 2 cm beside a wall's plane, shows a wall
// point 0.1 m off it, in front of the ground the truth shows).
@vertex
fn vs_mesh(v: MeshVertex) -> MeshFragment {
    var out: MeshFragment;
    out.world = grid_to_world(v.grid);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    out.face = v.face;
    return out;
}

// The texel of the column a wall at grid point `g` belongs to: the higher of the two
// beside its line, the one its facing looks away from. Along the line, the texel the
// point lies in.
fn wall_texel(g: vec3<f32>, facing: u32) -> vec2<i32> {
    let size = vec2<i32>(tiles.height.size);
    var cell = clamp(vec2<i32>(floor(g.xy)), vec2<i32>(0), size - 1);
    let line = vec2<i32>(round(g.xy));
    switch facing {
        case FACING_MINUS_X: { cell.x = line.x; }
        case FACING_PLUS_X: { cell.x = line.x - 1; }
        case FACING_MINUS_Y: { cell.y = line.y; }
        case FACING_PLUS_Y: { cell.y = line.y - 1; }
        default: {}
    }
    return clamp(cell, vec2<i32>(0), size - 1);
}

// The world unit normal of a face facing `facing` (lit frames; the mesh casts no
// shadows).
fn facing_normal(facing: u32) -> vec3<f32> {
    switch facing {
        case FACING_DOWN: { return vec3<f32>(0.0, 0.0, -1.0); }
        case FACING_MINUS_X: { return vec3<f32>(-1.0, 0.0, 0.0); }
        case FACING_PLUS_X: { return vec3<f32>(1.0, 0.0, 0.0); }
        case FACING_MINUS_Y: { return vec3<f32>(0.0, -1.0, 0.0); }
        case FACING_PLUS_Y: { return vec3<f32>(0.0, 1.0, 0.0); }
        default: { return vec3<f32>(0.0, 0.0, 1.0); }
    }
}

// It writes TargetOutput (shared/targets.wgsl), MethodOutput without frag_depth: the
// rasterised depth is the surface's own, so the depth test can run before the
// fragment stage.
@fragment
fn fs_mesh(v: MeshFragment) -> TargetOutput {
    let pixel_class = v.face & ((1u << FACE_CLASS_BITS) - 1u);
    let facing = v.face >> FACE_CLASS_BITS;
    let normal = facing_normal(facing);
    var albedo: vec3<f32>;
    if pixel_class == CLASS_WALL {
        // The facade as protruded-exact paints it: the wall's column picks the style,
        // the point on the wall the panel. A wall on a line of constant grid y runs
        // along world x.
        let cell = wall_texel(to_grid(v.world), facing);
        let uv_cell = (vec2<f32>(cell) + 0.5) / vec2<f32>(tiles.height.size);
        let along_x = facing == FACING_MINUS_Y || facing == FACING_PLUS_Y;
        albedo = facade_surface_color(v.world, along_x, facade_at(uv_cell), normal).rgb;
    } else {
        // Tops, the underside and low steps: the colour texture at the point.
        albedo = surface_color(v.world, to_texture_space(v.world).xy, normal).rgb;
    }
    // One shading for every face (a branch's code is paid by the pixels that skip it
    // too, where neighbouring pixels run in lockstep).
    var shaded = shade_surface(v.world, albedo, pixel_class, normal, true);
    shaded.color = method_tint(shaded.color, MESH_TINT);
    return targets_of(shaded);
}
