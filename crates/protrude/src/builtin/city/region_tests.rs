//! The N-km city: repeatable blocks, districts generated alone, avenues across borders.

use super::district::{avenue_start, district_city, AVENUES_PER_KM};
use super::layout::ROAD;
use super::*;
use crate::facade::NO_FACADE;
use crate::region::{BlockRect, Region, SceneRegion};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

const SEED: u64 = 77;

/// A 3 km city whose cache holds all nine districts, shared by the tests.
fn city3() -> &'static CityRegion {
    static CITY: OnceLock<CityRegion> = OnceLock::new();
    CITY.get_or_init(|| CityRegion::new(SEED, 3, None).unwrap().with_cache(9))
}

/// Its nine districts, row by row, generated on two threads.
fn districts3() -> &'static [Arc<District>] {
    static DISTRICTS: OnceLock<Vec<Arc<District>>> = OnceLock::new();
    DISTRICTS.get_or_init(|| {
        let city = city3();
        let half = |range: std::ops::Range<u32>| move || range.map(|k| city.cached(k % 3, k / 3).unwrap()).collect();
        std::thread::scope(|s| {
            let a = s.spawn(half(0..5));
            let b: Vec<_> = half(5..9)();
            let mut all: Vec<_> = a.join().unwrap();
            all.extend(b);
            all
        })
    })
}

fn district(dx: u32, dy: u32) -> &'static District {
    &districts3()[(dy * 3 + dx) as usize]
}

fn height(d: &District, x: u32, y: u32) -> u16 {
    d.heights[(y * DISTRICT_SIDE + x) as usize]
}

#[test]
fn the_same_seed_gives_the_same_blocks_another_seed_others() {
    let rect = BlockRect { x: 300, y: 1100, width: 64, height: 40 };
    let (a, b) = (CityRegion::new(5, 2, None).unwrap(), CityRegion::new(5, 2, None).unwrap());
    let c = CityRegion::new(6, 2, None).unwrap();
    let (a, b, c) = (a.block(rect).unwrap(), b.block(rect).unwrap(), c.block(rect).unwrap());
    assert_eq!(a, b);
    assert_eq!((a.heights.len(), a.colour.len(), a.facade.as_ref().unwrap().len()), (2560, 10240, 2560));
    assert_ne!(a.heights, c.heights);
    assert_ne!(a.colour, c.colour);
}

#[test]
fn a_block_across_borders_is_made_of_the_districts_pieces() {
    let city = city3();
    for rect in [
        BlockRect { x: 1000, y: 1000, width: 48, height: 48 },
        BlockRect { x: 1000, y: 2040, width: 1100, height: 9 },
        BlockRect { x: 2047, y: 0, width: 2, height: 3072 },
    ] {
        let block = city.block(rect).unwrap();
        let facade = block.facade.as_ref().unwrap();
        for j in 0..rect.height {
            for i in 0..rect.width {
                let (x, y) = (rect.x + i, rect.y + j);
                let d = district(x / DISTRICT_SIDE, y / DISTRICT_SIDE);
                let (lx, ly) = (x % DISTRICT_SIDE, y % DISTRICT_SIDE);
                let k = (j * rect.width + i) as usize;
                assert_eq!(block.heights[k], height(d, lx, ly), "height at ({x}, {y})");
                assert_eq!(facade[k], d.facade.texels()[(ly * DISTRICT_SIDE + lx) as usize], "facade at ({x}, {y})");
                for (ci, cj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let c = block.colour[((2 * j + cj) * 2 * rect.width + 2 * i + ci) as usize];
                    let want = d.colour.texels()[((2 * ly + cj) * 2 * DISTRICT_SIDE + 2 * lx + ci) as usize];
                    assert_eq!(c, want, "colour at ({x}, {y}) + ({ci}, {cj})");
                }
            }
        }
    }
}

