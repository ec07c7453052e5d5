//! A procedural city, `--scene city`: the paper's §5 application (Fig. 16) at its
//! 1024x1024 scale, generated from a seed.
//!
//! World units are metres. The base quad is `[-512, 512] x [-512, 512]`, the heightmap
//! has one texel per metre ([`HEIGHT_SIDE`]) and the colour texture two per metre
//! ([`COLOR_SIDE`]), so lane markings, kerbs and roof outlines stay crisp at street level
//! while every colour edge still falls on a heightmap texel edge.
//!
//! What it holds:
//! - **Streets**: a slightly irregular grid, block sizes jittered by the seed; every third
//!   or fourth street is an avenue (20 m, double yellow centre line, dashed lane lines,
//!   zebra crossings), the others side streets (10 m, dashed centre line). A few side
//!   street segments are left out, merging two blocks into one.
//! - **Blocks**: a pavement round every block; most blocks are split into lots, some are
//!   perimeter blocks (a ring of buildings round a courtyard); one plaza with a fountain,
//!   two parks (paths, trees, one with a pond).
//! - **Buildings**: rectangles, L-shapes, courtyard buildings and buildings of two parts;
//!   mostly 3-8 storeys of 3-4 m (taller downtown), and a few towers of 60-150 m near the
//!   centre, square with stepped setbacks or round. Roofs are flat with a little
//!   roughness and a 1 m parapet, some with a plant room or solar panels; a few are
//!   pitched (gable) or ramped (shed).
//! - **Facade map** ([`Scene::facade_map`], encoded as [`crate::facade::map`] says):
//!   per building a style `1..=FACADE_STYLES` (towers concrete with ribbon windows or
//!   glass), its storey height and, per texel, the storeys its column spans.
//!
//! Heights are stored as metres over [`DEFAULT_HEIGHT_SCALE`] (150 m, the tallest a tower
//! may reach), so at the default height scale the scene is in true metres and facade
//! storeys line up with the buildings' real heights. Everything comes from the seed
//! through a splitmix64 generator and integer hashes: the same seed gives a bit-identical
//! scene on every run.

use crate::error::Result;
use crate::facade::{FacadeStyle, FacadeTexel, FACADE_STYLES, NO_FACADE};
use crate::random::{texel_hash as hash, Rng};
use crate::scene::{BaseQuad, ColorTexture, Heightfield, Scene};
use glam::Vec2;

/// The seed `--scene city` uses.
pub const DEFAULT_SEED: u64 = 2006;
/// The height scale used when none is given: a heightmap value of 1 is 150 m, the
/// tallest a tower may reach, so the default scene is in true metres.
pub const DEFAULT_HEIGHT_SCALE: f32 = 150.0;
/// The heightmap's side in texels (and the city's side in metres).
pub const HEIGHT_SIDE: u32 = 1024;
/// The colour texture's side in texels: two per metre.
pub const COLOR_SIDE: u32 = 2048;

const SIDE: i32 = HEIGHT_SIDE as i32;
const COLOR_RATIO: u32 = COLOR_SIDE / HEIGHT_SIDE;
const AVENUE_WIDTH: i32 = 20;
const STREET_WIDTH: i32 = 10;
const PAVEMENT_WIDTH: i32 = 3;
/// A parapet stands this far above its roof, in metres.
const PARAPET_M: f32 = 1.0;
/// Amplitude of the flat roofs' gravel roughness, in metres (0.002 of the height range).
const ROOF_ROUGHNESS_M: f32 = 0.3;
/// Plant rooms stand this far above a low roof, in metres.
const PLANT_ROOM_M: f32 = 3.0;
/// Plant rooms stand this far above a tower's roof, in metres.
const TOWER_PLANT_ROOM_M: f32 = 4.5;
/// The tallest tower roof, in metres: with its plant room and roughness it stays below
/// [`DEFAULT_HEIGHT_SCALE`].
const TOWER_MAX_M: f32 = 144.0;
const TOWER_MIN_M: f32 = 60.0;

// Ground kinds, one per heightmap texel.
const ROAD: u8 = 0;
const PAVEMENT: u8 = 1;
const GRASS: u8 = 2;
const PATH: u8 = 3;
const WATER: u8 = 4;
const PLAZA: u8 = 5;
const RIM: u8 = 6;
const YARD_GRASS: u8 = 7;
const YARD_PAVED: u8 = 8;
const PARKING: u8 = 9;

// Roof codes, one per building texel: the kind in the low two bits, then flags.
const ROOF_FLAT: u8 = 1;
const ROOF_STRUCTURE: u8 = 2;
const ROOF_SLOPED: u8 = 3;
const ROOF_KIND: u8 = 3;
const ROOF_ALONG_X: u8 = 4;
const ROOF_SIDE_B: u8 = 8;
const ROOF_SHED: u8 = 16;

// Texel flags from the height pass.
const FLAG_PARAPET: u8 = 1;
const FLAG_OUTLINE: u8 = 2;

const FLAT_ROOFS: [[u8; 3]; 8] = [
    [150, 150, 146],
    [122, 122, 126],
    [96, 98, 104],
    [152, 140, 122],
    [118, 128, 120],
    [176, 170, 160],
    [136, 116, 100],
    [104, 110, 122],
];
const TOWER_ROOFS: [[u8; 3]; 4] = [[84, 90, 102], [110, 114, 122], [70, 74, 80], [128, 124, 118]];
const TILE_ROOFS: [[u8; 3]; 4] = [[168, 84, 64], [146, 70, 54], [86, 90, 100], [128, 94, 78]];
const METAL_ROOFS: [[u8; 3]; 2] = [[150, 156, 160], [96, 124, 130]];

