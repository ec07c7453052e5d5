// facade.wgsl: the repeating facade texture of steep walls, Yoo & Han 2006 §4.2
// (Fig. 6f, 15e-f).
//
// A wall pixel's colour comes not from the colour texture (whose single texel line
// would be stretched up the whole wall) but from a small facade texture repeated in
// panels (one bay by one storey),
// addressed by where the pixel is ON the wall: the world coordinate along the wall
// and the found height. Both come from the hit point itself, so windows line up
// with storeys and stay put when the camera moves.
// #import shared/common.wgsl

// The atlas's layout; keep in sync with protrude::facade::{FACADE_PANEL_TEXELS,
// ATLAS_STYLE_COLUMNS}.
const FACADE_PANEL_TEXELS: u32 = 64u;
const ATLAS_STYLE_COLUMNS: u32 = 2u;

// Which facade a building's wall gets: its atlas style (1..=facade_styles, drawn
// from atlas row style - 1) and the world size of one panel (one bay along the wall,
// one storey up it).
struct Facade {
    style: u32,
    panel: vec2<f32>,
}

// The facade of the column at texture-space `uv`: from the scene's facade map where
// it has an entry there (per building: style, and storey height in decimetres of
// world units, so floors line up with the building's real storeys; bays as wide as
// a storey is tall), else style 1 with the settings' panel size.
fn facade_at(uv: vec2<f32>) -> Facade {
    var f: Facade;
    // The default: style 1 with the settings' panel size.
    f.style = 1u;
    f.panel = frame.facade_panel;
    if any(tiles.facade.size > vec2<u32>(1u)) {
        let at = tile_texel_at(tiles.facade, uv);
        var layer = at.layer;
        var texel = vec2<i32>(at.texel);
        if STREAMED {
            // Streamed, the facade map's tiles are the ground's (common.wgsl's
            // GroundSlot), at the level each is drawn at.
            let dims = vec2<i32>(tiles.facade.size);
            let g = clamp(vec2<i32>(floor(uv * vec2<f32>(dims))), vec2<i32>(0), dims - 1);
            let slot = ground_slot(ground_tile_of(g));
            layer = slot.layer;
            texel = slot_texel(slot, g);
        }
        fetches += 1u;
        let m = textureLoad(facade_map, texel, layer, 0);
        let style = u32(round(m.r * 255.0));
        let storey = round(m.g * 255.0) / 10.0;
        // The encoding of protrude::facade::map (keep in sync): R = style s in
        // 1..=FACADE_STYLES, 0 = no entry; G = storey height in decimetres, 0 = no
        // entry. Scenes are validated on load, so s never exceeds the atlas.
        if style > 0u && storey > 0.0 {
            f.style = style;
            f.panel = vec2<f32>(storey, storey);
        }
    }
    return f;
}

// The facade colour at world point `p` on a wall that runs along world x
// (`along_x`) or along world y, with facade `f`, unfiltered (level 0).
fn facade_color(p: vec3<f32>, along_x: bool, f: Facade) -> vec4<f32> {
    return facade_color_level(p, along_x, f, 0.0);
}

// facade_color from the atlas's mip level `lod` (trilinear between two levels).
fn facade_color_level(p: vec3<f32>, along_x: bool, f: Facade, lod: f32) -> vec4<f32> {
    let style = f.style;
    let along = select(p.y, p.x, along_x) / f.panel.x;
    let storeys = max(p.z, 0.0) / f.panel.y;
    // The street-level storey gets the shop front.
    let shop_front = select(0.0, 1.0, storeys < 1.0);
    // Style s is number s - 1 in the atlas's order (protrude::facade::atlas_row), laid
    // out ATLAS_STYLE_COLUMNS styles across, each its upper-storey panel then its shop
    // front (protrude::facade::panel_origin).
    let index = min(max(style, 1u), frame.facade_styles) - 1u;
    let column = f32((index % ATLAS_STYLE_COLUMNS) * 2u) + shop_front;
    let row = f32(index / ATLAS_STYLE_COLUMNS);
    // Panel-local coordinates; v = 0 at the top of the storey. fract() here instead of
    // a repeating sampler keeps the atlas's neighbouring panels out of the filter.
    let local = vec2<f32>(fract(along), 1.0 - fract(storeys));
    let texel = vec2<f32>(textureDimensions(facade_atlas));
    // Keep half a texel of the coarser level read from the panel's edges, so the
    // filter stays inside the panel at every level (the atlas's levels go down to one
    // texel a panel, and no level's texel straddles two panels: src/mips.rs's
    // FACADE_MIP_LEVELS). At level 0 that is half a texel, the bilinear reach.
    let panel = vec2<f32>(f32(FACADE_PANEL_TEXELS));
    let margin = min(0.5 * exp2(ceil(max(lod, 0.0))), 0.5 * panel.x);
    let inset = clamp(local * panel, vec2<f32>(margin), panel - margin);
    let uv = (vec2<f32>(column, row) * panel + inset) / texel;
    fetches += 1u;
    return textureSampleLevel(facade_atlas, color_sampler, uv, lod);
}

// The facade colour at the found wall point `p` (wall along x or y, facade `f`, unit
// normal `normal`) as the pixel showing it should see it: unfiltered
// (FILTER_NEAREST), or the mean of the repeating panels over the pixel's footprint on
// the wall (FILTER_MIP; common.wgsl's ray differentials and footprint probes, in the
// panel's texels: along the wall, and down it).
fn facade_surface_color(p: vec3<f32>, along_x: bool, f: Facade, normal: vec3<f32>) -> vec4<f32> {
    if texture_filter() != FILTER_MIP {
        return facade_color(p, along_x, f);
    }
    let fp = pixel_footprint(p, normal);
    let to_texels = vec2<f32>(f32(FACADE_PANEL_TEXELS)) / f.panel;
    let ax = vec2<f32>(select(fp.dx.y, fp.dx.x, along_x), -fp.dx.z) * to_texels;
    let ay = vec2<f32>(select(fp.dy.y, fp.dy.x, along_x), -fp.dy.z) * to_texels;
    let probes = footprint_probes(ax, ay);
    var sum = vec4<f32>(0.0);
    for (var i = 0u; i < probes.count; i += 1u) {
        let o = probe_offset(probes, i) / to_texels;
        var q = p;
        if along_x {
            q.x += o.x;
        } else {
            q.y += o.x;
        }
        q.z -= o.y;
        sum += facade_color_level(q, along_x, f, probes.lod);
    }
    return sum / f32(probes.count);
}
