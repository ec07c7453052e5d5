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
//!
//! A [`CityRasteriser`] indexes the features by place once and then draws any window of
//! the grid on its own: the whole grid for a scene, one tile at a time for a tileset
//! ([`crate::region`]), with the same texels either way, since every coverage test is
//! made in the whole grid's coordinates and a window reads the one-texel halo its roof
//! outlines need.

use crate::error::Result;
use crate::features::AreaKind;
use crate::palette::{roof_color, FOREST, GREEN, GROUND, PAVEMENT, WATER};
use crate::progress::{Progress, Stage};
use crate::scratch::{scratch_error, Scratch};
use crate::store::{Kind, Store, StoreReader, Stored, StoredBuilding};
use glam::DVec2;
use protrude::facade::{FacadeTexel, FACADE_STYLES, NO_FACADE};
use protrude::random::mix64;
use protrude::region::BlockRect;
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

    /// The whole grid as a window.
    pub fn whole(&self) -> BlockRect {
        BlockRect { x: 0, y: 0, width: self.width, height: self.height }
    }
}

/// Calls `f` with the index in `window` (row-major, window-sized) of every texel of the
/// window whose centre lies inside the rings (given in projected metres) by the even-odd
/// rule. Every test is made in the whole grid's coordinates, so a texel is covered or not
/// whatever window it is drawn in.
pub fn fill_rings(grid: &Grid, window: BlockRect, rings: &[Vec<DVec2>], mut f: impl FnMut(usize)) {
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
    let (x0, x1) = (window.x as i64, (window.x + window.width) as i64);
    let (y0, y1) = (window.y as i64, (window.y + window.height) as i64);
    let row_start = ((y_min - 0.5).ceil() as i64).clamp(y0, y1);
    let row_end = ((y_max - 0.5).ceil() as i64).clamp(y0, y1);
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
        let row = (j - y0) as usize * window.width as usize;
        for pair in xs.chunks_exact(2) {
            let i0 = ((pair[0] - 0.5).ceil() as i64).clamp(x0, x1);
            let i1 = ((pair[1] - 0.5).ceil() as i64).clamp(x0, x1);
            (i0..i1).for_each(|i| f(row + (i - x0) as usize));
        }
    }
}

/// A stroke's half width in texels: at least half a texel, so thin paths do not vanish.
pub(crate) fn stroke_half_width(grid: &Grid, width_m: f64) -> f64 {
    (0.5 * width_m / grid.resolution).max(0.5)
}

