//! A city block, the paper's Fig. 15 analogue: buildings of different heights and
//! footprints (an L-shaped one, a tower, a thin kiosk) on streets, pavements and a
//! lawn, with gravel roofs and parapets.
//!
//! Roof heights carry a small deterministic roughness (a few thousandths of the
//! height range), like a heightmap measured from real data: enough that a steep-wall
//! threshold `delta` that is too small takes roof pixels for walls (Fig. 14a, 14c).

use crate::error::Result;
use crate::random::texel_hash as hash;
use crate::scene::{BaseQuad, ColorTexture, Heightfield, Scene};

/// The height scale used when none is given.
pub const DEFAULT_HEIGHT_SCALE: f32 = 0.6;

const HEIGHT_SIDE: u32 = 256;
const COLOR_SIDE: u32 = 512;
/// Amplitude of the roofs' roughness, in heightmap units.
pub const ROOF_ROUGHNESS: f32 = 0.004;

/// A building: a union of rectangles `[x0, x1) x [y0, y1)` in heightmap texels, a roof
/// height (0..1) and a roof colour.
struct Building {
    parts: &'static [[u32; 4]],
    height: f32,
    roof: [u8; 3],
}

const BUILDINGS: &[Building] = &[
    Building { parts: &[[20, 18, 92, 80]], height: 0.45, roof: [150, 150, 146] },
    // The tower near the north border: it overflows the polygon from southern views.
    Building { parts: &[[112, 10, 152, 104]], height: 1.0, roof: [96, 100, 110] },
    Building { parts: &[[172, 28, 238, 72]], height: 0.3, roof: [168, 84, 64] },
    // An L-shaped building.
    Building { parts: &[[20, 112, 60, 232], [60, 192, 112, 232]], height: 0.55, roof: [120, 112, 100] },
    Building { parts: &[[132, 136, 232, 180]], height: 0.7, roof: [140, 136, 120] },
    Building { parts: &[[144, 200, 204, 246]], height: 0.38, roof: [172, 92, 72] },
    // A thin kiosk: the kind of feature a coarse linear search steps over (§4.1, §6).
    Building { parts: &[[88, 150, 96, 158]], height: 0.2, roof: [60, 110, 150] },
];

fn building_at(i: u32, j: u32) -> Option<(usize, &'static Building)> {
    BUILDINGS
        .iter()
        .enumerate()
        .find(|(_, b)| b.parts.iter().any(|&[x0, y0, x1, y1]| (x0..x1).contains(&i) && (y0..y1).contains(&j)))
}

/// Distance in texels from `(i, j)` to the outside of its building (0 outside).
fn depth_inside(i: u32, j: u32, limit: u32) -> u32 {
    (0..limit)
        .find(|&d| {
            let probe = |di: i64, dj: i64| {
                let (x, y) = (i as i64 + di, j as i64 + dj);
                x < 0 || y < 0 || building_at(x as u32, y as u32).map(|b| b.0) != building_at(i, j).map(|b| b.0)
            };
            let d = d as i64 + 1;
            probe(d, 0) || probe(-d, 0) || probe(0, d) || probe(0, -d)
        })
        .unwrap_or(limit)
}

/// Builds the block scene with the given height scale.
pub fn block_scene(height_scale: f32) -> Result<Scene> {
    let heightfield = Heightfield::from_fn(HEIGHT_SIDE, HEIGHT_SIDE, |i, j| match building_at(i, j) {
        Some((_, b)) => {
            // A parapet one texel wide stands a little above the gravel.
            let parapet = if depth_inside(i, j, 2) == 0 { 0.012 } else { 0.0 };
            (b.height - 0.015 + parapet + ROOF_ROUGHNESS * hash(i, j, 1)).clamp(0.0, 1.0)
        }
        None => 0.0,
    })?;
    let ratio = COLOR_SIDE / HEIGHT_SIDE;
    let texture = ColorTexture::from_fn(COLOR_SIDE, COLOR_SIDE, |x, y| {
        let (i, j) = (x / ratio, y / ratio);
        let grain = hash(x, y, 7);
        let shade = |c: [u8; 3], k: f32| {
            let f = 1.0 + k * (grain - 0.5);
            [(c[0] as f32 * f) as u8, (c[1] as f32 * f) as u8, (c[2] as f32 * f) as u8, 255]
        };
        if let Some((_, b)) = building_at(i, j) {
            if depth_inside(i, j, 2) == 0 {
                return shade([b.roof[0] / 2, b.roof[1] / 2, b.roof[2] / 2], 0.1);
            }
            return shade(b.roof, 0.35);
        }
        // A lawn in the south-west, pavements beside buildings, asphalt elsewhere with
        // a dashed centre line along the main street (heightmap rows 104..112).
        if i < 120 && j > 236 {
            return shade([78, 140, 70], 0.4);
        }
        let near_building =
            [(-3i64, 0i64), (3, 0), (0, -3), (0, 3), (-2, -2), (2, 2), (-2, 2), (2, -2)].iter().any(|&(di, dj)| {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                a >= 0 && b >= 0 && building_at(a as u32, b as u32).is_some()
            });
        if near_building {
            return shade([182, 178, 170], 0.2);
        }
        if (213..=215).contains(&y) && (x / 24) % 2 == 0 {
            return [230, 220, 120, 255];
        }
        shade([70, 72, 76], 0.3)
    })?;
    Scene::new("block", BaseQuad::UNIT, heightfield, texture, height_scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buildings_stand_at_their_heights_with_rough_roofs() {
        let scene = block_scene(DEFAULT_HEIGHT_SCALE).unwrap();
        let h = &scene.heightfield;
        assert_eq!(h.at(0, 0), 0.0);
        let tower = h.at(130, 50);
        assert!((tower - 0.985).abs() <= ROOF_ROUGHNESS, "{tower}");
        assert!(h.max_value() <= 1.0 && h.max_value() > 0.99);
        // Roughness: neighbouring roof texels differ, by less than the roughness.
        let (a, b) = (h.at(60, 50), h.at(61, 50));
        assert!(a != b && (a - b).abs() < ROOF_ROUGHNESS);
        // The L is one building: both arms raised at its height.
        assert!(h.at(30, 200) > 0.5 && h.at(100, 210) > 0.5 && h.at(100, 150) == 0.0);
    }
}
