//! A tileset streamed from a fixed-size tile cache (issue 23): at `max_error 0` its
//! frames are those of its level 0 uploaded whole (class for class; colour and hit to a
//! rounding); with a larger error, tiles of several
//! levels meet with no crack; a tile not yet resident is drawn from its ancestor and
//! replaced when it arrives; a damaged tile is reported once and drawn from its ancestor;
//! the cache's bytes stay within its budget however far the eye goes.

mod common;

use common::random::Kind;
use common::{dump, for_each_backend, TestGpu};
use glam::Vec3;
use protrude::region::SceneRegion;
use protrude::region::{height_value, quantise_height};
use protrude::scene::{BaseQuad, ColorTexture, Heightfield, Scene};
use protrude::tileset::ColourCodec;
use protrude::{Camera, Frame, ImageSize, Method, PixelClass, RenderSettings, TextureFilter};
use protrude_gpu::{StreamOptions, Tiling, Uploads};
use std::path::PathBuf;

/// The GPU tests' random blocks (`common::random`) on the 16-bit height steps a tileset
/// stores (so it holds them exactly), one texel a metre centred on the origin, 40 m at
/// most, with a facade map on the columns and colour at one texel per height texel.
fn random_scene(seed: u64, w: u32, h: u32) -> Scene {
    let blocks = common::random::random_scene(&mut common::random::Rng::new(seed), Kind::Blocks, w, h);
    let stepped = |i, j| height_value(quantise_height(blocks.heightfield.at(i, j)));
    let hf = Heightfield::from_fn(w, h, stepped).unwrap();
    let texture = ColorTexture::from_fn(w, h, |i, j| [(i * 5) as u8, (j * 3) as u8, ((i ^ j) * 7) as u8, 255]).unwrap();
    let facade = ColorTexture::from_fn(w, h, |i, j| match hf.at(i, j) > 0.01 {
        true => {
            protrude::facade::FacadeTexel::new(1 + (i * 7 + j) % 8, 2.5 + (j % 4) as f32 * 0.5, 5).unwrap().encode()
        }
        false => protrude::facade::NO_FACADE,
    })
    .unwrap();
    let half = glam::Vec2::new(w as f32, h as f32) * 0.5;
    let mut scene = Scene::new("streamed", BaseQuad::new(-half, half).unwrap(), hf, texture, 40.0).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    scene
}

/// The lossless tileset of a random scene 200x150 texels in 32-texel tiles: 7x5 tiles
/// at level 0, 4 levels.
fn tileset(name: &str, seed: u64) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-streamed-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("t.pmtiles");
    let region = SceneRegion::new(random_scene(seed, 200, 150), vec!["test".into()]).unwrap();
    let options = protrude_tiles::BuildOptions {
        tile_side: 32,
        colour: ColourCodec::Lossless,
        jobs: 1,
        shard: None,
        force: true,
    };
    protrude_tiles::build(&region, &out, &options, &|_, _| true).unwrap();
    out
}

fn camera(eye: Vec3, target: Vec3) -> Camera {
    let mut camera = Camera::new(eye, target, 50.0).unwrap();
    camera.near = 0.05;
    camera
}

/// Views of the whole scene, from above, oblique and low.
fn whole_views() -> Vec<Camera> {
    vec![
        camera(Vec3::new(0.0, -10.0, 260.0), Vec3::ZERO),
        camera(Vec3::new(120.0, -190.0, 110.0), Vec3::ZERO),
        camera(Vec3::new(-210.0, -120.0, 40.0), Vec3::new(10.0, 10.0, 5.0)),
    ]
}

fn options(max_error_px: f32, cache_mib: u64) -> StreamOptions {
    StreamOptions { cache_bytes: cache_mib << 20, max_error_px, threads: 2 }
}

