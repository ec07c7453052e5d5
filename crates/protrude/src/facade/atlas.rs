//! The generated facade atlas that steep walls are textured with (paper §4.2, Fig. 6f).
//!
//! The atlas holds [`FACADE_STYLES`] styles, each two panels of
//! [`FACADE_PANEL_TEXELS`] texels side by side: the first is one bay of an upper storey
//! (wall and a window), the second the same bay at street level (a shop front). A
//! panel spans one storey in height and one bay along the wall; [`facade_color`] (and
//! the shader) repeats it along the wall and up by storeys. The styles are laid out
//! [`ATLAS_STYLE_COLUMNS`] across, in reading order ([`panel_origin`]), so the atlas is
//! square (256x256 texels), within the smallest texture limit a device may have.

use super::map::{DEFAULT_STYLE, FACADE_STYLES};
use crate::scene::ColorTexture;
use glam::{Vec2, Vec3, Vec4};

/// The side of one panel in the atlas, in texels.
pub const FACADE_PANEL_TEXELS: u32 = 64;

/// Styles side by side in one row of the atlas (each two panels wide). Keep in sync
/// with `ATLAS_STYLE_COLUMNS` in protrude-gpu's `shaders/shared/facade.wgsl`.
pub const ATLAS_STYLE_COLUMNS: u32 = 2;

/// The panel of style `style` (as [`atlas_row`] reads it) in the atlas, in panels from
/// its top-left corner: the upper-storey panel, or with `shop_front` the street-level one.
pub fn panel_origin(style: u32, shop_front: bool) -> [u32; 2] {
    let index = atlas_row(style);
    [(index % ATLAS_STYLE_COLUMNS) * 2 + u32::from(shop_front), index / ATLAS_STYLE_COLUMNS]
}

/// The atlas's styles by name, style `s` being `FacadeStyle::ALL[s - 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FacadeStyle {
    /// Pale render, blue-grey glass.
    PaleRender = 1,
    /// Red brick, dark windows.
    RedBrick,
    /// Grey concrete with ribbon windows.
    ConcreteRibbon,
    /// A glass curtain wall with thin mullions.
    GlassCurtain,
    /// Yellow stucco, white-framed windows with green shutters.
    YellowStucco,
    /// Dark timber boarding, light window trim.
    DarkTimber,
    /// White modern: ribbon windows between light horizontal bands.
    WhiteBands,
    /// Sandstone courses with tall narrow windows.
    Sandstone,
}

impl FacadeStyle {
    /// Every style, in facade-map order.
    pub const ALL: [FacadeStyle; FACADE_STYLES as usize] = [
        FacadeStyle::PaleRender,
        FacadeStyle::RedBrick,
        FacadeStyle::ConcreteRibbon,
        FacadeStyle::GlassCurtain,
        FacadeStyle::YellowStucco,
        FacadeStyle::DarkTimber,
        FacadeStyle::WhiteBands,
        FacadeStyle::Sandstone,
    ];

    /// The style's number in a facade map, `1..=FACADE_STYLES`.
    pub fn number(self) -> u32 {
        self as u32
    }
}

/// The place in the atlas's style order that draws `style`: `style - 1`, the default
/// style for 0 (no entry), the last style for anything larger (which a validated facade
/// map never holds). The shader's `facade_color` uses the same rule.
pub fn atlas_row(style: u32) -> u32 {
    let style = if style == 0 { DEFAULT_STYLE } else { style };
    style.min(FACADE_STYLES) - 1
}

/// A pattern over the plain wall of a style (never over windows, frames or slabs).
#[derive(Clone, Copy)]
enum Wall {
    /// One colour.
    Plain,
    /// Shutters of this colour either side of each upper-storey window.
    Shutters([u8; 3]),
    /// Vertical boards: a joint of this colour every eighth of the panel.
    Boards([u8; 3]),
    /// A horizontal band of this colour from `v0` to `v1` (0 at the top of the storey).
    Band([u8; 3], f32, f32),
    /// Stone courses: joints of this colour every fifth of a storey, staggered.
    Courses([u8; 3]),
}

/// One style: wall colour, window colour, frame colour, window width and height as
/// fractions of the panel, shop-front glass colour, and a pattern on the wall.
struct Style {
    wall: [u8; 3],
    window: [u8; 3],
    frame: [u8; 3],
    window_w: f32,
    window_h: f32,
    shop: [u8; 3],
    pattern: Wall,
}

