//! Nodata filling: holes in the elevation grid (NaN texels) take values from their
//! neighbours, ring by ring from the hole's rim inwards.
//!
//! Each round fills every hole texel that has at least one known 8-neighbour with the
//! mean of its known neighbours; texels filled in a round count as known only from the
//! next, so a hole closes evenly from all sides (a wide gap in a DSM, water or a shadow,
//! becomes a smooth surface spanning its rim, not a streak from one side). Each texel is
//! visited a bounded number of times: the work is linear in the grid.
//!
//! A texel filled in round `d` lies `d` texels (Chebyshev distance, 8-neighbour steps)
//! from the nearest known texel, and its value depends only on the texels within `d` of
//! it. So the rounds can be bounded ([`fill_holes_within`]): a window of a larger grid
//! that holds every texel within `d` of a texel fills that texel exactly as the whole
//! grid would. This is what lets a mosaic fill its holes a block at a time, reading a
//! halo around each block ([`crate::mosaic`]).

use crate::progress::{Progress, Stage};

/// Fills the NaN texels of a `width x height` grid in place (see the module docs).
/// Returns the number filled. A grid with no known texel at all is left as it is.
pub fn fill_holes(values: &mut [f32], width: u32, height: u32, progress: &mut dyn FnMut(Progress)) -> u64 {
    fill_holes_within(values, width, height, u32::MAX, progress)
}

/// [`fill_holes`] for at most `rounds` rounds: the holes farther than `rounds` texels
/// from every known texel stay NaN. Returns the number filled.
pub fn fill_holes_within(
    values: &mut [f32],
    width: u32,
    height: u32,
    rounds: u32,
    progress: &mut dyn FnMut(Progress),
) -> u64 {
    let (w, h) = (width as usize, height as usize);
    let holes = values.iter().filter(|v| v.is_nan()).count() as u64;
    if holes == 0 || holes == values.len() as u64 {
        return 0;
    }
    let neighbours = |k: usize| {
        let (i, j) = ((k % w) as i64, (k / w) as i64);
        (-1i64..=1)
            .flat_map(move |dj| (-1i64..=1).map(move |di| (i + di, j + dj)))
            .filter(move |&(x, y)| (x, y) != (i, j) && x >= 0 && y >= 0 && x < w as i64 && y < h as i64)
            .map(move |(x, y)| y as usize * w + x as usize)
    };
    // The first front: holes next to a known texel.
    let mut front: Vec<usize> =
        (0..values.len()).filter(|&k| values[k].is_nan() && neighbours(k).any(|q| !values[q].is_nan())).collect();
    let mut queued = vec![false; 0];
    let mut filled = 0u64;
    let mut next: Vec<usize> = Vec::new();
    let mut new_values: Vec<f32> = Vec::new();
    let mut round = 0u32;
    while !front.is_empty() && round < rounds {
        round += 1;
        new_values.clear();
        for &k in &front {
            let (sum, n) = neighbours(k)
                .filter_map(|q| (!values[q].is_nan()).then_some(values[q] as f64))
                .fold((0.0, 0u32), |(s, n), v| (s + v, n + 1));
            new_values.push((sum / n.max(1) as f64) as f32);
        }
        for (&k, &v) in front.iter().zip(&new_values) {
            values[k] = v;
        }
        filled += front.len() as u64;
        progress(Progress { stage: Stage::FillHoles, done: filled, total: holes });
        // The next front: holes next to this one, each once.
        if queued.is_empty() {
            queued = vec![false; values.len()];
        }
        next.clear();
        for &k in &front {
            for q in neighbours(k) {
                if values[q].is_nan() && !queued[q] {
                    queued[q] = true;
                    next.push(q);
                }
            }
        }
        std::mem::swap(&mut front, &mut next);
    }
    filled
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::no_progress;

    #[test]
    fn a_hole_is_filled_from_its_rim_and_known_texels_are_kept() {
        // A 5x5 ramp with a 3x3 hole in the middle.
        let mut v: Vec<f32> = (0..25).map(|k| (k % 5) as f32).collect();
        for j in 1..4 {
            for i in 1..4 {
                v[j * 5 + i] = f32::NAN;
            }
        }
        let filled = fill_holes(&mut v, 5, 5, &mut no_progress);
        assert_eq!(filled, 9);
        assert!(v.iter().all(|x| x.is_finite()));
        assert_eq!(v[0], 0.0);
        assert_eq!(v[4], 4.0);
        // The centre is the mean of its ring, and the ramp's symmetry keeps it at 2.
        assert!((v[12] - 2.0).abs() < 1e-6, "{}", v[12]);
        // Rim texels lie between their known neighbours.
        assert!(v[6] > 0.0 && v[6] < 2.0, "{}", v[6]);
    }

    #[test]
    fn a_grid_of_holes_alone_is_left_alone_and_a_single_value_spreads() {
        let mut all = vec![f32::NAN; 6];
        assert_eq!(fill_holes(&mut all, 3, 2, &mut no_progress), 0);
        let mut one = vec![f32::NAN; 12];
        one[11] = 7.5;
        assert_eq!(fill_holes(&mut one, 4, 3, &mut no_progress), 11);
        assert!(one.iter().all(|&x| x == 7.5));
    }

    #[test]
    fn bounded_rounds_fill_the_near_holes_as_the_whole_fill_does() {
        // A 9x3 grid known in its west column only: round d fills column d.
        let mut all: Vec<f32> = (0..27).map(|k| if k % 9 == 0 { 3.0 + (k / 9) as f32 } else { f32::NAN }).collect();
        let mut near = all.clone();
        fill_holes(&mut all, 9, 3, &mut no_progress);
        assert_eq!(fill_holes_within(&mut near, 9, 3, 4, &mut no_progress), 12);
        for k in 0..27 {
            if k % 9 <= 4 {
                assert_eq!(near[k], all[k], "texel {k}");
            } else {
                assert!(near[k].is_nan(), "texel {k}");
            }
        }
    }
}