/// Calls `f` with the index in `window` of every texel of the window whose centre lies
/// within `width_m / 2` of the polyline (at least half a texel). Texels may repeat.
pub fn stroke_line(grid: &Grid, window: BlockRect, line: &[DVec2], width_m: f64, mut f: impl FnMut(usize)) {
    let half = stroke_half_width(grid, width_m);
    let (x0, x1) = (window.x as i64, (window.x + window.width) as i64);
    let (y0, y1) = (window.y as i64, (window.y + window.height) as i64);
    for seg in line.windows(2) {
        let (a, b) = (grid.to_grid(seg[0]), grid.to_grid(seg[1]));
        let lo = a.min(b) - DVec2::splat(half + 0.5);
        let hi = a.max(b) + DVec2::splat(half + 0.5);
        let (i0, i1) = ((lo.x.floor() as i64).max(x0), (hi.x.ceil() as i64).min(x1));
        let (j0, j1) = ((lo.y.floor() as i64).max(y0), (hi.y.ceil() as i64).min(y1));
        let d = b - a;
        let len2 = d.length_squared();
        for j in j0..j1 {
            for i in i0..i1 {
                let c = DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
                let t = if len2 > 0.0 { ((c - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
                if (a + d * t - c).length_squared() <= half * half {
                    f((j - y0) as usize * window.width as usize + (i - x0) as usize);
                }
            }
        }
    }
}

/// The three images of a window, row-major, window-sized.
#[derive(Clone, Debug)]
pub struct Rasters {
    /// Building top heights in metres (0 on the ground).
    pub heights_m: Vec<f32>,
    /// Colour texture, RGBA8.
    pub texture: Vec<[u8; 4]>,
    /// Facade map, encoded as [`protrude::facade::map`] describes.
    pub facade: Vec<[u8; 4]>,
}

/// The grid's texels a set of points can reach, grown by `margin` texels: a conservative
/// box, clipped to the grid; `None` when it misses the grid.
pub(crate) fn texel_box<'a>(grid: &Grid, points: impl Iterator<Item = &'a DVec2>, margin: f64) -> Option<BlockRect> {
    let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
    for p in points {
        let g = grid.to_grid(*p);
        lo = lo.min(g);
        hi = hi.max(g);
    }
    if lo.x > hi.x {
        return None;
    }
    let x0 = (lo.x - margin).floor().max(0.0);
    let y0 = (lo.y - margin).floor().max(0.0);
    let x1 = (hi.x + margin).ceil().min(grid.width as f64);
    let y1 = (hi.y + margin).ceil().min(grid.height as f64);
    (x1 > x0 && y1 > y0).then_some(BlockRect {
        x: x0 as u32,
        y: y0 as u32,
        width: (x1 - x0) as u32,
        height: (y1 - y0) as u32,
    })
}

/// The city's features indexed by place on disk ([`crate::store`]), and what every
/// building looks like: all that drawing a window needs besides the window. Built once
/// ([`CityRasteriser::new`]); then any window is drawn on its own
/// ([`CityRasteriser::draw`]), from any thread, and its texels equal those of the whole
/// grid drawn at once. Memory holds, per building, its look, roof colour and facade
/// texel (11 bytes); the rest is read a window at a time.
#[derive(Debug)]
pub struct CityRasteriser {
    grid: Grid,
    store: Store,
    /// Per building, the index + 1 of the building whose roof colour and facade style it
    /// shows: its host for a part inside a building (the outline under most of its
    /// texels), itself otherwise.
    looks: Vec<u32>,
    /// Per building, its roof colour.
    roofs: Vec<[u8; 3]>,
    /// Per building, its facade texel: its look's style, its own storeys.
    facades: Vec<[u8; 4]>,
    /// Owns the store's files (removed with it); dropped after the store.
    _scratch: Scratch,
}

impl CityRasteriser {
    /// Finds each building's look over the indexed `store` (a part's host by its texels),
    /// whose files lie in `scratch`.
    pub fn new(grid: Grid, store: Store, scratch: Scratch) -> Result<CityRasteriser> {
        let n = store.buildings() as usize;
        let mut city = CityRasteriser {
            grid,
            store,
            looks: Vec::with_capacity(n),
            roofs: Vec::with_capacity(n),
            facades: Vec::with_capacity(n),
            _scratch: scratch,
        };
        let mut styles: Vec<u32> = Vec::with_capacity(n);
        let mut own: Vec<(u8, u8)> = Vec::with_capacity(n);
        let mut reader = city.store.reader();
        let mut looks = Vec::with_capacity(n);
        city.store.each_building(&mut |b| {
            let host = if b.part {
                host(&grid, &mut reader, &b).map_err(|e| scratch_error(reader.path(Kind::Building), e))?
            } else {
                0
            };
            looks.push(if host != 0 { host } else { b.index + 1 });
            city.roofs.push(roof_color(mix64(b.id_key)));
            styles.push(facade_style(mix64(b.id_key)));
            own.push((b.levels, b.storey_dm));
            Ok(())
        })?;
        drop(reader);
        city.looks = looks;
        city.facades = own
            .iter()
            .zip(&city.looks)
            .map(|(&(levels, storey_dm), &look)| {
                // At least a decimetre, the least the encoding holds.
                let storey = f32::from(storey_dm.max(1)) / 10.0;
                FacadeTexel::new(styles[look as usize - 1], storey, levels)
                    .expect("styles of 1..=FACADE_STYLES, storeys of 0.1..=25.5 m")
                    .encode()
            })
            .collect();
        Ok(city)
    }

    /// The grid drawn.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Draws the texels of `window` (which lies in the grid). `progress` hears of the
    /// buildings drawn. Fails only when a scratch file cannot be read.
    pub fn draw(&self, window: BlockRect, progress: &mut dyn FnMut(Progress)) -> Result<Rasters> {
        let mut reader = self.store.reader();
        self.draw_with(&mut reader, window, progress).map_err(|(kind, e)| scratch_error(reader.path(kind), e))
    }

    fn draw_with(
        &self,
        reader: &mut StoreReader,
        window: BlockRect,
        progress: &mut dyn FnMut(Progress),
    ) -> std::result::Result<Rasters, (Kind, std::io::Error)> {
        let grid = &self.grid;
        // One texel more on every side (inside the grid): a roof's outline looks at its
        // neighbours.
        let ex = window.x.saturating_sub(1);
        let ey = window.y.saturating_sub(1);
        let halo = BlockRect {
            x: ex,
            y: ey,
            width: (window.x + window.width + 1).min(grid.width) - ex,
            height: (window.y + window.height + 1).min(grid.height) - ey,
        };
        let mut color: Vec<[u8; 3]> = vec![GROUND; halo.texels()];
        for area in reader.areas(halo).map_err(|e| (Kind::Area, e))? {
            let c = match area.kind {
                AreaKind::Green => GREEN,
                AreaKind::Forest => FOREST,
                AreaKind::Water => WATER,
                AreaKind::Pavement => PAVEMENT,
            };
            fill_rings(grid, halo, &area.rings, |t| color[t] = c);
        }
        for street in reader.streets(halo).map_err(|e| (Kind::Street, e))? {
            stroke_line(grid, halo, &street.line, street.width_m, |t| color[t] = street.color);
        }

        let buildings = reader.buildings(halo).map_err(|e| (Kind::Building, e))?;
        let total = self.store.buildings() as u64;
        let mut done = 0u64;
        let mut tick = |progress: &mut dyn FnMut(Progress)| {
            done += 1;
            if done.is_multiple_of(64) || done == total {
                progress(Progress { stage: Stage::Rasterise, done, total });
            }
        };
        // Outlines first, the taller one winning where they overlap. `owner` holds the
        // index + 1 of the building or part that sets each texel (0: ground).
        let (mut heights, mut owner) = outlines(grid, halo, &buildings, || tick(progress));
        // Then the parts: over their own host's outline whatever its height, elsewhere the
        // taller wins.
        for b in buildings.iter().filter(|b| b.part) {
            let k = b.index as usize;
            let top = b.top;
            let host = self.looks[k];
            let own = host == k as u32 + 1;
            fill_rings(grid, halo, &b.rings, |t| {
                if (!own && owner[t] == host) || top > heights[t] {
                    heights[t] = top;
                    owner[t] = k as u32 + 1;
                }
            });
            tick(progress);
        }

        // A part shows its host's roof colour and facade style, with its own storeys.
        let look: Vec<u32> = owner.iter().map(|&o| if o == 0 { 0 } else { self.looks[o as usize - 1] }).collect();
        let hw = halo.width as usize;
        let mut texture = Vec::with_capacity(window.texels());
        let mut facade = Vec::with_capacity(window.texels());
        let mut heights_m = Vec::with_capacity(window.texels());
        for j in window.y..window.y + window.height {
            for i in window.x..window.x + window.width {
                let k = (j - halo.y) as usize * hw + (i - halo.x) as usize;
                let o = owner[k];
                heights_m.push(heights[k]);
                let c = if o == 0 {
                    facade.push(NO_FACADE);
                    color[k]
                } else {
                    let l = look[k];
                    facade.push(self.facades[o as usize - 1]);
                    let roof = self.roofs[l as usize - 1];
                    // The roof's outline: where the building (or the roof height) changes.
                    let differs = |q: usize| look[q] != l || (heights[q] - heights[k]).abs() > 0.5;
                    let edge = i == 0
                        || j == 0
                        || i + 1 == grid.width
                        || j + 1 == grid.height
                        || differs(k - 1)
                        || differs(k + 1)
                        || differs(k - hw)
                        || differs(k + hw);
                    if edge {
                        roof.map(|v| (v as u16 * 3 / 5) as u8)
                    } else {
                        roof
                    }
                };
                texture.push([c[0], c[1], c[2], 255]);
            }
        }
        Ok(Rasters { heights_m, texture, facade })
    }
}

/// The building outlines (not parts) among `buildings` over `window`, the taller one
/// winning where they overlap: per texel its height in metres and the index + 1 of its
/// building (0: ground). `tick` is called once per outline drawn.
fn outlines(
    grid: &Grid,
    window: BlockRect,
    buildings: &[StoredBuilding],
    mut tick: impl FnMut(),
) -> (Vec<f32>, Vec<u32>) {
    let n = window.texels();
    let (mut heights, mut owner) = (vec![0.0f32; n], vec![0u32; n]);
    for b in buildings.iter().filter(|b| !b.part) {
        let top = b.top;
        fill_rings(grid, window, &b.rings, |t| {
            if top > heights[t] {
                heights[t] = top;
                owner[t] = b.index + 1;
            }
        });
        tick();
    }
    (heights, owner)
}

/// A part's host: the index + 1 of the building outline under most of its texels (0:
/// none), the lower index winning a tie of votes.
fn host(grid: &Grid, reader: &mut StoreReader, part: &StoredBuilding) -> std::io::Result<u32> {
    let Some(window) = texel_box(grid, part.rings.iter().flatten(), 1.0) else { return Ok(0) };
    let (_, owner) = outlines(grid, window, &reader.buildings(window)?, || {});
    let mut votes: HashMap<u32, usize> = HashMap::new();
    fill_rings(grid, window, &part.rings, |k| *votes.entry(owner[k]).or_default() += usize::from(owner[k] != 0));
    Ok(votes.into_iter().filter(|&(_, v)| v > 0).max_by_key(|&(o, v)| (v, std::cmp::Reverse(o))).map_or(0, |(o, _)| o))
}

/// The texels a stored feature can reach ([`texel_box`]): a building's or an area's
/// rings grown by a texel, a street's line by its half width and a texel.
pub fn feature_box(grid: &Grid, feature: &Stored) -> Option<BlockRect> {
    match feature {
        Stored::Building(b) => texel_box(grid, b.rings.iter().flatten(), 1.0),
        Stored::Area(a) => texel_box(grid, a.rings.iter().flatten(), 1.0),
        Stored::Street(s) => texel_box(grid, s.line.iter(), stroke_half_width(grid, s.width_m) + 1.0),
    }
}

/// A building's facade style from its hash: any of the atlas's styles.
fn facade_style(h: u64) -> u32 {
    1 + ((h >> 8) % FACADE_STYLES as u64) as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scratch::Scratch;
    use crate::store::{StoreWriter, StoredArea, StoredStreet};
    use protrude::random::Rng;

    fn grid(w: u32, h: u32) -> Grid {
        Grid { width: w, height: h, resolution: 1.0, min: DVec2::ZERO }
    }

    fn covered(g: &Grid, rings: &[Vec<DVec2>]) -> Vec<bool> {
        let mut out = vec![false; g.whole().texels()];
        fill_rings(g, g.whole(), rings, |k| out[k] = !out[k]);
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
        let mut hit = vec![false; g.whole().texels()];
        stroke_line(&g, g.whole(), &[DVec2::new(2.0, 10.0), DVec2::new(18.0, 10.0)], 4.0, |k| hit[k] = true);
        let column: Vec<bool> = (0..20).map(|j| hit[j * 20 + 10]).collect();
        assert_eq!(column.iter().filter(|&&v| v).count(), 4);
    }

    fn rect(rng: &mut Rng, grid: &Grid) -> Vec<DVec2> {
        let (w, h) = (f64::from(grid.width), f64::from(grid.height));
        // Mostly small, some across many bins, some partly or wholly off the grid.
        let size = if rng.chance(0.1) { f64::from(rng.range(100.0, 900.0)) } else { f64::from(rng.range(0.2, 30.0)) };
        let x = f64::from(rng.range(-50.0, 50.0 + w as f32));
        let y = f64::from(rng.range(-50.0, 50.0 + h as f32));
        let (dx, dy) = (size, size * f64::from(rng.range(0.3, 2.0)));
        vec![DVec2::new(x, y), DVec2::new(x + dx, y), DVec2::new(x + dx, y + dy), DVec2::new(x, y + dy)]
    }

    #[test]
    fn random_windows_find_the_features_whose_boxes_meet_them_in_drawing_order() {
        for seed in 1..=5u64 {
            let mut rng = Rng::new(seed);
            let grid = Grid {
                width: rng.int(1, 1500) as u32,
                height: rng.int(1, 1500) as u32,
                resolution: 1.0,
                min: DVec2::ZERO,
            };
            let scratch = Scratch::new().unwrap();
            let mut writer = StoreWriter::new(&scratch).unwrap();
            let mut buildings = Vec::new();
            for k in 0..rng.int(0, 300) {
                let mut rings = vec![rect(&mut rng, &grid)];
                if rng.chance(0.2) {
                    rings.push(rect(&mut rng, &grid));
                }
                let b = StoredBuilding {
                    index: k as u32,
                    id_key: rng.next_u64(),
                    top: rng.range(0.0, 90.0),
                    part: rng.chance(0.3),
                    levels: rng.int(0, 255) as u8,
                    storey_dm: rng.int(1, 255) as u8,
                    rings,
                };
                writer.push_building(b.clone()).unwrap();
                buildings.push(b);
            }
            let class = crate::features::StreetClass { width_m: 7.0, color: [1, 2, 3], rank: 4 };
            let mut streets = Vec::new();
            let mut areas = Vec::new();
            for k in 0..rng.int(0, 100) {
                let key = order_key(rng.int(0, 9) as u64, k as u64);
                let line = rect(&mut rng, &grid)[..rng.int(1, 4) as usize].to_vec();
                writer
                    .push_street(key, StoredStreet { width_m: class.width_m, color: class.color, line: line.clone() })
                    .unwrap();
                streets.push((key, line));
                let key = order_key(rng.int(0, 2) as u64, k as u64);
                let rings = vec![rect(&mut rng, &grid)];
                writer.push_area(key, StoredArea { kind: AreaKind::Water, rings: rings.clone() }).unwrap();
                areas.push((key, rings));
            }
            let store = writer.finish(grid.width, grid.height, &|f| feature_box(&grid, f)).unwrap();
            let mut reader = store.reader();
            for _ in 0..40 {
                let width = rng.int(1, grid.width as i32) as u32;
                let height = rng.int(1, grid.height as i32) as u32;
                let x = rng.int(0, (grid.width - width) as i32) as u32;
                let y = rng.int(0, (grid.height - height) as i32) as u32;
                let window = BlockRect { x, y, width, height };
                let meets = |b: Option<BlockRect>| {
                    b.is_some_and(|b| b.x < x + width && x < b.x + b.width && b.y < y + height && y < b.y + b.height)
                };
                let want: Vec<&StoredBuilding> =
                    buildings.iter().filter(|b| meets(texel_box(&grid, b.rings.iter().flatten(), 1.0))).collect();
                let got = reader.buildings(window).unwrap();
                assert_eq!(got.iter().collect::<Vec<_>>(), want, "seed {seed}, {window:?}");
                let half = stroke_half_width(&grid, class.width_m) + 1.0;
                let mut want: Vec<&(u64, Vec<DVec2>)> =
                    streets.iter().filter(|s| meets(texel_box(&grid, s.1.iter(), half))).collect();
                want.sort_by_key(|s| s.0);
                let got: Vec<Vec<DVec2>> = reader.streets(window).unwrap().into_iter().map(|s| s.line).collect();
                assert_eq!(got, want.iter().map(|s| s.1.clone()).collect::<Vec<_>>(), "seed {seed}, {window:?}");
                let mut want: Vec<&(u64, Vec<Vec<DVec2>>)> =
                    areas.iter().filter(|a| meets(texel_box(&grid, a.1.iter().flatten(), 1.0))).collect();
                want.sort_by_key(|a| a.0);
                let got: Vec<Vec<Vec<DVec2>>> = reader.areas(window).unwrap().into_iter().map(|a| a.rings).collect();
                assert_eq!(got, want.iter().map(|a| a.1.clone()).collect::<Vec<_>>(), "seed {seed}, {window:?}");
            }
        }
    }

    /// A drawing-order key as the importer makes them.
    fn order_key(rank: u64, seq: u64) -> u64 {
        (rank << 40) | seq
    }
}
