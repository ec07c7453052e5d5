//! Rasterising: the grid over the buildings, scanline polygon fill, street strokes, and
//! the three images (heightmap, colour texture, facade map).
//!
//! Every image has one texel per `resolution` metres and the same size; texel `(i, j)`
//! covers `[i, i+1) x [j, j+1)` in grid units, row 0 along the north edge, as the core
//! crate's scene conventions ask. A polygon covers the texels whose **centre** lies
//! inside it by the even-odd rule over all its rings (so holes are holes, and a
//! self-intersecting footprint fills its odd-covered parts). Where footprints overlap, the
//! taller building owns the texel: its height, roof colour and facade; a `building:part`
//! replaces its own building's outline whatever their heights (see [`crate::features`]).

use crate::features::{AreaKind, Building, Features};
use crate::palette::{roof_color, FOREST, GREEN, GROUND, PAVEMENT, WATER};
use crate::progress::{Progress, Stage};
use glam::DVec2;
use protrude::facade::{FacadeTexel, FACADE_STYLES, NO_FACADE};
use protrude::random::mix64;
use std::collections::HashMap;

/// A grid of square texels over a rectangle of the projected plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Texels east-west.
    pub width: u32,
    /// Texels north-south.
    pub height: u32,
    /// Metres per texel.
    pub resolution: f64,
    /// The grid's south-west corner, projected metres.
    pub min: DVec2,
}

impl Grid {
    /// The north-east corner.
    pub fn max(&self) -> DVec2 {
        self.min + DVec2::new(self.width as f64, self.height as f64) * self.resolution
    }

    /// The centre.
    pub fn centre(&self) -> DVec2 {
        0.5 * (self.min + self.max())
    }

    /// A projected point in grid units: x east from the west edge, y south from the north
    /// edge, one unit per texel.
    pub fn to_grid(&self, p: DVec2) -> DVec2 {
        DVec2::new((p.x - self.min.x) / self.resolution, (self.max().y - p.y) / self.resolution)
    }

