//! The levels above 0: each tile made from its four children at half resolution.
//!
//! A child hands its parent a [`Quarter`]: itself halved. Where a child's valid part has
//! an odd side, its last half-texel covers one texel, not two; padding never counts.
//! - maximum heights (section 1): the largest of the texels covered, so a thin tall
//!   feature is never lost and every level is a conservative bound of the one below;
//! - mean heights (section 2): the rounded mean of the covered texels' means;
//! - colour: the rounded mean of each channel;
//! - facade map: the entry of the tallest covered texel (the first in row order on a tie).
//!
//! Everything works on the stored, quantised values, so a parent is a function of its
//! children's stored data alone: a merge of shards makes the same parents as one build.

use protrude::facade::NO_FACADE;
use protrude::tileset::TileData;

/// A child tile halved, for its parent.
pub struct Quarter {
    /// Side in height texels (the tile side's half).
    pub side: usize,
    /// Valid columns and rows of the halved child.
    pub valid: (usize, usize),
    /// Maximum heights.
    pub max: Vec<u16>,
    /// Mean heights.
    pub mean: Vec<u16>,
    /// Colour.
    pub colour: Vec<[u8; 3]>,
    /// Facade map.
    pub facade: Option<Vec<[u8; 4]>>,
}

/// Halves a tile (see the module's rules).
pub fn halve(tile: &TileData) -> Quarter {
    let side = tile.side as usize;
    let half = side / 2;
    let r = tile.colour_ratio as usize;
    let (vw, vh) = (tile.valid_width as usize, tile.valid_height as usize);
    let (hw, hh) = (vw.div_ceil(2), vh.div_ceil(2));
    let means = tile.mean_heights.as_ref().unwrap_or(&tile.heights);
    let mut max = vec![0u16; half * half];
    let mut mean = vec![0u16; half * half];
    let mut facade = tile.facade.as_ref().map(|_| vec![NO_FACADE; half * half]);
    for j in 0..hh {
        for i in 0..hw {
            let (mut best, mut best_at, mut sum, mut n) = (0u16, usize::MAX, 0u32, 0u32);
            for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (x, y) = (2 * i + di, 2 * j + dj);
                if x < vw && y < vh {
                    let k = y * side + x;
                    if best_at == usize::MAX || tile.heights[k] > best {
                        best = tile.heights[k];
                        best_at = k;
                    }
                    sum += means[k] as u32;
                    n += 1;
                }
            }
            max[j * half + i] = best;
            mean[j * half + i] = ((sum + n / 2) / n) as u16;
            if let (Some(out), Some(f)) = (facade.as_mut(), tile.facade.as_ref()) {
                out[j * half + i] = f[best_at];
            }
        }
    }
    // Colour: the valid colour part is `vw·r x vh·r`; halve it the same way.
    let (cs, ch) = (side * r, half * r);
    let (cvw, cvh) = (vw * r, vh * r);
    let mut colour = vec![[0u8; 3]; ch * ch];
    for j in 0..cvh.div_ceil(2) {
        for i in 0..cvw.div_ceil(2) {
            let (mut sum, mut n) = ([0u32; 3], 0u32);
            for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (x, y) = (2 * i + di, 2 * j + dj);
                if x < cvw && y < cvh {
                    let c = tile.colour[y * cs + x];
                    for k in 0..3 {
                        sum[k] += c[k] as u32;
                    }
                    n += 1;
                }
            }
            colour[j * ch + i] = sum.map(|s| ((s + n / 2) / n) as u8);
        }
    }
    Quarter { side: half, valid: (hw, hh), max, mean, colour, facade }
}

/// A parent tile of `level` from its children's quarters, in the order top-left,
/// top-right, bottom-left, bottom-right (`None` where a child lies outside the area).
/// `valid` is the parent's valid part.
pub fn assemble(
    level: u8,
    side: u32,
    colour_ratio: u32,
    valid: (u32, u32),
    has_facade: bool,
    quarters: [Option<Quarter>; 4],
) -> TileData {
    let s = side as usize;
    let h = s / 2;
    let r = colour_ratio as usize;
    let (cs, ch) = (s * r, h * r);
    let mut tile = TileData {
        level,
        side,
        colour_ratio,
        valid_width: valid.0,
        valid_height: valid.1,
        heights: vec![0; s * s],
        mean_heights: Some(vec![0; s * s]),
        colour: vec![[0; 3]; cs * cs],
        facade: has_facade.then(|| vec![NO_FACADE; s * s]),
    };
    for (q, quarter) in quarters.iter().enumerate() {
        let Some(quarter) = quarter else { continue };
        let (ox, oy) = ((q % 2) * h, (q / 2) * h);
        let mean = tile.mean_heights.as_mut().expect("set above");
        for j in 0..h {
            let dst = (oy + j) * s + ox;
            tile.heights[dst..dst + h].copy_from_slice(&quarter.max[j * h..(j + 1) * h]);
            mean[dst..dst + h].copy_from_slice(&quarter.mean[j * h..(j + 1) * h]);
            if let (Some(out), Some(f)) = (tile.facade.as_mut(), quarter.facade.as_ref()) {
                out[dst..dst + h].copy_from_slice(&f[j * h..(j + 1) * h]);
            }
        }
        let (cox, coy) = ((q % 2) * ch, (q / 2) * ch);
        for j in 0..ch {
            let dst = (coy + j) * cs + cox;
            tile.colour[dst..dst + ch].copy_from_slice(&quarter.colour[j * ch..(j + 1) * ch]);
        }
    }
    tile
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tile(side: u32, valid: (u32, u32), heights: impl Fn(usize, usize) -> u16) -> TileData {
        let s = side as usize;
        TileData {
            level: 0,
            side,
            colour_ratio: 1,
            valid_width: valid.0,
            valid_height: valid.1,
            heights: (0..s * s).map(|k| heights(k % s, k / s)).collect(),
            mean_heights: None,
            colour: (0..s * s).map(|k| [(k % s) as u8 * 10, 0, 255]).collect(),
            facade: Some((0..s * s).map(|k| [(k % s) as u8, 1, 0, 255]).collect()),
        }
    }

    #[test]
    fn halving_keeps_the_tallest_and_averages_the_rest() {
        // A thin pole of one texel in a flat 16² tile.
        let t = tile(16, (16, 16), |x, y| if (x, y) == (5, 7) { 60000 } else { 100 });
        let q = halve(&t);
        assert_eq!(q.max[3 * 8 + 2], 60000, "the pole survives as a maximum");
        assert_eq!(q.mean[3 * 8 + 2], ((60000 + 300 + 2) / 4) as u16);
        assert_eq!(q.facade.as_ref().unwrap()[3 * 8 + 2][0], 5, "the pole's facade entry");
        assert_eq!(q.colour[0], [5, 0, 255], "mean of 0 and 10, rounded half up");
    }

    #[test]
    fn padding_never_counts() {
        // Valid part 5x3: the last half-texel column covers column 4 alone.
        let t = tile(8, (5, 3), |x, _| if x >= 5 { 65535 } else { x as u16 });
        let q = halve(&t);
        assert_eq!(q.valid, (3, 2));
        assert_eq!(q.max[2], 4);
        assert_eq!(q.mean[2], 4);
        assert_eq!(q.max[3], 0, "outside the valid part stays zero");
    }
}
