//! The facade map: which facade the walls of each heightmap column get.
//!
//! ## The encoding (the one definition)
//! A facade map is an RGBA8 image the size of the heightmap ([`Scene::facade_map`]);
//! texel `(i, j)` describes the walls of heightmap column `(i, j)`:
//!
//! | channel | meaning |
//! |---|---|
//! | R | `0`: no entry. `s` in `1..=FACADE_STYLES`: atlas style `s`, drawn from its panels in the atlas ([`super::panel_origin`]). Anything larger is refused. |
//! | G | the storey height in decimetres of world units, `1..=255` (a panel is one storey high and as wide as it is high); `0`: no entry |
//! | B | the storeys the column spans, `0` when unknown (for tools; renderers do not read it) |
//! | A | 255 |
//!
//! A texel with no entry (R or G zero) gets the default: style [`DEFAULT_STYLE`] and the
//! render settings' panel size (`SteepSettings::facade_panel`). A scene without a
//! facade map is all default.
//!
//! [`FacadeTexel::encode`] writes a texel (the generated city, the OpenStreetMap
//! importer) and [`FacadeTexel::decode`] reads one (the loader's check, the ground
//! truth through [`facade_at`]). `facade_at` in protrude-gpu's `shaders/facade.wgsl`
//! reads the same texels on the GPU: keep the two in sync.
//!
//! A map with R above [`FACADE_STYLES`] anywhere is refused when a scene gets it
//! ([`validate_facade_map`], called by [`Scene::set_facade_map`] and so by the
//! scene-file loader), so a renderer never sees a style the atlas does not have.

use crate::error::{Error, Result};
use crate::scene::{ColorTexture, Scene};
use glam::Vec2;

/// The number of facade styles: the facade map's R is `1..=FACADE_STYLES`, and the
/// atlas has one row per style.
pub const FACADE_STYLES: u32 = 8;

/// The style walls get where the facade map has no entry, or the scene no map.
pub const DEFAULT_STYLE: u32 = 1;

/// The encoded texel of a column without facade entry (ground, or unknown).
pub const NO_FACADE: [u8; 4] = [0, 0, 0, 255];

/// One facade map entry, decoded: a style, a storey height and a storey count. Build it
/// with [`FacadeTexel::new`], which checks the ranges the encoding can hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FacadeTexel {
    style: u8,
    storey_dm: u8,
    levels: u8,
}

impl FacadeTexel {
    /// An entry of atlas style `style` (`1..=FACADE_STYLES`), storeys `storey_m` world
    /// units high (stored in whole decimetres: `0.05..25.55`), spanning `levels` storeys
    /// (0 = unknown).
    pub fn new(style: u32, storey_m: f32, levels: u8) -> Result<Self> {
        check_style(style)?;
        let dm = (storey_m * 10.0).round();
        if !(1.0..=255.0).contains(&dm) {
            return Err(Error::invalid(
                "facade storey height",
                storey_m,
                "must round to 0.1..=25.5 world units (the facade map holds whole decimetres)",
            ));
        }
        Ok(FacadeTexel { style: style as u8, storey_dm: dm as u8, levels })
    }

    /// The atlas style, `1..=FACADE_STYLES`.
    pub fn style(&self) -> u32 {
        self.style as u32
    }

    /// The storey height in world units (a whole number of decimetres).
    pub fn storey_m(&self) -> f32 {
        self.storey_dm as f32 / 10.0
    }

    /// The storey height in decimetres, as stored.
    pub fn storey_dm(&self) -> u8 {
        self.storey_dm
    }

    /// The storeys the column spans (0 = unknown).
    pub fn levels(&self) -> u8 {
        self.levels
    }

    /// The RGBA8 texel: `[style, storey dm, levels, 255]`.
    pub fn encode(&self) -> [u8; 4] {
        [self.style, self.storey_dm, self.levels, 255]
    }

    /// Reads a texel: `Ok(None)` where it has no entry (R or G zero), the entry
    /// otherwise; an error for a style the atlas does not have.
    pub fn decode(texel: [u8; 4]) -> Result<Option<Self>> {
        let [style, storey_dm, levels, _] = texel;
        if style as u32 > FACADE_STYLES {
            return Err(style_error(style as u32, ""));
        }
        Ok((style != 0 && storey_dm != 0).then_some(FacadeTexel { style, storey_dm, levels }))
    }
}

fn check_style(style: u32) -> Result<()> {
    if (1..=FACADE_STYLES).contains(&style) {
        Ok(())
    } else {
        Err(style_error(style, ""))
    }
}

/// The error for a style the atlas does not have, found `at` (empty, or " at ...").
fn style_error(style: u32, at: &str) -> Error {
    Error::invalid(
        "facade style",
        format!("{style}{at}"),
        format!("must be 1..={FACADE_STYLES} (the atlas's styles), or 0 for no facade"),
    )
}

/// Checks every texel of a facade map: an error naming the first texel whose R is not
/// a style of the atlas (or 0).
pub fn validate_facade_map(map: &ColorTexture) -> Result<()> {
    let w = map.width() as usize;
    match map.texels().iter().position(|t| t[0] as u32 > FACADE_STYLES) {
        None => Ok(()),
        Some(k) => Err(style_error(map.texels()[k][0] as u32, &format!(" at texel ({}, {})", k % w, k / w))),
    }
}

