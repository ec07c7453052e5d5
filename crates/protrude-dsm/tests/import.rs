//! The import as a whole: the scene folder written and loaded back, the ground level,
//! large rasters reduced, the ortho image, the output folder's safety, and bad input.

use protrude::import::Error as ImportError;
use protrude_dsm::{build_terrain, import_file, no_progress, Error, Ground, ImportOptions};
use protrude_test_support::geotiff::{Comp, Format, Georef, Layout, TestTiff};
use protrude_test_support::scratch;
use std::path::Path;

fn import(input: &Path, out: &Path, options: &ImportOptions) -> Result<protrude_dsm::DsmReport, Error> {
    import_file(input, out, options, &mut no_progress)
}

#[test]
fn the_scene_folder_loads_back_as_the_terrain_on_its_base_polygon() {
    let dir = scratch("scene");
    let mut tiff = TestTiff::new(Format::F32);
    tiff.nodata_tag = true;
    tiff.with_holes();
    let input = tiff.write(&dir, "city-dsm.tif");
    let mut stages = Vec::new();
    let report = import_file(&input, &dir.join("out"), &ImportOptions::default(), &mut |p| {
        if stages.last() != Some(&p.stage) {
            stages.push(p.stage);
        }
    })
    .unwrap();
    use protrude_dsm::Stage::*;
    assert_eq!(stages, [ReadRaster, FillHoles, Hillshade, Write]);
    assert_eq!(report.files[0], dir.join("out/scene.toml"));
    assert!(report.peak_memory.is_some_and(|m| m > 0));
    let text = report.to_string();
    for part in ["city-dsm.tif: 64x48 samples, 32-bit float", "32.0 x 24.0 m", "nodata 7 samples", "7 texels filled"] {
        assert!(text.contains(part), "'{part}' missing from the report:\n{text}");
    }
    let scene = protrude::scene::file::load(&report.files[0]).unwrap();
    assert_eq!(scene.name, "city-dsm");
    assert_eq!(scene.base.size(), glam::Vec2::new(32.0, 24.0));
    assert!((scene.height_scale() - 50.0).abs() < 0.01);
    // The ground stands on the base polygon, the 60 m building 50 m above it.
    let (min, max) = scene.bounds();
    assert_eq!(min.z, 0.0);
    assert!((max.z - 50.0).abs() < 0.01, "{max}");
    let ground = scene.surface_height(glam::Vec2::new(-15.0, -11.0)).unwrap();
    assert!(ground < 0.5, "{ground}");
    let roof = scene.surface_height(glam::Vec2::new(-16.0 + 0.2 * 32.0, 12.0 - 0.25 * 24.0)).unwrap();
    assert!((roof - 50.0).abs() < 0.01, "{roof}");
    // The texture is the hillshade, heightmap-sized and not flat grey.
    assert_eq!((scene.texture.width(), scene.texture.height()), (64, 48));
    let first = scene.texture.texels()[0];
    assert!(scene.texture.texels().iter().any(|t| *t != first));
}

#[test]
fn a_given_ground_level_clamps_what_lies_below_it() {
    let dir = scratch("ground");
    let input = TestTiff::new(Format::I16).write(&dir, "dem.tif");
    let options = ImportOptions { ground: Ground::Metres(15.0), ..Default::default() };
    let t = build_terrain(&input, &options, &mut no_progress).unwrap();
    assert_eq!(t.report.ground_m, 15.0);
    assert!((t.height_scale - 45.0).abs() < 1e-4);
    // Ground columns 0..~46 lie at 10..=14 m: clamped.
    assert!(t.report.clamped > 1000, "{}", t.report.clamped);
    assert!(t.report.to_string().contains("clamped to 0"));
    assert!(Ground::parse("auto").is_ok() && Ground::parse("-20.5").is_ok());
    let e = Ground::parse("sea").unwrap_err().to_string();
    assert!(e.contains("ground") && e.contains("sea"), "{e}");
}

#[test]
fn a_raster_larger_than_the_largest_side_is_reduced_by_block_means() {
    let dir = scratch("reduce");
    let tiff = TestTiff::new(Format::F64);
    let input = tiff.write(&dir, "big.tif");
    let options = ImportOptions { max_side: 30, ..Default::default() };
    let t = build_terrain(&input, &options, &mut no_progress).unwrap();
    // 64x48 by 3: 22x16, the extent kept.
    assert_eq!(t.report.factor, 3);
    assert_eq!(t.report.heightmap_size, [22, 16]);
    assert_eq!(t.report.extent_m, [32.0, 24.0]);
    let v = |i: usize, j: usize| t.report.ground_m + t.heightfield.values()[j * 22 + i] as f64 * t.height_scale as f64;
    let src = |i: usize, j: usize| tiff.values[j * 64 + i];
    let mean: f64 =
        (0..3).flat_map(|dj| (0..3).map(move |di| (di, dj))).map(|(di, dj)| src(30 + di, 27 + dj)).sum::<f64>() / 9.0;
    assert!((v(10, 9) - mean.max(t.report.ground_m)).abs() < 1e-3, "{} vs {mean}", v(10, 9));
    assert!(t.report.to_string().contains("reduced 3x"));
}