/// Builds the city of `seed`. `height_scale` defaults to [`DEFAULT_HEIGHT_SCALE`]; any
/// other value stretches the heights (the facade map keeps the storeys in metres).
/// Fails only on an invalid height scale.
pub fn city_scene(seed: u64, height_scale: Option<f32>) -> Result<Scene> {
    let city = City::generate(seed);
    let maps = Maps::rasterise(&city);
    let salt = (seed ^ (seed >> 32)) as u32;
    let heightfield = Heightfield::new(
        HEIGHT_SIDE,
        HEIGHT_SIDE,
        maps.heights.iter().map(|h| h / DEFAULT_HEIGHT_SCALE).map(|v| v.clamp(0.0, 1.0)).collect(),
    )?;
    let texture = color_texture(&city, &maps, salt)?;
    let facade_map = facade_map(&city, &maps)?;
    let base = BaseQuad::new(Vec2::splat(-(SIDE as f32) / 2.0), Vec2::splat(SIDE as f32 / 2.0))?;
    let mut scene = Scene::new("city", base, heightfield, texture, height_scale.unwrap_or(DEFAULT_HEIGHT_SCALE))?;
    scene.set_facade_map(Some(facade_map))?;
    scene.attribution = None;
    Ok(scene)
}

/// The city `--scene city` builds: [`DEFAULT_SEED`] at the default height scale.
pub fn default_city() -> Result<Scene> {
    city_scene(DEFAULT_SEED, None)
}

/// A rectangle of heightmap texels (metres), `[x0, x1) x [y0, y1)`, y running south.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Rect {
    fn new(x0: i32, y0: i32, x1: i32, y1: i32) -> Self {
        Rect { x0, y0, x1, y1 }
    }

    fn w(&self) -> i32 {
        self.x1 - self.x0
    }

    fn h(&self) -> i32 {
        self.y1 - self.y0
    }

    fn min_side(&self) -> i32 {
        self.w().min(self.h())
    }

    fn is_empty(&self) -> bool {
        self.w() <= 0 || self.h() <= 0
    }

    /// Shrinks by `w`, `n`, `e`, `s` on the west, north, east and south sides.
    fn inset4(&self, w: i32, n: i32, e: i32, s: i32) -> Rect {
        Rect::new(self.x0 + w, self.y0 + n, self.x1 - e, self.y1 - s)
    }

    fn inset(&self, d: i32) -> Rect {
        self.inset4(d, d, d, d)
    }

    /// The part inside the heightmap.
    fn clip(&self) -> Rect {
        Rect::new(self.x0.max(0), self.y0.max(0), self.x1.min(SIDE), self.y1.min(SIDE))
    }

    fn contains(&self, x: i32, y: i32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    fn centre(&self) -> Vec2 {
        Vec2::new((self.x0 + self.x1) as f32, (self.y0 + self.y1) as f32) * 0.5
    }

    /// A `w x h` rectangle centred in this one (sizes capped to this one's).
    fn centred(&self, w: i32, h: i32) -> Rect {
        let (w, h) = (w.min(self.w()), h.min(self.h()));
        let (x0, y0) = (self.x0 + (self.w() - w) / 2, self.y0 + (self.h() - h) / 2);
        Rect::new(x0, y0, x0 + w, y0 + h)
    }
}

/// A footprint: texel `(x, y)` belongs to it when its centre lies inside.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Rect(Rect),
    /// A rectangle with a rectangle taken out: an L (a corner cut) or a courtyard (a hole).
    Minus(Rect, Rect),
    Disc {
        centre: Vec2,
        radius: f32,
    },
}

impl Shape {
    fn bounds(&self) -> Rect {
        match *self {
            Shape::Rect(r) | Shape::Minus(r, _) => r,
            Shape::Disc { centre, radius } => Rect::new(
                (centre.x - radius).floor() as i32,
                (centre.y - radius).floor() as i32,
                (centre.x + radius).ceil() as i32,
                (centre.y + radius).ceil() as i32,
            ),
        }
    }

