//! A tileset streamed in the page (issue 24): `protrude web --scene FILE.pmtiles` writes a
//! page that reads the archive with HTTP range requests and draws it as the native
//! streaming renderer does. Headless Chromium's settled frames are held against the
//! native streaming frames of the same views (99 % of pixels within 8/255, lit, with
//! shadows and mips); the page's selection rule (`lod.js`) against Rust's `lod::select`
//! on seeded random cameras, tile for tile; and a missing, truncated or damaged archive
//! shows a panel, never a blank canvas.
//!
//! `PROTRUDE_PAGE_TILESET=FILE.pmtiles` runs the frame comparison on that tileset too
//! (the 8 km city: `protrude bench --areas` builds it), printing the first frame's time
//! and the bytes fetched against the archive's; `PROTRUDE_PAGE_LINK=MBIT,MS` serves it as
//! over a slow link.

mod common;

use common::{chromium, matching, out_dir, page_report, tempdir, LOCK};
use glam::{Vec2, Vec3};
use protrude::random::Rng;
use protrude::region::{quantise_height, RegionInfo};
use protrude::scene::BaseQuad;
use protrude::tileset::lod::{self, LodView, TileKey};
use protrude::tileset::{ColourCodec, TilesetMeta};
use protrude::{Camera, Frame, ImageSize, Lighting, Method, PixelClass, RenderSettings, TextureFilter};
use protrude_gpu::{Backend, Renderer, StreamOptions, Uploads};
use protrude_web::{export_tileset, web_context, ArchiveAt, Link, Server, TilesetExportOptions};
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The image size of the error cases' frames.
const SIZE: (u32, u32) = (160, 120);
/// The image size of the 8 km city's comparisons.
const CITY_SIZE: (u32, u32) = (320, 240);
/// The image size of `PROTRUDE_PAGE_TILESET`'s (a measurement, not run by CI).
const GIVEN_SIZE: (u32, u32) = (640, 480);
/// A channel within this of the native value counts as matching.
const CHANNEL_TOLERANCE: u8 = 8;
/// The share of pixels that must match.
const MIN_MATCHING: f64 = 0.99;

/// The `km` generated city's tileset in `dir` (2 km: 4x4 tiles of 512 texels at level 0, 3
/// levels, 15 MB; 8 km: 16x16, 5 levels, 236 MB, about 20 s to build here).
fn city_tileset_of(dir: &Path, km: u32) -> PathBuf {
    let out = dir.join(format!("city-{km}km.pmtiles"));
    let region = protrude::builtin::city::CityRegion::new(protrude::builtin::city::DEFAULT_SEED, km, None).unwrap();
    let options = protrude_tiles::BuildOptions {
        tile_side: protrude_tiles::DEFAULT_TILE_SIDE,
        colour: ColourCodec::Jpeg(protrude_tiles::DEFAULT_QUALITY),
        jobs: 2,
        shard: None,
        force: true,
    };
    protrude_tiles::build(&region, &out, &options, &|_, _| true).expect("building the city");
    out
}

/// The 2 km city's tileset in `dir`.
fn city_tileset(dir: &Path) -> PathBuf {
    city_tileset_of(dir, 2)
}

/// A tileset's page, served.
struct Site {
    server: Server,
    json: Value,
    dir: tempdir::Dir,
}

fn site(archive: &Path) -> Site {
    site_over(archive, None)
}

/// [`site`], served over `link` where one is given.
fn site_over(archive: &Path, link: Option<Link>) -> Site {
    let dir = tempdir::Dir::new("streamed");
    let out = dir.path().join("site");
    let options = TilesetExportOptions { force: false, archive: ArchiveAt::Beside };
    export_tileset(archive, &out, &options).expect("export");
    let json: Value = serde_json::from_slice(&std::fs::read(out.join("scene.json")).unwrap()).unwrap();
    let server = Server::start_with(&out, 0, link).expect("server");
    Site { server, json, dir }
}

