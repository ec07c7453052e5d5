//! The facade map loader, then the scene's check of its styles and size.
#![no_main]
libfuzzer_sys::fuzz_target!(init: protrude_fuzz::pass_caught_panics(), |data: &[u8]| {
    let path = protrude_fuzz::input_file(data, "png");
    let result = protrude::scene::file::load_facade_map(&path).map_err(|e| e.to_string());
    let Ok(map) = result else {
        return protrude_fuzz::names_file(result.map(drop), &path);
    };
    let (w, h) = (map.width(), map.height());
    let hf = protrude::Heightfield::flat(w, h, 0.5).expect("the map's size is valid");
    let tex = protrude::ColorTexture::from_fn(w, h, |_, _| [1, 2, 3, 255]).expect("the map's size is valid");
    let mut scene = protrude::Scene::new("f", protrude::BaseQuad::UNIT, hf, tex, 1.0).expect("a valid scene");
    let _ = scene.set_facade_map(Some(map));
});
