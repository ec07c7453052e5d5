//! One district of the N-km city: its kind, its streets (the global avenues, the
//! half streets along its borders, its own side streets) and its layout, built with
//! the 1 km city's machinery (`layout`, `building`) on a map of the same size.

use super::building::{low_building, TOWER_MAX_M};
use super::layout::{centre_distances, merged_blocks, special_blocks, split, BlockKind, City, Specials, Street};
use super::layout::{AVENUE_WIDTH, PARKING, PAVEMENT, PAVEMENT_WIDTH, STREET_WIDTH, YARD_GRASS, YARD_PAVED};
use super::shapes::Rect;
use super::SIDE;
use crate::random::{mix64, Rng};
use glam::Vec2;

/// Avenue lines per kilometre along each axis, before some are left out.
pub(super) const AVENUES_PER_KM: i64 = 3;

/// An avenue's start moves up to this far (metres) either way from its cell's centre.
const AVENUE_JITTER: i64 = 90;

/// The share of avenue lines left out (each line along its whole length).
const AVENUE_GAPS: f32 = 0.15;

/// What a district is: how dense, how tall, how green.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DistrictKind {
    /// Five to nine towers (the tallest 120-144 m), a plaza, seven or eight storeys
    /// on average at its centre and five at its edges, small blocks.
    Downtown,
    /// One to three towers of 60-115 m, perhaps a plaza, four to six storeys.
    Midtown,
    /// No towers, three to five storeys with yards and front gardens, many perimeter
    /// blocks, two to four parks.
    Residential,
    /// Houses of two or three storeys set back in gardens on large blocks, four to six
    /// parks.
    Suburb,
}

impl DistrictKind {
    /// The kind's name, for reports.
    pub fn name(self) -> &'static str {
        match self {
            DistrictKind::Downtown => "downtown",
            DistrictKind::Midtown => "midtown",
            DistrictKind::Residential => "residential",
            DistrictKind::Suburb => "suburb",
        }
    }
}

/// A district's generation settings, drawn from its kind and its own generator.
#[derive(Clone, Copy, Debug)]
struct Profile {
    /// Mean storeys at the district's centre and at its edge.
    storeys: (f32, f32),
    /// Block sides between side streets, metres.
    block: (f32, f32),
    /// The share of ordinary blocks built as perimeter blocks.
    perimeter: f32,
    /// How ordinary blocks are split into lots and built on.
    lots: Lots,
    specials: Specials,
}

/// How a district's ordinary blocks are split into lots and built on.
#[derive(Clone, Copy, Debug)]
struct Lots {
    /// The largest lot side, metres, drawn per block in `lo..=hi`.
    side: (i32, i32),
    /// A building keeps this far (metres, drawn per lot in `lo..=hi`) inside its lot.
    setback: (i32, i32),
    /// The share of lots left unbuilt.
    empty: f32,
    /// The share of yards that are lawns (the rest paved, a quarter of it parking).
    lawns: f32,
}

impl Profile {
    fn of(kind: DistrictKind, rng: &mut Rng) -> Profile {
        let jitter = rng.range(-0.5, 0.5);
        let (storeys, block, perimeter, lots, specials) = match kind {
            DistrictKind::Downtown => {
                let lots = Lots { side: (22, 40), setback: (0, 0), empty: 0.04, lawns: 0.2 };
                ((7.5, 5.0), (70.0, 100.0), 0.12, lots, specials((5, 9), (120.0, TOWER_MAX_M), 80.0, true, 1, rng))
            }
            DistrictKind::Midtown => {
                let lots = Lots { side: (22, 40), setback: (0, 1), empty: 0.06, lawns: 0.3 };
                let plaza = rng.chance(0.6);
                ((6.0, 4.5), (75.0, 110.0), 0.2, lots, specials((1, 3), (80.0, 115.0), 40.0, plaza, 2, rng))
            }
            DistrictKind::Residential => {
                let lots = Lots { side: (20, 34), setback: (1, 4), empty: 0.08, lawns: 0.55 };
                let plaza = rng.chance(0.2);
                ((4.5, 3.5), (80.0, 120.0), 0.3, lots, specials((0, 0), (0.0, 0.0), 0.0, plaza, 3, rng))
            }
            DistrictKind::Suburb => {
                let lots = Lots { side: (20, 30), setback: (2, 5), empty: 0.1, lawns: 0.85 };
                ((2.8, 2.3), (95.0, 140.0), 0.04, lots, specials((0, 0), (0.0, 0.0), 0.0, false, 5, rng))
            }
        };
        Profile { storeys: (storeys.0 + jitter, storeys.1 + jitter), block, perimeter, lots, specials }
    }
}