impl Site {
    fn root(&self) -> PathBuf {
        self.dir.path().join("site")
    }
}

/// The camera of the page's named view `name`, its near plane fitted as the page fits it.
fn view(site: &Site, name: &str) -> Camera {
    let v = site.json["views"].as_array().unwrap().iter().find(|v| v["name"] == name).expect("the view");
    let v3 = |k: &str| {
        Vec3::from_slice(&v[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect::<Vec<_>>())
    };
    let mut camera = Camera::new(v3("eye"), v3("target"), v["fov"].as_f64().unwrap() as f32).unwrap();
    let b = |k: &str| {
        Vec3::from_slice(
            &site.json[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect::<Vec<_>>(),
        )
    };
    camera.fit_near_plane(b("bounds_min"), b("bounds_max"));
    camera
}

fn query(camera: &Camera) -> String {
    protrude_web::export::camera_query(camera)
}

/// The page's settled frame of `camera` and what it reported of its streaming.
fn page_frame(chromium: &Path, site: &Site, camera: &Camera, size: (u32, u32)) -> (Vec<u8>, Value) {
    let q = format!("{}&size={}x{}&test=1&light=lit&sun=200,40&filter=mip", query(camera), size.0, size.1);
    let report = page_report(chromium, &site.server, &q, true);
    assert_eq!(report["ok"], true, "the page failed: {}", report["error"]);
    let pixels = report["pixels"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect();
    (pixels, report["streamed"].clone())
}

fn lit() -> RenderSettings {
    RenderSettings {
        light: Lighting::lit(protrude::light::Sun::new(200.0, 40.0).unwrap()),
        filter: TextureFilter::Mip,
        ..RenderSettings::default()
    }
}

/// The native streaming frame of `camera` (WebGPU's default limits, the page's cache).
fn native_frame(renderer: &Renderer, archive: &Path, camera: &Camera, (w, h): (u32, u32)) -> Frame {
    let options = StreamOptions {
        cache_bytes: protrude_web::export::tileset::PAGE_CACHE_MIB << 20,
        max_error_px: protrude_gpu::stream::DEFAULT_MAX_ERROR_PX,
        threads: 2,
    };
    let mut stream = renderer.open_stream(archive, options).expect("streaming natively");
    let size = ImageSize::new(w, h).unwrap();
    stream.prepare(renderer.context(), camera, size, Uploads::Complete).expect("a complete frame");
    renderer.render(stream.scene(), camera, Method::ProtrudedExact, &lit(), size).expect("native render")
}

fn rgba(frame: &Frame) -> Vec<u8> {
    frame.color.iter().zip(&frame.class).flat_map(|(c, _k): (&[u8; 4], &PixelClass)| [c[0], c[1], c[2], 255]).collect()
}

fn save(path: &Path, (w, h): (u32, u32), rgba: Vec<u8>) {
    image::RgbaImage::from_raw(w, h, rgba).unwrap().save(path).unwrap();
}

/// The most bytes a page that drew `streamed`'s tiles may have fetched: its header and
/// directories (the first 16 KiB, the metadata and every leaf directory), the pinned
/// root levels and the tiles it drew, nothing else.
fn needed_bytes(archive: &Path, streamed: &Value) -> u64 {
    let reader = protrude::tileset::Archive::open(archive).unwrap();
    let meta = reader.meta().clone();
    let h = *reader.header();
    let mut names: std::collections::HashSet<String> =
        streamed["tiles"].as_array().unwrap().iter().map(|t| t.as_str().unwrap().to_owned()).collect();
    for level in meta.levels.saturating_sub(protrude_gpu::stream::PINNED_LEVELS)..meta.levels {
        let (tx, ty) = meta.level_tiles(level);
        for y in 0..ty {
            for x in 0..tx {
                names.insert(format!("{level}/{x}/{y}"));
            }
        }
    }
    let tiles: u64 = reader
        .entries()
        .unwrap()
        .iter()
        .filter(|e| {
            let (zoom, x, y) = protrude::tileset::tile_coord(e.tile_id);
            names.contains(&format!("{}/{x}/{y}", meta.levels - 1 - zoom))
        })
        .map(|e| e.length)
        .sum();
    16384 + h.metadata.1 + h.leaves.1 + tiles
}

/// Holds the page's settled frames of `archive` against the native stream's, from the
/// default, an oblique, a grazing and a street view; returns what the page reported.
/// The page's frames are kept in `target/test-output/web/streamed-NAME-VIEW-browser.png`.
fn compare_views(
    chromium: &Path,
    renderer: &Renderer,
    archive: &Path,
    name: &str,
    size: (u32, u32),
    link: Option<Link>,
) -> Vec<(String, Value)> {
    let site = site_over(archive, link);
    let mut reports = Vec::new();
    let archive_bytes = site.json["tileset"]["archive_bytes"].as_u64().unwrap();
    for v in ["default", "oblique", "grazing", "street"] {
        let camera = view(&site, v);
        let (pixels, streamed) = page_frame(chromium, &site, &camera, size);
        let native = rgba(&native_frame(renderer, archive, &camera, size));
        let share = matching(&pixels, &native, CHANNEL_TOLERANCE);
        let fetched = streamed["bytes_fetched"].as_u64().unwrap();
        eprintln!(
            "  {name} {v}: {:.2} % within {CHANNEL_TOLERANCE}/255; archive open at {:.0} ms, root in at {:.0} ms, \
             first frame at {:.0} ms (its draw {:.0} ms), settled at {:.0} ms; fetched {:.1} of {:.1} MB ({:.1} %); {}",
            share * 100.0,
            streamed["archive_open_ms"].as_f64().unwrap(),
            streamed["root_ms"].as_f64().unwrap(),
            streamed["first_frame_ms"].as_f64().unwrap(),
            streamed["first_draw_ms"].as_f64().unwrap(),
            streamed["settled_ms"].as_f64().unwrap(),
            fetched as f64 / 1e6,
            archive_bytes as f64 / 1e6,
            100.0 * fetched as f64 / archive_bytes as f64,
            streamed["line"].as_str().unwrap_or("")
        );
        assert!(streamed["failures"].as_array().unwrap().is_empty(), "{v}: {}", streamed["failures"]);
        assert_eq!(streamed["from_ancestor"], 0, "{v}: a settled frame draws every tile at its own level");
        let most = needed_bytes(archive, &streamed);
        assert!(fetched <= most, "{v}: fetched {fetched} bytes, more than the {most} of what it draws");
        let stem = format!("streamed-{name}-{v}");
        save(&out_dir().join(format!("{stem}-browser.png")), size, pixels);
        if share < MIN_MATCHING {
            save(&out_dir().join(format!("{stem}-native.png")), size, native);
            panic!("{name} {v}: only {:.2} % of pixels match (images in {})", share * 100.0, out_dir().display());
        }
        reports.push((v.to_owned(), streamed));
    }
    reports
}

/// Issue 24's target: the 8 km generated city served by `protrude web --serve`, drawn in the
/// page from its root first (the time is printed: a test asserts no time), then settled,
/// matching the native stream's frame of each view, having fetched under a quarter of
/// the archive.
#[test]
fn a_streamed_tileset_in_the_page_draws_what_the_native_stream_draws() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let ctx = web_context(Backend::Vulkan).expect("a Vulkan adapter (lavapipe)");
    let renderer = Renderer::new(ctx).expect("renderer");
    let dir = tempdir::Dir::new("city8");
    let archive = city_tileset_of(dir.path(), 8);
    let total = std::fs::metadata(&archive).unwrap().len();
    for (view, streamed) in compare_views(&chromium, &renderer, &archive, "city-8km", CITY_SIZE, None) {
        let fetched = streamed["bytes_fetched"].as_u64().unwrap();
        assert!(fetched * 4 < total, "{view}: fetched {fetched} of the archive's {total} bytes");
    }
    drop(dir);
    if let Ok(path) = std::env::var("PROTRUDE_PAGE_TILESET") {
        // PROTRUDE_PAGE_LINK=MBIT,MS serves it as over a slow link.
        let link = std::env::var("PROTRUDE_PAGE_LINK").ok().map(|v| {
            let (mbps, ms) = v.split_once(',').expect("PROTRUDE_PAGE_LINK=MBIT,MS");
            Link::new(mbps.parse().unwrap(), ms.parse().unwrap()).unwrap()
        });
        compare_views(&chromium, &renderer, Path::new(&path), "given", GIVEN_SIZE, link);
    }
}

/// A random tileset's metadata: `side x side` texels of `texel` m, tiles of `tile`.
fn random_meta(rng: &mut Rng) -> TilesetMeta {
    let (w, h) = (rng.int(300, 9000) as u32, rng.int(300, 9000) as u32);
    let texel = rng.range(0.25, 2.0);
    let size = Vec2::new(w as f32, h as f32) * texel;
    let origin = Vec2::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0));
    let info = RegionInfo {
        name: "random".into(),
        width: w,
        height: h,
        colour_ratio: 1,
        base: BaseQuad::new(origin - size * 0.5, origin + size * 0.5).unwrap(),
        height_scale: rng.range(50.0, 400.0),
        has_facade: false,
        attribution: None,
        geo: None,
        crs: None,
        sources: vec![],
    };
    let tile = [128, 256, 512][rng.int(0, 2) as usize];
    let mut meta = TilesetMeta::for_region(&info, tile, None);
    meta.height_range = [0, quantise_height(rng.range(0.05, 1.0))];
    meta
}

