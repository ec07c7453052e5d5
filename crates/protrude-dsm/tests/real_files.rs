//! GeoTIFFs written by GDAL (shipped in `data/`, see its README): their tags, GeoKeys
//! and nodata as real tools write them.

use protrude_dsm::{build_terrain, no_progress, ImportOptions};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data").join(name)
}

#[test]
fn gdal_byte_raster_in_utm() {
    let t = build_terrain(&data("rasterio-byte.tif"), &ImportOptions::default(), &mut no_progress).unwrap();
    let r = &t.report;
    assert_eq!(r.heightmap_size, [20, 20]);
    assert_eq!(r.resolution_m, [60.0, 60.0]);
    assert!(r.georeference.contains("EPSG:26711") && r.georeference.contains("NAD27 / UTM zone 11N"), "{r}");
    assert_eq!(r.elevation_range_m, [74.0, 255.0]);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

#[test]
fn gdal_float_raster_with_nodata() {
    let t = build_terrain(&data("rasterio-float-nodata.tif"), &ImportOptions::default(), &mut no_progress).unwrap();
    let r = &t.report;
    assert_eq!(r.heightmap_size, [13, 12]);
    assert_eq!(r.resolution_m, [500.0, 500.0]);
    assert_eq!((r.nodata_samples, r.filled), (58, 58));
    assert!(r.elevation_range_m[0] >= 0.0 && r.elevation_range_m[1] <= 0.25 + 1e-6, "{r}");
}
