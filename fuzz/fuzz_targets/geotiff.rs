//! The GeoTIFF elevation importer up to the scene (everything but writing the files).
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "tif");
    let options = protrude_dsm::ImportOptions::default();
    let terrain = protrude_dsm::build_terrain(&path, &options, &mut protrude_dsm::no_progress);
    protrude_fuzz::names_file(terrain.map(drop).map_err(|e| e.to_string()), &path);
});
