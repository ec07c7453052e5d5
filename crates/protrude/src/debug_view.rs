//! Debug views: what a renderer's colour target can show instead of the scene.
//!
//! [`DebugView::Iterations`] paints each pixel's search iterations (linear and binary
//! steps, sphere-tracing steps, or the exact method's traversal steps) as a heat map,
//! so where a method spends its time can be seen at a glance. [`heat`] is the ramp,
//! shared with the GPU (`heat` in `protrude-gpu`'s `shaders/shared/common.wgsl`), and
//! [`with_legend`] puts a labelled scale under an image.

use crate::error::{Error, Result};

/// The iteration count painted hottest unless asked otherwise.
pub const DEFAULT_SCALE: f32 = 64.0;

/// What the colour target shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum DebugView {
    /// The scene, as the method draws it.
    #[default]
    Shaded,
    /// Search iterations per pixel, as a heat map over `0..=RenderSettings::debug_scale`.
    Iterations,
    /// Which way each pixel was drawn: tinted orange where a tile's mesh drew it, blue
    /// where the exact walk did (`hybrid`'s per-tile choice; `mesh` and
    /// `protruded-exact` are all one colour).
    Method,
}

impl DebugView {
    /// Parses `none` (the scene), `iterations` or `method`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "none" => Ok(DebugView::Shaded),
            "iterations" => Ok(DebugView::Iterations),
            "method" => Ok(DebugView::Method),
            _ => Err(Error::UnknownName {
                kind: "debug view",
                name: name.into(),
                expected: "none, iterations, method".into(),
            }),
        }
    }
}

/// The heat map: 0 dark blue, 1/4 cyan, 1/2 green, 3/4 yellow, 1 red, 1.25 and past
/// it white. Keep in sync with `heat` in `shaders/shared/common.wgsl`.
pub fn heat(x: f32) -> [f32; 3] {
    const STOPS: [[f32; 3]; 6] =
        [[0.05, 0.05, 0.35], [0.0, 0.75, 0.85], [0.1, 0.8, 0.2], [0.95, 0.85, 0.1], [0.85, 0.1, 0.05], [1.0, 1.0, 1.0]];
    let s = x.clamp(0.0, 1.25) * 4.0;
    let i = (s.floor() as usize).min(4);
    let f = s - i as f32;
    std::array::from_fn(|c| STOPS[i][c] + (STOPS[i + 1][c] - STOPS[i][c]) * f)
}

/// Digits 0-9 as 3x5 bitmaps, one row per 3 bits (top row first).
const DIGITS: [[u8; 5]; 10] = [
    [0b111, 0b101, 0b101, 0b101, 0b111],
    [0b010, 0b110, 0b010, 0b010, 0b111],
    [0b111, 0b001, 0b111, 0b100, 0b111],
    [0b111, 0b001, 0b111, 0b001, 0b111],
    [0b101, 0b101, 0b111, 0b001, 0b001],
    [0b111, 0b100, 0b111, 0b001, 0b111],
    [0b111, 0b100, 0b111, 0b101, 0b111],
    [0b111, 0b001, 0b010, 0b010, 0b010],
    [0b111, 0b101, 0b111, 0b101, 0b111],
    [0b111, 0b101, 0b111, 0b001, 0b111],
];

/// `image` with the heat map's legend below it: the ramp from 0 to `1.25 * scale`
/// iterations, with ticks and numbers at 0, scale/4, scale/2, 3 scale/4 and scale.
pub fn with_legend(image: &image::RgbaImage, scale: f32) -> image::RgbaImage {
    let (w, h) = image.dimensions();
    let dot = (w / 160).clamp(1, 4);
    let bar = 6 * dot + 4;
    let text = 7 * dot;
    let mut out = image::RgbaImage::from_pixel(w, h + bar + text + 4, image::Rgba([0, 0, 0, 255]));
    image::imageops::replace(&mut out, image, 0, 0);
    let margin = (8 * dot).min(w / 4);
    let span = w.saturating_sub(2 * margin).max(1);
    for x in 0..span {
        let c = heat(1.25 * x as f32 / span as f32).map(|v| (v * 255.0).round() as u8);
        for y in h + 2..h + bar {
            out.put_pixel(margin + x, y, image::Rgba([c[0], c[1], c[2], 255]));
        }
    }
    for k in 0..=4 {
        let value = (scale * k as f32 / 4.0).round() as u32;
        let x = margin + (span as f32 * k as f32 / 5.0) as u32;
        for y in h + bar - 2 * dot..h + bar + dot {
            out.put_pixel(x.min(w - 1), y, image::Rgba([255, 255, 255, 255]));
        }
        let label = value.to_string();
        let width = label.len() as u32 * 4 * dot;
        let mut cx = x.saturating_sub(width / 2);
        for ch in label.bytes() {
            let glyph = DIGITS[(ch - b'0') as usize];
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..3 {
                    if bits & (0b100 >> col) != 0 {
                        for dy in 0..dot {
                            for dx in 0..dot {
                                let (px, py) = (cx + col * dot + dx, h + bar + 2 + row as u32 * dot + dy);
                                if px < w && py < out.height() {
                                    out.put_pixel(px, py, image::Rgba([255, 255, 255, 255]));
                                }
                            }
                        }
                    }
                }
            }
            cx += 4 * dot;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_from_blue_through_red_to_white() {
        assert_eq!(heat(0.0), [0.05, 0.05, 0.35]);
        assert_eq!(heat(1.0), [0.85, 0.1, 0.05]);
        assert_eq!(heat(2.0), [1.0, 1.0, 1.0]);
        assert_eq!(heat(-1.0), heat(0.0));
        // Continuous at the stops.
        for k in 1..5 {
            let x = k as f32 / 4.0;
            let (a, b) = (heat(x - 1e-4), heat(x + 1e-4));
            assert!(a.iter().zip(b).all(|(p, q)| (p - q).abs() < 1e-2), "{x}: {a:?} {b:?}");
        }
    }

    #[test]
    fn the_legend_goes_below_the_image() {
        let img = image::RgbaImage::from_pixel(200, 100, image::Rgba([9, 9, 9, 255]));
        let out = with_legend(&img, 64.0);
        assert_eq!(out.width(), 200);
        assert!(out.height() > 110);
        assert_eq!(out.get_pixel(50, 50).0, [9, 9, 9, 255]);
        // The ramp's hot end is to the right of its cold end.
        let row = 103;
        let (cold, hot) = (out.get_pixel(9, row).0, out.get_pixel(155, row).0);
        assert!(hot[0] > cold[0] && cold[2] > hot[2], "{cold:?} {hot:?}");
        assert!(DebugView::parse("iterations").is_ok() && DebugView::parse("heat").is_err());
    }
}