    fn texels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// Calls `f` with the index of every texel whose centre lies inside the rings (given in
/// projected metres) by the even-odd rule.
pub fn fill_rings(grid: &Grid, rings: &[Vec<DVec2>], mut f: impl FnMut(usize)) {
    // Edges in grid units, as (top, bottom) with top.y < bottom.y; horizontal ones never
    // cross a scanline.
    let mut edges: Vec<(DVec2, DVec2)> = Vec::new();
    for ring in rings {
        for k in 0..ring.len() {
            let (a, b) = (grid.to_grid(ring[k]), grid.to_grid(ring[(k + 1) % ring.len()]));
            if a.y != b.y {
                edges.push(if a.y < b.y { (a, b) } else { (b, a) });
            }
        }
    }
    if edges.is_empty() {
        return;
    }
    edges.sort_by(|a, b| a.0.y.total_cmp(&b.0.y));
    let y_min = edges[0].0.y;
    let y_max = edges.iter().map(|e| e.1.y).fold(f64::MIN, f64::max);
    let (w, h) = (grid.width as i64, grid.height as i64);
    let row_start = ((y_min - 0.5).ceil() as i64).clamp(0, h);
    let row_end = ((y_max - 0.5).ceil() as i64).clamp(0, h);
    let (mut next, mut active, mut xs) = (0usize, Vec::<usize>::new(), Vec::<f64>::new());
    for j in row_start..row_end {
        let yc = j as f64 + 0.5;
        while next < edges.len() && edges[next].0.y <= yc {
            active.push(next);
            next += 1;
        }
        active.retain(|&e| edges[e].1.y > yc);
        xs.clear();
        for &e in &active {
            let (a, b) = edges[e];
            xs.push(a.x + (yc - a.y) * (b.x - a.x) / (b.y - a.y));
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let i0 = ((pair[0] - 0.5).ceil() as i64).clamp(0, w);
            let i1 = ((pair[1] - 0.5).ceil() as i64).clamp(0, w);
            let row = j as usize * w as usize;
            (i0..i1).for_each(|i| f(row + i as usize));
        }
    }
}

/// Calls `f` with the index of every texel whose centre lies within `width_m / 2` of the
/// polyline (at least half a texel, so thin paths do not vanish). Texels may repeat.
pub fn stroke_line(grid: &Grid, line: &[DVec2], width_m: f64, mut f: impl FnMut(usize)) {
    let half = (0.5 * width_m / grid.resolution).max(0.5);
    let (w, h) = (grid.width as i64, grid.height as i64);
    for seg in line.windows(2) {
        let (a, b) = (grid.to_grid(seg[0]), grid.to_grid(seg[1]));
        let lo = a.min(b) - DVec2::splat(half + 0.5);
        let hi = a.max(b) + DVec2::splat(half + 0.5);
        let (i0, i1) = ((lo.x.floor() as i64).max(0), (hi.x.ceil() as i64).min(w));
        let (j0, j1) = ((lo.y.floor() as i64).max(0), (hi.y.ceil() as i64).min(h));
        let d = b - a;
        let len2 = d.length_squared();
        for j in j0..j1 {
            for i in i0..i1 {
                let c = DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
                let t = if len2 > 0.0 { ((c - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
                if (a + d * t - c).length_squared() <= half * half {
                    f(j as usize * w as usize + i as usize);
                }
            }
        }
    }
}

/// The three images, row-major, grid-sized.
#[derive(Clone, Debug)]
pub struct Rasters {
    /// Building top heights in metres (0 on the ground).
    pub heights_m: Vec<f32>,
    /// Colour texture, RGBA8.
    pub texture: Vec<[u8; 4]>,
    /// Facade map, encoded as [`protrude::facade::map`] describes.
    pub facade: Vec<[u8; 4]>,
}

/// Draws the features into the grid. `storey_dm` gives each building's facade storey
/// height (see [`crate::height::BuildingHeight::storey_dm`]).
pub fn rasterise(
    grid: &Grid,
    features: &Features,
    storey_dm: impl Fn(&Building) -> u8,
    progress: &mut dyn FnMut(Progress),
) -> Rasters {
    let n = grid.texels();
    let mut color: Vec<[u8; 3]> = vec![GROUND; n];
    for area in &features.areas {
        let c = match area.kind {
            AreaKind::Green => GREEN,
            AreaKind::Forest => FOREST,
            AreaKind::Water => WATER,
            AreaKind::Pavement => PAVEMENT,
        };
        fill_rings(grid, &area.rings, |k| color[k] = c);
    }
    for street in &features.streets {
        stroke_line(grid, &street.line, street.class.width_m, |k| color[k] = street.class.color);
    }

    let buildings = &features.buildings;
    let total = buildings.len() as u64;
    let mut done = 0u64;
    let mut tick = |progress: &mut dyn FnMut(Progress)| {
        done += 1;
        if done.is_multiple_of(64) || done == total {
            progress(Progress { stage: Stage::Rasterise, done, total });
        }
    };
    // Outlines first, the taller one winning where they overlap. `owner` holds the
    // index + 1 of the building or part that sets each texel (0: ground).
    let mut heights = vec![0.0f32; n];
    let mut owner = vec![0u32; n];
    for (index, b) in buildings.iter().enumerate().filter(|(_, b)| !b.part) {
        let top = b.height.top as f32;
        fill_rings(grid, &b.rings, |k| {
            if top > heights[k] {
                heights[k] = top;
                owner[k] = index as u32 + 1;
            }
        });
        tick(progress);
    }
    // Each part's host: the outline under most of its texels.
    let mut host: Vec<u32> = vec![0; buildings.len()];
    for (index, b) in buildings.iter().enumerate().filter(|(_, b)| b.part) {
        let mut votes: HashMap<u32, usize> = HashMap::new();
        fill_rings(grid, &b.rings, |k| *votes.entry(owner[k]).or_default() += usize::from(owner[k] != 0));
        host[index] = votes
            .into_iter()
            .filter(|&(_, v)| v > 0)
            .max_by_key(|&(o, v)| (v, std::cmp::Reverse(o)))
            .map_or(0, |(o, _)| o);
    }
    // Then the parts: over their own host's outline whatever its height, elsewhere the
    // taller wins.
    for (index, b) in buildings.iter().enumerate().filter(|(_, b)| b.part) {
        let top = b.height.top as f32;
        let h = host[index];
        fill_rings(grid, &b.rings, |k| {
            if (h != 0 && owner[k] == h) || top > heights[k] {
                heights[k] = top;
                owner[k] = index as u32 + 1;
            }
        });
        tick(progress);
    }

    // A part shows its host's roof colour and facade style, with its own storeys.
    let look_of = |o: u32| if host[o as usize - 1] != 0 { host[o as usize - 1] } else { o };
    let roofs: Vec<[u8; 3]> = buildings.iter().map(|b| roof_color(mix64(b.id.key()))).collect();
    // Each building's or part's facade texel: its look's style, its own storeys.
    let styles: Vec<u32> = buildings.iter().map(|b| facade_style(mix64(b.id.key()))).collect();
    let facades: Vec<[u8; 4]> = (1..=buildings.len() as u32)
        .map(|o| {
            let b = &buildings[o as usize - 1];
            let levels = b.height.levels.map_or(0, |l| l.round().clamp(0.0, 255.0) as u8);
            // At least a decimetre, the least the encoding holds.
            let storey = f32::from(storey_dm(b).max(1)) / 10.0;
            let style = styles[look_of(o) as usize - 1];
            FacadeTexel::new(style, storey, levels)
                .expect("styles of 1..=FACADE_STYLES, storeys of 0.1..=25.5 m")
                .encode()
        })
        .collect();
    let (w, hgt) = (grid.width as usize, grid.height as usize);
    let mut texture = vec![[0u8; 4]; n];
    let mut facade = vec![NO_FACADE; n];
    let look: Vec<u32> = owner.iter().map(|&o| if o == 0 { 0 } else { look_of(o) }).collect();
    for j in 0..hgt {
        for i in 0..w {
            let k = j * w + i;
            let o = owner[k];
            let c = if o == 0 {
                color[k]
            } else {
                let l = look[k];
                facade[k] = facades[o as usize - 1];
                let roof = roofs[l as usize - 1];
                // The roof's outline: where the building (or the roof height) changes.
                let differs = |q: usize| look[q] != l || (heights[q] - heights[k]).abs() > 0.5;
                let edge = i == 0
                    || j == 0
                    || i + 1 == w
                    || j + 1 == hgt
                    || differs(k - 1)
                    || differs(k + 1)
                    || differs(k - w)
                    || differs(k + w);
                if edge {
                    roof.map(|v| (v as u16 * 3 / 5) as u8)
                } else {
                    roof
                }
            };
            texture[k] = [c[0], c[1], c[2], 255];
        }
    }
    Rasters { heights_m: heights, texture, facade }
}

/// A building's facade style from its hash: any of the atlas's styles.
fn facade_style(h: u64) -> u32 {
    1 + ((h >> 8) % FACADE_STYLES as u64) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(w: u32, h: u32) -> Grid {
        Grid { width: w, height: h, resolution: 1.0, min: DVec2::ZERO }
    }

    fn covered(g: &Grid, rings: &[Vec<DVec2>]) -> Vec<bool> {
        let mut out = vec![false; g.texels()];
        fill_rings(g, rings, |k| out[k] = !out[k]);
        out
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<DVec2> {
        vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
    }

    #[test]
    fn a_square_covers_the_texels_whose_centres_it_holds() {
        let g = grid(10, 10);
        let c = covered(&g, &[square(2.0, 3.0, 6.0, 5.0)]);
        assert_eq!(c.iter().filter(|&&v| v).count(), 8);
        // Row 0 is the north edge: y = 3..5 (north of the south edge y=0) is rows 5 and 6.
        for j in 0..10 {
            for i in 0..10 {
                let inside = (2..6).contains(&i) && (5..7).contains(&j);
                assert_eq!(c[j * 10 + i], inside, "texel {i},{j}");
            }
        }
    }

    #[test]
    fn holes_are_left_open_and_each_texel_is_visited_once() {
        let g = grid(12, 12);
        let c = covered(&g, &[square(1.0, 1.0, 11.0, 11.0), square(4.0, 4.0, 8.0, 8.0)]);
        assert_eq!(c.iter().filter(|&&v| v).count(), 100 - 16);
        assert!(!c[6 * 12 + 6]);
    }

    #[test]
    fn clipped_at_the_grid_edge() {
        let g = grid(4, 4);
        let c = covered(&g, &[square(-5.0, -5.0, 2.0, 9.0)]);
        assert_eq!(c.iter().filter(|&&v| v).count(), 8);
    }

    #[test]
    fn strokes_have_their_width() {
        let g = grid(20, 20);
        let mut hit = vec![false; g.texels()];
        stroke_line(&g, &[DVec2::new(2.0, 10.0), DVec2::new(18.0, 10.0)], 4.0, |k| hit[k] = true);
        let column: Vec<bool> = (0..20).map(|j| hit[j * 20 + 10]).collect();
        assert_eq!(column.iter().filter(|&&v| v).count(), 4);
    }
}
