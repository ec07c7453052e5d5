//! The truth traced through a tileset's level 0, read a tile at a time through a small
//! cache, is the truth of the scene it was built from: the same hit for every ray, on a
//! random scene (seeded) of towers, thin poles and rough ground, from random eyes above,
//! beside and inside it; and the same exact image, lit with shadows and facades.

use glam::DVec3;
use glam::Vec3;
use protrude::random::Rng;
use protrude::region::SceneRegion;
use protrude::scene::{BaseQuad, ColorTexture, Heightfield, Scene};
use protrude::tileset::{Archive, ColourCodec};
use protrude::{Camera, ImageSize};
use protrude_truth::{trace_ray, trace_ray_over, trace_surface, trace_with, TilesetSurface, TraceOptions};

/// Heights on the 16-bit steps a tileset stores, so the tileset holds them exactly; a
/// facade map on the towers.
fn random_scene(seed: u64, w: u32, h: u32) -> Scene {
    let mut rng = Rng::new(seed);
    let towers: Vec<[i32; 5]> = (0..30)
        .map(|_| {
            let (x, y) = (rng.int(0, w as i32), rng.int(0, h as i32));
            let (dx, dy) = if rng.chance(0.3) { (1, 1) } else { (rng.int(2, 30), rng.int(2, 30)) };
            [x, y, x + dx, y + dy, rng.int(1000, 65535)]
        })
        .collect();
    let hf = Heightfield::from_fn(w, h, |i, j| {
        let (i, j) = (i as i32, j as i32);
        let top = towers.iter().filter(|t| i >= t[0] && i < t[2] && j >= t[1] && j < t[3]).map(|t| t[4]).max();
        top.unwrap_or((i * 31 + j * 17) % 300) as f32 / 65535.0
    })
    .unwrap();
    let texture = ColorTexture::from_fn(w, h, |i, j| [i as u8, j as u8, 90, 255]).unwrap();
    let facade = ColorTexture::from_fn(w, h, |i, j| {
        if hf.at(i, j) > 0.01 {
            protrude::facade::FacadeTexel::new(1 + (i * 7 + j) % 8, 2.5 + (j % 4) as f32 * 0.5, 5).unwrap().encode()
        } else {
            protrude::facade::NO_FACADE
        }
    })
    .unwrap();
    let base = BaseQuad::new(glam::Vec2::new(-100.0, -70.0), glam::Vec2::new(100.0, 70.0)).unwrap();
    let mut scene = Scene::new("truth", base, hf, texture, 40.0).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    scene
}

/// The random scene and its lossless tileset in 32-texel tiles (7x5 of them).
fn built(name: &str) -> (Scene, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("protrude-truth-tileset-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("t.pmtiles");
    let scene = random_scene(11, 200, 140);
    let region = SceneRegion::new(scene.clone(), vec!["test".into()]).unwrap();
    let options = protrude_tiles::BuildOptions {
        tile_side: 32,
        colour: ColourCodec::Lossless,
        jobs: 1,
        shard: None,
        force: true,
    };
    protrude_tiles::build(&region, &out, &options, &|_, _| true).unwrap();
    (scene, out)
}

#[test]
fn the_exact_image_through_a_tileset_is_its_scenes_lit_with_shadows_and_facades() {
    let (scene, out) = built("image");
    let tiles = TilesetSurface::new(Archive::open(&out).unwrap(), 4).unwrap();
    let options = TraceOptions {
        facades: Some(protrude_truth::measure::facades(&protrude::SteepSettings::default())),
        light: protrude::Lighting::lit(protrude::light::Sun::new(210.0, 30.0).unwrap()),
        samples: 1,
    };
    let size = ImageSize::new(120, 90).unwrap();
    for (eye, target) in [
        (Vec3::new(60.0, -160.0, 90.0), Vec3::ZERO),
        (Vec3::new(-95.0, -60.0, 3.0), Vec3::new(40.0, 30.0, 2.0)),
        (Vec3::new(10.0, 5.0, 150.0), Vec3::new(10.0, 6.0, 0.0)),
    ] {
        let camera = Camera::new(eye, target, 50.0).unwrap();
        let want = trace_with(&scene, &camera, size, &options);
        let got = trace_surface(&tiles, &camera, size, &options);
        assert!(want.color == got.color, "colour from {eye}");
        assert!(want.class == got.class && want.hit == got.hit && want.shadow == got.shadow, "from {eye}");
        assert!(want.class.contains(&protrude::PixelClass::Wall), "facades seen from {eye}");
    }
    assert!(tiles.held() <= 4 && tiles.take_error().is_none());
}

#[test]
fn the_truth_through_a_tileset_is_the_truth_of_its_scene() {
    let (scene, out) = built("rays");
    // Three tiles of a 7x5 grid at a time: rays cross many, so the cache turns over.
    let heights = TilesetSurface::new(Archive::open(&out).unwrap(), 3).unwrap();
    let meta = heights.archive().meta().clone();
    let base = meta.base().unwrap();
    let mut rng = Rng::new(4);
    let (mut hits, mut rays) = (0, 0);
    for _ in 0..4000 {
        let eye = DVec3::new(
            f64::from(rng.range(-140.0, 140.0)),
            f64::from(rng.range(-100.0, 100.0)),
            f64::from(rng.range(0.5, 120.0)),
        );
        let at = DVec3::new(f64::from(rng.range(-100.0, 100.0)), f64::from(rng.range(-70.0, 70.0)), 0.0);
        let dir = if rng.chance(0.1) {
            DVec3::new(f64::from(rng.range(-1.0, 1.0)), f64::from(rng.range(-1.0, 1.0)), 0.0)
        } else {
            at - eye
        };
        let want = trace_ray(&scene, eye, dir);
        let got = trace_ray_over(&heights, base, meta.height_scale, eye, dir);
        assert_eq!(got, want, "from {eye} along {dir}");
        rays += 1;
        hits += usize::from(want.is_some());
    }
    assert!(hits > rays / 2, "most rays hit: {hits} of {rays}");
    assert!(heights.held() <= 3, "the cache holds at most its capacity");
    assert!(heights.reads() > 35, "tiles were read again after eviction: {}", heights.reads());
    assert!(heights.take_error().is_none());
}
