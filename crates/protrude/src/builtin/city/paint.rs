//! The colour texture: roofs (parapets, tiles, solar panels), road markings, kerbs,
//! pavements, lawns with trees, water, plazas, yards and parking.

use super::building::{ROOF_ALONG_X, ROOF_KIND, ROOF_SHED, ROOF_SIDE_B, ROOF_SLOPED, ROOF_STRUCTURE};
use super::layout::{City, Street, GRASS, PARKING, PATH, PAVEMENT, PLAZA, RIM, ROAD, WATER, YARD_GRASS};
use super::raster::{Maps, FLAG_OUTLINE, FLAG_PARAPET};
use super::{COLOR_RATIO, COLOR_SIDE, HEIGHT_SIDE, SIDE};
use crate::error::Result;
use crate::random::texel_hash as hash;
use crate::scene::ColorTexture;
use glam::Vec2;

/// For each heightmap column (or row), the index of the street that covers it.
pub(super) fn street_lookup(streets: &[Street]) -> Vec<Option<usize>> {
    let mut out = vec![None; SIDE as usize];
    for (i, s) in streets.iter().enumerate() {
        for c in s.start.max(0)..s.end().min(SIDE) {
            out[c as usize] = Some(i);
        }
    }
    out
}

/// For each colour column (or row), the distance in metres to the nearest street band.
pub(super) fn street_distance(streets: &[Street]) -> Vec<f32> {
    (0..COLOR_SIDE)
        .map(|c| {
            let p = (c as f32 + 0.5) / COLOR_RATIO as f32;
            streets
                .iter()
                .map(|s| if p < s.start as f32 { s.start as f32 - p } else { (p - s.end() as f32).max(0.0) })
                .fold(f32::INFINITY, f32::min)
        })
        .collect()
}

pub(super) fn shade(c: [u8; 3], f: f32) -> [u8; 4] {
    let m = |v: u8| (v as f32 * f).clamp(0.0, 255.0) as u8;
    [m(c[0]), m(c[1]), m(c[2]), 255]
}

/// Whether colour coordinate `p` (metres across a street) is on a line at `at` metres,
/// one colour texel wide.
pub(super) fn on_line(p: f32, at: f32) -> bool {
    (p * COLOR_RATIO as f32).floor() == (at * COLOR_RATIO as f32).floor()
}

/// The markings on a street at `across` metres from its edge and `along` metres along
/// it, `to_cross` metres from the nearest crossing street: white or yellow, or `None`.
pub(super) fn marking(s: &Street, across: f32, along: f32, to_cross: f32) -> Option<[u8; 3]> {
    const WHITE: [u8; 3] = [226, 226, 218];
    const YELLOW: [u8; 3] = [222, 190, 70];
    let w = s.width as f32;
    if s.avenue {
        // A zebra crossing just before each junction: 1 m stripes, 1 m gaps.
        if (1.0..4.0).contains(&to_cross) && across > 1.0 && across < w - 1.0 {
            return ((across as i32) % 2 == 0).then_some(WHITE);
        }
        if to_cross < 5.0 {
            return (to_cross > 4.5 && across > 1.0 && across < w - 1.0).then_some(WHITE);
        }
        let centre = (across - w * 0.5).abs();
        if centre > 0.5 && centre <= 1.0 {
            return Some(YELLOW);
        }
        let dash = along.rem_euclid(9.0) < 3.0;
        if dash && (on_line(across, w * 0.25) || on_line(across, w * 0.75)) {
            return Some(WHITE);
        }
        None
    } else {
        let dash = along.rem_euclid(6.0) < 2.0;
        (to_cross > 2.0 && dash && on_line(across, w * 0.5)).then_some(WHITE)
    }
}

