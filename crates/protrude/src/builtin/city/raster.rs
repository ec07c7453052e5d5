//! The city drawn into per-texel maps at heightmap resolution: who owns each texel,
//! its roof, parapets and roughness, the final heights, and the facade map.

use super::building::{ROOF_FLAT, ROOF_KIND, ROOF_STRUCTURE};
use super::layout::City;
use super::{HEIGHT_SIDE, SIDE};
use crate::error::Result;
use crate::facade::{FacadeTexel, NO_FACADE};
use crate::random::texel_hash as hash;
use crate::scene::ColorTexture;

/// A parapet stands this far above its roof, in metres.
pub(super) const PARAPET_M: f32 = 1.0;

/// Amplitude of the flat roofs' gravel roughness, in metres (0.002 of the height range).
pub(super) const ROOF_ROUGHNESS_M: f32 = 0.3;

// Texel flags from the height pass.
pub(super) const FLAG_PARAPET: u8 = 1;

pub(super) const FLAG_OUTLINE: u8 = 2;

/// The city drawn into per-texel maps at heightmap resolution.
#[derive(Default)]
pub(super) struct Maps {
    /// Building index + 1, 0 for ground.
    pub(super) owner: Vec<u32>,
    /// Roof height in metres before parapets and roughness.
    pub(super) level: Vec<f32>,
    /// Roof codes.
    pub(super) roof: Vec<u8>,
    /// `FLAG_*` bits.
    pub(super) flags: Vec<u8>,
    /// Final heights in metres.
    pub(super) heights: Vec<f32>,
}

impl Maps {
    /// The city drawn into new maps.
    pub(super) fn rasterise(city: &City) -> Maps {
        Maps::rasterise_into(city, Maps::default())
    }

    /// The city drawn into `maps`, whose contents are replaced and whose allocations
    /// are reused.
    pub(super) fn rasterise_into(city: &City, maps: Maps) -> Maps {
        let n = (SIDE * SIDE) as usize;
        let Maps { mut owner, mut level, mut roof, mut flags, mut heights } = maps;
        zeroed(&mut owner, n);
        zeroed(&mut level, n);
        zeroed(&mut roof, n);
        for (id, b) in city.buildings.iter().enumerate() {
            let o = id as u32 + 1;
            for part in &b.parts {
                let r = part.shape.bounds().clip();
                for y in r.y0..r.y1.max(r.y0) {
                    for x in r.x0..r.x1.max(r.x0) {
                        let k = (y * SIDE + x) as usize;
                        if part.shape.contains(x, y) && (!part.on_roof || owner[k] == o) {
                            owner[k] = o;
                            (level[k], roof[k]) = part.roof_at(x, y);
                        }
                    }
                }
            }
        }
        zeroed(&mut flags, n);
        zeroed(&mut heights, n);
        // Roughness follows global texels (see `City::origin`).
        let [ox, oy] = city.origin;
        for y in 0..SIDE {
            for x in 0..SIDE {
                let k = (y * SIDE + x) as usize;
                let o = owner[k];
                if o == 0 {
                    continue;
                }
                let l = level[k];
                let (mut other, mut lower) = (false, false);
                for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= SIDE || ny >= SIDE {
                        other = true;
                        continue;
                    }
                    let m = (ny * SIDE + nx) as usize;
                    other |= owner[m] != o;
                    lower |= level[m] < l - 0.5;
                }
                let kind = roof[k] & ROOF_KIND;
                let parapet = kind == ROOF_FLAT && (other || lower);
                flags[k] = if parapet { FLAG_PARAPET } else { 0 } | if other { FLAG_OUTLINE } else { 0 };
                let grain = hash(x as u32 + ox, y as u32 + oy, 11);
                heights[k] = if parapet {
                    l + PARAPET_M
                } else {
                    match kind {
                        ROOF_FLAT => l - ROOF_ROUGHNESS_M * grain,
                        ROOF_STRUCTURE => l - 0.5 * ROOF_ROUGHNESS_M * grain,
                        _ => l - 0.1 * ROOF_ROUGHNESS_M * grain,
                    }
                };
            }
        }
        Maps { owner, level, roof, flags, heights }
    }
}

/// Makes `v` `n` zeros (its allocation reused).
fn zeroed<T: Clone + Default>(v: &mut Vec<T>, n: usize) {
    v.clear();
    v.resize(n, T::default());
}

/// The facade map (see [`crate::facade::map`]): per building texel its style, storey
/// height and the storeys its column spans; no entry on the ground. Written into
/// `texels`, whose allocation is reused.
pub(super) fn facade_map(city: &City, maps: &Maps, mut texels: Vec<[u8; 4]>) -> Result<ColorTexture> {
    texels.clear();
    texels.reserve_exact(maps.owner.len());
    for (&o, &l) in maps.owner.iter().zip(&maps.level) {
        if o == 0 {
            texels.push(NO_FACADE);
            continue;
        }
        let b = &city.buildings[o as usize - 1];
        let levels = (l / b.storey).round().clamp(1.0, 255.0) as u8;
        texels.push(FacadeTexel::new(b.style as u32, b.storey, levels)?.encode());
    }
    ColorTexture::new(HEIGHT_SIDE, HEIGHT_SIDE, texels)
}