/// A [`Style`] from its colours (wall, window, frame, shop-front glass), its window's
/// width and height, and its wall's pattern, so the table of styles reads one style a
/// line.
const fn style(colours: [[u8; 3]; 4], window: [f32; 2], pattern: Wall) -> Style {
    let [wall, window_colour, frame, shop] = colours;
    Style { wall, window: window_colour, frame, window_w: window[0], window_h: window[1], shop, pattern }
}

// The patterns by name, for the table's lines.
use Wall::{Band, Boards, Courses, Plain, Shutters};

const STYLES: [Style; FACADE_STYLES as usize] = [
    // 1: pale render, blue-grey glass.
    style([[214, 204, 184], [60, 84, 112], [240, 238, 230], [70, 110, 130]], [0.5, 0.55], Plain),
    // 2: red brick, dark windows.
    style([[150, 70, 52], [40, 44, 52], [220, 214, 200], [90, 70, 50]], [0.4, 0.6], Plain),
    // 3: grey concrete, ribbon windows.
    style([[150, 152, 156], [52, 70, 90], [110, 112, 116], [60, 90, 110]], [0.86, 0.42], Plain),
    // 4: glass curtain wall, thin mullions.
    style([[70, 90, 110], [110, 150, 185], [50, 60, 70], [120, 160, 190]], [0.9, 0.85], Plain),
    // 5: yellow stucco, white frames, green shutters.
    style([[224, 190, 108], [54, 64, 78], [246, 242, 230], [84, 100, 90]], [0.34, 0.52], Shutters([64, 108, 76])),
    // 6: dark timber boarding, light trim.
    style([[92, 62, 42], [38, 46, 56], [206, 194, 166], [70, 84, 92]], [0.42, 0.5], Boards([66, 44, 30])),
    // 7: white modern, ribbon windows between light grey bands.
    style(
        [[238, 238, 234], [62, 82, 100], [200, 204, 208], [80, 110, 130]],
        [0.96, 0.36],
        Band([188, 192, 198], 0.76, 0.84),
    ),
    // 8: sandstone, tall narrow windows.
    style([[206, 178, 136], [48, 54, 64], [230, 214, 184], [76, 80, 84]], [0.24, 0.7], Courses([182, 154, 116])),
];

/// Builds the atlas: `2 * ATLAS_STYLE_COLUMNS` panels wide, `FACADE_STYLES /
/// ATLAS_STYLE_COLUMNS` tall.
pub fn facade_atlas() -> ColorTexture {
    let t = FACADE_PANEL_TEXELS;
    let rows = FACADE_STYLES.div_ceil(ATLAS_STYLE_COLUMNS);
    ColorTexture::from_fn(2 * ATLAS_STYLE_COLUMNS * t, rows * t, panel_texel).expect("the atlas size is valid")
}

/// Atlas texel `(x, y)`.
fn panel_texel(x: u32, y: u32) -> [u8; 4] {
    let t = FACADE_PANEL_TEXELS;
    let index = ((y / t) * ATLAS_STYLE_COLUMNS + x / (2 * t)) as usize;
    let style = &STYLES[index.min(STYLES.len() - 1)];
    let shop_front = (x / t) % 2 == 1;
    // Panel-local coordinates in 0..1, v = 0 at the top of the storey.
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
        return rgb(glass.map(|c| (c as f32 * k) as u8));
    }
    if in_frame {
        return rgb(style.frame);
    }
    let pattern = match style.pattern {
        Wall::Plain => None,
        Wall::Shutters(c) => {
            // As wide as half the window, either side of its frame, upper storeys only.
            let side = w * 0.5;
            let beside = (u > x0 - border - side && u < x0 - border) || (u > x1 + border && u < x1 + border + side);
            (!shop_front && beside && v > y0 && v < y1).then_some(c)
        }
        Wall::Boards(c) => ((u * 8.0).fract() < 0.12).then_some(c),
        Wall::Band(c, v0, v1) => (v > v0 && v < v1).then_some(c),
        Wall::Courses(c) => {
            let course = v * 5.0;
            let offset = if (course as u32).is_multiple_of(2) { 0.0 } else { 0.5 };
            (course.fract() < 0.08 || ((u * 2.0 + offset).fract() < 0.04)).then_some(c)
        }
    };
    rgb(pattern.unwrap_or(style.wall))
}

