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
// #import shared/shadow.wgsl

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

// Where the ray of the pixel at `pixel` meets the plane of the face facing `facing`
// through grid point `g` (a top's height, a wall's grid line), in grid space: the
// point the truth's ray finds, where the rasteriser's interpolated `g` is off by its
// rounding (enough, seen from afar, to flip a shadow ray that grazes a roof's edge).
fn ray_point(pixel: vec2<f32>, g: vec3<f32>, facing: u32) -> vec3<f32> {
    let o = to_grid(frame.eye.xyz);
    let d = grid_direction(pixel_ray_direction(pixel));
    var t: f32;
    switch facing {
        case FACING_MINUS_X, FACING_PLUS_X: { t = (round(g.x) - o.x) / d.x; }
        case FACING_MINUS_Y, FACING_PLUS_Y: { t = (round(g.y) - o.y) / d.y; }
        default: { t = (g.z - o.z) / d.z; }
    }
    let p = o + t * d;
    // A ray parallel to the plane (never for a face the rasteriser drew) keeps `g`.
    return select(g, p, t > 0.0 && all(p == p));
}

// The height of texel `texel` (grid coordinates, scene-wide, clamped to the scene).
fn height_of(texel: vec2<f32>) -> f32 {
    let size = vec2<i32>(tiles.height.size);
    let at = tile_texel(tiles.height, vec2<u32>(clamp(vec2<i32>(texel), vec2<i32>(0), size - 1)));
    fetches += 1u;
    return textureLoad(heightmap, at.texel, at.layer, 0).r;
}

// Where the shadow ray of grid point `g` on a face facing `facing` of class
// `pixel_class` starts, as protruded-exact starts it (protrude::light's offsets, the
// truth's): out of a wall into the street and up; from a top, up, kept inside the
// texel under the point; on the side of a step too low to be a wall (roof roughness,
// part of the roof), from the top of its column, inside that column's texel.
fn shadow_start(g: vec3<f32>, facing: u32, pixel_class: u32) -> vec3<f32> {
    var out_grid = vec2<f32>(0.0);
    switch facing {
        case FACING_MINUS_X: { out_grid = vec2<f32>(-1.0, 0.0); }
        case FACING_PLUS_X: { out_grid = vec2<f32>(1.0, 0.0); }
        // Facings are in grid axes (protrude::mesh::Facing).
        case FACING_MINUS_Y: { out_grid = vec2<f32>(0.0, -1.0); }
        case FACING_PLUS_Y: { out_grid = vec2<f32>(0.0, 1.0); }
        default: {}
    }
    if pixel_class == CLASS_WALL {
        return vec3<f32>(g.xy + out_grid * SHADOW_OFFSET_TEXELS, g.z + SHADOW_OFFSET_HEIGHT);
    }
    var texel = floor(g.xy);
    var top = g.z;
    if facing != FACING_UP {
        texel = vec2<f32>(wall_texel(g, facing));
        top = height_of(texel);
    } else if height_of(texel) > g.z {
        // A point on a roof's edge rounded into the taller neighbour: the top is the
        // texel across the border it lies on.
        let border = round(g.xy);
        let on_border = abs(g.xy - border) < vec2<f32>(1e-3);
        texel = select(texel, select(border, border - 1.0, texel == border), on_border);
    }
    let lo = texel + SHADOW_OFFSET_TEXELS;
    return vec3<f32>(clamp(g.xy, lo, lo + 1.0 - 2.0 * SHADOW_OFFSET_TEXELS), max(g.z, top) + SHADOW_OFFSET_HEIGHT);
}

// The world unit normal of a face facing `facing`.
fn facing_normal(facing: u32) -> vec3<f32> {
    switch facing {
        case FACING_DOWN: { return vec3<f32>(0.0, 0.0, -1.0); }
        case FACING_MINUS_X: { return vec3<f32>(-1.0, 0.0, 0.0); }
        case FACING_PLUS_X: { return vec3<f32>(1.0, 0.0, 0.0); }
        // Toward smaller grid y is toward world +y (protrude::mesh::Facing::world_normal).
        case FACING_MINUS_Y: { return vec3<f32>(0.0, 1.0, 0.0); }
        case FACING_PLUS_Y: { return vec3<f32>(0.0, -1.0, 0.0); }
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
    // A step too low to be a wall is part of the roof it belongs to (the truth's and
    // protruded-exact's rule): lit as a top, from above.
    var normal = facing_normal(facing);
    if pixel_class != CLASS_WALL && facing != FACING_DOWN {
        normal = vec3<f32>(0.0, 0.0, 1.0);
    }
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
    // The shadow ray, through the same pyramid as protruded-exact's (shared/shadow.wgsl),
    // so mesh, hybrid and the walk cast the same shadows; the underside faces away.
    var reaches_sun = true;
    if casts_shadows() && faces_sun(normal) {
        reaches_sun = !shadowed(shadow_start(ray_point(v.clip.xy, to_grid(v.world), facing), facing, pixel_class), grid_direction(frame.sun.xyz));
    }
    // One shading for every face (a branch's code is paid by the pixels that skip it
    // too, where neighbouring pixels run in lockstep).
    var shaded = shade_surface(v.world, albedo, pixel_class, normal, reaches_sun);
    shaded.color = method_tint(shaded.color, MESH_TINT);
    return targets_of(shaded);
}