/// Renders a streamed frame of `camera`, complete, and what preparing it reported.
fn streamed_frame(
    gpu: &TestGpu,
    stream: &mut protrude_gpu::TileStream,
    camera: &Camera,
    settings: &RenderSettings,
    size: ImageSize,
) -> (Frame, protrude_gpu::StreamFrame) {
    let ctx = gpu.renderer.context();
    let report = stream.prepare(ctx, camera, size, Uploads::Complete).unwrap_or_else(|e| panic!("{}: {e}", gpu.name));
    let frame = gpu
        .renderer
        .render(stream.scene(), camera, Method::ProtrudedExact, settings, size)
        .unwrap_or_else(|e| panic!("{}: {e}", gpu.name));
    (frame, report)
}

/// Pixels of `b` not alike `a`'s: another class, a colour channel more than 2 apart,
/// or a hit point more than 10^-5 of its distance away. (The pipelines of a streamed
/// and of a whole scene are compiled apart, and the shader compiler may fuse a
/// multiply-add in one and not the other: a texture coordinate one rounding apart.)
fn not_alike(a: &Frame, b: &Frame) -> usize {
    let near = |p: [f32; 4], q: [f32; 4]| (0..3).all(|k| (p[k] - q[k]).abs() <= 1e-5 * p[3].max(1.0));
    let colour = |p: [u8; 4], q: [u8; 4]| (0..4).all(|k| p[k].abs_diff(q[k]) <= 2);
    (0..a.class.len())
        .filter(|&i| a.class[i] != b.class[i] || !colour(a.color[i], b.color[i]) || !near(a.hit[i], b.hit[i]))
        .count()
}

/// Pixels whose colour, class or hit differ.
fn differing(a: &Frame, b: &Frame) -> usize {
    (0..a.class.len()).filter(|&i| a.color[i] != b.color[i] || a.class[i] != b.class[i] || a.hit[i] != b.hit[i]).count()
}

#[test]
fn a_tileset_streamed_at_no_error_draws_the_frames_of_its_level_0_uploaded_whole() {
    for seed in [5, 23] {
        streamed_is_whole(&tileset(&format!("identity-{seed}"), seed));
    }
}

/// [`a_tileset_streamed_at_no_error_draws_the_frames_of_its_level_0_uploaded_whole`]
/// for one tileset.
fn streamed_is_whole(path: &std::path::Path) {
    let scene = protrude::tileset::open_tileset(path).unwrap();
    let size = ImageSize::new(160, 120).unwrap();
    let lit = RenderSettings {
        light: protrude::Lighting::lit(protrude::light::Sun::new(210.0, 30.0).unwrap()),
        filter: TextureFilter::Mip,
        ..RenderSettings::default()
    };
    for_each_backend(|gpu| {
        let whole = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 32 }).unwrap();
        let mut stream = gpu.renderer.open_stream(path, options(0.0, 64)).unwrap();
        for (k, camera) in whole_views().iter().enumerate() {
            for (name, settings) in [("unlit", RenderSettings::default()), ("lit", lit)] {
                let expected = gpu.renderer.render(&whole, camera, Method::ProtrudedExact, &settings, size).unwrap();
                let (frame, report) = streamed_frame(gpu, &mut stream, camera, &settings, size);
                assert_eq!(report.from_ancestor, 0, "{}: view {k}: {report:?}", gpu.name);
                assert!(report.tiles_drawn[0] > 0 && report.tiles_drawn[1..].iter().all(|&n| n == 0), "{report:?}");
                let covered = expected.class.iter().filter(|c| **c != PixelClass::Background).count();
                assert!(covered > 1000, "view {k} sees the scene: {covered}");
                let apart = not_alike(&expected, &frame);
                if apart != 0 {
                    let dir = dump(&format!("streamed-identity-{}-{k}-{name}", gpu.name), &expected, &frame);
                    panic!(
                        "{}: view {k} {name}: {apart} pixels differ from the whole upload ({})",
                        gpu.name,
                        dir.display()
                    );
                }
            }
        }
    });
}

