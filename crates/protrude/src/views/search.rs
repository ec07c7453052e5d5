//! Searching a heightmap for places to stand: streets and courtyards.
//!
//! Everything here is in heightmap grid units (texel `(i, j)` is the unit square
//! `[i, i+1] x [j, j+1]`, `j` running south); a texel of height 0 is ground, any other
//! is a building. The searches are linear sweeps over the grid, deterministic, with
//! ties going to the first candidate in row-major order.

use crate::scene::Heightfield;
use glam::Vec2;

/// A ray that meets no building within its cap.
const MISS: u16 = u16::MAX;

/// The eight compass directions in grid steps: east, north, west, south, then the
/// diagonals (north is `-j`).
const COMPASS: [(i32, i32); 8] = [(1, 0), (0, -1), (-1, 0), (0, 1), (1, -1), (-1, -1), (-1, 1), (1, 1)];

/// The fewest texels with buildings on both sides that make a street.
const MIN_STREET_TEXELS: u32 = 8;

/// A place in a street.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Street {
    /// Where to stand, grid units.
    pub at: Vec2,
    /// Which way the street runs from there (a unit grid step).
    pub dir: Vec2,
    /// How far it runs that way, texels.
    pub ahead: f32,
}

/// A place in a courtyard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Courtyard {
    /// Where to stand, grid units.
    pub at: Vec2,
    /// Which way the wall to look at lies (a unit grid step along an axis).
    pub dir: Vec2,
    /// How far that wall is, texels.
    pub wall: f32,
}

/// The heightmap as ground and buildings.
pub(super) struct Grid<'a> {
    values: &'a [f32],
    w: usize,
    h: usize,
}

impl<'a> Grid<'a> {
    pub fn new(hf: &'a Heightfield) -> Self {
        Grid { values: hf.values(), w: hf.width() as usize, h: hf.height() as usize }
    }

    fn building(&self, k: usize) -> bool {
        self.values[k] > 0.0
    }

    /// A sensible search radius: the grid's larger side over `fraction`, clamped.
    fn cap(&self, fraction: usize, lo: usize, hi: usize) -> u16 {
        (self.w.max(self.h) / fraction).clamp(lo, hi) as u16
    }

    /// For every texel, how many ground texels lie between it and the first building
    /// in direction `(di, dj)`, where that building is at most `cap` such texels away;
    /// [`MISS`] where there is none that near (or only the grid's edge).
    fn free_run(&self, (di, dj): (i32, i32), cap: u16) -> Vec<u16> {
        let (w, h) = (self.w as i64, self.h as i64);
        let mut out = vec![MISS; self.values.len()];
        // Sweep so that each texel's neighbour in the direction is done before it.
        let rows: Vec<i64> = if dj > 0 { (0..h).rev().collect() } else { (0..h).collect() };
        let cols: Vec<i64> = if di > 0 { (0..w).rev().collect() } else { (0..w).collect() };
        for &j in &rows {
            for &i in &cols {
                let (ni, nj) = (i + di as i64, j + dj as i64);
                if ni < 0 || nj < 0 || ni >= w || nj >= h {
                    continue;
                }
                let n = (nj * w + ni) as usize;
                out[(j * w + i) as usize] = if self.building(n) {
                    0
                } else if out[n] < cap {
                    out[n] + 1
                } else {
                    MISS
                };
            }
        }
        out
    }

    /// The best street (see [`super::street_view`]), or `None`.
    pub fn street(&self) -> Option<Street> {
        let cap = self.cap(48, 4, 64);
        let [east, north, west, south, ..] = COMPASS.map(|d| self.free_run(d, cap));
        // Lines along x are flanked north and south, lines along y east and west.
        let w = self.w;
        let along_x = Lines { len: self.w, count: self.h, step: Vec2::X, texel: &|p, line| line * w + p };
        let along_y = Lines { len: self.h, count: self.w, step: Vec2::Y, texel: &|p, line| p * w + line };
        let mut best: Option<(f32, Street)> = None;
        for (lines, left, right) in [(along_x, &north, &south), (along_y, &west, &east)] {
            for line in 0..lines.count {
                let centrality = 1.0 - ((line as f32 + 0.5) / lines.count as f32 - 0.5).abs() * 2.0;
                for (start, end, count) in self.stretches(&lines, line, |k| left[k] != MISS && right[k] != MISS, cap) {
                    let score = count as f32 * centrality;
                    if count < MIN_STREET_TEXELS || best.as_ref().is_some_and(|(s, _)| *s >= score) {
                        continue;
                    }
                    // Stand at the flanked texel nearest the centre, in the street's middle.
                    let middle = lines.len as f32 * 0.5;
                    let flanked = |q: &usize| {
                        let k = (lines.texel)(*q, line);
                        left[k] != MISS && right[k] != MISS
                    };
                    let q = (start..end)
                        .filter(flanked)
                        .min_by(|&x, &y| (x as f32 + 0.5 - middle).abs().total_cmp(&(y as f32 + 0.5 - middle).abs()))?;
                    let k = (lines.texel)(q, line);
                    let across = line as f32 + 0.5 + (right[k] as f32 - left[k] as f32) * 0.5;
                    let (forward, back) = (end as f32 - (q as f32 + 0.5), q as f32 + 0.5 - start as f32);
                    let (dir, ahead) = if forward >= back { (lines.step, forward) } else { (-lines.step, back) };
                    let along = q as f32 + 0.5;
                    let at = if lines.step == Vec2::X { Vec2::new(along, across) } else { Vec2::new(across, along) };
                    best = Some((score, Street { at, dir, ahead }));
                }
            }
        }
        best.map(|(_, s)| s)
    }

