//! Buildings: their parts, roofs, storeys, facade styles and roof colours; the low-rise
//! buildings on lots and the towers.

use super::shapes::{Rect, Shape};
use crate::facade::{FacadeStyle, FACADE_STYLES};
use crate::random::{texel_hash as hash, Rng};

/// Plant rooms stand this far above a low roof, in metres.
pub(super) const PLANT_ROOM_M: f32 = 3.0;

/// Plant rooms stand this far above a tower's roof, in metres.
pub(super) const TOWER_PLANT_ROOM_M: f32 = 4.5;

/// The tallest tower roof, in metres: with its plant room and roughness it stays below
/// [`super::DEFAULT_HEIGHT_SCALE`].
pub(super) const TOWER_MAX_M: f32 = 144.0;

pub(super) const TOWER_MIN_M: f32 = 60.0;

// Roof codes, one per building texel: the kind in the low two bits, then flags.
pub(super) const ROOF_FLAT: u8 = 1;

pub(super) const ROOF_STRUCTURE: u8 = 2;

pub(super) const ROOF_SLOPED: u8 = 3;

pub(super) const ROOF_KIND: u8 = 3;

pub(super) const ROOF_ALONG_X: u8 = 4;

pub(super) const ROOF_SIDE_B: u8 = 8;

pub(super) const ROOF_SHED: u8 = 16;

pub(super) const FLAT_ROOFS: [[u8; 3]; 8] = [
    [150, 150, 146],
    [122, 122, 126],
    [96, 98, 104],
    [152, 140, 122],
    [118, 128, 120],
    [176, 170, 160],
    [136, 116, 100],
    [104, 110, 122],
];

pub(super) const TOWER_ROOFS: [[u8; 3]; 4] = [[84, 90, 102], [110, 114, 122], [70, 74, 80], [128, 124, 118]];

pub(super) const TILE_ROOFS: [[u8; 3]; 4] = [[168, 84, 64], [146, 70, 54], [86, 90, 100], [128, 94, 78]];

pub(super) const METAL_ROOFS: [[u8; 3]; 2] = [[150, 156, 160], [96, 124, 130]];

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Roof {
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
pub(super) struct Part {
    pub(super) shape: Shape,
    pub(super) height: f32,
    pub(super) roof: Roof,
    pub(super) on_roof: bool,
}

impl Part {
    pub(super) fn new(shape: Shape, height: f32, roof: Roof) -> Self {
        Part { shape, height, roof, on_roof: false }
    }

    /// The roof height at texel `(x, y)` and its roof code.
    pub(super) fn roof_at(&self, x: i32, y: i32) -> (f32, u8) {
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
    pub(super) fn top(&self) -> f32 {
        let b = self.shape.bounds();
        match self.roof {
            Roof::Flat | Roof::Structure => self.height,
            Roof::Gable { along_x, pitch } => self.height + pitch * 0.5 * if along_x { b.h() } else { b.w() } as f32,
            Roof::Shed { rise, .. } => self.height + rise,
        }
    }
}

#[derive(Clone, Debug)]
pub(super) struct Building {
    pub(super) parts: Vec<Part>,
    /// Storey height in metres (whole decimetres).
    pub(super) storey: f32,
    /// Facade style, `1..=FACADE_STYLES`.
    pub(super) style: u8,
    pub(super) roof_color: [u8; 3],
    pub(super) tower: bool,
    pub(super) solar: bool,
}

impl Building {
    /// The main roof's height (the tallest part that is not a rooftop structure).
    #[cfg(test)]
    pub(super) fn roof_height(&self) -> f32 {
        self.parts.iter().filter(|p| p.roof != Roof::Structure).map(|p| p.height).fold(0.0, f32::max)
    }

    /// The highest point of the building.
    #[cfg(test)]
    pub(super) fn top(&self) -> f32 {
        self.parts.iter().map(Part::top).fold(0.0, f32::max)
    }
}

/// A storey height in `lo..hi` metres, in whole decimetres.
pub(super) fn storey_height(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    (rng.range(lo, hi) * 10.0).round() / 10.0
}

/// The facade style of building `id`: a hash over all styles; towers concrete with
/// ribbon windows or a glass curtain wall.
pub(super) fn style_of(id: usize, tower: bool) -> u8 {
    let h = (hash(id as u32, 0x0051_71e5, 3) * 65536.0) as u32;
    let style = if tower {
        [FacadeStyle::GlassCurtain, FacadeStyle::ConcreteRibbon][(h % 2) as usize].number()
    } else {
        1 + h % FACADE_STYLES
    };
    style as u8
}

/// A palette colour, each channel jittered by up to 6%.
pub(super) fn roof_color(palette: &[[u8; 3]], rng: &mut Rng) -> [u8; 3] {
    let c = palette[rng.int(0, palette.len() as i32 - 1) as usize];
    c.map(|v| (v as f32 * rng.range(0.94, 1.06)).clamp(0.0, 255.0) as u8)
}

/// A low-rise building on `lot`: a rectangle, an L, a courtyard building or two parts,
/// around `mean` storeys; `None` where the lot is too small.
pub(super) fn low_building(lot: Rect, mean: f32, rng: &mut Rng) -> Option<Building> {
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
pub(super) const TOWER_KINDS: i32 = 3;

/// A tower of about `height` metres on `lot`, of kind `kind` (see [`TOWER_KINDS`]),
/// with a plant room on top.
pub(super) fn tower(lot: Rect, height: f32, kind: i32, rng: &mut Rng) -> Building {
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
