//! An extract read as a region ([`OsmRegion`]) gives, block by block, the texels of the
//! whole-city import: on random cities (seeded) of overlapping buildings, parts, holes,
//! irregular footprints, streets and areas, cut into random blocks, and on the shipped
//! Helsinki extract cut into tiles.

mod common;

use common::Synth;
use protrude::random::Rng;
use protrude::region::{quantise_height, BlockRect, Region};
use protrude_osm::{build_city, no_progress, City, ImportOptions, OsmData, OsmRegion};

/// A random city around 60.17 N: buildings of all sizes (some overlapping, some with
/// parts inside them, some irregular), streets of several classes and green and water
/// areas, within about 400 m.
fn random_city(seed: u64) -> OsmData {
    let mut rng = Rng::new(seed);
    let mut s = Synth::new("random.osm.pbf");
    let (lat0, lon0) = (60.17, 24.94);
    let at =
        |rng: &mut Rng| (lat0 + f64::from(rng.range(-0.0018, 0.0018)), lon0 + f64::from(rng.range(-0.0036, 0.0036)));
    for _ in 0..60 {
        let (lat, lon) = at(&mut rng);
        let (w, h) = (f64::from(rng.range(4.0, 60.0)), f64::from(rng.range(4.0, 60.0)));
        let height = format!("{}", rng.int(3, 80));
        let levels = format!("{}", rng.int(1, 20));
        let tags: Vec<(&str, &str)> = match rng.int(0, 3) {
            0 => vec![("height", &height)],
            1 => vec![("building:levels", &levels)],
            _ => vec![],
        };
        s.building(lat, lon, w, h, &tags);
        if rng.chance(0.3) {
            // A part inside it, lower or taller.
            let ring = s.rect(lat, lon, w * 0.4, h * 0.4);
            let part_height = format!("{}", rng.int(2, 90));
            s.way(&ring, &[("building:part", "yes"), ("height", &part_height)]);
        }
    }
    for _ in 0..15 {
        // Irregular footprints: a random star-shaped polygon.
        let (lat, lon) = at(&mut rng);
        let n = rng.int(5, 12);
        let mut ring: Vec<i64> = (0..n)
            .map(|k| {
                let a = k as f32 / n as f32 * std::f32::consts::TAU;
                let r = rng.range(0.00005, 0.0003);
                s.node(lat + f64::from(r * a.sin()), lon + f64::from(2.0 * r * a.cos()))
            })
            .collect();
        ring.push(ring[0]);
        s.way(&ring, &[("building", "yes"), ("height", "20")]);
    }
    for class in ["primary", "residential", "footway", "service"] {
        for _ in 0..3 {
            let (a, b, c) = (at(&mut rng), at(&mut rng), at(&mut rng));
            let line = [s.node(a.0, a.1), s.node(b.0, b.1), s.node(c.0, c.1)];
            s.way(&line, &[("highway", class)]);
        }
    }
    for (key, value) in [("leisure", "park"), ("natural", "water"), ("landuse", "forest")] {
        let (lat, lon) = at(&mut rng);
        let ring = s.rect(lat, lon, f64::from(rng.range(30.0, 200.0)), f64::from(rng.range(30.0, 200.0)));
        s.way(&ring, &[(key, value)]);
    }
    s.data()
}

/// Fails unless `region`'s block `rect` holds the texels of the whole `city` there.
fn assert_block_matches(region: &OsmRegion, city: &City, rect: BlockRect) {
    let block = region.block(rect).unwrap();
    let w = city.heightfield.width() as usize;
    let (values, colour, facade) = (city.heightfield.values(), city.texture.texels(), city.facade_map.texels());
    let block_facade = block.facade.as_ref().expect("an OSM region has a facade map");
    for j in 0..rect.height as usize {
        for i in 0..rect.width as usize {
            let (k, g) = (j * rect.width as usize + i, (rect.y as usize + j) * w + rect.x as usize + i);
            let at = (rect.x as usize + i, rect.y as usize + j);
            assert_eq!(block.heights[k], quantise_height(values[g]), "height at {at:?} in {rect:?}");
            assert_eq!(block.colour[k], colour[g], "colour at {at:?} in {rect:?}");
            assert_eq!(block_facade[k], facade[g], "facade at {at:?} in {rect:?}");
        }
    }
}

#[test]
fn random_blocks_of_random_cities_are_the_whole_imports_texels() {
    let options = ImportOptions::default();
    for seed in 1..=4u64 {
        let data = random_city(seed);
        let city = build_city(&data, &options, &mut no_progress).unwrap();
        let region = OsmRegion::new(data.clone(), &options).unwrap();
        let info = region.info();
        assert_eq!((info.width, info.height), (city.heightfield.width(), city.heightfield.height()));
        assert_eq!((info.base, info.height_scale, info.geo), (city.base, city.height_scale, city.geo));
        assert!(info.has_facade && info.attribution == city.attribution);
        let mut rng = Rng::new(seed * 7919);
        for _ in 0..12 {
            let width = rng.int(1, 300.min(info.width as i32)) as u32;
            let height = rng.int(1, 300.min(info.height as i32)) as u32;
            let x = rng.int(0, (info.width - width) as i32) as u32;
            let y = rng.int(0, (info.height - height) as i32) as u32;
            assert_block_matches(&region, &city, BlockRect { x, y, width, height });
        }
        // The corners, where the roof outline meets the grid's edge.
        let (w, h) = (info.width, info.height);
        assert_block_matches(&region, &city, BlockRect { x: 0, y: 0, width: 7, height: 5 });
        assert_block_matches(&region, &city, BlockRect { x: w - 5, y: h - 7, width: 5, height: 7 });
    }
}

#[test]
fn helsinki_in_tiles_is_the_whole_import() {
    let data = protrude_osm::pbf::read(&common::helsinki(), &mut no_progress).unwrap();
    let options = ImportOptions::default();
    let city = build_city(&data, &options, &mut no_progress).unwrap();
    let region = OsmRegion::new(data.clone(), &options).unwrap();
    let (w, h) = (region.info().width, region.info().height);
    let side = 384;
    for y in (0..h).step_by(side as usize) {
        for x in (0..w).step_by(side as usize) {
            let rect = BlockRect { x, y, width: side.min(w - x), height: side.min(h - y) };
            assert_block_matches(&region, &city, rect);
        }
    }
    assert!(region.block(BlockRect { x: w - 1, y: 0, width: 2, height: 1 }).is_err(), "a block past the edge");
}

#[test]
fn a_region_read_from_its_file_on_disk_is_the_one_read_into_memory() {
    let options = ImportOptions::default();
    let path = common::helsinki();
    let data = protrude_osm::pbf::read(&path, &mut no_progress).unwrap();
    let memory = OsmRegion::new(data, &options).unwrap();
    let disk = OsmRegion::open(&path, &options, &mut no_progress).unwrap();
    assert_eq!(disk.info(), memory.info());
    let (a, b) = (disk.report(), memory.report());
    assert_eq!(
        (a.buildings, a.parts, a.streets, &a.warnings, &a.skipped),
        (b.buildings, b.parts, b.streets, &b.warnings, &b.skipped)
    );
    let (w, h) = (disk.info().width, disk.info().height);
    for rect in
        [BlockRect { x: 0, y: 0, width: w, height: h }, BlockRect { x: w / 3, y: h / 4, width: 97, height: 301 }]
    {
        let (x, y) = (disk.block(rect).unwrap(), memory.block(rect).unwrap());
        assert!(x.heights == y.heights && x.colour == y.colour && x.facade == y.facade, "{rect:?}");
    }
}
