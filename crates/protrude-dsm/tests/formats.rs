//! Every sample format, layout, compression and predictor reads back the elevations
//! written, holes filled and counted.

use protrude_dsm::{build_terrain, no_progress, ImportOptions, Terrain};
use protrude_test_support::geotiff::{Comp, Format, Layout, Pred, TestTiff};
use protrude_test_support::scratch;

/// The elevations of the terrain, metres, from its heightfield.
fn elevations(t: &Terrain) -> Vec<f64> {
    let g = t.report.ground_m;
    t.heightfield.values().iter().map(|&v| g + v as f64 * t.height_scale as f64).collect()
}

/// Imports `tiff` and checks every texel that was not a hole against what was written.
fn check(tiff: &TestTiff, name: &str, dir: &std::path::Path) -> Terrain {
    let path = tiff.write(dir, name);
    let t = build_terrain(&path, &ImportOptions::default(), &mut no_progress).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(t.report.heightmap_size, [tiff.width, tiff.height], "{name}");
    let got = elevations(&t);
    let ground = t.report.ground_m;
    // Exact up to float rounding, except below the ground (clamped to it).
    let tolerance = t.report.step_m + 1e-3;
    for (k, (&want, &have)) in tiff.values.iter().zip(&got).enumerate() {
        if want.is_nan() || want == tiff.format.nodata() {
            continue;
        }
        let want = want.max(ground);
        assert!((want - have).abs() <= tolerance, "{name}: texel {k}: wrote {want}, read {have}");
    }
    t
}

/// [`check`]s `tiff`, and that the report names its layout with `says`.
fn check_layout(tiff: &TestTiff, name: &str, dir: &std::path::Path, says: &str) {
    let t = check(tiff, name, dir);
    assert!(t.report.layout.contains(says), "{name}: {}", t.report.layout);
}

#[test]
fn every_format_in_strips_with_every_compression_reads_back() {
    let dir = scratch("strips");
    for format in Format::ALL {
        for comp in Comp::ALL {
            let tiff = TestTiff::coded(format, Layout::Strips(8), comp, Pred::None);
            check_layout(&tiff, &format!("{format:?}-{comp:?}.tif"), &dir, "strips of");
        }
        // The horizontal predictor on integers (the encoder refuses it on floats).
        if !format.is_float() {
            for comp in [Comp::Lzw, Comp::Deflate] {
                let tiff = TestTiff::coded(format, Layout::Strips(8), comp, Pred::Horizontal);
                check_layout(&tiff, &format!("{format:?}-{comp:?}-pred2.tif"), &dir, "horizontal predictor");
            }
        }
    }
}

#[test]
fn every_format_in_tiles_with_every_compression_and_predictor_reads_back() {
    let dir = scratch("tiles");
    for format in Format::ALL {
        let preds: &[Pred] =
            if format.is_float() { &[Pred::None, Pred::FloatingPoint] } else { &[Pred::None, Pred::Horizontal] };
        for comp in Comp::ALL {
            for &pred in preds {
                // 64x48 in tiles of 48x32: the right and bottom tiles are padded.
                let tiff = TestTiff::coded(format, Layout::Tiles(48, 32), comp, pred);
                check_layout(&tiff, &format!("{format:?}-{comp:?}-{pred:?}-tiles.tif"), &dir, "tiles of 48x32");
            }
        }
    }
}

#[test]
fn the_floating_point_predictor_in_strips_reads_back() {
    let dir = scratch("fp-strips");
    for format in [Format::F32, Format::F64] {
        for comp in [Comp::Lzw, Comp::Deflate] {
            let tiff = TestTiff::coded(format, Layout::HandStrips(5), comp, Pred::FloatingPoint);
            check_layout(&tiff, &format!("{format:?}-{comp:?}-pred3.tif"), &dir, "floating-point predictor");
        }
    }
}

#[test]
fn nodata_and_nan_holes_are_filled_from_their_neighbours_and_counted() {
    let dir = scratch("holes");
    for format in Format::ALL {
        for nodata_tag in [true, false] {
            if !format.is_float() && !nodata_tag {
                continue; // an integer raster's holes need the tag
            }
            let mut tiff = TestTiff::new(format);
            tiff.nodata_tag = nodata_tag;
            tiff.layout = Layout::Tiles(32, 16);
            tiff.comp = Comp::Deflate;
            let holes = tiff.with_holes();
            let name = format!("{format:?}-nodata-{nodata_tag}.tif");
            let t = check(&tiff, &name, &dir);
            assert_eq!(t.report.nodata_samples, holes.len() as u64, "{name}");
            assert_eq!(t.report.filled, holes.len() as u64, "{name}");
            // A filled texel lies within its neighbours' range.
            let e = elevations(&t);
            let k = holes[4]; // (41, 31): inside the 35 m building's south edge region or ground
            let w = tiff.width as usize;
            let around: Vec<f64> =
                [k - w - 1, k - w, k - w + 1, k + w - 1, k + w, k + w + 1].iter().map(|&q| e[q]).collect();
            let (lo, hi) = around.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            assert!(e[k] >= lo - 1e-3 && e[k] <= hi + 1e-3, "{name}: filled {} outside {lo}..{hi}", e[k]);
        }
    }
}

#[test]
fn bigtiff_files_read_back() {
    let dir = scratch("bigtiff");
    for format in [Format::I16, Format::F32] {
        let mut tiff = TestTiff::new(format);
        tiff.big = true;
        tiff.comp = Comp::Deflate;
        check(&tiff, &format!("{format:?}-big.tif"), &dir);
    }
}
