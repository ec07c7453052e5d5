//! The scene file loader on arbitrary text, beside images it may name (h.png, c.png, f.png).
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "toml");
    protrude_fuzz::names_file(protrude::scene::file::load(&path).map(drop).map_err(|e| e.to_string()), &path);
});
