//! The tileset reader on arbitrary bytes: the archive's header, directories and
//! metadata, then every tile it lists, decoded, and the whole opened as a scene.
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "pmtiles");
    let result = protrude::tileset::Archive::open(&path).map_err(|e| e.to_string()).and_then(|archive| {
        for entry in archive.entries().map_err(|e| e.to_string())?.iter().take(64) {
            let (z, x, y) = protrude::tileset::tile_coord(entry.tile_id);
            if z < archive.meta().levels {
                archive.tile(archive.meta().levels - 1 - z, x, y).map_err(|e| e.to_string())?;
            }
        }
        protrude::tileset::open_tileset(&path).map(drop).map_err(|e| e.to_string())
    });
    protrude_fuzz::names_file(result, &path);
});
