//! The city's layout: streets across it, the blocks between them, and what each block
//! holds (lots, a perimeter block, a tower, a park, the plaza).

use super::building::{low_building, roof_color, storey_height, style_of, tower, Building, Part, Roof};
use super::building::{FLAT_ROOFS, TILE_ROOFS, TOWER_KINDS, TOWER_MAX_M, TOWER_MIN_M};
use super::shapes::{Rect, Shape};
use super::SIDE;
use crate::random::Rng;
use glam::Vec2;

pub(super) const AVENUE_WIDTH: i32 = 20;

pub(super) const STREET_WIDTH: i32 = 10;

pub(super) const PAVEMENT_WIDTH: i32 = 3;

// Ground kinds, one per heightmap texel.
pub(super) const ROAD: u8 = 0;

pub(super) const PAVEMENT: u8 = 1;

pub(super) const GRASS: u8 = 2;

pub(super) const PATH: u8 = 3;

pub(super) const WATER: u8 = 4;

pub(super) const PLAZA: u8 = 5;

pub(super) const RIM: u8 = 6;

pub(super) const YARD_GRASS: u8 = 7;

pub(super) const YARD_PAVED: u8 = 8;

pub(super) const PARKING: u8 = 9;

/// A street: a band of texels `[start, start + width)` across the whole city.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Street {
    pub(super) start: i32,
    pub(super) width: i32,
    pub(super) avenue: bool,
}

