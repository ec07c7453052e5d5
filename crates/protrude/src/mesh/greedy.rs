//! The faces of one ground tile, merged greedily: tops into maximal rectangles of one
//! height, walls into runs along their grid line.

use super::{top_class, wall_class, Budget, Corner, Facing, Quad, MIN_QUAD_BYTES};
use crate::frame::PixelClass;
use crate::scene::Heightfield;

/// A tile's texels: x from `x[0]` to before `x[1]`, y likewise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct TileRect {
    pub x: [u32; 2],
    pub y: [u32; 2],
}

impl TileRect {
    /// Whether a corner lies in the tile's closed square (its border included).
    pub fn holds(&self, c: &Corner) -> bool {
        (self.x[0]..=self.x[1]).contains(&c.x) && (self.y[0]..=self.y[1]).contains(&c.y)
    }

    /// Whether a corner lies on the tile's border.
    fn on_border(&self, c: &Corner) -> bool {
        c.x == self.x[0] || c.x == self.x[1] || c.y == self.y[0] || c.y == self.y[1]
    }
}

/// A tile's faces, and the corners of them on its border.
pub(super) struct TileFaces {
    pub quads: Vec<Quad>,
    pub border: Vec<Corner>,
}

/// The faces found so far, charged to the budget in batches. `None` from
/// [`Faces::push`] once the budget is spent.
struct Faces<'a> {
    quads: Vec<Quad>,
    uncharged: u64,
    budget: &'a Budget,
}

impl Faces<'_> {
    const BATCH: u64 = 4096;

    fn push(&mut self, quad: Quad) -> Option<()> {
        self.quads.push(quad);
        self.uncharged += 1;
        if self.uncharged == Self::BATCH {
            self.uncharged = 0;
            return self.budget.charge(Self::BATCH * MIN_QUAD_BYTES).then_some(());
        }
        Some(())
    }
}

/// Every face of tile `rect` of `hf`: its tops, the walls on the grid lines it owns
/// (those through its texels' left and upper sides, and the scene's right and lower
/// border where the tile reaches it: every line belongs to one tile) and its
/// underside. `None` once the budget is spent.
pub(super) fn tile_faces(hf: &Heightfield, rect: TileRect, budget: &Budget) -> Option<TileFaces> {
    let mut faces = Faces { quads: Vec::new(), uncharged: 0, budget };
    tops(hf, rect, &mut faces)?;
    walls(hf, rect, true, &mut faces)?;
    walls(hf, rect, false, &mut faces)?;
    faces.push(Quad { facing: Facing::Down, class: PixelClass::Ground, x: rect.x, y: rect.y, z: [0.0; 2] })?;
    budget.charge(faces.uncharged * MIN_QUAD_BYTES).then_some(())?;
    let mut border: Vec<Corner> = faces.quads.iter().flat_map(|q| q.corners()).filter(|c| rect.on_border(c)).collect();
    border.sort_by_key(|c| (c.x, c.y, c.z.to_bits()));
    border.dedup();
    Some(TileFaces { quads: faces.quads, border })
}

/// The value of texel `(i, j)`, with `-0` read as `0` (so equal heights have equal bits).
fn value(hf: &Heightfield, i: u32, j: u32) -> f32 {
    let v = hf.at(i, j);
    if v == 0.0 {
        0.0
    } else {
        v
    }
}

/// The tile's tops: from each texel not yet covered, in row order, the run of equal
/// texels along the row, grown down row by row while the whole run is equal and
/// uncovered.
fn tops(hf: &Heightfield, rect: TileRect, faces: &mut Faces) -> Option<()> {
    let ([x0, x1], [y0, y1]) = (rect.x, rect.y);
    let w = (x1 - x0) as usize;
    let mut covered = vec![false; w * (y1 - y0) as usize];
    let at = |i: u32, j: u32| ((j - y0) as usize) * w + (i - x0) as usize;
    for j in y0..y1 {
        for i in x0..x1 {
            if covered[at(i, j)] {
                continue;
            }
            let v = value(hf, i, j);
            let same = |covered: &[bool], k: u32, row: u32| !covered[at(k, row)] && value(hf, k, row) == v;
            let mut i1 = i + 1;
            while i1 < x1 && same(&covered, i1, j) {
                i1 += 1;
            }
            let mut j1 = j + 1;
            while j1 < y1 && (i..i1).all(|k| same(&covered, k, j1)) {
                j1 += 1;
            }
            for row in j..j1 {
                covered[at(i, row)..at(i1 - 1, row) + 1].fill(true);
            }
            faces.push(Quad { facing: Facing::Up, class: top_class(v), x: [i, i1], y: [j, j1], z: [v; 2] })?;
        }
    }
    Some(())
}

/// The walls on the grid lines the tile owns across x (`across_x`: lines of constant
/// grid x, running along y) or across y, each a run of unit faces with the same lower
/// and upper height and facing.
fn walls(hf: &Heightfield, rect: TileRect, across_x: bool, faces: &mut Faces) -> Option<()> {
    let (w, h) = (hf.width(), hf.height());
    // The line's coordinate range and the range along it.
    let (lines, along, end) = if across_x { (rect.x, rect.y, w) } else { (rect.y, rect.x, h) };
    let last_line = if lines[1] == end { lines[1] } else { lines[1] - 1 };
    // The height on each side of the line at `line` and `k` along it: 0 outside the
    // scene, where there is no volume.
    let side = |line: u32, before: bool, k: u32| -> f32 {
        let c = if before { line.checked_sub(1) } else { (line < end).then_some(line) };
        match (c, across_x) {
            (Some(c), true) => value(hf, c, k),
            (Some(c), false) => value(hf, k, c),
            (None, _) => 0.0,
        }
    };
    for line in lines[0]..=last_line {
        // The run being merged: where it starts, its lower and upper height and facing.
        let mut run: Option<(u32, f32, f32, Facing)> = None;
        for k in along[0]..=along[1] {
            let face = (k < along[1])
                .then(|| (side(line, true, k), side(line, false, k)))
                .filter(|(before, after)| before != after)
                .map(|(before, after)| {
                    // The face belongs to the higher column and looks toward the lower.
                    let facing = match (across_x, after > before) {
                        (true, true) => Facing::MinusX,
                        (true, false) => Facing::PlusX,
                        (false, true) => Facing::MinusY,
                        (false, false) => Facing::PlusY,
                    };
                    (before.min(after), before.max(after), facing)
                });
            let continues = matches!((run, face), (Some((_, a, b, f)), Some((c, d, g))) if (a, b, f) == (c, d, g));
            if continues {
                continue;
            }
            if let Some((start, lo, hi, facing)) = run.take() {
                let (x, y) = if across_x { ([line; 2], [start, k]) } else { ([start, k], [line; 2]) };
                faces.push(Quad { facing, class: wall_class(lo, hi), x, y, z: [lo, hi] })?;
            }
            run = face.map(|(lo, hi, facing)| (k, lo, hi, facing));
        }
    }
    Some(())
}