/// The facade of the column at `uv`: its style and panel size (world units, along and
/// up the wall) from the facade map where it has an entry there, else style 0 (drawn as
/// [`DEFAULT_STYLE`]) and `default_panel`. Styles come back as written, `1..=8`; a
/// style above [`FACADE_STYLES`] (only in a map that skipped [`validate_facade_map`])
/// counts as no entry.
///
/// The CPU twin of `facade_at` in protrude-gpu's `shaders/facade.wgsl`.
pub fn facade_at(map: Option<&ColorTexture>, uv: Vec2, default_panel: Vec2) -> (u32, Vec2) {
    let Some(map) = map else { return (0, default_panel) };
    let w = map.width() as usize;
    facade_at_texels((map.width(), map.height()), uv, default_panel, |i, j| map.texels()[j as usize * w + i as usize])
}

/// [`facade_at`] of a `size` (width, height) facade map held anywhere: `texel(i, j)`
/// gives its texel `(i, j)`, which lies inside it (a map read a tile at a time, say).
pub fn facade_at_texels(
    size: (u32, u32),
    uv: Vec2,
    default_panel: Vec2,
    texel: impl FnOnce(u32, u32) -> [u8; 4],
) -> (u32, Vec2) {
    let (w, h) = size;
    let i = ((uv.x * w as f32).floor() as i64).clamp(0, w as i64 - 1) as u32;
    let j = ((uv.y * h as f32).floor() as i64).clamp(0, h as i64 - 1) as u32;
    match FacadeTexel::decode(texel(i, j)) {
        Ok(Some(t)) => (t.style(), Vec2::splat(t.storey_m())),
        _ => (0, default_panel),
    }
}

impl Scene {
    /// Gives the scene a facade map (or takes it away): it must be the heightmap's size
    /// and hold only the styles the atlas has (see [`validate_facade_map`]).
    pub fn set_facade_map(&mut self, map: Option<ColorTexture>) -> Result<()> {
        if let Some(map) = &map {
            let (w, h) = (self.heightfield.width(), self.heightfield.height());
            if (map.width(), map.height()) != (w, h) {
                return Err(Error::invalid(
                    "facade map size",
                    format!("{}x{}", map.width(), map.height()),
                    format!("must match the heightmap's {w}x{h}"),
                ));
            }
            validate_facade_map(map)?;
        }
        self.facade_map = map;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_style_written_is_the_style_read() {
        for style in 1..=FACADE_STYLES {
            for (storey, levels) in [(3.0, 0), (3.7, 12), (25.5, 255), (0.1, 1)] {
                let t = FacadeTexel::new(style, storey, levels).unwrap();
                let texel = t.encode();
                assert_eq!(texel, [style as u8, (storey * 10.0f32).round() as u8, levels, 255]);
                let back = FacadeTexel::decode(texel).unwrap().unwrap();
                assert_eq!(back, t);
                assert_eq!((back.style(), back.storey_m(), back.levels()), (style, storey, levels));
            }
        }
    }

    #[test]
    fn out_of_range_entries_are_refused() {
        assert!(FacadeTexel::new(0, 3.0, 1).is_err());
        assert!(FacadeTexel::new(FACADE_STYLES + 1, 3.0, 1).is_err());
        for storey in [0.0, 0.04, 25.6, -3.0, f32::NAN, f32::INFINITY] {
            assert!(FacadeTexel::new(1, storey, 1).is_err(), "{storey}");
        }
        let err = FacadeTexel::decode([9, 30, 2, 255]).unwrap_err().to_string();
        assert!(err.contains("facade style 9") && err.contains("1..=8"), "{err}");
        assert_eq!(FacadeTexel::decode(NO_FACADE).unwrap(), None);
        assert_eq!(FacadeTexel::decode([3, 0, 2, 255]).unwrap(), None, "no storey height: no entry");
    }

    #[test]
    fn facade_at_returns_the_written_style_and_its_storeys() {
        let default = Vec2::new(0.5, 0.25);
        // One texel per style, then a texel without entry.
        let mut texels: Vec<[u8; 4]> =
            (1..=FACADE_STYLES).map(|s| FacadeTexel::new(s, 2.0 + s as f32 * 0.1, 4).unwrap().encode()).collect();
        texels.push(NO_FACADE);
        let n = texels.len() as u32;
        let map = ColorTexture::new(n, 1, texels).unwrap();
        for s in 1..=FACADE_STYLES {
            let uv = Vec2::new((s as f32 - 0.5) / n as f32, 0.5);
            let (style, panel) = facade_at(Some(&map), uv, default);
            assert_eq!(style, s);
            assert!((panel - Vec2::splat(2.0 + s as f32 * 0.1)).abs().max_element() < 1e-6, "{panel}");
        }
        assert_eq!(facade_at(Some(&map), Vec2::new(1.0, 0.5), default), (0, default), "no entry");
        assert_eq!(facade_at(None, Vec2::ZERO, default), (0, default), "no map");
        // An unchecked map with a style past the atlas: no entry, never another style.
        let bad = ColorTexture::new(1, 1, vec![[FACADE_STYLES as u8 + 1, 30, 1, 255]]).unwrap();
        assert_eq!(facade_at(Some(&bad), Vec2::ZERO, default), (0, default));
    }

    #[test]
    fn a_map_with_a_style_past_the_atlas_names_the_texel() {
        let mut texels = vec![NO_FACADE; 12];
        texels[7] = [FACADE_STYLES as u8 + 1, 30, 1, 255];
        let map = ColorTexture::new(4, 3, texels).unwrap();
        let err = validate_facade_map(&map).unwrap_err().to_string();
        assert!(err.contains("(3, 1)") && err.contains(&format!("style {}", FACADE_STYLES + 1)), "{err}");
    }
}