/// The colour texture of `city`, written into `texels` (whose allocation is reused).
pub(super) fn color_texture(city: &City, maps: &Maps, salt: u32, texels: Vec<[u8; 4]>) -> Result<ColorTexture> {
    let cols = street_lookup(&city.x_streets);
    let rows = street_lookup(&city.y_streets);
    let to_x_street = street_distance(&city.x_streets);
    let to_y_street = street_distance(&city.y_streets);
    let ground_at = |x: i64, y: i64| -> Option<u8> {
        let (i, j) = (x.div_euclid(COLOR_RATIO as i64), y.div_euclid(COLOR_RATIO as i64));
        (i >= 0 && j >= 0 && i < SIDE as i64 && j < SIDE as i64).then(|| {
            let k = (j * SIDE as i64 + i) as usize;
            if maps.owner[k] != 0 {
                u8::MAX
            } else {
                city.ground[k]
            }
        })
    };
    let [ox, oy] = city.origin.map(|o| o * COLOR_RATIO);
    ColorTexture::from_fn_into(COLOR_SIDE, COLOR_SIDE, texels, |x, y| {
        let (i, j) = (x / COLOR_RATIO, y / COLOR_RATIO);
        let k = (j * HEIGHT_SIDE + i) as usize;
        // The global colour texel: noise and ground patterns follow it across districts.
        let (gx, gy) = (x + ox, y + oy);
        let grain = hash(gx, gy, salt);
        let jitter = |c: [u8; 3], amount: f32| shade(c, 1.0 + amount * (grain - 0.5));
        // Global position in metres, x east and y south from the north-west corner of
        // the city, for patterns; `lx`, `ly` the same within this map, for streets.
        let (px, py) = ((gx as f32 + 0.5) / COLOR_RATIO as f32, (gy as f32 + 0.5) / COLOR_RATIO as f32);
        let (lx, ly) = ((x as f32 + 0.5) / COLOR_RATIO as f32, (y as f32 + 0.5) / COLOR_RATIO as f32);
        let o = maps.owner[k];
        if o != 0 {
            let b = &city.buildings[o as usize - 1];
            let c = b.roof_color;
            let flags = maps.flags[k];
            let code = maps.roof[k];
            if flags & FLAG_PARAPET != 0 {
                return jitter(c.map(|v| v / 2 + 10), 0.1);
            }
            return match code & ROOF_KIND {
                ROOF_STRUCTURE => {
                    jitter(if flags & FLAG_OUTLINE != 0 { [120, 120, 116] } else { [176, 176, 170] }, 0.15)
                }
                ROOF_SLOPED => {
                    if flags & FLAG_OUTLINE != 0 {
                        return jitter(c.map(|v| (v as f32 * 0.6) as u8), 0.1);
                    }
                    let along_x = code & ROOF_ALONG_X != 0;
                    // Tiles or corrugations: stripes parallel to the ridge, one metre apart.
                    let across = if along_x { py } else { px };
                    let stripe = if across.rem_euclid(1.0) < 0.5 { 0.9 } else { 1.0 };
                    let side = if code & ROOF_SHED == 0 && code & ROOF_SIDE_B != 0 { 0.8 } else { 1.0 };
                    shade(c, stripe * side * (1.0 + 0.12 * (grain - 0.5)))
                }
                _ => {
                    // Rows of solar panels on a few roofs, kept off the parapet's inner edge.
                    let inner = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)].iter().all(|&(dx, dy)| {
                        let (ni, nj) = (i as i32 + dx, j as i32 + dy);
                        let inside = ni >= 0 && nj >= 0 && ni < SIDE && nj < SIDE;
                        let m = (nj.max(0) * SIDE + ni.max(0)) as usize;
                        inside && maps.owner[m] == o && maps.flags[m] & FLAG_PARAPET == 0
                    });
                    if b.solar && inner && py.rem_euclid(3.0) < 1.5 && px.rem_euclid(12.0) < 10.0 {
                        return jitter([44, 58, 92], 0.15);
                    }
                    jitter(c, 0.3)
                }
            };
        }
        match city.ground[k] {
            ROAD => {
                let (v, h) = (cols[i as usize], rows[j as usize]);
                let m = match (v, h) {
                    (Some(s), None) => {
                        let s = &city.x_streets[s];
                        marking(s, lx - s.start as f32, py, to_y_street[y as usize])
                    }
                    (None, Some(s)) => {
                        let s = &city.y_streets[s];
                        marking(s, ly - s.start as f32, px, to_x_street[x as usize])
                    }
                    _ => None,
                };
                match m {
                    Some(c) => jitter(c, 0.1),
                    None => jitter([66, 68, 72], 0.25),
                }
            }
            PAVEMENT => {
                let kerb = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
                    .iter()
                    .any(|&(dx, dy)| ground_at(x as i64 + dx, y as i64 + dy) == Some(ROAD));
                if kerb {
                    return jitter([206, 204, 196], 0.1);
                }
                let seam = px.rem_euclid(2.0) < 0.5 || py.rem_euclid(2.0) < 0.5;
                jitter(if seam { [164, 160, 152] } else { [184, 180, 172] }, 0.15)
            }
            GRASS => {
                // Trees: one crown in most 9 m cells, kept inside its cell.
                let (cx, cy) = ((px / 9.0).floor(), (py / 9.0).floor());
                let (hx, hy) = (cx as i32 as u32, cy as i32 as u32);
                let r = 2.0 + 1.5 * hash(hx, hy, salt ^ 0x77);
                let centre = Vec2::new(
                    cx * 9.0 + 3.5 + 2.0 * hash(hx, hy, salt ^ 0x78),
                    cy * 9.0 + 3.5 + 2.0 * hash(hx, hy, salt ^ 0x79),
                );
                let d = (Vec2::new(px, py) - centre).length();
                if hash(hx, hy, salt ^ 0x7a) < 0.55 && d < r {
                    return jitter([46, 96, 48], 0.3).map(|v| (v as f32 * (1.0 - 0.35 * d / r)) as u8);
                }
                jitter([92, 146, 74], 0.35)
            }
            PATH => jitter([198, 182, 144], 0.2),
            WATER => jitter([70, 118, 168], 0.08),
            RIM => jitter([208, 202, 190], 0.1),
            PLAZA => {
                let seam = px.rem_euclid(5.0) < 0.5 || py.rem_euclid(5.0) < 0.5;
                jitter(if seam { [170, 160, 146] } else { [206, 196, 178] }, 0.15)
            }
            YARD_GRASS => jitter([112, 150, 88], 0.35),
            PARKING => {
                let line = px.rem_euclid(2.5) < 0.5 && py.rem_euclid(12.0) > 1.0 && py.rem_euclid(12.0) < 6.0;
                jitter(if line { [210, 210, 204] } else { [84, 86, 90] }, 0.2)
            }
            _ => jitter([168, 164, 156], 0.2),
        }
    })
}