/// The facade colour at world point `p` on a wall running along world x (`along_x`)
/// or y, in facade style `style` (as [`super::facade_at`] returns it: 0 for the
/// default), with panels of world size `panel` (along, up).
///
/// The CPU twin of `facade_color` in protrude-gpu's `shaders/facade.wgsl`; keep the two
/// in sync (the ground truth paints walls with this, so `protruded-steep` can be
/// compared with it colour for colour).
pub fn facade_color(atlas: &ColorTexture, p: Vec3, along_x: bool, style: u32, panel: Vec2) -> Vec4 {
    let along = if along_x { p.x } else { p.y } / panel.x;
    let storeys = p.z.max(0.0) / panel.y;
    // The street-level storey gets the shop front.
    let [column, row] = panel_origin(style, storeys < 1.0);
    let local = Vec2::new(along - along.floor(), 1.0 - (storeys - storeys.floor()));
    let texel = Vec2::new(atlas.width() as f32, atlas.height() as f32);
    let size = Vec2::splat(FACADE_PANEL_TEXELS as f32);
    // Half a texel from the panel's edges, so bilinear filtering stays inside it.
    let inset = (local * size).clamp(Vec2::splat(0.5), size - 0.5);
    let uv = (Vec2::new(column as f32, row as f32) * size + inset) / texel;
    atlas.sample_bilinear(uv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_styles_are_numbered_from_one_in_order() {
        for (i, style) in FacadeStyle::ALL.iter().enumerate() {
            assert_eq!(*style as usize, i + 1, "{style:?}");
        }
    }

    #[test]
    fn the_atlas_has_two_panels_per_style_and_fits_a_256_texel_device() {
        let atlas = facade_atlas();
        assert_eq!((atlas.width(), atlas.height()), (256, 256));
        // Every style's two panels have their own place.
        let mut seen = std::collections::HashSet::new();
        for s in 1..=FACADE_STYLES {
            for shop in [false, true] {
                let [x, y] = panel_origin(s, shop);
                assert!(
                    (x + 1) * FACADE_PANEL_TEXELS <= atlas.width() && (y + 1) * FACADE_PANEL_TEXELS <= atlas.height()
                );
                assert!(seen.insert((x, y)), "style {s} shares a panel");
            }
        }
        assert_eq!(panel_origin(0, false), panel_origin(DEFAULT_STYLE, false));
        assert_eq!(FacadeStyle::ALL.len(), FACADE_STYLES as usize);
        for (k, s) in FacadeStyle::ALL.iter().enumerate() {
            assert_eq!(s.number(), k as u32 + 1);
        }
    }

    #[test]
    fn every_style_has_its_own_look() {
        // The mean colour of each style's upper-storey panel: no two alike.
        let atlas = facade_atlas();
        let t = FACADE_PANEL_TEXELS as usize;
        let w = atlas.width() as usize;
        let means: Vec<[f32; 3]> = (1..=FACADE_STYLES)
            .map(|style| {
                let [px, py] = panel_origin(style, false).map(|v| v as usize);
                let mut sum = [0.0f32; 3];
                for y in py * t..(py + 1) * t {
                    for x in px * t..(px + 1) * t {
                        let c = atlas.texels()[y * w + x];
                        (0..3).for_each(|i| sum[i] += c[i] as f32 / (t * t) as f32);
                    }
                }
                sum
            })
            .collect();
        for a in 0..means.len() {
            for b in a + 1..means.len() {
                let d: f32 = (0..3).map(|i| (means[a][i] - means[b][i]).abs()).sum();
                assert!(d > 20.0, "styles {} and {} look alike: {:?} {:?}", a + 1, b + 1, means[a], means[b]);
            }
        }
    }

    #[test]
    fn each_style_is_drawn_from_its_own_panels() {
        let atlas = facade_atlas();
        let t = FACADE_PANEL_TEXELS as f32;
        let (w, h) = (atlas.width() as f32, atlas.height() as f32);
        // A point in the middle of an upper storey's wall left of the window, one storey up.
        let panel = Vec2::new(4.0, 4.0);
        let p = Vec3::new(0.04 * panel.x, 0.0, panel.y * 1.5);
        for style in 1..=FACADE_STYLES {
            let got = facade_color(&atlas, p, true, style, panel);
            let [col, row] = panel_origin(style, false).map(|v| v as f32);
            let want = atlas
                .sample_bilinear(Vec2::new((col * t + (0.04 * t).clamp(0.5, t - 0.5)) / w, (row * t + 0.5 * t) / h));
            assert!((got - want).abs().max_element() < 1e-5, "style {style}: {got} vs {want}");
        }
        assert_eq!(atlas_row(0), DEFAULT_STYLE - 1);
        assert_eq!(atlas_row(FACADE_STYLES + 5), FACADE_STYLES - 1);
        assert_eq!(facade_color(&atlas, p, true, 0, panel), facade_color(&atlas, p, true, DEFAULT_STYLE, panel));
    }
}
