//! Tilesets built from small seeded scenes: read back exactly, levels as promised, the
//! same bytes however the build is split, and damage reported, never a panic.

use protrude::facade::FacadeTexel;
use protrude::random::Rng;
use protrude::region::{quantise_height, SceneRegion};
use protrude::scene::{BaseQuad, ColorTexture, Heightfield, Scene};
use protrude::tileset::{open_tileset, Archive, ColourCodec};
use protrude_tiles::{build, info, merge, BuildOptions, Shard};
use std::path::{Path, PathBuf};

/// A scene of boxes on rough ground, `w x h` heights, colour at `ratio`, with a facade map.
fn random_scene(seed: u64, w: u32, h: u32, ratio: u32) -> Scene {
    let mut rng = Rng::new(seed);
    let boxes: Vec<[i32; 5]> = (0..12)
        .map(|_| {
            let (x, y) = (rng.int(0, w as i32), rng.int(0, h as i32));
            [x, y, x + rng.int(1, 40), y + rng.int(1, 40), rng.int(100, 65535)]
        })
        .collect();
    let height = |i: u32, j: u32| {
        let (i, j) = (i as i32, j as i32);
        let top = boxes.iter().filter(|b| i >= b[0] && i < b[2] && j >= b[1] && j < b[3]).map(|b| b[4]).max();
        top.unwrap_or((i * 7 + j * 13) % 50) as f32 / 65535.0
    };
    let heightfield = Heightfield::from_fn(w, h, height).unwrap();
    let texture =
        ColorTexture::from_fn(w * ratio, h * ratio, |i, j| [(i * 3) as u8, (j * 5) as u8, ((i ^ j) * 11) as u8, 255])
            .unwrap();
    let facade = ColorTexture::from_fn(w, h, |i, j| {
        if height(i, j) > 0.01 {
            FacadeTexel::new(1 + (i + j) % 8, 3.0 + (i % 3) as f32 * 0.1, 4).unwrap().encode()
        } else {
            protrude::facade::NO_FACADE
        }
    })
    .unwrap();
    let base = BaseQuad::new(glam::Vec2::new(-150.0, -100.0), glam::Vec2::new(150.0, 100.0)).unwrap();
    let mut scene = Scene::new(format!("random-{seed}"), base, heightfield, texture, 80.0).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    scene.attribution = Some("made in a test".into());
    scene
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("protrude-tiles-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn options(side: u32, colour: ColourCodec) -> BuildOptions {
    BuildOptions { tile_side: side, colour, jobs: 2, shard: None, force: false }
}

fn build_scene(scene: &Scene, out: &Path, options: &BuildOptions) {
    let region = SceneRegion::new(scene.clone(), vec!["test".into()]).unwrap();
    build(&region, out, options, &|_, _| true).unwrap();
}

#[test]
fn a_lossless_tileset_opens_as_its_scene() {
    let d = dir("lossless");
    let scene = random_scene(1, 300, 170, 2);
    let out = d.join("a.pmtiles");
    build_scene(&scene, &out, &options(64, ColourCodec::Lossless));
    let back = open_tileset(&out).unwrap();
    assert_eq!(back.base, scene.base);
    assert_eq!(back.height_scale(), scene.height_scale());
    assert_eq!(back.attribution, scene.attribution);
    let q = |s: &Scene| s.heightfield.values().iter().map(|&v| quantise_height(v)).collect::<Vec<_>>();
    assert_eq!(q(&back), q(&scene));
    assert_eq!(back.texture.texels(), scene.texture.texels());
    assert_eq!(back.facade_map.as_ref().unwrap().texels(), scene.facade_map.as_ref().unwrap().texels());
    // It opens by name wherever a scene does.
    let named = protrude::open_scene(out.to_str().unwrap(), None).unwrap();
    assert_eq!(named.heightfield.values(), back.heightfield.values());
}

#[test]
fn coarser_levels_bound_the_level_below_and_keep_thin_poles() {
    let d = dir("levels");
    let mut scene = random_scene(2, 257, 130, 1);
    // One-texel poles: the linear search's nightmare, and what a maximum keeps.
    let mut values = scene.heightfield.values().to_vec();
    for (i, j) in [(3u32, 5u32), (200, 129), (256, 0)] {
        values[(j * 257 + i) as usize] = 1.0;
    }
    scene.heightfield = Heightfield::new(257, 130, values).unwrap();
    let out = d.join("b.pmtiles");
    build_scene(&scene, &out, &options(32, ColourCodec::Jpeg(85)));
    let archive = Archive::open(&out).unwrap();
    let meta = archive.meta().clone();
    assert_eq!(meta.levels, 5, "257 texels in tiles of 32: 9, 5, 3, 2, 1 tiles across");
    let q: Vec<u16> = scene.heightfield.values().iter().map(|&v| quantise_height(v)).collect();
    for level in 0..meta.levels {
        let (tx, ty) = meta.level_tiles(level);
        for ty_ in 0..ty {
            for tx_ in 0..tx {
                let tile = archive.tile(level, tx_, ty_).unwrap().expect("every tile in the area is stored");
                let span = 32usize << level;
                let (x0, y0) = (tx_ as usize * span, ty_ as usize * span);
                let mut tallest = 0u16;
                for j in y0..(y0 + span).min(130) {
                    for i in x0..(x0 + span).min(257) {
                        tallest = tallest.max(q[j * 257 + i]);
                    }
                }
                assert_eq!(tile.tallest(), tallest, "level {level} tile {tx_}/{ty_}: a maximum of level 0");
                assert_eq!(tile.mean_heights.is_some(), level > 0);
            }
        }
    }
    let root = archive.tile(meta.levels - 1, 0, 0).unwrap().unwrap();
    assert_eq!(root.tallest(), 65535, "the poles reach the root");
}

#[test]
fn shards_merged_and_thread_counts_give_the_same_bytes() {
    let d = dir("shards");
    // 44 x 29 tiles of 16: 7 levels, so segments are subtrees of three levels.
    let scene = random_scene(3, 700, 450, 1);
    let one = d.join("one.pmtiles");
    build_scene(&scene, &one, &options(16, ColourCodec::Jpeg(80)));
    let single = BuildOptions { jobs: 1, ..options(16, ColourCodec::Jpeg(80)) };
    let serial = d.join("serial.pmtiles");
    build_scene(&scene, &serial, &single);
    assert!(std::fs::read(&one).unwrap() == std::fs::read(&serial).unwrap(), "1 and 2 threads differ");
    for count in [2u32, 7, 40, 70] {
        let parts: Vec<PathBuf> = (0..count)
            .map(|i| {
                let part = d.join(format!("part-{i}-of-{count}.pmtiles"));
                let o = BuildOptions { shard: Some(Shard { index: i, count }), ..options(16, ColourCodec::Jpeg(80)) };
                build_scene(&scene, &part, &o);
                part
            })
            .collect();
        // A part is not a scene.
        let refused = open_tileset(&parts[0]).unwrap_err().to_string();
        assert!(refused.contains("merge"), "{refused}");
        let merged = d.join(format!("merged-{count}.pmtiles"));
        let mut reversed = parts.clone();
        reversed.reverse();
        merge(&reversed, &merged, false, 2, &|_, _| true).unwrap();
        assert!(
            std::fs::read(&merged).unwrap() == std::fs::read(&one).unwrap(),
            "{count} shards merged differ from one build"
        );
        // Missing or repeated shards are refused, naming the problem.
        let missing = merge(&parts[1..], &d.join("x.pmtiles"), false, 1, &|_, _| true).unwrap_err().to_string();
        assert!(missing.contains("missing"), "{missing}");
        let twice = [parts[0].clone(), parts[0].clone()];
        let repeated = merge(&twice, &d.join("y.pmtiles"), false, 1, &|_, _| true).unwrap_err().to_string();
        assert!(repeated.contains("repeats") || repeated.contains("missing"), "{repeated}");
    }
    let report = info(&one).unwrap();
    assert_eq!(report.levels.len() as u8, report.meta.levels);
    assert_eq!(report.levels.len(), 7);
    assert_eq!(protrude_tiles::build::segment_level(7), 2);
    assert_eq!(report.levels[0].tiles, 44 * 29);
    let text = report.to_string();
    assert!(text.contains("700x450"), "{text}");
}

#[test]
fn an_existing_output_is_kept_without_force() {
    let d = dir("force");
    let scene = random_scene(4, 40, 40, 1);
    let out = d.join("c.pmtiles");
    std::fs::write(&out, b"precious").unwrap();
    let region = SceneRegion::new(scene.clone(), vec![]).unwrap();
    let err = build(&region, &out, &options(16, ColourCodec::Lossless), &|_, _| true).unwrap_err().to_string();
    assert!(err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    build(&region, &out, &BuildOptions { force: true, ..options(16, ColourCodec::Lossless) }, &|_, _| true).unwrap();
    assert!(open_tileset(&out).is_ok());
    let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "no spool or partial file left: {leftovers:?}");
}

#[test]
fn damaged_archives_are_errors_naming_the_file() {
    let d = dir("damage");
    let scene = random_scene(5, 90, 70, 1);
    let out = d.join("d.pmtiles");
    build_scene(&scene, &out, &options(32, ColourCodec::Jpeg(90)));
    let bytes = std::fs::read(&out).unwrap();
    let bad = d.join("bad.pmtiles");
    let step = (bytes.len() / 97).max(1);
    for cut in (0..bytes.len()).step_by(step) {
        std::fs::write(&bad, &bytes[..cut]).unwrap();
        let err = open_tileset(&bad).expect_err("a truncated archive");
        assert!(err.to_string().contains("bad.pmtiles"), "cut at {cut}: {err}");
    }
    let mut rng = Rng::new(9);
    for _ in 0..150 {
        let mut flipped = bytes.clone();
        for _ in 0..3 {
            let k = (rng.next_u64() % flipped.len() as u64) as usize;
            flipped[k] = rng.next_u64() as u8;
        }
        std::fs::write(&bad, &flipped).unwrap();
        if let Err(e) = open_tileset(&bad) {
            assert!(e.to_string().contains("bad.pmtiles"), "{e}");
        }
        let _ = info(&bad);
    }
}

#[test]
fn tile_ids_agree_with_the_pmtiles_crate() {
    let mut rng = Rng::new(17);
    for _ in 0..2000 {
        let z = (rng.next_u64() % 20) as u8;
        let (x, y) = ((rng.next_u64() % (1u64 << z)) as u32, (rng.next_u64() % (1u64 << z)) as u32);
        let theirs = pmtiles::TileId::from(pmtiles::TileCoord::new(z, x, y).unwrap()).value();
        assert_eq!(protrude::tileset::tile_id(z, x, y), theirs, "{z}/{x}/{y}");
        assert_eq!(protrude::tileset::tile_coord(theirs), (z, x, y));
    }
}

/// A long thin region wider than one upload: 20000 x 8 texels of a ramp.
struct Strip(protrude::region::RegionInfo);

impl protrude::region::Region for Strip {
    fn info(&self) -> &protrude::region::RegionInfo {
        &self.0
    }

    fn block(&self, rect: protrude::region::BlockRect) -> protrude::Result<protrude::region::RegionBlock> {
        let heights =
            (0..rect.texels()).map(|k| ((rect.x as usize + k % rect.width as usize) % 65536) as u16).collect();
        Ok(protrude::region::RegionBlock { rect, heights, colour: vec![[9, 9, 9, 255]; rect.texels()], facade: None })
    }
}

#[test]
fn a_tileset_too_large_for_one_upload_is_refused_naming_streaming() {
    let d = dir("large");
    let base = BaseQuad::new(glam::Vec2::new(-10000.0, -4.0), glam::Vec2::new(10000.0, 4.0)).unwrap();
    let strip = Strip(protrude::region::RegionInfo {
        name: "strip".into(),
        width: 20000,
        height: 8,
        colour_ratio: 1,
        base,
        height_scale: 100.0,
        has_facade: false,
        attribution: None,
        geo: None,
        crs: None,
        sources: vec!["a test".into()],
    });
    let out = d.join("strip.pmtiles");
    build(&strip, &out, &options(256, ColourCodec::Jpeg(50)), &|_, _| true).unwrap();
    let err = open_tileset(&out).unwrap_err().to_string();
    assert!(err.contains("strip.pmtiles") && err.contains("--stream"), "{err}");
    let archive = Archive::open(&out).unwrap();
    let tile = archive.tile(0, 78, 0).unwrap().unwrap();
    assert_eq!((tile.valid_width, tile.valid_height), (20000 - 78 * 256, 8));
    assert_eq!(tile.heights[0], (78 * 256) as u16);
}

#[test]
fn the_background_loader_reads_what_is_wanted_once_and_reports_a_damaged_tile() {
    use protrude::tileset::loader::TileLoader;
    use protrude::tileset::lod::TileKey;
    use std::collections::HashMap;
    use std::time::Duration;
    let d = dir("loader");
    let out = d.join("a.pmtiles");
    build_scene(&random_scene(4, 300, 170, 1), &out, &options(32, ColourCodec::Lossless));
    let archive = Archive::open(&out).unwrap();
    let meta = archive.meta().clone();
    let mut keys = Vec::new();
    for level in 0..meta.levels {
        let (tx, ty) = meta.level_tiles(level);
        keys.extend((0..ty).flat_map(|y| (0..tx).map(move |x| TileKey { level, x, y })));
    }
    let loader = TileLoader::new(Archive::open(&out).unwrap(), 3);
    // Asked twice over, and for a tile past the area: each once, the missing one as none.
    let past = TileKey { level: 0, x: 500, y: 0 };
    let mut asked = keys.clone();
    asked.extend(keys.iter().copied());
    asked.push(past);
    loader.want(&asked);
    let mut got: HashMap<TileKey, Option<protrude::tileset::TileData>> = HashMap::new();
    while got.len() < keys.len() + 1 {
        let loaded = loader.next(Duration::from_secs(60)).expect("every wanted tile arrives");
        assert!(got.insert(loaded.key, loaded.result.unwrap()).is_none(), "{:?} read twice", loaded.key);
    }
    assert!(got[&past].is_none(), "a tile past the area is none, not another tile's");
    assert!(archive.tile(meta.levels, 0, 0).unwrap().is_none(), "a level past the top is none");
    for k in &keys {
        assert!(got[k] == archive.tile(k.level, k.x, k.y).unwrap(), "{k:?}");
    }
    assert_eq!(loader.pending(), 0);
    assert!(loader.take().is_empty());

    // A new wish replaces what is not started: the tile of the last wish still comes
    // (read now, or already in flight from the first), each tile at most once.
    loader.want(&keys);
    loader.want(&[keys[0]]);
    let start = std::time::Instant::now();
    while loader.pending() > 0 {
        assert!(start.elapsed() < Duration::from_secs(60), "the queue drains");
        std::thread::sleep(Duration::from_millis(2));
    }
    let arrived: Vec<TileKey> = loader.take().into_iter().map(|l| l.key).collect();
    assert!(arrived.contains(&keys[0]), "{arrived:?}");
    let mut unique = arrived.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), arrived.len(), "{arrived:?}");

    // Damage one tile's bytes: it arrives as an error naming it; the rest as before.
    let entry = archive.entries().unwrap()[1];
    let mut bytes = std::fs::read(&out).unwrap();
    let at = (archive.header().data.0 + entry.offset + entry.length / 2) as usize;
    for b in &mut bytes[at..at + 8.min(entry.length as usize / 2)] {
        *b ^= 0x5a;
    }
    let bad = d.join("bad.pmtiles");
    std::fs::write(&bad, &bytes).unwrap();
    let (z, x, y) = protrude::tileset::tile_coord(entry.tile_id);
    let damaged = TileKey { level: meta.levels - 1 - z, x, y };
    let loader = TileLoader::new(Archive::open(&bad).unwrap(), 2);
    loader.want(&[damaged, keys[0]]);
    let mut results = HashMap::new();
    while results.len() < 2 {
        let loaded = loader.next(Duration::from_secs(60)).expect("both arrive");
        results.insert(loaded.key, loaded.result);
    }
    let err = results[&damaged].as_ref().expect_err("the damaged tile fails").to_string();
    assert!(err.contains("bad.pmtiles"), "{err}");
    if damaged != keys[0] {
        assert!(results[&keys[0]].is_ok());
    }
}
