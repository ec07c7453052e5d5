//! What the fuzz targets share: the readers take paths, so each input is written to a
//! file of this process's own first, and a check that an error names that file.

use std::path::{Path, PathBuf};

/// Writes `data` to this process's input file with extension `ext` and returns its path.
pub fn input_file(data: &[u8], ext: &str) -> PathBuf {
    let path = dir().join(format!("input.{ext}"));
    std::fs::write(&path, data).expect("write the fuzz input");
    path
}

/// This process's scratch folder, with the images a fuzzed scene file may name.
pub fn dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-fuzz-{}", std::process::id()));
    if !dir.exists() {
        std::fs::create_dir_all(&dir).expect("create the fuzz folder");
        let grey = image::GrayImage::from_fn(8, 6, |x, y| image::Luma([(x * 30 + y) as u8]));
        grey.save(dir.join("h.png")).expect("write h.png");
        let rgb = image::RgbImage::from_fn(8, 6, |x, _| image::Rgb([x as u8 * 30, 9, 9]));
        rgb.save(dir.join("c.png")).expect("write c.png");
        let f = image::RgbaImage::from_fn(8, 6, |x, _| image::Rgba(if x % 2 == 0 { [2, 32, 3, 255] } else { [0, 0, 0, 255] }));
        f.save(dir.join("f.png")).expect("write f.png");
    }
    dir
}

/// Panics (a finding) unless a reader's error names the input file.
pub fn names_file(result: Result<(), String>, path: &Path) {
    if let Err(e) = result {
        let name = path.file_name().expect("a file name").to_string_lossy();
        assert!(e.contains(&*name), "the error does not name {name}: {e}");
    }
}

/// Lets panics that the code under test catches itself pass (the PBF reader turns the
/// decoder's panics on malformed blocks into errors, by design): libfuzzer-sys's own
/// hook aborts on every panic, caught or not. A panic that escapes still aborts, when
/// libfuzzer-sys's wrapper catches it, and is a finding.
pub fn pass_caught_panics() {
    std::panic::set_hook(Box::new(|info| eprintln!("panic (a finding only if the run aborts): {info}")));
}
