//! The glTF loader on arbitrary bytes: a binary .glb when they start with its magic,
//! a JSON .gltf otherwise.
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let ext = if data.starts_with(b"glTF") { "glb" } else { "gltf" };
    let path = protrude_fuzz::input_file(data, ext);
    let loaded = protrude_gltf::load(&path, glam::Mat4::IDENTITY).map(drop).map_err(|e| e.to_string());
    protrude_fuzz::names_file(loaded, &path);
});