    fn contains(&self, x: i32, y: i32) -> bool {
        match *self {
            Shape::Rect(r) => r.contains(x, y),
            Shape::Minus(r, hole) => r.contains(x, y) && !hole.contains(x, y),
            Shape::Disc { centre, radius } => {
                (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - centre).length_squared() <= radius * radius
            }
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Roof {
    Flat,
    /// A plant room or other rooftop structure: flat, no parapet.
    Structure,
    /// A pitched roof, ridge along x or y, rising `pitch` metres per metre from the eaves.
    Gable {
        along_x: bool,
        pitch: f32,
    },
    /// A ramped roof rising `rise` metres from one side to the other, across x or y.
    Shed {
        along_x: bool,
        rise: f32,
    },
}

/// One part of a building: a footprint raised to `height` metres (the eaves for a
/// sloped roof). Parts are drawn in order, later over earlier; an `on_roof` part only
/// where its building already stands.
#[derive(Clone, Copy, Debug)]
struct Part {
    shape: Shape,
    height: f32,
    roof: Roof,
    on_roof: bool,
}

impl Part {
    fn new(shape: Shape, height: f32, roof: Roof) -> Self {
        Part { shape, height, roof, on_roof: false }
    }

    /// The roof height at texel `(x, y)` and its roof code.
    fn roof_at(&self, x: i32, y: i32) -> (f32, u8) {
        let b = self.shape.bounds();
        let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
        match self.roof {
            Roof::Flat => (self.height, ROOF_FLAT),
            Roof::Structure => (self.height, ROOF_STRUCTURE),
            Roof::Gable { along_x, pitch } => {
                let c = b.centre();
                let (across, half) =
                    if along_x { (py - c.y, b.h() as f32 * 0.5) } else { (px - c.x, b.w() as f32 * 0.5) };
                let side = if across < 0.0 { 0 } else { ROOF_SIDE_B };
                let axis = if along_x { ROOF_ALONG_X } else { 0 };
                (self.height + pitch * (half - across.abs()).max(0.0), ROOF_SLOPED | axis | side)
            }
            Roof::Shed { along_x, rise } => {
                let t = if along_x { (py - b.y0 as f32) / b.h() as f32 } else { (px - b.x0 as f32) / b.w() as f32 };
                let axis = if along_x { ROOF_ALONG_X } else { 0 };
                (self.height + rise * t.clamp(0.0, 1.0), ROOF_SLOPED | ROOF_SHED | axis)
            }
        }
    }

    /// The highest point of this part.
    #[cfg(test)]
    fn top(&self) -> f32 {
        let b = self.shape.bounds();
        match self.roof {
            Roof::Flat | Roof::Structure => self.height,
            Roof::Gable { along_x, pitch } => self.height + pitch * 0.5 * if along_x { b.h() } else { b.w() } as f32,
            Roof::Shed { rise, .. } => self.height + rise,
        }
    }
}

#[derive(Clone, Debug)]
struct Building {
    parts: Vec<Part>,
    /// Storey height in metres (whole decimetres).
    storey: f32,
    /// Facade style, `1..=FACADE_STYLES`.
    style: u8,
    roof_color: [u8; 3],
    tower: bool,
    solar: bool,
}

impl Building {
    /// The main roof's height (the tallest part that is not a rooftop structure).
    #[cfg(test)]
    fn roof_height(&self) -> f32 {
        self.parts.iter().filter(|p| p.roof != Roof::Structure).map(|p| p.height).fold(0.0, f32::max)
    }

    /// The highest point of the building.
    #[cfg(test)]
    fn top(&self) -> f32 {
        self.parts.iter().map(Part::top).fold(0.0, f32::max)
    }
}

/// A street: a band of texels `[start, start + width)` across the whole city.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Street {
    start: i32,
    width: i32,
    avenue: bool,
}

impl Street {
    fn end(&self) -> i32 {
        self.start + self.width
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum BlockKind {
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
struct City {
    /// Streets running north-south (bands of columns).
    x_streets: Vec<Street>,
    /// Streets running east-west (bands of rows).
    y_streets: Vec<Street>,
    blocks: Vec<(Rect, BlockKind)>,
    buildings: Vec<Building>,
    ground: Vec<u8>,
}

/// Street positions along one axis: blocks of 70-115 m, an avenue every third or fourth.
fn streets(rng: &mut Rng) -> Vec<Street> {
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
fn spans(streets: &[Street]) -> Vec<(i32, i32)> {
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
    fn generate(seed: u64) -> City {
        let mut rng = Rng::new(seed);
        let x_streets = streets(&mut rng);
        let y_streets = streets(&mut rng);
        let (xs, ys) = (spans(&x_streets), spans(&y_streets));

        // Blocks, a few merged across a left-out side-street segment.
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

        // What each block is: towers and a plaza downtown, parks further out.
        let centre = Vec2::splat(SIDE as f32 / 2.0);
        let dist: Vec<f32> = rects.iter().map(|r| (r.centre() - centre).length()).collect();
        let mut order: Vec<(f32, usize)> =
            dist.iter().enumerate().map(|(i, d)| (d + rng.range(0.0, 160.0), i)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut kinds: Vec<Option<BlockKind>> = vec![None; rects.len()];
        let towers = rng.int(5, 8);
        let tower_phase = rng.int(0, TOWER_KINDS - 1);
        let mut placed = 0;
        for &(_, i) in &order {
            if placed < towers && rects[i].inset(PAVEMENT_WIDTH).min_side() >= 40 {
                let height =
                    if placed == 0 { rng.range(125.0, TOWER_MAX_M) } else { TOWER_MIN_M + 80.0 * rng.unit().powf(1.5) };
                kinds[i] = Some(BlockKind::Tower { height, kind: (placed + tower_phase) % TOWER_KINDS });
                placed += 1;
            } else if placed >= towers && rects[i].inset(PAVEMENT_WIDTH).min_side() >= 30 {
                kinds[i] = Some(BlockKind::Plaza);
                break;
            }
        }
        // The big park: the largest free block away from the centre, pond included;
        // the small one a random free block.
        let inside = |r: &Rect| r.x0 > 0 && r.y0 > 0 && r.x1 < SIDE && r.y1 < SIDE;
        let free: Vec<usize> =
            (0..rects.len()).filter(|&i| kinds[i].is_none() && dist[i] > 180.0 && inside(&rects[i])).collect();
        if let Some(&big) = free.iter().max_by_key(|&&i| (rects[i].w() * rects[i].h(), std::cmp::Reverse(i))) {
            kinds[big] = Some(BlockKind::Park { pond: true });
            let rest: Vec<usize> = free.iter().copied().filter(|&i| i != big).collect();
            if !rest.is_empty() {
                let small = rest[rng.int(0, rest.len() as i32 - 1) as usize];
                kinds[small] = Some(BlockKind::Park { pond: false });
            }
        }

        let mut city = City {
            x_streets,
            y_streets,
            blocks: Vec::with_capacity(rects.len()),
            buildings: Vec::new(),
            ground: vec![ROAD; (SIDE * SIDE) as usize],
        };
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
    fn push(&mut self, mut b: Building) {
        b.style = style_of(self.buildings.len(), b.tower);
        self.buildings.push(b);
    }

    /// Sets the ground kind of a rectangle's texels.
    fn paint(&mut self, r: Rect, kind: u8) {
        let r = r.clip();
        for y in r.y0..r.y1.max(r.y0) {
            for x in r.x0..r.x1.max(r.x0) {
                self.ground[(y * SIDE + x) as usize] = kind;
            }
        }
    }

    /// Sets the ground kind of a shape's texels.
    fn paint_shape(&mut self, s: Shape, kind: u8) {
        let r = s.bounds().clip();
        for y in r.y0..r.y1.max(r.y0) {
            for x in r.x0..r.x1.max(r.x0) {
                if s.contains(x, y) {
                    self.ground[(y * SIDE + x) as usize] = kind;
                }
            }
        }
    }

    fn build_block(&mut self, interior: Rect, kind: BlockKind, mean: f32, rng: &mut Rng) {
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
    fn lots(&mut self, interior: Rect, mean: f32, rng: &mut Rng) {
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
    fn perimeter(&mut self, interior: Rect, mean: f32, rng: &mut Rng) {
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
    fn park(&mut self, interior: Rect, pond: bool) {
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

/// Splits a rectangle along its longer side until no side exceeds `max_side`.
fn split(r: Rect, max_side: i32, rng: &mut Rng, out: &mut Vec<Rect>) {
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

/// A storey height in `lo..hi` metres, in whole decimetres.
fn storey_height(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    (rng.range(lo, hi) * 10.0).round() / 10.0
}

/// The facade style of building `id`: a hash over all styles; towers concrete with
/// ribbon windows or a glass curtain wall.
fn style_of(id: usize, tower: bool) -> u8 {
    let h = (hash(id as u32, 0x0051_71e5, 3) * 65536.0) as u32;
    let style = if tower {
        [FacadeStyle::GlassCurtain, FacadeStyle::ConcreteRibbon][(h % 2) as usize].number()
    } else {
        1 + h % FACADE_STYLES
    };
    style as u8
}

/// A palette colour, each channel jittered by up to 6%.
fn roof_color(palette: &[[u8; 3]], rng: &mut Rng) -> [u8; 3] {
    let c = palette[rng.int(0, palette.len() as i32 - 1) as usize];
    c.map(|v| (v as f32 * rng.range(0.94, 1.06)).clamp(0.0, 255.0) as u8)
}

/// A low-rise building on `lot`: a rectangle, an L, a courtyard building or two parts,
/// around `mean` storeys; `None` where the lot is too small.
fn low_building(lot: Rect, mean: f32, rng: &mut Rng) -> Option<Building> {
    let mut inset = || if rng.chance(0.5) { 0 } else { rng.int(1, 3) };
    let fp = lot.inset4(inset(), inset(), inset(), inset());
    if fp.w() < 6 || fp.h() < 6 {
        return None;
    }
    let storey = storey_height(rng, 3.0, 4.0);
    let storeys = if mean > 5.0 && rng.chance(0.05) {
        rng.int(9, 14) as f32
    } else {
        (mean + rng.range(-1.5, 1.5)).round().clamp(2.0, 10.0)
    };
    let height = storeys * storey;
    let r = rng.unit();
    let mut parts = Vec::with_capacity(3);
    if fp.min_side() >= 30 && r < 0.3 {
        let hole = fp.inset(rng.int(8, 13));
        parts.push(Part::new(
            if hole.min_side() >= 6 { Shape::Minus(fp, hole) } else { Shape::Rect(fp) },
            height,
            Roof::Flat,
        ));
    } else if fp.min_side() >= 14 && r < 0.55 {
        let cw = (fp.w() as f32 * rng.range(0.4, 0.6)).round() as i32;
        let ch = (fp.h() as f32 * rng.range(0.4, 0.6)).round() as i32;
        let cut = match rng.int(0, 3) {
            0 => Rect::new(fp.x0, fp.y0, fp.x0 + cw, fp.y0 + ch),
            1 => Rect::new(fp.x1 - cw, fp.y0, fp.x1, fp.y0 + ch),
            2 => Rect::new(fp.x0, fp.y1 - ch, fp.x0 + cw, fp.y1),
            _ => Rect::new(fp.x1 - cw, fp.y1 - ch, fp.x1, fp.y1),
        };
        parts.push(Part::new(Shape::Minus(fp, cut), height, Roof::Flat));
    } else {
        let along_x = fp.w() >= fp.h();
        let roof = match rng.unit() {
            u if u < 0.12 && fp.min_side() <= 22 => Roof::Gable { along_x, pitch: rng.range(0.45, 0.8) },
            u if u > 0.95 => Roof::Shed { along_x: !along_x, rise: rng.range(2.0, 4.0) },
            _ => Roof::Flat,
        };
        parts.push(Part::new(Shape::Rect(fp), height, roof));
        // Two parts of different heights: the far end of the long side steps up or down.
        let long = fp.w().max(fp.h());
        if roof == Roof::Flat && long >= 20 && rng.chance(0.18) {
            let len = (long as f32 * rng.range(0.35, 0.5)).round() as i32;
            let sub = if along_x { Rect { x0: fp.x1 - len, ..fp } } else { Rect { y0: fp.y1 - len, ..fp } };
            let step = rng.int(1, 3) as f32 * if rng.chance(0.5) { 1.0 } else { -1.0 };
            let storeys2 = (storeys + step).max(2.0);
            parts.push(Part::new(Shape::Rect(sub), storeys2 * storey, Roof::Flat));
        }
    }
    let flat = parts[0].roof == Roof::Flat;
    if flat && fp.min_side() >= 14 && rng.chance(0.25) {
        let (w, h) = (rng.int(4, 8), rng.int(3, 6));
        let x0 = rng.int(fp.x0 + 3, fp.x1 - 3 - w);
        let y0 = rng.int(fp.y0 + 3, fp.y1 - 3 - h);
        let top = parts.iter().map(|p| p.height).fold(0.0, f32::max);
        let mut room = Part::new(Shape::Rect(Rect::new(x0, y0, x0 + w, y0 + h)), top + PLANT_ROOM_M, Roof::Structure);
        room.on_roof = true;
        parts.push(room);
    }
    let palette = match parts[0].roof {
        Roof::Gable { .. } => &TILE_ROOFS[..],
        Roof::Shed { .. } => &METAL_ROOFS[..],
        _ => &FLAT_ROOFS[..],
    };
    Some(Building {
        parts,
        storey,
        style: 0,
        roof_color: roof_color(palette, rng),
        tower: false,
        solar: flat && rng.chance(0.12),
    })
}

/// Tower kinds: stepped (two or three setbacks), round (one or two tiers), slab (a
/// plain, longer box).
const TOWER_KINDS: i32 = 3;

/// A tower of about `height` metres on `lot`, of kind `kind` (see [`TOWER_KINDS`]),
/// with a plant room on top.
fn tower(lot: Rect, height: f32, kind: i32, rng: &mut Rng) -> Building {
    let room = lot.inset(rng.int(4, 7));
    let side = rng.int(30, 44);
    let fp = if kind == 2 {
        let (long, short) = (side + rng.int(8, 16), (side * 2 / 3).max(20));
        if rng.chance(0.5) {
            room.centred(long, short)
        } else {
            room.centred(short, long)
        }
    } else {
        room.centred(side + rng.int(-3, 3), side + rng.int(-3, 3))
    };
    let storey = storey_height(rng, 3.6, 4.2);
    let top = (height.min(TOWER_MAX_M) / storey).floor().max(3.0) * storey;
    let round = kind == 1;
    let step = rng.int(4, 7);
    let mut tiers = match kind {
        0 => rng.int(2, 3),
        1 => rng.int(1, 2),
        _ => 1,
    };
    while tiers > 1 && fp.min_side() - 2 * step * (tiers - 1) < 12 {
        tiers -= 1;
    }
    let fractions: &[f32] = match tiers {
        1 => &[1.0],
        2 => &[rng.range(0.5, 0.75), 1.0],
        _ => &[rng.range(0.3, 0.45), rng.range(0.6, 0.8), 1.0],
    };
    let mut parts = Vec::with_capacity(4);
    let mut top_shape = Shape::Rect(fp);
    for (k, f) in fractions.iter().enumerate() {
        let h = if k + 1 == fractions.len() { top } else { (top * f / storey).round().max(3.0) * storey };
        let shape = if round {
            let radius = fp.min_side() as f32 * 0.5 - (k as i32 * step) as f32;
            Shape::Disc { centre: fp.centre(), radius }
        } else {
            Shape::Rect(fp.inset(k as i32 * step))
        };
        top_shape = shape;
        parts.push(Part::new(shape, h, Roof::Flat));
    }
    let tb = top_shape.bounds();
    let plant =
        tb.centred((tb.w() as f32 * 0.35).round().max(5.0) as i32, (tb.h() as f32 * 0.35).round().max(5.0) as i32);
    let mut plant = Part::new(Shape::Rect(plant), top + TOWER_PLANT_ROOM_M, Roof::Structure);
    plant.on_roof = true;
    parts.push(plant);
    Building { parts, storey, style: 0, roof_color: roof_color(&TOWER_ROOFS, rng), tower: true, solar: false }
}

/// The city drawn into per-texel maps at heightmap resolution.
struct Maps {
    /// Building index + 1, 0 for ground.
    owner: Vec<u32>,
    /// Roof height in metres before parapets and roughness.
    level: Vec<f32>,
    /// Roof codes.
    roof: Vec<u8>,
    /// `FLAG_*` bits.
    flags: Vec<u8>,
    /// Final heights in metres.
    heights: Vec<f32>,
}

impl Maps {
    fn rasterise(city: &City) -> Maps {
        let n = (SIDE * SIDE) as usize;
        let (mut owner, mut level, mut roof) = (vec![0u32; n], vec![0f32; n], vec![0u8; n]);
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
        let mut flags = vec![0u8; n];
        let mut heights = vec![0f32; n];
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
                let grain = hash(x as u32, y as u32, 11);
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

/// The facade map (see [`crate::facade::map`]): per building texel its style, storey
/// height and the storeys its column spans; no entry on the ground.
fn facade_map(city: &City, maps: &Maps) -> Result<ColorTexture> {
    let texels = maps
        .owner
        .iter()
        .zip(&maps.level)
        .map(|(&o, &l)| {
            if o == 0 {
                return Ok(NO_FACADE);
            }
            let b = &city.buildings[o as usize - 1];
            let levels = (l / b.storey).round().clamp(1.0, 255.0) as u8;
            Ok(FacadeTexel::new(b.style as u32, b.storey, levels)?.encode())
        })
        .collect::<Result<_>>()?;
    ColorTexture::new(HEIGHT_SIDE, HEIGHT_SIDE, texels)
}

/// For each heightmap column (or row), the index of the street that covers it.
fn street_lookup(streets: &[Street]) -> Vec<Option<usize>> {
    let mut out = vec![None; SIDE as usize];
    for (i, s) in streets.iter().enumerate() {
        for c in s.start.max(0)..s.end().min(SIDE) {
            out[c as usize] = Some(i);
        }
    }
    out
}

/// For each colour column (or row), the distance in metres to the nearest street band.
fn street_distance(streets: &[Street]) -> Vec<f32> {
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

fn shade(c: [u8; 3], f: f32) -> [u8; 4] {
    let m = |v: u8| (v as f32 * f).clamp(0.0, 255.0) as u8;
    [m(c[0]), m(c[1]), m(c[2]), 255]
}

/// Whether colour coordinate `p` (metres across a street) is on a line at `at` metres,
/// one colour texel wide.
fn on_line(p: f32, at: f32) -> bool {
    (p * COLOR_RATIO as f32).floor() == (at * COLOR_RATIO as f32).floor()
}

/// The markings on a street at `across` metres from its edge and `along` metres along
/// it, `to_cross` metres from the nearest crossing street: white or yellow, or `None`.
fn marking(s: &Street, across: f32, along: f32, to_cross: f32) -> Option<[u8; 3]> {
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

fn color_texture(city: &City, maps: &Maps, salt: u32) -> Result<ColorTexture> {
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
    ColorTexture::from_fn(COLOR_SIDE, COLOR_SIDE, |x, y| {
        let (i, j) = (x / COLOR_RATIO, y / COLOR_RATIO);
        let k = (j * HEIGHT_SIDE + i) as usize;
        let grain = hash(x, y, salt);
        let jitter = |c: [u8; 3], amount: f32| shade(c, 1.0 + amount * (grain - 0.5));
        // World position in metres, x east and y south from the north-west corner.
        let (px, py) = ((x as f32 + 0.5) / COLOR_RATIO as f32, (y as f32 + 0.5) / COLOR_RATIO as f32);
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
                        marking(s, px - s.start as f32, py, to_y_street[y as usize])
                    }
                    (None, Some(s)) => {
                        let s = &city.y_streets[s];
                        marking(s, py - s.start as f32, px, to_x_street[x as usize])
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;
    use std::sync::OnceLock;
    use std::time::Instant;

    /// The default city, built once for all tests.
    fn city() -> &'static Scene {
        static SCENE: OnceLock<Scene> = OnceLock::new();
        SCENE.get_or_init(|| default_city().unwrap())
    }

    /// The default city's layout and maps.
    fn layout() -> &'static (City, Maps) {
        static LAYOUT: OnceLock<(City, Maps)> = OnceLock::new();
        LAYOUT.get_or_init(|| {
            let city = City::generate(DEFAULT_SEED);
            let maps = Maps::rasterise(&city);
            (city, maps)
        })
    }

    #[test]
    fn generation_is_quick() {
        let start = Instant::now();
        let scene = city_scene(DEFAULT_SEED, None).unwrap();
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let (h, t) = (&scene.heightfield, &scene.texture);
        eprintln!(
            "city: {}x{} heightmap, {}x{} texture and facade map generated in {ms:.0} ms",
            h.width(),
            h.height(),
            t.width(),
            t.height()
        );
        // Generous: a loaded test machine must not fail this; it is ~0.15 s unloaded.
        assert!(ms < 10_000.0, "{ms} ms");
    }

    #[test]
    fn same_seed_same_city_other_seed_other_city() {
        let (a, b, c) = (city_scene(7, None).unwrap(), city_scene(7, None).unwrap(), city_scene(8, None).unwrap());
        assert_eq!(a.heightfield, b.heightfield);
        assert_eq!(a.texture, b.texture);
        assert_eq!(a.facade_map, b.facade_map);
        assert_ne!(a.heightfield, c.heightfield);
        assert_ne!(a.texture, c.texture);
        assert_ne!(a.heightfield, city().heightfield);
    }

    #[test]
    fn the_city_is_a_square_kilometre_at_one_texel_per_metre() {
        let scene = city();
        assert_eq!(scene.name, "city");
        assert_eq!(scene.attribution, None);
        assert_eq!((scene.heightfield.width(), scene.heightfield.height()), (1024, 1024));
        assert_eq!((scene.texture.width(), scene.texture.height()), (COLOR_SIDE, COLOR_SIDE));
        let facade = scene.facade_map.as_ref().unwrap();
        assert_eq!((facade.width(), facade.height()), (1024, 1024));
        assert_eq!(scene.base.min, Vec2::splat(-512.0));
        assert_eq!(scene.base.max, Vec2::splat(512.0));
        assert_eq!(scene.height_scale(), DEFAULT_HEIGHT_SCALE);
        let tall = city_scene(DEFAULT_SEED, Some(300.0)).unwrap();
        assert_eq!(tall.height_scale(), 300.0);
        assert_eq!(tall.heightfield, scene.heightfield);
        assert!(city_scene(DEFAULT_SEED, Some(0.0)).is_err());
        assert!(city_scene(DEFAULT_SEED, Some(f32::NAN)).is_err());
    }

    #[test]
    fn a_few_towers_stand_among_mostly_low_buildings() {
        let scene = city();
        let (city, maps) = layout();
        // Each building's highest texel, in metres, read back from the scene.
        let mut top: HashMap<u32, f32> = HashMap::new();
        for (&o, &v) in maps.owner.iter().zip(scene.heightfield.values()) {
            if o != 0 {
                let t = top.entry(o).or_insert(0.0);
                *t = t.max(v * scene.height_scale());
            }
        }
        let towers = top.values().filter(|&&t| t > TOWER_MIN_M).count();
        let max = top.values().copied().fold(0.0, f32::max);
        let low = city.buildings.iter().filter(|b| b.roof_height() / b.storey < 8.5).count();
        let parks = city.blocks.iter().filter(|b| matches!(b.1, BlockKind::Park { .. })).count();
        let merged = city.blocks.iter().filter(|b| b.0.w() > 130 || b.0.h() > 130).count();
        eprintln!(
            "city: {} blocks ({merged} merged, {parks} parks), {} buildings, {towers} towers, {low} of 8 storeys or \
             fewer, tallest {max:.1} m",
            city.blocks.len(),
            top.len(),
        );
        assert_eq!(top.len(), city.buildings.len(), "every building stands on the map");
        assert!((3..=10).contains(&towers), "{towers}");
        assert!(city.buildings.iter().filter(|b| b.tower).all(|b| b.top() > TOWER_MIN_M && b.top() < 150.0));
        assert!(max > 120.0 && max < DEFAULT_HEIGHT_SCALE, "{max}");
        assert!(low as f32 >= 0.8 * city.buildings.len() as f32, "{low} of {}", city.buildings.len());
        assert!(city.buildings.len() > 500, "{}", city.buildings.len());
        assert!(parks == 2 && city.blocks.iter().any(|b| b.1 == BlockKind::Plaza));
        // Storeys are 3-4 m on low buildings, and whole decimetres.
        for b in &city.buildings {
            let dm = b.storey * 10.0;
            assert!((30.0..=42.0).contains(&dm) && (dm - dm.round()).abs() < 1e-3, "{}", b.storey);
        }
    }

    #[test]
    fn footprints_and_roofs_are_varied() {
        let (city, _) = layout();
        let parts = || city.buildings.iter().flat_map(|b| &b.parts);
        let count = |f: &dyn Fn(&Part) -> bool| parts().filter(|p| f(p)).count();
        let minus = count(&|p| matches!(p.shape, Shape::Minus(..)));
        let gables = count(&|p| matches!(p.roof, Roof::Gable { .. }));
        let sheds = count(&|p| matches!(p.roof, Roof::Shed { .. }));
        let plant_rooms = count(&|p| p.roof == Roof::Structure);
        let round = city.buildings.iter().filter(|b| b.tower && matches!(b.parts[0].shape, Shape::Disc { .. })).count();
        let stepped = city
            .buildings
            .iter()
            .filter(|b| b.tower && matches!(b.parts[0].shape, Shape::Rect(_)) && b.parts.len() > 2)
            .count();
        let two_part = city
            .buildings
            .iter()
            .filter(|b| !b.tower && b.parts.iter().filter(|p| p.roof == Roof::Flat).count() > 1)
            .count();
        eprintln!(
            "city: {minus} L-shaped or courtyard parts, {two_part} two-part buildings, {gables} gable and {sheds} shed \
             roofs, {plant_rooms} plant rooms, {round} round and {stepped} stepped towers"
        );
        assert!(minus > 20 && gables > 5 && sheds > 0 && plant_rooms > 20 && two_part > 5, "too little variety");
        assert!(round > 0 && stepped > 0, "{round} round, {stepped} stepped");
    }

    #[test]
    fn flat_roofs_are_rough_with_parapets() {
        let scene = city();
        let (_, maps) = layout();
        let h = |i: usize| scene.heightfield.values()[i] * scene.height_scale();
        let mut inner = 0;
        for k in 0..maps.owner.len() {
            if maps.roof[k] & ROOF_KIND != ROOF_FLAT {
                continue;
            }
            if maps.flags[k] & FLAG_PARAPET != 0 {
                assert!((h(k) - maps.level[k] - PARAPET_M).abs() < 1e-3);
            } else {
                let below = maps.level[k] - h(k);
                assert!((0.0..=ROOF_ROUGHNESS_M + 1e-3).contains(&below), "{below}");
                inner += 1;
            }
            // Every flat roof texel on a building's outline is a parapet.
            if maps.flags[k] & FLAG_OUTLINE != 0 {
                assert!(maps.flags[k] & FLAG_PARAPET != 0);
            }
        }
        assert!(inner > 100_000);
        // Roughness: neighbouring roof texels differ, by less than the roughness.
        let k = (0..maps.owner.len())
            .find(|&k| {
                maps.roof[k] == ROOF_FLAT
                    && maps.flags[k] == 0
                    && maps.flags[k + 1] == 0
                    && maps.owner[k + 1] == maps.owner[k]
                    && maps.level[k + 1] == maps.level[k]
            })
            .unwrap();
        assert!(h(k) != h(k + 1) && (h(k) - h(k + 1)).abs() < ROOF_ROUGHNESS_M);
    }

    #[test]
    fn avenues_are_ground_from_edge_to_edge() {
        let scene = city();
        let (city, _) = layout();
        let h = &scene.heightfield;
        let inside = |s: &&Street| s.avenue && s.end() <= SIDE;
        let (xs, ys): (Vec<_>, Vec<_>) =
            (city.x_streets.iter().filter(inside).collect(), city.y_streets.iter().filter(inside).collect());
        assert!(!xs.is_empty() && !ys.is_empty());
        for s in xs {
            assert_eq!(s.width, AVENUE_WIDTH);
            for i in s.start..s.end() {
                assert!((0..HEIGHT_SIDE).all(|j| h.at(i as u32, j) == 0.0), "column {i}");
            }
        }
        for s in ys {
            for j in s.start..s.end() {
                assert!((0..HEIGHT_SIDE).all(|i| h.at(i, j as u32) == 0.0), "row {j}");
            }
        }
    }

    #[test]
    fn the_facade_map_marks_exactly_the_buildings() {
        let scene = city();
        let facade = scene.facade_map.as_ref().unwrap();
        let mut styles = [0usize; 256];
        for (f, &v) in facade.texels().iter().zip(scene.heightfield.values()) {
            assert_eq!(f[3], 255);
            assert_eq!(f[0] != 0, v > 0.0, "{f:?} at height {v}");
            if f[0] != 0 {
                assert!((1..=FACADE_STYLES as u8).contains(&f[0]), "{f:?}");
                assert!((25..=60).contains(&f[1]), "{f:?}");
                assert!(f[2] >= 1, "{f:?}");
                styles[f[0] as usize] += 1;
            } else {
                assert_eq!(f, &[0, 0, 0, 255]);
            }
        }
        assert!(styles[1..=FACADE_STYLES as usize].iter().all(|&n| n > 0), "every style is used: {styles:?}");
        // The storeys a texel spans match its roof: levels x storey height is within
        // half a storey of the texel's height.
        for (f, &v) in facade.texels().iter().zip(scene.heightfield.values()) {
            if f[0] != 0 {
                let (storey, levels, h) = (f[1] as f32 / 10.0, f[2] as f32, v * scene.height_scale());
                assert!((levels * storey - h).abs() <= 0.5 * storey + PARAPET_M + 0.1, "{f:?} at {h} m");
            }
        }
    }

    /// FNV-1a, 64 bits: a stable fingerprint of a map's bytes.
    fn fingerprint(bytes: impl Iterator<Item = u8>) -> u64 {
        bytes.fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
    }

    /// The default city is pinned: these fingerprints were taken before the generator
    /// was reorganised (issue 8), so a refactor that changes one texel fails here.
    /// Change them only with a change that means to alter the city, and say so.
    #[test]
    fn the_default_city_is_pinned() {
        let scene = city();
        let height = fingerprint(scene.heightfield.values().iter().flat_map(|v| v.to_bits().to_le_bytes()));
        let texture = fingerprint(scene.texture.texels().iter().flatten().copied());
        let facade = scene.facade_map.as_ref().unwrap().texels();
        // The facade map's storey heights, levels and alpha; its styles are pinned below.
        let storeys = fingerprint(facade.iter().flat_map(|t| [t[1], t[2], t[3]]));
        let all = fingerprint(facade.iter().flatten().copied());
        assert_eq!(height, 0x7d2c_1129_e3e7_4c11, "heightfield {height:#018x}");
        assert_eq!(texture, 0x713c_ab25_0c3d_d7fb, "texture {texture:#018x}");
        assert_eq!(storeys, 0x6f65_7505_9252_cd9c, "facade storeys and levels {storeys:#018x}");
        // Before issue 8 the atlas had four styles (fingerprint 0xe422_b0d7_3cb5_b705);
        // with eight, low buildings draw from all eight: only the R channel changed.
        assert_eq!(all, 0x769a_d4e4_7905_906d, "facade map {all:#018x}");
    }

    #[test]
    fn any_seed_builds_a_valid_city() {
        for seed in [0, 1, 0xdead_beef, u64::MAX] {
            let city = City::generate(seed);
            let maps = Maps::rasterise(&city);
            assert!(maps.heights.iter().all(|h| (0.0..DEFAULT_HEIGHT_SCALE).contains(h)), "seed {seed}");
            assert!(city.buildings.iter().filter(|b| b.tower).count() >= 3, "seed {seed}");
            assert!(facade_map(&city, &maps).is_ok());
        }
    }
}
