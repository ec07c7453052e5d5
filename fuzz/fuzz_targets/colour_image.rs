//! The colour texture loader on arbitrary bytes: PNG or JPEG, by the first byte.
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let ext = if data.first() == Some(&0xFF) { "jpg" } else { "png" };
    let path = protrude_fuzz::input_file(data, ext);
    protrude_fuzz::names_file(protrude::scene::file::load_texture(&path).map(drop).map_err(|e| e.to_string()), &path);
});
