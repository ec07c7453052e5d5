//! `protrude import-dsm` from the command line: a GeoTIFF DSM to a scene that `render`
//! draws in tiles, an existing output kept without --force, bad files refused.

use protrude_test_support::scratch;
use std::path::Path;
use std::process::{Command, Output};

fn protrude(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_protrude")).current_dir(dir).args(args).output().expect("run protrude")
}

/// A 96x64 float DSM in EPSG:25832 at 0.5 m: ground at 12 m, a 30 m block in the middle,
/// a nodata hole.
fn write_dsm(path: &Path) {
    use tiff::encoder::{colortype::Gray32Float, Compression, TiffEncoder};
    use tiff::tags::Tag;
    let (w, h) = (96u32, 64u32);
    let data: Vec<f32> = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            if (40..56).contains(&i) && (24..40).contains(&j) {
                30.0
            } else if (i, j) == (10, 10) {
                -9999.0
            } else {
                12.0 + i as f32 * 0.01
            }
        })
        .collect();
    let mut file = std::fs::File::create(path).unwrap();
    let mut tiff = TiffEncoder::new(&mut file).unwrap().with_compression(Compression::Lzw);
    let mut image = tiff.new_image::<Gray32Float>(w, h).unwrap();
    let dir = image.encoder();
    dir.write_tag(Tag::ModelPixelScaleTag, &[0.5f64, 0.5, 0.0][..]).unwrap();
    dir.write_tag(Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, 385_000.0, 6_672_000.0, 0.0][..]).unwrap();
    dir.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 25832][..]).unwrap();
    dir.write_tag(Tag::Unknown(42113), "-9999").unwrap();
    image.write_data(&data).unwrap();
}

#[test]
fn a_dsm_imports_and_renders_in_tiles_and_its_output_is_kept_without_force() {
    let dir = scratch("run");
    write_dsm(&dir.join("dsm.tif"));
    let out = protrude(&dir, &["import-dsm", "dsm.tif", "--out", "scene"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "import: {}", String::from_utf8_lossy(&out.stderr));
    for part in ["dsm.tif: 96x64 samples", "48.0 x 32.0 m", "1 texels filled", "peak memory", "wrote scene/scene.toml"]
    {
        assert!(stdout.contains(part), "'{part}' missing from: {stdout}");
    }
    let again = protrude(&dir, &["import-dsm", "dsm.tif", "--out", "scene"]);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success() && stderr.contains("--force") && stderr.contains("scene"), "{stderr}");
    let forced = protrude(&dir, &["import-dsm", "dsm.tif", "--out", "scene", "--force", "--ground", "12"]);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));

    let args = ["render", "--scene", "scene/scene.toml", "--size", "96x72", "--tile-texels", "32", "--out", "dsm.png"];
    let out = protrude(&dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let required = std::env::var("PROTRUDE_REQUIRE_BACKENDS").unwrap_or_default().contains("vulkan");
    if !out.status.success() && stderr.contains("no GPU adapter") && !required {
        eprintln!("skipped: {stderr}");
        return;
    }
    assert!(out.status.success(), "render: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("ground in 3x2 tiles"), "{stdout}");
    let img = image::open(dir.join("dsm.png")).unwrap().to_rgba8();
    let lit = img.pixels().filter(|p| p[0] > 0 || p[1] > 0 || p[2] > 0).count();
    assert!(lit > 96 * 72 / 4, "the terrain fills the view: {lit} lit pixels");
}

#[test]
fn bad_rasters_and_options_get_one_clear_line() {
    let dir = scratch("bad");
    std::fs::write(dir.join("photo.tif"), b"\x89PNG\r\n\x1a\n").unwrap();
    for (args, needles) in [
        (vec!["import-dsm", "photo.tif", "--out", "o"], vec!["photo.tif", "not a TIFF"]),
        (vec!["import-dsm", "missing.tif", "--out", "o"], vec!["missing.tif", "cannot read"]),
        (vec!["import-dsm", "photo.tif", "--out", "o", "--ground", "low"], vec!["ground", "low"]),
        (vec!["import-dsm", "photo.tif", "--out", "o", "--max-side", "0"], vec!["largest side", "0"]),
    ] {
        let out = protrude(&dir, &args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: one line: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: '{n}' missing from {stderr}");
        }
        assert!(!dir.join("o").exists(), "{args:?} left an output folder");
    }
}