#[test]
fn an_ortho_image_replaces_the_hillshade_resampled_to_the_heightmap() {
    let dir = scratch("ortho");
    let input = TestTiff::new(Format::U16).write(&dir, "dsm.tif");
    let png = dir.join("ortho.png");
    image::RgbImage::from_fn(128, 96, |x, _| image::Rgb([if x < 64 { 200 } else { 20 }, 90, 40])).save(&png).unwrap();
    let options = ImportOptions { ortho: Some(png), ..Default::default() };
    let t = build_terrain(&input, &options, &mut no_progress).unwrap();
    assert_eq!((t.texture.width(), t.texture.height()), (64, 48));
    assert_eq!(t.texture.texels()[0], [200, 90, 40, 255]);
    assert_eq!(t.texture.texels()[63], [20, 90, 40, 255]);
    assert_eq!(t.report.texture, "ortho.png");
    // A missing ortho is an error naming it.
    let options = ImportOptions { ortho: Some(dir.join("nope.png")), ..Default::default() };
    let e = build_terrain(&input, &options, &mut no_progress).unwrap_err().to_string();
    assert!(e.contains("nope.png"), "{e}");
}

#[test]
fn an_existing_output_is_kept_unless_forced_and_a_failure_leaves_nothing() {
    let dir = scratch("output");
    let input = TestTiff::new(Format::U8).write(&dir, "dem.tif");
    let out = dir.join("out");
    std::fs::create_dir(&out).unwrap();
    import(&input, &out, &ImportOptions::default()).expect("an empty folder is written into");
    let e = import(&input, &out, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Import(ImportError::OutputExists { .. })), "{e}");
    assert!(e.to_string().contains("--force"), "{e}");
    std::fs::write(out.join("mine.txt"), "keep?").unwrap();
    import(&input, &out, &ImportOptions { force: true, ..Default::default() }).unwrap();
    assert!(!out.join("mine.txt").exists() && out.join("scene.toml").exists());
    // A failing import (bad ortho) writes nothing at all, beside the target included.
    let fresh = dir.join("fresh");
    let options = ImportOptions { ortho: Some(dir.join("missing.png")), ..Default::default() };
    assert!(import(&input, &fresh, &options).is_err());
    assert!(!fresh.exists());
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
}

/// The message of importing these bytes, which must fail.
fn error_of(bytes: &[u8], name: &str) -> String {
    let dir = scratch(&format!("bad-{name}"));
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let e = build_terrain(&path, &ImportOptions::default(), &mut no_progress).expect_err(name).to_string();
    assert!(e.contains(name), "the error names the file: {e}");
    e
}

#[test]
fn bad_files_get_one_clear_error_naming_them() {
    let good = {
        let mut t = TestTiff::new(Format::F32);
        t.comp = Comp::Deflate;
        t.layout = Layout::Tiles(32, 16);
        t.to_bytes()
    };
    assert!(error_of(b"", "empty.tif").contains("is empty"));
    assert!(error_of(b"\x89PNG\r\n\x1a\nrest", "png.tif").contains("not a TIFF"));
    let e = error_of(&good[..good.len() / 3], "truncated.tif");
    assert!(e.contains("truncated") || e.contains("corrupt"), "{e}");
    // Every cut and flipped byte fails cleanly or imports: never a panic.
    for cut in (8..good.len()).step_by(good.len() / 37) {
        let dir = scratch("cuts");
        let path = dir.join("cut.tif");
        std::fs::write(&path, &good[..cut]).unwrap();
        let _ = build_terrain(&path, &ImportOptions::default(), &mut no_progress);
        let mut flipped = good.clone();
        flipped[cut] ^= 0x5a;
        std::fs::write(&path, &flipped).unwrap();
        let _ = build_terrain(&path, &ImportOptions::default(), &mut no_progress);
    }
    let missing = build_terrain(Path::new("/nonexistent/dem.tif"), &ImportOptions::default(), &mut no_progress)
        .unwrap_err()
        .to_string();
    assert!(missing.contains("/nonexistent/dem.tif"), "{missing}");
}

