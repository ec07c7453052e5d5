//! The geometry and raster pipeline on in-memory OSM data: footprints, holes, heights,
//! overlaps, building parts, projection far from the equator and across the
//! antimeridian, and bad buildings that are skipped or warned about while the rest of the
//! city is imported.

mod common;

use common::Synth;
use glam::Vec2;
use protrude::import::Error as ImportError;
use protrude_osm::model::LatLon;
use protrude_osm::{build_city, no_progress, City, Error, ImportOptions, OsmData, SkipReason};

fn build(data: &OsmData) -> City {
    build_city(data, &ImportOptions::default(), &mut no_progress).unwrap_or_else(|e| panic!("import failed: {e}"))
}

/// The texel of the city's images under a world point.
fn texel(city: &City, p: Vec2) -> (u32, u32) {
    let uv = city.base.uv(p);
    let (w, h) = (city.heightfield.width(), city.heightfield.height());
    (((uv.x * w as f32) as u32).min(w - 1), ((uv.y * h as f32) as u32).min(h - 1))
}

fn height_at(city: &City, at: LatLon) -> f32 {
    let (i, j) = texel(city, city.world_position(at));
    city.heightfield.at(i, j) * city.height_scale
}

fn facade_at(city: &City, at: LatLon) -> [u8; 4] {
    let (i, j) = texel(city, city.world_position(at));
    city.facade_map.texels()[(j * city.facade_map.width() + i) as usize]
}

fn color_at(city: &City, at: LatLon) -> [u8; 4] {
    let (i, j) = texel(city, city.world_position(at));
    city.texture.texels()[(j * city.texture.width() + i) as usize]
}

fn ll(lat: f64, lon: f64) -> LatLon {
    LatLon { lat, lon }
}

fn assert_close(got: f32, want: f32, what: &str) {
    assert!((got - want).abs() < 1e-3, "{what}: got {got}, want {want}");
}

fn building_texels(city: &City) -> usize {
    city.heightfield.values().iter().filter(|&&v| v > 0.0).count()
}

#[test]
fn a_building_becomes_a_column_of_its_height_with_roof_and_facade() {
    let mut s = Synth::new("one.osm.pbf");
    s.building(60.17, 24.94, 40.0, 20.0, &[("height", "24"), ("building:levels", "6")]);
    s.building(60.1705, 24.94, 10.0, 10.0, &[("building:levels", "2")]);
    s.building(60.1695, 24.94, 10.0, 10.0, &[]);
    let city = build(&s.data());
    let r = &city.report;
    assert_eq!((r.buildings, r.measured, r.estimated, r.defaulted), (3, 1, 1, 1), "{r}");
    assert_eq!(city.height_scale, 24.0);
    assert_close(height_at(&city, ll(60.17, 24.94)), 24.0, "");
    assert!((height_at(&city, ll(60.1705, 24.94)) - 6.0).abs() < 1e-3);
    assert!((height_at(&city, ll(60.1695, 24.94)) - 9.0).abs() < 1e-3);
    assert_close(height_at(&city, ll(60.17, 24.9408)), 0.0, "east of the building is ground");
    // The 40 x 20 m footprint at 1 m per texel, give or take its outline.
    let big = city.heightfield.values().iter().filter(|&&v| v == 1.0).count();
    assert!((big as f64 - 800.0).abs() < 70.0, "{big} texels");
    // Facade: an atlas style, storey height 24 m / 6 levels = 4 m, 6 levels.
    let f = facade_at(&city, ll(60.17, 24.94));
    assert!(
        (1..=protrude::facade::FACADE_STYLES as u8).contains(&f[0]) && f[1] == 40 && f[2] == 6 && f[3] == 255,
        "{f:?}"
    );
    assert_eq!(facade_at(&city, ll(60.1705, 24.94))[1..3], [30, 2]);
    assert_eq!(facade_at(&city, ll(60.1695, 24.94))[1..3], [30, 0]);
    assert_eq!(facade_at(&city, ll(60.17, 24.9408)), [0, 0, 0, 255]);
    // Roofs are not the ground colour; the ground is.
    assert_ne!(color_at(&city, ll(60.17, 24.94))[..3], protrude_osm::palette::GROUND);
    assert_eq!(color_at(&city, ll(60.17, 24.9408))[..3], protrude_osm::palette::GROUND);
    // The base quad is the extent in metres, centred on the origin, plus the margin.
    assert_eq!(city.base.min, -city.base.max);
    let size = city.base.size();
    // 40 m wide; 111 m between the outer buildings' centres plus their 10 m; 2 x 20 m margin.
    assert!((size.x - 80.0).abs() < 2.0 && (size.y - 161.0).abs() < 2.0, "{size}");
    let scene = city.to_scene().unwrap();
    assert_eq!(scene.attribution.as_deref(), Some("© OpenStreetMap contributors, ODbL 1.0"));
    assert!(scene.facade_map.is_some());
}

