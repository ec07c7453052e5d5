//! The heightmap loader on arbitrary bytes (PNG, or anything the format sniffing takes).
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "png");
    protrude_fuzz::names_file(protrude::scene::file::load_heightmap(&path).map(drop).map_err(|e| e.to_string()), &path);
});