/// The page's selection rule (`lod.js`) is Rust's (`lod::select`): on 80 seeded random
/// tilesets and cameras (from above and at street level, some tiles' tallest known), the
/// same tiles, in the same order.
#[test]
fn the_page_selects_the_tiles_rust_selects() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let mut rng = Rng::new(24);
    let mut cases = Vec::new();
    let mut expected: Vec<Vec<String>> = Vec::new();
    while cases.len() < 80 {
        let meta = random_meta(&mut rng);
        let (min, max) = (Vec2::from_array(meta.base_min), Vec2::from_array(meta.base_max));
        let span = (max - min).max_element();
        let centre = (min + max) * 0.5;
        let street = rng.range(0.0, 1.0) < 0.4;
        let at = |rng: &mut Rng| centre + (max - min) * Vec2::new(rng.range(-0.7, 0.7), rng.range(-0.7, 0.7));
        let eye_xy = at(&mut rng);
        let eye = match street {
            true => eye_xy.extend(rng.range(1.5, 30.0)),
            false => eye_xy.extend(rng.range(0.05, 2.0) * span),
        };
        let target = match street {
            true => at(&mut rng).extend(rng.range(0.0, 20.0)),
            false => at(&mut rng).extend(0.0),
        };
        let Ok(mut camera) = Camera::new(eye, target, rng.range(20.0, 90.0)) else { continue };
        camera.near = rng.range(0.01, 2.0);
        let (width, height) = (rng.int(64, 1600) as u32, rng.int(64, 1200) as u32);
        let max_error = rng.range(0.3, 4.0);
        // Some tiles' tallest known (lower than the tileset's), as after loads.
        let mut tallest = HashMap::new();
        for _ in 0..rng.int(0, 30) {
            let level = rng.int(0, i32::from(meta.levels) - 1) as u8;
            let (tx, ty) = meta.level_tiles(level);
            let key = TileKey { level, x: rng.int(0, tx as i32 - 1) as u32, y: rng.int(0, ty as i32 - 1) as u32 };
            tallest.insert(key, (rng.range(0.0, 1.0) * f32::from(meta.height_range[1])) as u16);
        }
        let size = ImageSize::new(width, height).unwrap();
        let selection = lod::select(&meta, &LodView::new(&camera, size), max_error, &|k| tallest.get(&k).copied());
        expected.push(selection.tiles.iter().map(|t| format!("{}/{}/{}", t.key.level, t.key.x, t.key.y)).collect());
        let known: serde_json::Map<String, Value> =
            tallest.iter().map(|(k, q)| (format!("{}/{}/{}", k.level, k.x, k.y), json!(q))).collect();
        cases.push(json!({
            "meta": meta, "eye": camera.eye.to_array(), "target": camera.target.to_array(), "fov": camera.fov_y_deg,
            "near": camera.near, "width": width, "height": height, "max_error": max_error, "tallest": known,
        }));
    }
    let dir = tempdir::Dir::new("lod");
    for (name, text) in protrude_web::export::PAGE_FILES {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    // The prefetch's camera: where one that moved from a to b goes in ten frames more
    // (the viewer's ahead_of); none where it did not move.
    let cam = |eye: [f32; 3], target: [f32; 3]| json!({ "eye": eye, "target": target, "fov": 50.0, "near": 0.5 });
    let motion = json!([
        [cam([0.0, 0.0, 10.0], [0.0, 100.0, 0.0]), cam([1.0, 2.0, 10.0], [1.0, 102.0, 0.5])],
        [cam([5.0, 5.0, 5.0], [50.0, 5.0, 5.0]), cam([5.0, 5.0, 5.0], [50.0, 5.0, 5.0])],
    ]);
    let file = json!({ "cases": cases, "motion": motion });
    std::fs::write(dir.path().join("lod-cases.json"), serde_json::to_vec(&file).unwrap()).unwrap();
    let server = Server::start(dir.path(), 0).unwrap();
    let report = page_report(&chromium, &server, "lodtest=lod-cases.json", false);
    assert_eq!(report["ok"], true, "{}", report["error"]);
    let page: Vec<Vec<String>> = serde_json::from_value(report["selections"].clone()).unwrap();
    assert_eq!(page.len(), expected.len());
    let tiles: usize = expected.iter().map(Vec::len).sum();
    for (i, (p, e)) in page.iter().zip(&expected).enumerate() {
        assert_eq!(p, e, "case {i}: {}", cases[i]);
    }
    eprintln!("  {} cameras, {tiles} tiles selected, the page's selection equal to Rust's", expected.len());
    let v3 = |v: &Value| -> Vec<f64> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    assert_eq!(v3(&report["ahead"][0]["eye"]), [11.0, 22.0, 10.0]);
    assert_eq!(v3(&report["ahead"][0]["target"]), [11.0, 122.0, 5.5]);
    assert_eq!(report["ahead"][1], Value::Null, "a camera that did not move has no view ahead");
}