#[test]
fn multipolygon_from_reversed_ways_keeps_its_courtyard_open() {
    let mut s = Synth::new("courtyard");
    // A 60 x 60 m block split into two outer ways (the second reversed), with a
    // 20 x 20 m courtyard made of two inner ways.
    let outer = s.rect(60.17, 24.94, 60.0, 60.0); // sw, se, ne, nw, sw
    let inner = s.rect(60.17, 24.94, 20.0, 20.0);
    let a = s.way(&[outer[0], outer[1], outer[2]], &[]);
    let b = s.way(&[outer[0], outer[3], outer[2]], &[]); // reversed: sw -> nw -> ne
    let c = s.way(&inner[0..3], &[]);
    let d = s.way(&[inner[2], inner[3], inner[0]], &[]);
    let id = s.id();
    s.multipolygon(
        id,
        &[(a, "outer"), (c, "inner"), (b, "outer"), (d, "inner")],
        &[("building", "apartments"), ("height", "15")],
    );
    let city = build(&s.data());
    assert_eq!((city.report.buildings, city.report.from_relations), (1, 1), "{}", city.report);
    assert!(city.report.warnings.is_empty(), "{:?}", city.report.warnings);
    assert_close(height_at(&city, ll(60.17, 24.94)), 0.0, "the courtyard is open");
    let in_wing = ll(60.17 + 20.0 / 111_132.0, 24.94);
    assert_close(height_at(&city, in_wing), 15.0, "");
    let texels = building_texels(&city);
    assert!((texels as f64 - 3200.0).abs() < 150.0, "{texels} texels, expected 60² - 20²");
}

#[test]
fn overlapping_footprints_take_the_taller_and_parts_replace_their_outline() {
    let mut s = Synth::new("overlap");
    s.building(60.17, 24.94, 40.0, 40.0, &[("height", "10")]);
    s.building(60.17, 24.9403, 20.0, 20.0, &[("height", "30")]); // overlaps the east half
                                                                 // A building with a 50 m tower part and a 6 m podium part, its outline 20 m.
    let outline = s.rect(60.172, 24.94, 40.0, 40.0);
    s.way(&outline, &[("building", "yes"), ("height", "20")]);
    let tower = s.rect(60.172, 24.9397, 10.0, 10.0);
    s.way(&tower, &[("building:part", "yes"), ("height", "50")]);
    let podium = s.rect(60.172, 24.9403, 16.0, 16.0);
    s.way(&podium, &[("building:part", "yes"), ("height", "6"), ("min_height", "0")]);
    let city = build(&s.data());
    assert_eq!((city.report.buildings, city.report.parts), (3, 2), "{}", city.report);
    assert_close(height_at(&city, ll(60.17, 24.9397)), 10.0, "");
    assert_close(height_at(&city, ll(60.17, 24.9403)), 30.0, "the taller building wins the overlap");
    assert_close(height_at(&city, ll(60.172, 24.9397)), 50.0, "the tower part");
    assert_close(height_at(&city, ll(60.172, 24.9403)), 6.0, "the podium part, lower than its outline");
    assert_close(height_at(&city, ll(60.172 + 15.0 / 111_132.0, 24.94)), 20.0, "outline where no part is");
    assert_eq!(city.height_scale, 50.0);
}