/// A district's special blocks: `parks` is the middle of a range of three.
fn specials(towers: (i32, i32), tallest: (f32, f32), spread: f32, plaza: bool, parks: i32, rng: &mut Rng) -> Specials {
    let parks = rng.int(parks - 1, parks + 1) as usize;
    Specials { towers, tallest, spread, plaza, parks, park_distance: 150.0 }
}

impl City {
    /// Splits a block into lots and builds on most of them, as [`Lots`] says.
    fn district_lots(&mut self, interior: Rect, mean: f32, style: &Lots, rng: &mut Rng) {
        let mut lots = Vec::new();
        split(interior, rng.int(style.side.0, style.side.1), rng, &mut lots);
        for lot in lots {
            let yard = match rng.unit() {
                u if u < style.lawns => YARD_GRASS,
                u if u < 1.0 - 0.25 * (1.0 - style.lawns) => YARD_PAVED,
                _ => PARKING,
            };
            self.paint(lot, yard);
            if rng.chance(style.empty) {
                continue;
            }
            let setback = rng.int(style.setback.0, style.setback.1);
            if let Some(b) = low_building(lot.inset(setback), mean, rng) {
                self.push(b);
            }
        }
    }
}

/// District `(dx, dy)`'s own seed: a hash of the city's seed and its indices.
pub(super) fn district_seed(seed: u64, dx: u32, dy: u32) -> u64 {
    mix64(seed ^ mix64(((dx as u64) << 32) | dy as u64))
}

/// A value in `[0, 1)` from a hash of `key`.
fn unit(key: u64) -> f32 {
    (mix64(key) >> 40) as f32 / 16_777_216.0
}