#[test]
fn avenues_run_on_across_district_borders() {
    let layouts: Vec<_> = (0..9).map(|k| district_city(SEED, 3, k % 3, k / 3).1).collect();
    let (mut crossings, mut avenues) = (0, [0; 2]);
    for axis in 0..2u32 {
        for line in 0..3 * AVENUES_PER_KM {
            let Some(start) = avenue_start(SEED, axis, line) else { continue };
            avenues[axis as usize] += 1;
            let start = start as u32;
            // The district band it lies in, and the cross-band where it meets each border.
            let (band, at) = (start / DISTRICT_SIDE, start % DISTRICT_SIDE);
            assert!(at >= 60 && at + 20 + 60 <= DISTRICT_SIDE, "avenue {axis}/{line} at {start}");
            for other in 0..3 {
                let (dx, dy) = if axis == 0 { (band, other) } else { (other, band) };
                let (d, layout) = (district(dx, dy), &layouts[(dy * 3 + dx) as usize]);
                // Ground along its whole length through every district it crosses,
                // road over its width at both ends (where it meets the neighbours').
                for along in 0..DISTRICT_SIDE {
                    for across in at..at + 20 {
                        let (x, y) = if axis == 0 { (across, along) } else { (along, across) };
                        assert_eq!(height(d, x, y), 0, "avenue {axis}/{line} in district ({dx}, {dy}) at ({x}, {y})");
                        if !(12..DISTRICT_SIDE - 12).contains(&along) {
                            let k = (y * DISTRICT_SIDE + x) as usize;
                            assert_eq!(layout.ground[k], ROAD, "avenue {axis}/{line} ({dx}, {dy}) at ({x}, {y})");
                        }
                    }
                }
                crossings += (other > 0) as usize;
            }
        }
    }
    eprintln!("city-3km: {avenues:?} avenue lines, {crossings} border crossings");
    assert!(avenues[0] >= 3 && avenues[1] >= 3, "{avenues:?}");
    // Avenue markings continue too: the yellow centre line and the lane dashes (9 m
    // apart, in global metres) fall on the same columns either side of a border,
    // `m` metres north of it and `m` south, for `m` a multiple of 9.
    let start = (0..3 * AVENUES_PER_KM).find_map(|g| avenue_start(SEED, 0, g)).unwrap() as u32;
    let (n, s) = (district(start / DISTRICT_SIDE, 0), district(start / DISTRICT_SIDE, 1));
    let lx = start % DISTRICT_SIDE;
    let marked = |d: &District, row: u32| -> Vec<bool> {
        (2 * lx..2 * (lx + 20)).map(|c| d.colour.texels()[(row * 2 * DISTRICT_SIDE + c) as usize][0] > 150).collect()
    };
    for m in [18, 27, 36, 45] {
        let (north, south) = (marked(n, 2 * (DISTRICT_SIDE - m)), marked(s, 2 * m));
        assert!(north.iter().any(|&b| b), "no marking {m} m north of the border");
        assert_eq!(north, south, "{m} m either side of the border");
    }
}

#[test]
fn nothing_stands_near_a_district_border() {
    // The half street (5 m) and the pavement (3 m) along every border.
    let margin = 8;
    for d in districts3() {
        for y in 0..DISTRICT_SIDE {
            for x in 0..DISTRICT_SIDE {
                let near = x.min(y) < margin || x.max(y) >= DISTRICT_SIDE - margin;
                if near {
                    assert_eq!(height(d, x, y), 0, "district ({}, {}) at ({x}, {y})", d.x, d.y);
                    assert_eq!(d.facade.texels()[(y * DISTRICT_SIDE + x) as usize], NO_FACADE);
                }
            }
        }
    }
}