#[test]
fn colour_images_all_nodata_and_absurd_sizes_are_refused() {
    // An RGB photo is not an elevation raster.
    let mut rgb = std::io::Cursor::new(Vec::new());
    tiff::encoder::TiffEncoder::new(&mut rgb)
        .unwrap()
        .write_image::<tiff::encoder::colortype::RGB8>(4, 4, &[7u8; 48])
        .unwrap();
    let e = error_of(rgb.get_ref(), "photo.tif");
    assert!(e.contains("a colour image") && e.contains("--ortho"), "{e}");

    let mut all = TestTiff::new(Format::I16);
    all.nodata_tag = true;
    all.values.iter_mut().for_each(|v| *v = Format::I16.nodata());
    let e = error_of(&all.to_bytes(), "void.tif");
    assert!(e.contains("no elevation") && e.contains("-32768"), "{e}");

    // A header claiming 2,000,000 columns.
    let mut wide = TestTiff::new(Format::U8);
    wide.width = 2_000_000;
    wide.height = 1;
    wide.values = vec![1.0; 2_000_000];
    wide.georef = Georef::None;
    let e = error_of(&wide.to_bytes(), "wide.tif");
    assert!(e.contains("2000000x1") && e.contains("1048576"), "{e}");

    // A raster of no texels.
    let mut empty = TestTiff::new(Format::U8);
    (empty.width, empty.layout) = (0, Layout::Tiles(16, 16));
    let e = error_of(&empty.to_bytes(), "zero-size.tif");
    assert!(e.contains("0x48"), "{e}");

    // Texels of zero size.
    let mut zero = TestTiff::new(Format::U8);
    zero.georef = Georef::Projected { epsg: 25832, texel: [0.0, 0.5], corner: [0.0, 0.0], unit: None };
    let e = error_of(&zero.to_bytes(), "zero-texel.tif");
    assert!(e.contains("bad georeference"), "{e}");
}

#[test]
fn an_rgb_geotiff_ortho_is_read_and_a_tall_range_says_what_16_bits_lose() {
    let dir = scratch("ortho-tiff");
    let mut tiff = TestTiff::new(Format::I16);
    // Ground at 0 m, a summit at 8000 m: 16-bit steps of 0.12 m.
    tiff.values.iter_mut().enumerate().for_each(|(k, v)| *v = if k == 100 { 8000.0 } else { (k % 7) as f64 });
    let input = tiff.write(&dir, "range.tif");
    let ortho = dir.join("ortho.tif");
    let rgb: Vec<u8> = (0..64 * 48).flat_map(|k| [(k % 64) as u8 * 4, 100, 200]).collect();
    let mut file = std::fs::File::create(&ortho).unwrap();
    tiff::encoder::TiffEncoder::new(&mut file)
        .unwrap()
        .with_compression(tiff::encoder::Compression::Lzw)
        .write_image::<tiff::encoder::colortype::RGB8>(64, 48, &rgb)
        .unwrap();
    let options = ImportOptions { ortho: Some(ortho), ground: Ground::Metres(0.0), ..Default::default() };
    let t = build_terrain(&input, &options, &mut no_progress).unwrap();
    assert_eq!(t.texture.texels()[64 + 5], [20, 100, 200, 255]);
    let text = t.report.to_string();
    assert!(text.contains("coarser than 0.1 m") && text.contains("0.122 m"), "{text}");
}

#[test]
fn samples_beyond_any_elevation_are_holes_even_without_a_nodata_tag() {
    // GDAL's float nodata written without its tag, and garbage, in a float DSM, also in
    // the reduction's block means (which summed them to infinity in f32).
    let dir = scratch("beyond");
    for (format, max_side) in [(Format::F32, 4096), (Format::F64, 30)] {
        let mut tiff = TestTiff::new(format);
        let mut beyond = 0;
        for k in (0..tiff.values.len()).step_by(97) {
            tiff.values[k] = if k % 2 == 0 { -3.4e38 } else { 1e30 };
            beyond += 1;
        }
        let input = tiff.write(&dir, &format!("beyond-{format:?}.tif"));
        let options = ImportOptions { max_side, ..Default::default() };
        let t = build_terrain(&input, &options, &mut no_progress).unwrap();
        assert_eq!(t.report.nodata_samples, beyond, "{format:?}");
        assert!(t.heightfield.values().iter().all(|v| v.is_finite()));
        // The range is the test raster's own (10 m ground to the 60 m building).
        assert!((t.report.elevation_range_m[1] - 60.0).abs() < 1.0, "{:?}", t.report.elevation_range_m);
        assert!(t.height_scale < 60.0, "{}", t.height_scale);
    }
}