#[test]
fn an_unparseable_height_is_a_warning_naming_the_way_and_the_value() {
    let mut s = Synth::new("bad-height");
    let bad = s.building(60.17, 24.94, 20.0, 20.0, &[("height", "tall"), ("building:levels", "4")]);
    let worse = s.building(60.1705, 24.94, 20.0, 20.0, &[("height", "-7 m")]);
    s.building(60.1695, 24.94, 20.0, 20.0, &[("height", "40'")]);
    let city = build(&s.data());
    let r = &city.report;
    assert_eq!((r.buildings, r.measured, r.estimated, r.defaulted), (3, 1, 1, 1), "{r}");
    let w = r.warnings.join("\n");
    assert!(w.contains(&format!("way {bad}")) && w.contains("'tall'") && w.contains("building:levels"), "{w}");
    assert!(w.contains(&format!("way {worse}")) && w.contains("'-7 m'") && w.contains("negative"), "{w}");
    assert_close(height_at(&city, ll(60.17, 24.94)), 12.0, "4 levels of 3 m");
    assert!((height_at(&city, ll(60.1695, 24.94)) - 12.192).abs() < 1e-3, "40 feet");
}

#[test]
fn a_self_intersecting_footprint_is_warned_about_and_drawn_even_odd() {
    let mut s = Synth::new("bow-tie");
    let r = s.rect(60.17, 24.94, 30.0, 30.0); // sw, se, ne, nw
    let bow = s.way(&[r[0], r[2], r[1], r[3], r[0]], &[("building", "yes"), ("height", "12")]);
    s.building(60.1705, 24.94, 20.0, 20.0, &[("height", "9")]);
    let city = build(&s.data());
    let rep = &city.report;
    assert_eq!((rep.buildings, rep.self_intersecting), (2, 1), "{rep}");
    assert!(rep.warnings.iter().any(|w| w.contains(&format!("way {bow}")) && w.contains("itself")), "{rep}");
    // The two triangles of the bow tie (left and right of the crossing) are filled.
    let west = ll(60.17, 24.94 - 10.0 / 55_500.0);
    let south = ll(60.17 - 10.0 / 111_132.0, 24.94);
    assert_close(height_at(&city, west), 12.0, "");
    assert_close(height_at(&city, south), 0.0, "");
    assert_close(height_at(&city, ll(60.1705, 24.94)), 9.0, "the rest is imported");
}

#[test]
fn degenerate_open_and_incomplete_buildings_are_skipped_and_the_rest_imported() {
    let mut s = Synth::new("skips");
    s.building(60.17, 24.94, 20.0, 20.0, &[("height", "10")]);
    let a = s.node(60.171, 24.94);
    let b = s.node(60.171, 24.9402);
    let two = s.way(&[a, b, a], &[("building", "yes")]);
    let line = s.way(&[a, b], &[("building", "yes")]);
    let r = s.rect(60.172, 24.94, 20.0, 20.0);
    let missing = s.way(&[r[0], r[1], 999_999, r[3], r[0]], &[("building", "yes")]);
    let rel = s.id();
    s.multipolygon(rel, &[(888_888, "outer")], &[("building", "yes")]);
    let city = build(&s.data());
    let rep = &city.report;
    assert_eq!(rep.buildings, 1, "{rep}");
    assert_eq!(rep.skipped.get(&SkipReason::Degenerate), Some(&1));
    assert_eq!(rep.skipped.get(&SkipReason::NotClosed), Some(&1));
    assert_eq!(rep.skipped.get(&SkipReason::MissingNodes), Some(&1));
    assert_eq!(rep.skipped.get(&SkipReason::MissingMembers), Some(&1));
    let w = rep.warnings.join("\n");
    for needle in [
        format!("way {two}: it has only 2 distinct nodes"),
        format!("way {line}: tagged building but not closed"),
        format!("way {missing}: 1 of its nodes is missing from the data (first: node 999999)"),
        format!("relation {rel}: 1 member way missing from the data (first: way 888888)"),
    ] {
        assert!(w.contains(&needle), "'{needle}' in {w}");
    }
    assert_close(height_at(&city, ll(60.17, 24.94)), 10.0, "");
}