/// How urban the district at `(dx, dy)` of a `km`-km city is, about `0..=1`: high near
/// the city's centre and near the sub-centres (one, of random strength, at a random
/// place in every 8 km x 8 km cell).
fn urbanity(seed: u64, km: u32, dx: u32, dy: u32) -> f32 {
    let p = Vec2::new(dx as f32 + 0.5, dy as f32 + 0.5);
    let centre = Vec2::splat(km as f32 / 2.0);
    let mut u = (-(p - centre).length() / (1.0 + 0.5 * (km as f32).sqrt())).exp();
    let (cx, cy) = ((dx / 8) as i64, (dy / 8) as i64);
    for (ox, oy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (0, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
        let (x, y) = (cx + ox, cy + oy);
        if x < 0 || y < 0 {
            continue;
        }
        let key = seed ^ mix64(0x5eb_c3e7 ^ ((x as u64) << 32 | y as u64));
        let at = Vec2::new(x as f32 * 8.0 + 8.0 * unit(key), y as f32 * 8.0 + 8.0 * unit(key ^ 1));
        let strength = 0.5 + 0.4 * unit(key ^ 2);
        u = u.max(strength * (-(p - at).length() / 1.2).exp());
    }
    u
}

/// The kind of district `(dx, dy)` of a `km`-km city, from its urbanity and a hash of
/// `(seed, dx, dy)`. The district holding the city's centre is always downtown.
pub(super) fn district_kind(seed: u64, km: u32, dx: u32, dy: u32) -> DistrictKind {
    if (dx, dy) == (km / 2, km / 2) {
        return DistrictKind::Downtown;
    }
    let score = 0.55 * urbanity(seed, km, dx, dy) + 0.45 * unit(district_seed(seed, dx, dy) ^ 0x6b1d);
    match score {
        s if s > 0.72 => DistrictKind::Downtown,
        s if s > 0.5 => DistrictKind::Midtown,
        s if s > 0.28 => DistrictKind::Residential,
        _ => DistrictKind::Suburb,
    }
}

/// The global start (texels from the city's west or north edge) of avenue line `line`
/// along `axis` (0: avenues running north-south, bands of columns; 1: east-west, bands
/// of rows), or `None` where the line is left out. Line `g` lies in the `g`-th third
/// of a kilometre, jittered about its centre: a function of the seed, the axis and the
/// line alone, so every district it crosses draws it at the same place. An avenue keeps
/// at least 60 m from every district border.
pub(super) fn avenue_start(seed: u64, axis: u32, line: i64) -> Option<i64> {
    let key = mix64(seed ^ 0xa7e0_0000_0000_0000 ^ ((axis as u64) << 40) ^ line as u64);
    let mut rng = Rng::new(key);
    if rng.chance(AVENUE_GAPS) {
        return None;
    }
    let cell = line * SIDE as i64 / AVENUES_PER_KM;
    let half = SIDE as i64 / AVENUES_PER_KM / 2;
    let jitter = rng.int(-(AVENUE_JITTER as i32), AVENUE_JITTER as i32) as i64;
    Some(cell + half - AVENUE_WIDTH as i64 / 2 + jitter)
}

/// The avenues crossing district `d` along `axis`, in the district's coordinates.
pub(super) fn district_avenues(seed: u64, axis: u32, d: u32) -> Vec<Street> {
    let lines = d as i64 * AVENUES_PER_KM..(d as i64 + 1) * AVENUES_PER_KM;
    lines
        .filter_map(|g| avenue_start(seed, axis, g))
        .map(|s| Street { start: (s - d as i64 * SIDE as i64) as i32, width: AVENUE_WIDTH, avenue: true })
        .collect()
}

/// A district's streets along one axis, in order: half a side street along each
/// border (the other half is the neighbour's), the avenues, and side streets between
/// them making blocks of `block` metres.
fn district_streets(avenues: Vec<Street>, block: (f32, f32), rng: &mut Rng) -> Vec<Street> {
    let half = STREET_WIDTH / 2;
    let mut fixed = vec![Street { start: -half, width: STREET_WIDTH, avenue: false }];
    fixed.extend(avenues);
    fixed.push(Street { start: SIDE - half, width: STREET_WIDTH, avenue: false });
    let mut out = Vec::with_capacity(fixed.len() * 4);
    for pair in fixed.windows(2) {
        out.push(pair[0]);
        let (a, b) = (pair[0].end(), pair[1].start);
        side_streets(a, b, block, rng, &mut out);
    }
    out.push(*fixed.last().unwrap());
    out
}

/// Side streets across the span `a..b`, leaving blocks of about `block` metres.
fn side_streets(a: i32, b: i32, block: (f32, f32), rng: &mut Rng, out: &mut Vec<Street>) {
    let len = (b - a) as f32;
    let pitch = 0.5 * (block.0 + block.1) + STREET_WIDTH as f32;
    let n = ((len + STREET_WIDTH as f32) / pitch).round().max(1.0) as usize;
    let sizes: Vec<f32> = (0..n).map(|_| rng.range(block.0, block.1)).collect();
    let scale = (len - ((n - 1) as i32 * STREET_WIDTH) as f32) / sizes.iter().sum::<f32>();
    let mut cum = 0.0;
    for (k, size) in sizes[..n - 1].iter().enumerate() {
        cum += size * scale;
        let start = a + (cum.round() as i32) + k as i32 * STREET_WIDTH;
        out.push(Street { start, width: STREET_WIDTH, avenue: false });
    }
}

/// District `(dx, dy)` of the `km`-km city of `seed`, laid out alone: its kind and its
/// layout in its own coordinates (`City::origin` its north-west corner).
pub(super) fn district_city(seed: u64, km: u32, dx: u32, dy: u32) -> (DistrictKind, City) {
    let kind = district_kind(seed, km, dx, dy);
    let dseed = district_seed(seed, dx, dy);
    let profile = Profile::of(kind, &mut Rng::new(dseed ^ 0x9f0f_11e5));
    let mut rng = Rng::new(dseed);
    let x_streets = district_streets(district_avenues(seed, 0, dx), profile.block, &mut rng);
    let y_streets = district_streets(district_avenues(seed, 1, dy), profile.block, &mut rng);
    let rects = merged_blocks(&x_streets, &y_streets, &mut rng);
    let dist = centre_distances(&rects);
    let kinds = special_blocks(&rects, &dist, &profile.specials, &mut rng);
    let mut city = City::empty(x_streets, y_streets, rects.len(), [dx * SIDE as u32, dy * SIDE as u32]);
    let (inner, outer) = profile.storeys;
    for (i, rect) in rects.into_iter().enumerate() {
        let ordinary = if rng.chance(profile.perimeter) { BlockKind::Perimeter } else { BlockKind::Lots };
        let block = kinds[i].unwrap_or(ordinary);
        let mean = inner - (inner - outer) * (dist[i] / 600.0).min(1.0) + rng.range(-1.0, 1.0);
        city.paint(rect, PAVEMENT);
        match block {
            BlockKind::Lots => city.district_lots(rect.inset(PAVEMENT_WIDTH), mean, &profile.lots, &mut rng),
            _ => city.build_block(rect.inset(PAVEMENT_WIDTH), block, mean, &mut rng),
        }
        city.blocks.push((rect, block));
    }
    (kind, city)
}