/// A missing or truncated archive, and one whose root tile does not decode: a panel
/// naming the archive and what is wrong. A damaged tile below the roots: a warning, and
/// the frame drawn from its ancestor.
#[test]
fn a_bad_archive_shows_a_panel_and_a_bad_tile_a_warning() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let dir = tempdir::Dir::new("bad");
    let archive = city_tileset(dir.path());
    let site = site(&archive);
    let served = site.root().join("city-2km.pmtiles");
    let good = std::fs::read(&archive).unwrap();
    let camera = view(&site, "default");
    let error_with = |what: &str, extra: &str| -> String {
        let q = format!("{}&size=32x24&test=1{extra}", query(&camera));
        let report = page_report(&chromium, &site.server, &q, true);
        assert_eq!(report["ok"], false, "{what}: expected a panel, got a frame");
        report["error"].as_str().unwrap().to_owned()
    };
    let error = |what: &str| error_with(what, "");
    // Too few texture layers for the root levels and one tile more; a cache too small.
    let e = error_with("few layers", "&limits=maxTextureArrayLayers:4");
    assert!(e.starts_with("GPU too small") && e.contains("maxTextureArrayLayers"), "{e}");
    let e = error_with("small cache", "&cache-mib=20");
    assert!(e.starts_with("Tile cache too small") && e.contains("cache-mib"), "{e}");
    std::fs::remove_file(&served).unwrap();
    let e = error("missing");
    assert!(e.contains("city-2km.pmtiles") && e.contains("404"), "missing: {e}");
    std::fs::write(&served, &good[..good.len() / 2]).unwrap();
    let e = error("truncated");
    assert!(e.contains("city-2km.pmtiles"), "truncated: {e}");
    eprintln!("  truncated: {e}");
    std::fs::write(&served, &good[..100]).unwrap();
    let e = error("truncated header");
    assert!(e.contains("city-2km.pmtiles"), "truncated header: {e}");
    // Another tileset under the page's URL.
    let other = tempdir::Dir::new("other");
    let region = protrude::builtin::city::CityRegion::new(7, 1, None).unwrap();
    let options = protrude_tiles::BuildOptions {
        tile_side: 256,
        colour: ColourCodec::Jpeg(80),
        jobs: 2,
        shard: None,
        force: true,
    };
    let other_archive = other.path().join("other.pmtiles");
    protrude_tiles::build(&region, &other_archive, &options, &|_, _| true).unwrap();
    std::fs::copy(&other_archive, &served).unwrap();
    let e = error("another tileset");
    assert!(e.starts_with("Another tileset") && e.contains("tile_side"), "{e}");
    // Damaged tiles: every level-0 tile's heights (the frame falls back on level 1, and
    // says so), then the root's (nothing to fall back on: a panel).
    let damaged = |levels: &[u8]| -> Vec<u8> {
        let reader = protrude::tileset::Archive::open(&archive).unwrap();
        let meta = reader.meta().clone();
        let start = reader.header().data.0;
        let mut bytes = good.clone();
        for e in reader.entries().unwrap() {
            let (zoom, _, _) = protrude::tileset::tile_coord(e.tile_id);
            if levels.contains(&(meta.levels - 1 - zoom)) {
                // Inside the heights section's zlib stream, past the headers.
                let at = (start + e.offset) as usize + 40;
                bytes[at..at + 24].iter_mut().for_each(|b| *b = !*b);
            }
        }
        bytes
    };
    std::fs::write(&served, damaged(&[0])).unwrap();
    let (_, streamed) = page_frame(&chromium, &site, &view(&site, "street"), SIZE);
    let failures: Vec<&str> = streamed["failures"].as_array().unwrap().iter().map(|f| f.as_str().unwrap()).collect();
    assert!(!failures.is_empty() && failures.iter().all(|f| f.starts_with("0/")), "{failures:?}");
    assert!(streamed["from_ancestor"].as_u64().unwrap() > 0, "{streamed}");
    eprintln!("  a damaged tile: {}", failures[0]);
    let root =
        std::fs::read(&archive).map(|_| protrude::tileset::Archive::open(&archive).unwrap().meta().levels - 1).unwrap();
    std::fs::write(&served, damaged(&[root])).unwrap();
    let e = error("a damaged root");
    assert!(e.contains("root tile"), "{e}");
    std::fs::write(&served, &good).unwrap();
}

/// The interactive page (no `test=1`) on a tileset: it draws, and its panel shows the
/// tiles drawn, those pending and the cache's use.
#[test]
fn the_interactive_page_streams_and_shows_its_tiles() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let dir = tempdir::Dir::new("interactive");
    let site = site(&city_tileset(dir.path()));
    let report = page_report(&chromium, &site.server, "offscreen=1", true);
    assert_eq!(report["ok"], true, "{}", report["error"]);
    let line = report["stream"].as_str().unwrap_or("");
    assert!(line.contains("tiles ") && line.contains("pending") && line.contains("slots"), "{line}");
    eprintln!("  interactive: {line}");
}