#[test]
fn districts_differ() {
    let all = districts3();
    for d in all {
        eprintln!(
            "city-3km district ({}, {}): {:<11} {:>4} buildings, {} towers, tallest {:5.1} m, {:4.1}% built",
            d.x,
            d.y,
            d.kind.name(),
            d.buildings,
            d.towers,
            d.tallest_m(),
            100.0 * d.built_share()
        );
        assert!(d.buildings > 100, "district ({}, {}): {} buildings", d.x, d.y, d.buildings);
        assert!(d.tallest_m() < DEFAULT_HEIGHT_SCALE);
    }
    assert_eq!(district(1, 1).kind, DistrictKind::Downtown, "the centre is downtown");
    assert!(district(1, 1).towers >= 5 && district(1, 1).tallest_m() > 120.0);
    let kinds: std::collections::HashSet<_> = all.iter().map(|d| d.kind).collect();
    assert!(kinds.len() >= 2, "{kinds:?}");
    assert!(all.iter().any(|d| d.towers == 0), "some districts have no towers");
    let tallest: Vec<u16> = all.iter().map(|d| *d.heights.iter().max().unwrap()).collect();
    assert!(tallest.iter().any(|&t| t != tallest[0]), "{tallest:?}");
    let shares: Vec<f32> = all.iter().map(|d| d.built_share()).collect();
    let (lo, hi) = shares.iter().fold((1.0f32, 0.0f32), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    assert!(hi - lo > 0.05, "built-up shares {shares:?}");
}

#[test]
fn the_city_says_what_it_is() {
    let info = city3().info();
    assert_eq!(info.name, "city-3km");
    assert_eq!((info.width, info.height, info.colour_ratio), (3072, 3072, 2));
    assert_eq!((info.base.min, info.base.max), (glam::Vec2::splat(-1536.0), glam::Vec2::splat(1536.0)));
    assert_eq!(info.texel_size(), [1.0, 1.0]);
    assert_eq!(info.height_scale, DEFAULT_HEIGHT_SCALE);
    assert!(info.has_facade && info.attribution.is_none() && info.geo.is_none());
    assert_eq!(info.sources, vec!["generated city, seed 77, 3 km".to_string()]);
    // District (1, 2): the middle column, the southern row.
    let d = district(1, 2);
    assert_eq!((d.base.min, d.base.max), (glam::Vec2::new(-512.0, -1536.0), glam::Vec2::new(512.0, -512.0)));
    let big = CityRegion::new(1, MAX_CITY_KM, Some(300.0)).unwrap();
    assert_eq!((big.info().width, big.info().height_scale, big.info().name.as_str()), (262_144, 300.0, "city-256km"));
    assert!(CityRegion::new(1, 2, Some(0.0)).is_err());
}

#[test]
fn sizes_and_rectangles_out_of_range_are_refused() {
    for km in [0, MAX_CITY_KM + 1] {
        let message = CityRegion::new(1, km, None).err().unwrap().to_string();
        assert!(message.contains("city size"), "{message}");
    }
    let message = CityRegion::new(1, 9, None).unwrap().scene().unwrap_err().to_string();
    assert!(message.contains("--city-km 9") && message.contains("tiles build"), "{message}");
    assert!(city3().district(3, 0).is_err() && city3().district(0, 3).is_err());
    assert!(city3().block(BlockRect { x: 3000, y: 0, width: 73, height: 1 }).is_err());
    assert!(city3().block(BlockRect { x: 0, y: 0, width: 0, height: 1 }).is_err());
}

#[test]
fn a_district_is_generated_once_for_its_four_tiles() {
    let city = CityRegion::new(SEED, 2, None).unwrap();
    let tile = |x: u32, y: u32| BlockRect { x, y, width: 512, height: 512 };
    let tiles: Vec<_> = [(1024, 0), (1536, 0), (1024, 512), (1536, 512)].map(|(x, y)| tile(x, y)).into();
    let blocks: Vec<_> = tiles.iter().map(|&t| city.block(t).unwrap()).collect();
    assert_eq!(city.districts_generated(), 1);
    // Four threads at once on another district: still one generation.
    let shared = &city;
    std::thread::scope(|s| {
        for t in &tiles {
            let rect = BlockRect { y: t.y + 1024, ..*t };
            s.spawn(move || shared.block(rect).unwrap());
        }
    });
    assert_eq!(city.districts_generated(), 2);
    // The tiles are the district's quarters.
    let d = city.district(1, 0).unwrap();
    assert_eq!(city.districts_generated(), 2);
    for (b, t) in blocks.iter().zip(&tiles) {
        let (ox, oy) = (t.x - 1024, t.y);
        assert!((0..512).all(|j| (0..512).all(|i| b.heights[j * 512 + i] == height(&d, ox + i as u32, oy + j as u32))));
    }
}

#[test]
fn a_small_city_is_a_scene_of_its_blocks() {
    let city = CityRegion::new(SEED, 1, Some(200.0)).unwrap();
    let start = Instant::now();
    let scene = city.scene().unwrap();
    let ms = start.elapsed().as_secs_f64() * 1e3;
    eprintln!("city-1km: one district generated and assembled into a scene in {ms:.0} ms");
    assert_eq!(scene.name, "city-1km");
    assert_eq!((scene.heightfield.width(), scene.texture.width()), (1024, 2048));
    assert_eq!(scene.height_scale(), 200.0);
    let region = SceneRegion::new(scene, vec![]).unwrap();
    let rect = BlockRect { x: 450, y: 700, width: 100, height: 30 };
    assert_eq!(region.block(rect).unwrap(), city.block(rect).unwrap());
    // Generous: a loaded test machine must not fail this.
    assert!(ms < 20_000.0, "{ms} ms");
}

/// Times district generation against the 1 km city's (run with `--release
/// --include-ignored` for numbers worth reporting).
#[test]
#[ignore]
fn district_generation_time() {
    let start = Instant::now();
    default_city().unwrap();
    let one_km = start.elapsed().as_secs_f64() * 1e3;
    let city = CityRegion::new(SEED, 3, None).unwrap().with_cache(1);
    let mut times = Vec::new();
    for k in 0..9 {
        let start = Instant::now();
        let d = city.district(k % 3, k / 3).unwrap();
        times.push((d.kind.name(), start.elapsed().as_secs_f64() * 1e3));
    }
    let mean = times.iter().map(|t| t.1).sum::<f64>() / times.len() as f64;
    eprintln!("default city {one_km:.0} ms; districts of city-3km: mean {mean:.0} ms, {times:.0?}");
}
