//! The generated facade atlas that steep walls are textured with (paper §4.2, Fig. 6f).
//!
//! The atlas holds [`FACADE_STYLES`] styles stacked vertically, each one row of two
//! tiles of [`FACADE_TILE`] texels: column 0 is one bay of an upper storey (wall and a
//! window), column 1 the same bay at street level (a shop front). A tile spans one
//! storey in height and one bay along the wall; the shader repeats it along the wall
//! and up by storeys, so windows line up with floors and stay put as the camera moves.

use crate::scene::ColorTexture;

/// The side of one tile, in texels.
pub const FACADE_TILE: u32 = 64;
/// The number of styles in the atlas.
pub const FACADE_STYLES: u32 = 4;

/// One style: wall colour, window colour, frame colour, window width and height as
/// fractions of the tile, shop-front glass colour.
struct Style {
    wall: [u8; 3],
    window: [u8; 3],
    frame: [u8; 3],
    window_w: f32,
    window_h: f32,
    shop: [u8; 3],
}

const STYLES: [Style; FACADE_STYLES as usize] = [
    // Pale render, blue-grey glass.
    Style {
        wall: [214, 204, 184],
        window: [60, 84, 112],
        frame: [240, 238, 230],
        window_w: 0.5,
        window_h: 0.55,
        shop: [70, 110, 130],
    },
    // Red brick, dark windows.
    Style {
        wall: [150, 70, 52],
        window: [40, 44, 52],
        frame: [220, 214, 200],
        window_w: 0.4,
        window_h: 0.6,
        shop: [90, 70, 50],
    },
    // Grey concrete, ribbon windows.
    Style {
        wall: [150, 152, 156],
        window: [52, 70, 90],
        frame: [110, 112, 116],
        window_w: 0.86,
        window_h: 0.42,
        shop: [60, 90, 110],
    },
    // Glass curtain wall, thin mullions.
    Style {
        wall: [70, 90, 110],
        window: [110, 150, 185],
        frame: [50, 60, 70],
        window_w: 0.9,
        window_h: 0.85,
        shop: [120, 160, 190],
    },
];

/// Builds the atlas: `2 * FACADE_TILE` wide, `FACADE_STYLES * FACADE_TILE` tall.
pub fn facade_atlas() -> ColorTexture {
    let t = FACADE_TILE;
    ColorTexture::from_fn(2 * t, FACADE_STYLES * t, |x, y| {
        let style = &STYLES[(y / t) as usize];
        let shop_front = x >= t;
        // Tile-local coordinates in 0..1, v = 0 at the top of the storey.
        let u = (x % t) as f32 / t as f32 + 0.5 / t as f32;
        let v = (y % t) as f32 / t as f32 + 0.5 / t as f32;
        let rgb = |c: [u8; 3]| [c[0], c[1], c[2], 255];
        // A floor slab line at the bottom of every storey.
        if v > 0.94 {
            return rgb(style.frame);
        }
        let (w, h, top, glass) = if shop_front {
            (0.86, 0.7, 0.12, style.shop)
        } else {
            (style.window_w, style.window_h, 0.5 - style.window_h * 0.5, style.window)
        };
        let (x0, x1) = (0.5 - w * 0.5, 0.5 + w * 0.5);
        let (y0, y1) = (top, top + h);
        let inside = u > x0 && u < x1 && v > y0 && v < y1;
        let border = 0.035;
        let in_frame = u > x0 - border && u < x1 + border && v > y0 - border && v < y1 + border;
        if inside {
            // A little vertical gradient so glass does not read as a flat hole.
            let k = 1.0 - 0.25 * ((v - y0) / h);
            rgb(glass.map(|c| (c as f32 * k) as u8))
        } else if in_frame {
            rgb(style.frame)
        } else {
            rgb(style.wall)
        }
    })
    .expect("the atlas size is valid")
}

/// The facade colour at world point `p` on a wall running along world x (`along_x`)
/// or y, in atlas style `style`, with tiles of world size `tile` (along, up).
///
/// The CPU twin of `facade_color` in `protrude-gpu`'s `shaders/facade.wgsl`; keep the
/// two in sync (the ground truth paints walls with this, so `protruded-steep` can be
/// compared with it colour for colour).
pub fn facade_color(atlas: &ColorTexture, p: glam::Vec3, along_x: bool, style: u32, tile: glam::Vec2) -> glam::Vec4 {
    use glam::Vec2;
    let along = if along_x { p.x } else { p.y } / tile.x;
    let storeys = p.z.max(0.0) / tile.y;
    let column = if storeys < 1.0 { 1.0 } else { 0.0 };
    let row = style.min(FACADE_STYLES - 1) as f32;
    let local = Vec2::new(along - along.floor(), 1.0 - (storeys - storeys.floor()));
    let texel = Vec2::new(atlas.width() as f32, atlas.height() as f32);
    let size = Vec2::new(texel.x * 0.5, texel.y / FACADE_STYLES as f32);
    let inset = (local * size).clamp(Vec2::splat(0.5), size - 0.5);
    let uv = (Vec2::new(column, row) * size + inset) / texel;
    atlas.sample_bilinear(uv)
}

/// The facade of the column at `uv`: its style and tile size (world units, along and
/// up) from the scene's facade map where it has an entry, else style 0 and
/// `default_tile`. The CPU twin of `facade_at` in `shaders/facade.wgsl`.
pub fn facade_at(map: Option<&ColorTexture>, uv: glam::Vec2, default_tile: glam::Vec2) -> (u32, glam::Vec2) {
    let Some(map) = map else { return (0, default_tile) };
    let i = ((uv.x * map.width() as f32).floor() as i64).clamp(0, map.width() as i64 - 1);
    let j = ((uv.y * map.height() as f32).floor() as i64).clamp(0, map.height() as i64 - 1);
    let t = map.texels()[j as usize * map.width() as usize + i as usize];
    let (style, storey) = (t[0] as u32, t[1] as f32 / 10.0);
    if style > 0 && storey > 0.0 {
        ((style - 1) % FACADE_STYLES, glam::Vec2::splat(storey))
    } else {
        (0, default_tile)
    }
}