    /// The stretches of one line that are street: `(start, end, flanked texels)`, each
    /// from a flanked ground texel to the last one before a building, or before more
    /// than `2 * cap` ground texels in a row without buildings on both sides (a square,
    /// a park: a crossing street is shorter).
    fn stretches(
        &self,
        lines: &Lines,
        line: usize,
        flanked: impl Fn(usize) -> bool,
        cap: u16,
    ) -> Vec<(usize, usize, u32)> {
        let gap = 2 * cap as usize;
        let mut out = Vec::new();
        let mut open: Option<(usize, usize, u32)> = None; // start, last flanked, count
        for p in 0..lines.len {
            let k = (lines.texel)(p, line);
            let building = self.building(k);
            if let Some((start, last, count)) = open {
                if building || (flanked(k) && p - last > gap + 1) || (!flanked(k) && p - last > gap) {
                    out.push((start, last + 1, count));
                    open = None;
                }
            }
            if !building && flanked(k) {
                open = Some(match open {
                    Some((start, _, count)) => (start, p, count + 1),
                    None => (p, p, 1),
                });
            }
        }
        out.extend(open.map(|(start, last, count)| (start, last + 1, count)));
        out
    }

    /// The best courtyard (see [`super::courtyard_view`]), or `None`. `step` is the world
    /// size of a texel along x and y, so distances compare in world units.
    pub fn courtyard(&self, step: Vec2) -> Option<Courtyard> {
        // Rays run to the grid's edge; on open ground only walls within `reach` count.
        let reach = self.cap(32, 8, 128);
        let runs = COMPASS.map(|d| self.free_run(d, self.w.max(self.h).min(MISS as usize - 1) as u16));
        let closed = self.closed_ground();
        let lengths = COMPASS.map(|(di, dj)| Vec2::new(di as f32 * step.x, dj as f32 * step.y).length());
        let centre = Vec2::new(self.w as f32, self.h as f32) * 0.5;
        let (runs, closed) = (&runs, &closed);
        let point = |k: usize| Vec2::new((k % self.w) as f32 + 0.5, (k / self.w) as f32 + 0.5);
        let walls = |k: usize| (0..8).filter(move |&d| runs[d][k] != MISS && (closed[k] || runs[d][k] <= reach));
        let distance = |d: usize, k: usize| (runs[d][k] as f32 + 0.5) * lengths[d];
        // (enclosed, rays that meet a wall, distance to the nearest of those walls,
        // -distance from the centre): the larger the better, the first of equals.
        let mut best: Option<((bool, usize, f32, f32), usize)> = None;
        for k in (0..self.values.len()).filter(|&k| !self.building(k)) {
            let hits = walls(k).count();
            if hits < 6 && !closed[k] {
                continue;
            }
            let clearance = walls(k).map(|d| distance(d, k)).fold(f32::INFINITY, f32::min);
            let key = (closed[k], hits, clearance, -point(k).distance_squared(centre));
            let better = |b: &(bool, usize, f32, f32)| {
                (key.0, key.1) > (b.0, b.1) || ((key.0, key.1) == (b.0, b.1) && (key.2, key.3) > (b.2, b.3))
            };
            if best.as_ref().is_none_or(|(b, _)| better(b)) {
                best = Some((key, k));
            }
        }
        let (_, k) = best?;
        // Look along the axis whose wall is farthest (in world units; the first of equals).
        let mut look: Option<usize> = None;
        for d in walls(k).filter(|&d| d < 4) {
            if look.is_none_or(|e| distance(d, k) > distance(e, k)) {
                look = Some(d);
            }
        }
        let d = look?;
        let dir = Vec2::new(COMPASS[d].0 as f32, COMPASS[d].1 as f32);
        Some(Courtyard { at: point(k), dir, wall: runs[d][k] as f32 + 0.5 })
    }

    /// For every texel, whether it is ground in a region (4-connected) that does not
    /// reach the grid's edge: ground enclosed by buildings.
    fn closed_ground(&self) -> Vec<bool> {
        let (w, h) = (self.w, self.h);
        let mut region = vec![usize::MAX; self.values.len()];
        let mut open = Vec::new();
        let mut stack = Vec::new();
        for start in 0..self.values.len() {
            if self.building(start) || region[start] != usize::MAX {
                continue;
            }
            let id = open.len();
            let mut touches_edge = false;
            region[start] = id;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (i, j) = (k % w, k / w);
                touches_edge |= i == 0 || j == 0 || i + 1 == w || j + 1 == h;
                let neighbours = [
                    (i > 0).then(|| k - 1),
                    (i + 1 < w).then(|| k + 1),
                    (j > 0).then(|| k - w),
                    (j + 1 < h).then(|| k + w),
                ];
                for n in neighbours.into_iter().flatten() {
                    if !self.building(n) && region[n] == usize::MAX {
                        region[n] = id;
                        stack.push(n);
                    }
                }
            }
            open.push(touches_edge);
        }
        region.iter().map(|&r| r != usize::MAX && !open[r]).collect()
    }
}

/// The grid as lines of texels along one axis: `texel(p, line)` is the index of the
/// texel at position `p` along line `line`; `step` is the way positions run.
struct Lines<'f> {
    len: usize,
    count: usize,
    step: Vec2,
    texel: &'f dyn Fn(usize, usize) -> usize,
}