#[test]
fn tiles_of_several_levels_meet_with_no_crack_and_a_late_tile_is_drawn_from_its_ancestor() {
    let path = tileset("levels", 9);
    let scene = protrude::tileset::open_tileset(&path).unwrap();
    let size = ImageSize::new(160, 120).unwrap();
    // Low over the scene's south-west corner, looking across it: the near tiles at level
    // 0, the far ones coarser.
    let low = camera(Vec3::new(-95.0, -70.0, 12.0), Vec3::new(60.0, 50.0, 0.0));
    for_each_backend(|gpu| {
        let whole = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 32 }).unwrap();
        let expected =
            gpu.renderer.render(&whole, &low, Method::ProtrudedExact, &RenderSettings::default(), size).unwrap();
        let mut stream = gpu.renderer.open_stream(&path, options(2.0, 64)).unwrap();
        // Straight after opening only the root levels are resident: the frame is drawn
        // from them, every pixel the whole scene covers covered (a coarse tile's columns
        // are its children's maxima, so they stand over everything below them).
        let ctx = gpu.renderer.context();
        let early = stream.prepare(ctx, &low, size, Uploads::AtMost(0)).unwrap();
        let pinned = early.resident as u32;
        let selected: u32 = early.tiles_drawn.iter().sum();
        assert_eq!((early.tiles_loaded, pinned), (0, 5), "{early:?}");
        assert!(early.from_ancestor > 0 && early.from_ancestor <= selected, "{early:?}");
        let first = gpu.renderer.render(stream.scene(), &low, Method::ProtrudedExact, &RenderSettings::default(), size);
        let first = first.unwrap();
        let (done, report) = streamed_frame(gpu, &mut stream, &low, &RenderSettings::default(), size);
        assert_eq!(report.from_ancestor, 0, "{report:?}");
        let levels = report.tiles_drawn.iter().filter(|&&n| n > 0).count();
        assert!(levels >= 2, "the view mixes levels: {report:?}");
        for (frame, what) in [(&first, "from the root"), (&done, "complete")] {
            let holes = (0..expected.class.len())
                .filter(|&i| expected.class[i] != PixelClass::Background && frame.class[i] == PixelClass::Background)
                .count();
            if holes != 0 {
                let dir = dump(&format!("streamed-crack-{}-{what}", gpu.name), &expected, frame);
                panic!("{}: {what}: {holes} pixels the scene covers are holes ({})", gpu.name, dir.display());
            }
        }
        // Near the eye every tile is at level 0: the pixels that show the nearest part of
        // the scene are exact.
        let near: Vec<usize> = (0..expected.class.len())
            .filter(|&i| expected.class[i] != PixelClass::Background && expected.hit[i][3] < 40.0)
            .collect();
        assert!(near.len() > 500, "{}", near.len());
        let apart =
            near.iter().filter(|&&i| done.class[i] != expected.class[i] || done.hit[i] != expected.hit[i]).count();
        assert!(apart * 200 <= near.len(), "{}: {apart} of {} near pixels differ", gpu.name, near.len());
        // The tiles have arrived: the frame is no longer the root's.
        assert!(differing(&first, &done) > 0);
    });
}

