//! The OpenStreetMap PBF reader, then the city built from what it read.
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "osm.pbf");
    let result = protrude_osm::pbf::read(&path, &mut protrude_osm::no_progress).map_err(|e| e.to_string());
    let Ok(osm) = result else {
        return protrude_fuzz::names_file(result.map(drop), &path);
    };
    let options = protrude_osm::ImportOptions::default();
    let city = protrude_osm::build_city(&osm, &options, &mut protrude_osm::no_progress);
    protrude_fuzz::names_file(city.map(drop).map_err(|e| e.to_string()), &path);
});
