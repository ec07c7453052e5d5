//! Texel sizes and heights in metres from each kind of georeference and unit.

use protrude::scene::geo::{LatLon, Projection};
use protrude_dsm::{build_terrain, no_progress, ImportOptions};
use protrude_test_support::geotiff::{Format, Georef, TestTiff};
use protrude_test_support::scratch;

fn import(tiff: &TestTiff, name: &str) -> protrude_dsm::Terrain {
    let dir = scratch(name);
    let path = tiff.write(&dir, &format!("{name}.tif"));
    build_terrain(&path, &ImportOptions::default(), &mut no_progress).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-9)
}

#[test]
fn a_projected_raster_in_metres_keeps_its_size() {
    let t = import(&TestTiff::new(Format::F32), "projected");
    assert_eq!(t.report.resolution_m, [0.5, 0.5]);
    assert_eq!(t.report.extent_m, [32.0, 24.0]);
    assert_eq!(t.base.size(), glam::Vec2::new(32.0, 24.0));
    assert!(t.report.georeference.contains("EPSG:25832 (projected, metre)"), "{}", t.report.georeference);
    assert!(t.report.warnings.is_empty(), "{:?}", t.report.warnings);
    // Ground at the 2nd percentile: the terrain's lowest ground, 10.25 m.
    assert!((t.report.ground_m - 10.25).abs() < 0.01, "{}", t.report.ground_m);
    assert!((t.height_scale as f64 - 50.0).abs() < 0.01, "{}", t.height_scale);
}

#[test]
fn a_raster_in_a_transverse_mercator_grid_is_placed_on_the_earth() {
    // ETRS-TM35FIN over central Helsinki, and the German grid with the zone before the
    // easting (EPSG:4647) over Hamburg; a CRS without a known inverse stays unplaced.
    for (epsg, corner, want) in [
        (3067u16, [385_700.0, 6_672_000.0], Some((60.17, 24.94))),
        (4647, [32_566_000.0, 5_934_000.0], Some((53.55, 10.0))),
        (2263, [980_000.0, 200_000.0], None),
    ] {
        let mut tiff = TestTiff::new(Format::F32);
        tiff.georef = Georef::Projected { epsg, texel: [0.5, 0.5], corner, unit: None };
        let t = import(&tiff, &format!("tm-{epsg}"));
        match want {
            Some((lat, lon)) => {
                let geo = t.geo.unwrap_or_else(|| panic!("EPSG:{epsg} is placed"));
                assert!((geo.lat - lat).abs() < 0.02 && (geo.lon - lon).abs() < 0.03, "EPSG:{epsg}: {geo:?}");
            }
            None => assert!(t.geo.is_none(), "EPSG:{epsg} has no inverse here"),
        }
    }
}

#[test]
fn feet_are_converted_horizontally_and_vertically() {
    let mut tiff = TestTiff::new(Format::F32);
    tiff.georef = Georef::Projected { epsg: 2263, texel: [2.0, 2.0], corner: [980_000.0, 200_000.0], unit: Some(9003) };
    tiff.vertical_unit = Some(9002);
    let t = import(&tiff, "feet");
    let us_foot = 1200.0 / 3937.0;
    assert!(close(t.report.resolution_m[0], 2.0 * us_foot, 1e-12), "{:?}", t.report.resolution_m);
    assert!(close(t.height_scale as f64, 50.0 * 0.3048, 1e-5), "{}", t.height_scale);
    assert!(t.report.vertical_unit.contains("foot"), "{}", t.report.vertical_unit);
}

#[test]
fn a_geographic_raster_is_converted_to_metres_about_its_centre() {
    let mut tiff = TestTiff::new(Format::I16);
    let (lon0, lat0, d) = (24.9, 60.2, 1e-5);
    tiff.georef = Georef::Geographic { texel_deg: [2.0 * d, d], corner: [lon0, lat0] };
    let t = import(&tiff, "geographic");
    let centre = LatLon { lat: lat0 - 24.0 * d, lon: lon0 + 64.0 * d };
    let p = Projection::new(centre);
    let east = p.project(LatLon { lat: centre.lat, lon: centre.lon + 2.0 * d }).x;
    let north = p.project(LatLon { lat: centre.lat + d, lon: centre.lon }).y;
    assert!(close(t.report.resolution_m[0], east, 1e-6), "{:?} vs {east}", t.report.resolution_m);
    assert!(close(t.report.resolution_m[1], north, 1e-6), "{:?} vs {north}", t.report.resolution_m);
    // At 60°N a degree of longitude is about half a degree of latitude.
    assert!(close(t.report.resolution_m[0] / t.report.resolution_m[1], 2.0 * centre.lat.to_radians().cos(), 0.01));
    assert!(t.report.georeference.contains("EPSG:4326 (geographic"), "{}", t.report.georeference);
    // The scene is georeferenced about the same centre: a world point maps back to the
    // latitude and longitude of the texel it lies over.
    let geo = t.geo.expect("a north-up geographic raster gives a georeference");
    let (lat, lon) = geo.lat_lon(glam::Vec2::new(east as f32 * 10.0, north as f32 * -4.0));
    assert!(close(lat, centre.lat - 4.0 * d, 1e-9) && close(lon, centre.lon + 20.0 * d, 1e-9), "{lat} {lon}");
}

#[test]
fn a_model_transformation_gives_the_texel_size() {
    let mut tiff = TestTiff::new(Format::U16);
    let mut m = [0.0; 16];
    (m[0], m[3], m[5], m[7], m[15]) = (0.25, 500_000.0, -0.25, 6_000_000.0, 1.0);
    tiff.georef = Georef::Transform(m);
    let t = import(&tiff, "transform");
    assert_eq!(t.report.resolution_m, [0.25, 0.25]);
    assert!(t.report.georeference.contains("EPSG:32633"), "{}", t.report.georeference);
}

#[test]
fn missing_georeference_and_keys_are_assumed_and_said() {
    let mut tiff = TestTiff::new(Format::U8);
    tiff.georef = Georef::None;
    let t = import(&tiff, "no-georef");
    assert_eq!(t.report.resolution_m, [1.0, 1.0]);
    assert!(t.report.warnings.iter().any(|w| w.contains("1 x 1 m")), "{:?}", t.report.warnings);
    assert!(t.report.vertical_unit.contains("assumed"), "{}", t.report.vertical_unit);

    let mut tiff = TestTiff::new(Format::U8);
    tiff.georef = Georef::NoKeys { texel: [1e-5, 1e-5], corner: [10.0, 50.0] };
    let t = import(&tiff, "no-keys-degrees");
    assert!(t.report.warnings.iter().any(|w| w.contains("look like degrees")), "{:?}", t.report.warnings);
    assert!(t.report.resolution_m[0] < 1.0 && t.report.resolution_m[1] > 1.0);

    let mut tiff = TestTiff::new(Format::U8);
    tiff.georef = Georef::NoKeys { texel: [2.0, 2.0], corner: [400_000.0, 5_000_000.0] };
    let t = import(&tiff, "no-keys-metres");
    assert_eq!(t.report.resolution_m, [2.0, 2.0]);
    assert!(t.report.warnings.iter().any(|w| w.contains("projected metres")), "{:?}", t.report.warnings);
}

#[test]
fn a_navd88_feet_vertical_crs_without_a_unit_key_is_in_feet() {
    let mut tiff = TestTiff::new(Format::F32);
    tiff.vertical_crs = Some(6360);
    let t = import(&tiff, "navd88-ftus");
    assert!(close(t.height_scale as f64, 50.0 * 1200.0 / 3937.0, 1e-5), "{}", t.height_scale);
}