#[test]
fn the_cache_stays_within_its_budget_and_evicts_what_the_view_left() {
    let path = tileset("budget", 13);
    let size = ImageSize::new(96, 72).unwrap();
    for_each_backend(|gpu| {
        let ctx = gpu.renderer.context();
        // A cache of about 20 slots of 32-texel tiles: the whole level 0 (35 tiles) never
        // fits, so flying over the scene must evict.
        let slot = {
            let probe = gpu.renderer.open_stream(&path, options(0.0, 64)).unwrap();
            probe.slot_bytes()
        };
        let budget = 20 * slot + slot / 2;
        let mut stream = gpu
            .renderer
            .open_stream(&path, StreamOptions { cache_bytes: budget, max_error_px: 0.0, threads: 2 })
            .unwrap();
        assert_eq!(stream.slots(), 20);
        let mut loaded = 0;
        for step in 0..12 {
            let x = -90.0 + 15.0 * step as f32;
            let camera = camera(Vec3::new(x, -20.0, 25.0), Vec3::new(x, 10.0, 0.0));
            let report = stream.prepare(ctx, &camera, size, Uploads::Complete).unwrap();
            assert!(report.gpu_bytes <= budget, "step {step}: {} > {budget}", report.gpu_bytes);
            assert!(report.resident <= 20);
            loaded += report.tiles_loaded;
            let frame = gpu.renderer.render(stream.scene(), &camera, Method::ProtrudedExact, &Default::default(), size);
            assert!(frame.unwrap().class.iter().any(|c| *c != PixelClass::Background));
        }
        assert!(loaded > 20, "the flight loaded {loaded} tiles into 20 slots: some were evicted");
        // A cache that cannot hold the root levels and one tile is refused, naming the
        // option that sizes it.
        let tiny = StreamOptions { cache_bytes: 2 * slot, max_error_px: 1.0, threads: 1 };
        let e = gpu.renderer.open_stream(&path, tiny).err().expect("too small").to_string();
        assert!(e.contains("--cache-mib"), "{e}");
    });
}

#[test]
fn a_damaged_tile_is_reported_once_and_drawn_from_its_ancestor() {
    let path = tileset("damaged", 17);
    let scene = protrude::tileset::open_tileset(&path).unwrap();
    // Damage one level-0 tile's bytes in the archive (its directory entry stays valid).
    let archive = protrude::tileset::Archive::open(&path).unwrap();
    let entry = archive
        .entries()
        .unwrap()
        .into_iter()
        .find(|e| protrude::tileset::tile_coord(e.tile_id) == (archive.meta().zoom(0), 3, 2))
        .expect("tile 3/2 of level 0");
    let offset = archive.header().data.0 + entry.offset + 30;
    drop(archive);
    let mut bytes = std::fs::read(&path).unwrap();
    for b in &mut bytes[offset as usize..offset as usize + 40] {
        *b ^= 0x5a;
    }
    std::fs::write(&path, &bytes).unwrap();
    let size = ImageSize::new(160, 120).unwrap();
    for_each_backend(|gpu| {
        let ctx = gpu.renderer.context();
        let mut stream = gpu.renderer.open_stream(&path, options(0.0, 64)).unwrap();
        let over = camera(Vec3::new(0.0, -10.0, 260.0), Vec3::ZERO);
        let first = stream.prepare(ctx, &over, size, Uploads::Complete).unwrap();
        assert_eq!(first.failures.len(), 1, "{first:?}");
        assert_eq!((first.failures[0].0.x, first.failures[0].0.y), (3, 2));
        assert_eq!(first.from_ancestor, 1, "{first:?}");
        let frame = gpu.renderer.render(stream.scene(), &over, Method::ProtrudedExact, &Default::default(), size);
        let frame = frame.unwrap();
        let whole = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 32 }).unwrap();
        let expected = gpu.renderer.render(&whole, &over, Method::ProtrudedExact, &Default::default(), size).unwrap();
        let holes = (0..frame.class.len())
            .filter(|&i| expected.class[i] != PixelClass::Background && frame.class[i] == PixelClass::Background)
            .count();
        assert_eq!(holes, 0, "{}: no hole where the tile failed", gpu.name);
        // Elsewhere the frame is exact; where the tile failed it shows its parent.
        assert!(differing(&expected, &frame) > 0);
        // Reported once: the next frame does not ask for it again.
        let again = stream.prepare(ctx, &over, size, Uploads::Complete).unwrap();
        assert!(again.failures.is_empty(), "{again:?}");
    });
}