#[test]
fn no_buildings_is_an_error_that_says_so() {
    let mut s = Synth::new("park.osm.pbf");
    let r = s.rect(60.17, 24.94, 100.0, 100.0);
    s.way(&r, &[("leisure", "park")]);
    let e = build_city(&s.data(), &ImportOptions::default(), &mut no_progress).unwrap_err();
    assert!(matches!(e, Error::NoBuildings { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("park.osm.pbf") && text.contains("no buildings"), "{text}");

    // Buildings that are all unusable: still no buildings, and the reasons are given.
    let a = s.node(60.1, 24.9);
    s.way(&[a, a, a], &[("building", "yes")]);
    let text = build_city(&s.data(), &ImportOptions::default(), &mut no_progress).unwrap_err().to_string();
    assert!(text.contains("no buildings") && text.contains("fewer than 3 distinct nodes"), "{text}");
}

/// Exact lengths on the WGS84 ellipsoid: along a parallel, and along a meridian
/// (Simpson's rule over the meridional radius of curvature).
mod wgs84 {
    const A: f64 = 6_378_137.0;
    const F: f64 = 1.0 / 298.257_223_563;

    fn e2() -> f64 {
        F * (2.0 - F)
    }

    pub fn parallel(lat: f64, dlon: f64) -> f64 {
        let s = lat.to_radians().sin();
        A / (1.0 - e2() * s * s).sqrt() * lat.to_radians().cos() * dlon.to_radians()
    }

    pub fn meridian(lat0: f64, lat1: f64) -> f64 {
        let m = |phi: f64| {
            let s = phi.sin();
            A * (1.0 - e2()) / (1.0 - e2() * s * s).powf(1.5)
        };
        let (a, b) = (lat0.to_radians(), lat1.to_radians());
        let n = 1000;
        let h = (b - a) / n as f64;
        let mut sum = m(a) + m(b);
        for k in 1..n {
            sum += m(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }
}

fn node_position(city: &City, data: &OsmData, id: i64) -> (LatLon, Vec2) {
    let p = data.nodes[&id];
    (p, city.world_position(p))
}

#[test]
fn far_north_at_78_degrees_distances_are_right_within_half_a_percent() {
    let mut s = Synth::new("svalbard");
    let a = s.rect(78.0, 15.0, 400.0, 200.0);
    s.way(&a, &[("building", "yes")]);
    let b = s.rect(78.045, 15.2, 100.0, 300.0); // about 5 km north, 4.6 km east
    s.way(&b, &[("building", "yes")]);
    let data = s.data();
    let city = build(&data);
    let check = |what: &str, got: f32, exact: f64| {
        let err = (got as f64 - exact).abs() / exact;
        assert!(err < 0.005, "{what}: {got:.2} m, exactly {exact:.2} m, error {:.3} %", err * 100.0);
    };
    for ring in [&a, &b] {
        let (sw, sw_w) = node_position(&city, &data, ring[0]);
        let (se, se_w) = node_position(&city, &data, ring[1]);
        let (nw, nw_w) = node_position(&city, &data, ring[3]);
        check("east-west edge", se_w.x - sw_w.x, wgs84::parallel(sw.lat, se.lon - sw.lon));
        check("north-south edge", nw_w.y - sw_w.y, wgs84::meridian(sw.lat, nw.lat));
    }
    let (a_sw, a_w) = node_position(&city, &data, a[0]);
    let (b_sw, b_w) = node_position(&city, &data, b[0]);
    check("north-south between buildings", b_w.y - a_w.y, wgs84::meridian(a_sw.lat, b_sw.lat));
    // East-west between the buildings, measured along the parallel halfway between them.
    let mid = 0.5 * (a_sw.lat + b_sw.lat);
    check("east-west between buildings", b_w.x - a_w.x, wgs84::parallel(mid, b_sw.lon - a_sw.lon));
    // The footprint's texel count matches its area.
    let area = wgs84::parallel(78.0, data.nodes[&a[1]].lon - data.nodes[&a[0]].lon)
        * wgs84::meridian(data.nodes[&a[0]].lat, data.nodes[&a[3]].lat)
        + wgs84::parallel(78.045, data.nodes[&b[1]].lon - data.nodes[&b[0]].lon)
            * wgs84::meridian(data.nodes[&b[0]].lat, data.nodes[&b[3]].lat);
    let texels = building_texels(&city) as f64;
    assert!((texels - area).abs() / area < 0.01, "{texels} texels for {area:.0} m²");
}

#[test]
fn beyond_85_degrees_is_a_clear_error() {
    let mut s = Synth::new("pole.osm.pbf");
    s.building(86.0, 10.0, 20.0, 20.0, &[]);
    let e = build_city(&s.data(), &ImportOptions::default(), &mut no_progress).unwrap_err();
    assert!(matches!(e, Error::Latitude { .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("pole.osm.pbf") && text.contains("latitude 85.9999") && text.contains("±85°"), "{text}");
}

#[test]
fn an_extract_across_the_antimeridian_stays_compact() {
    let mut s = Synth::new("fiji");
    let west = s.rect(-16.5, 179.99, 30.0, 30.0);
    s.way(&west, &[("building", "yes")]);
    let east = s.rect(-16.5, -179.99, 30.0, 30.0);
    s.way(&east, &[("building", "yes")]);
    // A building straddling the antimeridian itself, about 60 m wide.
    let dlon = 30.0 / (111_320.0 * 16.5f64.to_radians().cos());
    let across = [
        s.node(-16.5005, 180.0 - dlon),
        s.node(-16.5005, -180.0 + dlon),
        s.node(-16.4995, -180.0 + dlon),
        s.node(-16.4995, 180.0 - dlon),
    ];
    s.way(&[across[0], across[1], across[2], across[3], across[0]], &[("building", "yes"), ("height", "20")]);
    let city = build(&s.data());
    let r = &city.report;
    assert_eq!(r.buildings, 3, "{r}");
    // 0.02° of longitude at 16.5°S is about 2.13 km; plus the buildings and margins.
    assert!(r.extent_m[0] > 2100.0 && r.extent_m[0] < 2250.0, "extent {:?}", r.extent_m);
    assert!(r.extent_m[1] < 200.0, "extent {:?}", r.extent_m);
    let (w, w_w) = node_position(&city, &s.data(), west[0]);
    let (e, e_w) = node_position(&city, &s.data(), east[0]);
    let exact = wgs84::parallel(w.lat, 0.02);
    assert!(e_w.x > w_w.x, "the east building lies east");
    assert!(((e_w.x - w_w.x) as f64 - exact).abs() / exact < 0.005, "{} vs {exact}", e_w.x - w_w.x);
    assert_eq!(e.lat, w.lat);
    let straddling = city.heightfield.values().iter().filter(|&&v| v == 1.0).count() as f64;
    let area = 2.0 * wgs84::parallel(-16.5, dlon) * wgs84::meridian(-16.5005, -16.4995);
    assert!((straddling - area).abs() / area < 0.05, "{straddling} texels for {area:.0} m²");
    let origin = city.origin();
    assert!(origin.lon.abs() > 179.9, "origin {origin:?}");
}

#[test]
fn options_out_of_range_and_oversized_rasters_are_errors() {
    let mut s = Synth::new("big");
    s.building(60.0, 24.0, 20.0, 20.0, &[]);
    s.building(60.0, 25.0, 20.0, 20.0, &[]); // 55 km apart
    for (name, options) in [
        ("resolution", ImportOptions { resolution_m: 0.0, ..Default::default() }),
        ("resolution", ImportOptions { resolution_m: f64::NAN, ..Default::default() }),
        ("storey height", ImportOptions { storey_height_m: -3.0, ..Default::default() }),
        ("default height", ImportOptions { default_height_m: f64::INFINITY, ..Default::default() }),
    ] {
        let e = build_city(&s.data(), &options, &mut no_progress).unwrap_err();
        assert!(matches!(e, Error::Import(ImportError::InvalidOption { .. })) && e.to_string().contains(name), "{e}");
    }
    let e = build_city(&s.data(), &ImportOptions::default(), &mut no_progress).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("--resolution 3.5"), "{e}");
    let coarse = ImportOptions { resolution_m: 3.5, ..Default::default() };
    let city = build_city(&s.data(), &coarse, &mut no_progress).unwrap();
    assert!(city.heightfield.width() <= protrude::scene::MAX_IMAGE_SIDE);
}

#[test]
fn streets_water_and_parks_color_the_ground() {
    let mut s = Synth::new("ground");
    s.building(60.17, 24.94, 20.0, 20.0, &[]);
    // Buildings to the north and south make the grid cover the park and the pond.
    s.building(60.1715, 24.94, 10.0, 10.0, &[]);
    s.building(60.1685, 24.94, 10.0, 10.0, &[]);
    let park = s.rect(60.171, 24.94, 60.0, 40.0);
    s.way(&park, &[("leisure", "park")]);
    let pond = s.rect(60.1692, 24.9395, 30.0, 20.0);
    let pond_way = s.way(&pond, &[]);
    let id = s.id();
    s.multipolygon(id, &[(pond_way, "outer")], &[("natural", "water")]);
    let a = s.node(60.17, 24.9385);
    let b = s.node(60.17, 24.9415);
    s.way(&[a, b], &[("highway", "residential")]);
    let c = s.node(60.1695, 24.9385);
    let d = s.node(60.1695, 24.9415);
    s.way(&[c, d], &[("highway", "primary"), ("tunnel", "yes")]);
    let city = build(&s.data());
    let r = &city.report;
    assert_eq!((r.green_areas, r.water_areas, r.streets), (1, 1, 1), "{r}");
    let ground = protrude_osm::palette::GROUND;
    let park_color = color_at(&city, ll(60.171, 24.94));
    assert!(park_color[1] > park_color[0] && park_color[1] > park_color[2], "green: {park_color:?}");
    let pond_color = color_at(&city, ll(60.1692, 24.9395));
    assert!(pond_color[2] > pond_color[0], "blue: {pond_color:?}");
    let street = color_at(&city, ll(60.17, 24.9388));
    assert!(street[..3] != ground && street[0] == street[1], "grey asphalt: {street:?}");
    assert_eq!(color_at(&city, ll(60.1695, 24.9388))[..3], ground, "tunnels are not drawn");
}

#[test]
fn facade_styles_survive_the_png_the_importer_writes_and_the_loader_reads() {
    use protrude::facade::{facade_at, FacadeTexel, FACADE_STYLES};
    let mut s = Synth::new("styles.osm.pbf");
    // A grid of 48 small buildings: enough that every style is drawn.
    for k in 0..48 {
        let (row, col) = ((k / 8) as f64, (k % 8) as f64);
        s.building(60.17 + row * 0.0003, 24.94 + col * 0.0006, 12.0, 12.0, &[("building:levels", "3")]);
    }
    let city = build(&s.data());
    let dir = common::scratch("facade-round-trip");
    protrude_osm::write_scene(&city, &dir, true, &mut no_progress).unwrap();
    let scene = protrude::scene::file::load(&dir.join("scene.toml")).unwrap();
    let map = scene.facade_map.as_ref().unwrap();
    assert_eq!(map, &city.facade_map, "the facade map reads back texel for texel");
    // The georeference reads back too, and maps a building's world position to the
    // latitude and longitude it was imported from.
    let geo = scene.geo.expect("an imported city is georeferenced");
    let corner = protrude_osm::LatLon { lat: 60.17 + 5.0 * 0.0003, lon: 24.94 + 7.0 * 0.0006 };
    let (lat, lon) = geo.lat_lon(city.world_position(corner));
    assert!((lat - corner.lat).abs() < 1e-7 && (lon - corner.lon).abs() < 1e-7, "{lat} {lon} vs {corner:?}");
    let mut seen = vec![0usize; FACADE_STYLES as usize + 1];
    let (w, h) = (map.width(), map.height());
    for (k, (written, read)) in city.facade_map.texels().iter().zip(map.texels()).enumerate() {
        let decoded = FacadeTexel::decode(*read).unwrap();
        assert_eq!(FacadeTexel::decode(*written).unwrap(), decoded);
        let Some(t) = decoded else { continue };
        seen[t.style() as usize] += 1;
        // What the renderers read at this texel is the style written.
        let uv = Vec2::new((k as u32 % w) as f32 + 0.5, (k as u32 / w) as f32 + 0.5) / Vec2::new(w as f32, h as f32);
        assert_eq!(facade_at(Some(map), uv, Vec2::ONE), (t.style(), Vec2::splat(3.0)));
    }
    assert!(seen[1..].iter().all(|&n| n > 0), "every style is drawn: {seen:?}");
}