impl Street {
    pub(super) fn end(&self) -> i32 {
        self.start + self.width
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum BlockKind {
    Lots,
    Perimeter,
    /// A tower of about `height` metres, of one of [`TOWER_KINDS`] kinds.
    Tower {
        height: f32,
        kind: i32,
    },
    Park {
        pond: bool,
    },
    Plaza,
}

/// The generated city: streets, blocks, buildings and the ground kind of every texel.
pub(super) struct City {
    /// Streets running north-south (bands of columns).
    pub(super) x_streets: Vec<Street>,
    /// Streets running east-west (bands of rows).
    pub(super) y_streets: Vec<Street>,
    pub(super) blocks: Vec<(Rect, BlockKind)>,
    pub(super) buildings: Vec<Building>,
    pub(super) ground: Vec<u8>,
    /// The global heightmap texel of this map's north-west corner: `[0, 0]` for the
    /// 1 km city, the district's corner in an N-km city. Texel noise and the patterns
    /// painted on the ground (dashes, seams, trees) follow global coordinates, so they
    /// run on across district borders.
    pub(super) origin: [u32; 2],
}

/// Street positions along one axis: blocks of 70-115 m, an avenue every third or fourth.
pub(super) fn streets(rng: &mut Rng) -> Vec<Street> {
    let period = rng.int(3, 4);
    let phase = rng.int(0, period - 1);
    let mut cursor = -rng.int(20, 60);
    let mut out = Vec::new();
    loop {
        cursor += rng.int(70, 115);
        if cursor >= SIDE {
            return out;
        }
        let avenue = out.len() as i32 % period == phase;
        let width = if avenue { AVENUE_WIDTH } else { STREET_WIDTH };
        out.push(Street { start: cursor, width, avenue });
        cursor += width;
    }
}

/// The spans between streets along one axis, from 0 to the city's side.
pub(super) fn spans(streets: &[Street]) -> Vec<(i32, i32)> {
    let mut out = Vec::with_capacity(streets.len() + 1);
    let mut start = 0;
    for s in streets {
        out.push((start, s.start.min(SIDE)));
        start = s.end().min(SIDE);
    }
    out.push((start, SIDE));
    out
}

impl City {
    /// A map of these streets with nothing built yet, all road, room for `blocks`
    /// blocks, its north-west corner at global texel `origin`.
    pub(super) fn empty(x_streets: Vec<Street>, y_streets: Vec<Street>, blocks: usize, origin: [u32; 2]) -> City {
        City {
            x_streets,
            y_streets,
            blocks: Vec::with_capacity(blocks),
            buildings: Vec::new(),
            ground: vec![ROAD; (SIDE * SIDE) as usize],
            origin,
        }
    }

    pub(super) fn generate(seed: u64) -> City {
        let mut rng = Rng::new(seed);
        let x_streets = streets(&mut rng);
        let y_streets = streets(&mut rng);

        let rects = merged_blocks(&x_streets, &y_streets, &mut rng);

        // What each block is: towers and a plaza downtown, parks further out.
        let dist = centre_distances(&rects);
        let kinds = special_blocks(&rects, &dist, &ONE_KM_SPECIALS, &mut rng);

        let mut city = City::empty(x_streets, y_streets, rects.len(), [0, 0]);
        for (i, rect) in rects.into_iter().enumerate() {
            let kind = kinds[i].unwrap_or(if rng.chance(0.15) { BlockKind::Perimeter } else { BlockKind::Lots });
            // Taller downtown: 7 storeys on average at the centre, 3.5 at the edges.
            let mean = 7.0 - 3.5 * (dist[i] / 600.0).min(1.0) + rng.range(-1.0, 1.0);
            city.paint(rect, PAVEMENT);
            city.build_block(rect.inset(PAVEMENT_WIDTH), kind, mean, &mut rng);
            city.blocks.push((rect, kind));
        }
        city
    }

    /// Adds a building, giving it its facade style.
    pub(super) fn push(&mut self, mut b: Building) {
        b.style = style_of(self.buildings.len(), b.tower);
        self.buildings.push(b);
    }

    /// Sets the ground kind of a rectangle's texels.
    pub(super) fn paint(&mut self, r: Rect, kind: u8) {
        let r = r.clip();
        for y in r.y0..r.y1.max(r.y0) {
            for x in r.x0..r.x1.max(r.x0) {
                self.ground[(y * SIDE + x) as usize] = kind;
            }
        }
    }

    /// Sets the ground kind of a shape's texels.
    pub(super) fn paint_shape(&mut self, s: Shape, kind: u8) {
        let r = s.bounds().clip();
        for y in r.y0..r.y1.max(r.y0) {
            for x in r.x0..r.x1.max(r.x0) {
                if s.contains(x, y) {
                    self.ground[(y * SIDE + x) as usize] = kind;
                }
            }
        }
    }

    pub(super) fn build_block(&mut self, interior: Rect, kind: BlockKind, mean: f32, rng: &mut Rng) {
        if interior.is_empty() {
            return;
        }
        match kind {
            BlockKind::Lots => self.lots(interior, mean, rng),
            BlockKind::Perimeter => self.perimeter(interior, mean, rng),
            BlockKind::Tower { height, kind } => {
                // The tower's lot spans the block's depth at one end; the rest is lots.
                let s = rng.int(40, 56);
                let west = rng.chance(0.5);
                let (lot, rest) = if interior.w() >= interior.h() {
                    let s = s.min(interior.w());
                    let cut = if west { interior.x0 + s } else { interior.x1 - s };
                    let (a, b) = (Rect { x1: cut, ..interior }, Rect { x0: cut, ..interior });
                    if west {
                        (a, b)
                    } else {
                        (b, a)
                    }
                } else {
                    let s = s.min(interior.h());
                    let cut = if west { interior.y0 + s } else { interior.y1 - s };
                    let (a, b) = (Rect { y1: cut, ..interior }, Rect { y0: cut, ..interior });
                    if west {
                        (a, b)
                    } else {
                        (b, a)
                    }
                };
                self.paint(lot, PLAZA);
                let tower = tower(lot, height, kind, rng);
                self.push(tower);
                self.lots(rest, mean + 1.5, rng);
            }
            BlockKind::Park { pond } => self.park(interior, pond),
            BlockKind::Plaza => {
                self.paint(interior, PLAZA);
                let centre = interior.centre();
                self.paint_shape(Shape::Disc { centre, radius: 7.5 }, RIM);
                self.paint_shape(Shape::Disc { centre, radius: 6.0 }, WATER);
            }
        }
    }

    /// Splits a block into lots and builds on most of them.
    pub(super) fn lots(&mut self, interior: Rect, mean: f32, rng: &mut Rng) {
        let mut lots = Vec::new();
        split(interior, rng.int(22, 40), rng, &mut lots);
        for lot in lots {
            let yard = match rng.unit() {
                u if u < 0.55 => YARD_PAVED,
                u if u < 0.85 => YARD_GRASS,
                _ => PARKING,
            };
            self.paint(lot, yard);
            if rng.chance(0.08) {
                continue;
            }
            if let Some(b) = low_building(lot, mean, rng) {
                self.push(b);
            }
        }
    }

    /// A perimeter block: a ring of buildings of different heights round a courtyard.
    pub(super) fn perimeter(&mut self, interior: Rect, mean: f32, rng: &mut Rng) {
        let d = rng.int(10, 14);
        if interior.w() < 2 * d + 8 || interior.h() < 2 * d + 8 {
            return self.lots(interior, mean, rng);
        }
        self.paint(interior, if rng.chance(0.6) { YARD_GRASS } else { YARD_PAVED });
        let i = interior;
        let strips = [
            (Rect::new(i.x0, i.y0, i.x1, i.y0 + d), true),
            (Rect::new(i.x0, i.y1 - d, i.x1, i.y1), true),
            (Rect::new(i.x0, i.y0 + d, i.x0 + d, i.y1 - d), false),
            (Rect::new(i.x1 - d, i.y0 + d, i.x1, i.y1 - d), false),
        ];
        for (strip, along_x) in strips {
            let (lo, hi) = if along_x { (strip.x0, strip.x1) } else { (strip.y0, strip.y1) };
            let mut a = lo;
            while a < hi {
                let mut b = a + rng.int(12, 28);
                if hi - b < 8 {
                    b = hi;
                }
                let seg = if along_x { Rect { x0: a, x1: b, ..strip } } else { Rect { y0: a, y1: b, ..strip } };
                a = b;
                // Now and then a gap: a passage into the courtyard.
                if rng.chance(0.06) {
                    continue;
                }
                let storey = storey_height(rng, 3.0, 4.0);
                let storeys = (mean + rng.range(-1.0, 1.0)).round().clamp(2.0, 10.0);
                let height = storeys * storey;
                let roof =
                    if rng.chance(0.15) { Roof::Gable { along_x, pitch: rng.range(0.45, 0.8) } } else { Roof::Flat };
                let palette = if matches!(roof, Roof::Gable { .. }) { &TILE_ROOFS[..] } else { &FLAT_ROOFS[..] };
                self.push(Building {
                    parts: vec![Part::new(Shape::Rect(seg), height, roof)],
                    storey,
                    style: 0,
                    roof_color: roof_color(palette, rng),
                    tower: false,
                    solar: roof == Roof::Flat && rng.chance(0.1),
                });
            }
        }
    }

    /// A park: lawn, paths crossing it, and a pond ringed by a path.
    pub(super) fn park(&mut self, interior: Rect, pond: bool) {
        self.paint(interior, GRASS);
        let r = interior.clip();
        let c = interior.centre();
        let (w, h) = (interior.w() as f32, interior.h() as f32);
        for y in r.y0..r.y1.max(r.y0) {
            for x in r.x0..r.x1.max(r.x0) {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - c;
                // A cross and the two diagonals, 3 m wide.
                let diagonal = |s: f32| (p.x * h - s * p.y * w).abs() / (w * w + h * h).sqrt() < 1.5;
                if p.x.abs() < 1.5 || p.y.abs() < 1.5 || diagonal(1.0) || diagonal(-1.0) {
                    self.ground[(y * SIDE + x) as usize] = PATH;
                }
            }
        }
        if pond {
            let radius = (interior.min_side() as f32 * 0.22).max(4.0);
            self.paint_shape(Shape::Disc { centre: c, radius: radius + 3.0 }, PATH);
            self.paint_shape(Shape::Disc { centre: c, radius }, WATER);
        }
    }
}

/// How many of a map's blocks are special, and how: towers, the plaza, parks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Specials {
    /// The number of towers, drawn in `lo..=hi`.
    pub(super) towers: (i32, i32),
    /// The tallest tower's height in metres, drawn in `lo..hi`.
    pub(super) tallest: (f32, f32),
    /// The other towers stand `TOWER_MIN_M + spread * u^1.5` metres tall.
    pub(super) spread: f32,
    /// Whether a plaza with a fountain follows the towers.
    pub(super) plaza: bool,
    /// Parks: the first the largest free block, with a pond; the others at random.
    pub(super) parks: usize,
    /// Parks keep at least this far (metres) from the map's centre.
    pub(super) park_distance: f32,
}

/// The 1 km city's special blocks: five to eight towers, a plaza, two parks.
pub(super) const ONE_KM_SPECIALS: Specials = Specials {
    towers: (5, 8),
    tallest: (125.0, TOWER_MAX_M),
    spread: 80.0,
    plaza: true,
    parks: 2,
    park_distance: 180.0,
};

/// Each block's distance from the map's centre, metres: what [`special_blocks`] and the
/// storeys go by.
pub(super) fn centre_distances(rects: &[Rect]) -> Vec<f32> {
    let centre = Vec2::splat(SIDE as f32 / 2.0);
    rects.iter().map(|r| (r.centre() - centre).length()).collect()
}

/// The kinds of a map's special blocks, `None` for an ordinary one: towers and the
/// plaza nearest the centre (`dist`, metres, jittered), parks further out.
pub(super) fn special_blocks(rects: &[Rect], dist: &[f32], sp: &Specials, rng: &mut Rng) -> Vec<Option<BlockKind>> {
    let mut order: Vec<(f32, usize)> = dist.iter().enumerate().map(|(i, d)| (d + rng.range(0.0, 160.0), i)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut kinds: Vec<Option<BlockKind>> = vec![None; rects.len()];
    let towers = rng.int(sp.towers.0, sp.towers.1);
    let tower_phase = rng.int(0, TOWER_KINDS - 1);
    let mut placed = 0;
    for &(_, i) in &order {
        if placed < towers && rects[i].inset(PAVEMENT_WIDTH).min_side() >= 40 {
            let height = if placed == 0 {
                rng.range(sp.tallest.0, sp.tallest.1)
            } else {
                TOWER_MIN_M + sp.spread * rng.unit().powf(1.5)
            };
            kinds[i] = Some(BlockKind::Tower { height, kind: (placed + tower_phase) % TOWER_KINDS });
            placed += 1;
        } else if placed >= towers {
            if !sp.plaza {
                break;
            }
            if rects[i].inset(PAVEMENT_WIDTH).min_side() >= 30 {
                kinds[i] = Some(BlockKind::Plaza);
                break;
            }
        }
    }
    // The big park: the largest free block away from the centre, pond included; the
    // others random free blocks.
    let inside = |r: &Rect| r.x0 > 0 && r.y0 > 0 && r.x1 < SIDE && r.y1 < SIDE;
    let free: Vec<usize> =
        (0..rects.len()).filter(|&i| kinds[i].is_none() && dist[i] > sp.park_distance && inside(&rects[i])).collect();
    if sp.parks == 0 {
        return kinds;
    }
    if let Some(&big) = free.iter().max_by_key(|&&i| (rects[i].w() * rects[i].h(), std::cmp::Reverse(i))) {
        kinds[big] = Some(BlockKind::Park { pond: true });
        let mut rest: Vec<usize> = free.iter().copied().filter(|&i| i != big).collect();
        for _ in 1..sp.parks {
            if rest.is_empty() {
                break;
            }
            let small = rest.remove(rng.int(0, rest.len() as i32 - 1) as usize);
            kinds[small] = Some(BlockKind::Park { pond: false });
        }
    }
    kinds
}

/// The blocks between streets, a few merged across a left-out side-street segment
/// (never across an avenue): about 6% with the block to the east, 6% to the south.
pub(super) fn merged_blocks(x_streets: &[Street], y_streets: &[Street], rng: &mut Rng) -> Vec<Rect> {
    let (xs, ys) = (spans(x_streets), spans(y_streets));
    let mut merged = vec![false; xs.len() * ys.len()];
    let mut rects = Vec::new();
    for cy in 0..ys.len() {
        for cx in 0..xs.len() {
            if merged[cy * xs.len() + cx] || xs[cx].0 >= xs[cx].1 || ys[cy].0 >= ys[cy].1 {
                continue;
            }
            merged[cy * xs.len() + cx] = true;
            let (mut x1, mut y1) = (xs[cx].1, ys[cy].1);
            let east = cx + 1 < xs.len() && !x_streets[cx].avenue && !merged[cy * xs.len() + cx + 1];
            let south = cy + 1 < ys.len() && !y_streets[cy].avenue && !merged[(cy + 1) * xs.len() + cx];
            let r = rng.unit();
            if east && r < 0.06 && xs[cx + 1].0 < xs[cx + 1].1 {
                merged[cy * xs.len() + cx + 1] = true;
                x1 = xs[cx + 1].1;
            } else if south && r > 0.94 && ys[cy + 1].0 < ys[cy + 1].1 {
                merged[(cy + 1) * xs.len() + cx] = true;
                y1 = ys[cy + 1].1;
            }
            rects.push(Rect::new(xs[cx].0, ys[cy].0, x1, y1));
        }
    }

    rects
}

/// Splits a rectangle along its longer side until no side exceeds `max_side`.
pub(super) fn split(r: Rect, max_side: i32, rng: &mut Rng, out: &mut Vec<Rect>) {
    if r.is_empty() {
        return;
    }
    let long = r.w().max(r.h());
    if long <= max_side || long < 20 {
        out.push(r);
        return;
    }
    let at = ((long as f32 * rng.range(0.35, 0.65)).round() as i32).clamp(10, long - 10);
    if r.w() >= r.h() {
        split(Rect { x1: r.x0 + at, ..r }, max_side, rng, out);
        split(Rect { x0: r.x0 + at, ..r }, max_side, rng, out);
    } else {
        split(Rect { y1: r.y0 + at, ..r }, max_side, rng, out);
        split(Rect { y0: r.y0 + at, ..r }, max_side, rng, out);
    }
}
