//! The page's tile reader in a real browser (headless Chromium): `web/pmtiles.js` reads
//! a protrude tileset over HTTP range requests and `web/tile.js` decodes each tile and
//! builds the layers one GPU cache slot holds; the test holds them against Rust's
//! (`Archive::tile` and `protrude_gpu::slot::slot_layers`): bit-identical for lossless
//! colour, and for JPEG colour every layer but the colour bit-identical and the colour
//! within the two JPEG decoders' difference. Damaged, missing and truncated archives, a
//! file that is not PMTiles, a shard's part and a server that ignores ranges are clear
//! errors; a corrupted tile is an error of its own and the other tiles still decode.
//!
//! Chromium is `$PROTRUDE_CHROMIUM`, else `chromium` or `chromium-browser` on the PATH.
//! Without one the tests skip with a message, unless `PROTRUDE_REQUIRE_BROWSER=1`.

use glam::Vec2;
use protrude::facade::{FacadeTexel, NO_FACADE};
use protrude::random::texel_hash;
use protrude::region::{height_value, quantise_height, SceneRegion};
use protrude::scene::{BaseQuad, ColorTexture, Heightfield, Scene};
use protrude::tileset::archive::{tile_id, DirEntry, PMTILES_HEADER_BYTES};
use protrude::tileset::{Archive, ColourCodec};
use protrude_gpu::slot::{slot_layers, SlotLayers};
use protrude_web::serve::{read_request, Request};
use protrude_web::Server;
use serde_json::{json, Value};
use std::io::{BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::time::{Duration, Instant};

mod common;
use common::{chromium, open_browser, tempdir, LOCK};

/// How long one page may take to run its cases and report.
const PAGE_TIMEOUT: Duration = Duration::from_secs(60);

/// The page: runs the cases of `?cases=` (JSON) one after another and posts their
/// results to `report`.
const TEST_PAGE: &str =
    r#"<!doctype html><meta charset="utf-8"><title>tiles</title><script type="module" src="tiletest.js"></script>"#;

const TEST_MODULE: &str = r#"
import { openArchive } from './pmtiles.js';
import { decodeTile, slotLayers } from './tile.js';

const fnv = (bytes) => { let h = 0x811c9dc5; for (let k = 0; k < bytes.length; k++) h = Math.imul(h ^ bytes[k], 0x01000193) >>> 0; return h; };
const u8 = (a) => new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
const base64 = (b) => { let s = ''; for (let k = 0; k < b.length; k += 0x8000) s += String.fromCharCode(...b.subarray(k, k + 0x8000)); return btoa(s); };
const errorOf = (e) => ({ name: e?.name ?? 'Error', title: e?.title ?? null, message: e?.message ?? String(e) });

async function tileResult(archive, level, x, y, c) {
  const out = { level, x, y };
  const bytes = await archive.tileBytes(level, x, y);
  if (bytes === null) return { ...out, none: true };
  out.length = bytes.length;
  const { tile_side: side, colour_ratio: ratio } = archive.meta;
  try {
    out.ms = [];
    let tile, layers;
    for (let k = 0; k < (c.repeat ?? 1); k++) {
      const t0 = performance.now();
      tile = await decodeTile(bytes, side, ratio);
      layers = slotLayers(tile, side, ratio);
      out.ms.push(performance.now() - t0);
    }
    out.tileLevel = tile.level;
    out.heights = fnv(u8(layers.heights));
    out.colour = layers.colour.map((m) => [m.width, m.height, fnv(m.bytes)]);
    out.facade = layers.facade === null ? null : fnv(layers.facade);
    out.tallest = layers.tallest;
    if (c.colour0) out.colour0 = base64(layers.colour[0].bytes);
  } catch (e) {
    out.error = errorOf(e);
  }
  return out;
}

// Fetch functions standing in for a misbehaving network (options.fetch): one that
// sends half of every body but the first, one that fails, one that never answers.
const fakes = {
  short: async (url, init) => {
    const r = await fetch(url, init);
    const body = new Uint8Array(await r.arrayBuffer());
    if (init.headers.Range.startsWith('bytes=0-')) return new Response(body, { status: r.status, headers: r.headers });
    return new Response(body.subarray(0, body.length >> 1), { status: 206 });
  },
  fail: () => Promise.reject(new TypeError('Failed to fetch')),
  hang: (url, init) => new Promise((_, reject) => init.signal.addEventListener('abort', () => reject(new DOMException('aborted', 'AbortError')))),
};

async function run(c) {
  const r = { ok: false };
  try {
    const options = { ...c.options };
    if (c.fetch) options.fetch = fakes[c.fetch];
    const archive = await openArchive(c.archive, options);
    Object.assign(r, { warning: archive.warning, fileLength: archive.fileLength, bytesAfterOpen: archive.bytesFetched, tiles: [] });
    if (c.read === 'one') r.tiles.push(await tileResult(archive, 0, 0, 0, c));
    if (c.read === 'all') {
      for (let level = 0; level < archive.meta.levels; level++) {
        const [tx, ty] = archive.levelTiles(level);
        for (let y = 0; y < ty; y++) for (let x = 0; x < tx; x++) {
          r.tiles.push(await tileResult(archive, level, x, y, c));
          r.bytesAfterOne ??= archive.bytesFetched;
        }
      }
      const [tx, ty] = archive.levelTiles(0);
      const outside = [[archive.meta.levels, 0, 0], [0, tx, 0], [0, 0, ty], [0, -1, 0]];
      r.outside = await Promise.all(outside.map(([l, x, y]) => archive.tileBytes(l, x, y)));
    }
    r.bytesFetched = archive.bytesFetched;
    r.ok = true;
  } catch (e) {
    r.error = errorOf(e);
  }
  return r;
}

const post = (body) => fetch('report', { method: 'POST', body: JSON.stringify(body) });
addEventListener('unhandledrejection', (e) => post([{ ok: false, error: errorOf(e.reason), unhandled: true }]));
try {
  const cases = JSON.parse(new URLSearchParams(location.search).get('cases'));
  const results = [];
  for (const c of cases) results.push(await run(c));
  await post(results);
} catch (e) {
  await post([{ ok: false, error: errorOf(e), page: true }]);
}
"#;

/// Opens the test page at `base` (a server's address) with `cases` and waits for its
/// results, one per case.
fn page_report(
    chromium: &Path,
    base: &str,
    reports: &dyn Fn(Duration) -> Option<Vec<u8>>,
    cases: &Value,
) -> Vec<Value> {
    let query = urlencode(&cases.to_string());
    let url = format!("{base}?cases={query}");
    let _browser = open_browser(chromium, &url, false);
    let start = Instant::now();
    let body = reports(PAGE_TIMEOUT).unwrap_or_else(|| panic!("no report from the test page in {PAGE_TIMEOUT:?}"));
    eprintln!("  browser: {} case(s) in {:.1} s", cases.as_array().map_or(0, Vec::len), start.elapsed().as_secs_f64());
    let results: Vec<Value> = serde_json::from_slice(&body).expect("the report is JSON");
    assert!(
        results.iter().all(|r| r.get("unhandled").is_none() && r.get("page").is_none()),
        "the page failed: {results:?}"
    );
    results
}

fn urlencode(s: &str) -> String {
    s.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' => (b as char).to_string(),
            _ => format!("%{b:02X}"),
        })
        .collect()
}

/// The test site: the page, its module, the two modules under test.
fn write_site(dir: &Path) {
    // The page is the site's index.html (Server serves only a folder that has one).
    std::fs::write(dir.join("index.html"), TEST_PAGE).unwrap();
    std::fs::write(dir.join("tiletest.js"), TEST_MODULE).unwrap();
    std::fs::write(dir.join("pmtiles.js"), include_str!("../web/pmtiles.js")).unwrap();
    std::fs::write(dir.join("tile.js"), include_str!("../web/tile.js")).unwrap();
    std::fs::write(dir.join("inflate.js"), include_str!("../web/inflate.js")).unwrap();
}

/// Random blocks on the 16-bit height steps a tileset stores, with a facade map on the
/// blocks and colour at `ratio` texels per height texel: smooth gradients with a little
/// noise (what JPEG is for).
fn random_scene(seed: u32, w: u32, h: u32, ratio: u32) -> Scene {
    let block = move |i: u32, j: u32| {
        let (bx, by) = (i / 7, j / 6);
        match texel_hash(bx, by, seed) {
            v if v < 0.45 => 0.0,
            v => 0.1 + 0.8 * v + 0.02 * texel_hash(i, j, seed + 1),
        }
    };
    let hf = Heightfield::from_fn(w, h, |i, j| height_value(quantise_height(block(i, j)))).unwrap();
    let texture = ColorTexture::from_fn(w * ratio, h * ratio, |i, j| {
        let n = (texel_hash(i, j, seed + 2) * 24.0) as u32;
        [((i * 3 + n) % 256) as u8, ((j * 2 + n) % 256) as u8, ((i + j) / 3 % 256) as u8, 255]
    })
    .unwrap();
    let facade = ColorTexture::from_fn(w, h, |i, j| {
        if hf.at(i, j) > 0.01 {
            FacadeTexel::new(1 + (i * 7 + j) % 8, 2.5 + (j % 4) as f32 * 0.5, 5).unwrap().encode()
        } else {
            NO_FACADE
        }
    })
    .unwrap();
    let half = Vec2::new(w as f32, h as f32) * 0.5;
    let mut scene = Scene::new("page-tiles", BaseQuad::new(-half, half).unwrap(), hf, texture, 40.0).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    scene
}

/// Builds the tileset of a random scene `w x h` texels in tiles of `side` at `path`.
fn build(path: &Path, seed: u32, (w, h): (u32, u32), side: u32, ratio: u32, colour: ColourCodec) {
    let region = SceneRegion::new(random_scene(seed, w, h, ratio), vec!["test".into()]).unwrap();
    let options = protrude_tiles::BuildOptions { tile_side: side, colour, jobs: 1, shard: None, force: true };
    protrude_tiles::build(&region, path, &options, &|_, _| true).unwrap();
}

/// The 200x150 test area in 32-texel tiles: 7x5 tiles at level 0, 4 levels.
const AREA: (u32, u32) = (200, 150);

/// FNV-1a, as the page computes it.
fn fnv(bytes: impl IntoIterator<Item = u8>) -> u32 {
    bytes.into_iter().fold(0x811c_9dc5u32, |h, b| (h ^ u32::from(b)).wrapping_mul(0x0100_0193))
}

/// One tile's place and what Rust makes of it: the slot layers, or `None` where the
/// tile does not decode.
type RustTile = ((u8, u32, u32), Option<SlotLayers>);

/// What Rust makes of every tile of `path`, in the page's order: the slot layers, or
/// `None` where a tile does not decode.
fn rust_tiles(path: &Path) -> Vec<RustTile> {
    let archive = Archive::open(path).unwrap();
    let meta = archive.meta().clone();
    let mut out = Vec::new();
    for level in 0..meta.levels {
        let (tx, ty) = meta.level_tiles(level);
        for y in 0..ty {
            for x in 0..tx {
                let layers = match archive.tile(level, x, y) {
                    Ok(tile) => {
                        let tile = tile.expect("every tile of a level is in the archive");
                        Some(slot_layers(&tile, meta.tile_side, meta.colour_ratio).unwrap())
                    }
                    Err(_) => None,
                };
                out.push(((level, x, y), layers));
            }
        }
    }
    out
}

/// The page's hashes of slot layers.
fn hashes(l: &SlotLayers) -> Value {
    let colour: Vec<Value> = l
        .colour
        .iter()
        .map(|level| {
            let side = (level.len() as f64).sqrt() as u32; // every level is square
            json!([side, side, fnv(level.iter().flatten().copied())])
        })
        .collect();
    json!({
        "heights": fnv(l.heights.iter().flat_map(|v| v.to_le_bytes())),
        "colour": colour,
        "facade": l.facade.as_ref().map(|f| fnv(f.iter().flatten().copied())),
        "tallest": l.tallest,
    })
}

/// Holds the page's tiles against Rust's; with `exact_colour` false, colour level 0 is
/// returned for comparison (the page's and Rust's bytes) and the colour's hashes are
/// not compared.
fn check_tiles(page: &Value, rust: &[RustTile], exact_colour: bool) -> Vec<(Vec<u8>, Vec<u8>)> {
    let tiles = page["tiles"].as_array().expect("tiles");
    assert_eq!(tiles.len(), rust.len(), "tile count");
    let mut colours = Vec::new();
    for (got, ((level, x, y), want)) in tiles.iter().zip(rust) {
        let at = format!("tile ({level}, {x}, {y})");
        assert_eq!(
            (got["level"].as_u64(), got["x"].as_u64(), got["y"].as_u64()),
            (Some(*level as u64), Some(*x as u64), Some(*y as u64))
        );
        let want = want.as_ref().unwrap_or_else(|| panic!("{at}: Rust does not decode it"));
        assert!(got.get("error").is_none(), "{at}: {}", got["error"]);
        assert_eq!(got["tileLevel"], json!(level), "{at}: the tile's level");
        let mut expected = hashes(want);
        let mut got = got.clone();
        if !exact_colour {
            let page_colour = base64_decode(got["colour0"].as_str().expect("colour0"));
            colours.push((page_colour, want.colour[0].iter().flatten().copied().collect()));
            for h in [&mut expected, &mut got] {
                for level in h["colour"].as_array_mut().unwrap() {
                    level[2] = Value::Null;
                }
            }
        }
        for key in ["heights", "colour", "facade", "tallest"] {
            assert_eq!(got[key], expected[key], "{at}: {key} differ (page, Rust)");
        }
    }
    colours
}

fn base64_decode(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    for chunk in s.as_bytes().chunks(4) {
        let n = chunk.iter().filter(|&&c| c != b'=').count();
        let v = chunk.iter().take(n).fold(0u32, |v, &c| (v << 6) | u32::from(value(c))) << (6 * (4 - n));
        out.extend_from_slice(&v.to_be_bytes()[1..n]);
    }
    out
}

/// The bytes a page that read every tile in order should have fetched: the first read
/// (16 KiB at most), then each tile's bytes (a tile sharing another's bytes again) and
/// each leaf directory once, where they lie past it.
fn expected_fetch(path: &Path) -> u64 {
    let archive = Archive::open(path).unwrap();
    let (header, meta) = (*archive.header(), archive.meta().clone());
    let prefix = archive.file_len().min(16384);
    let past = |start: u64, len: u64| if start + len <= prefix { 0 } else { len };
    let mut total = opened(path) - prefix;
    total += leaf_entries(path).iter().map(|leaf| past(header.leaves.0 + leaf.offset, leaf.length)).sum::<u64>();
    let entries = archive.entries().unwrap();
    for level in 0..meta.levels {
        let (tx, ty) = meta.level_tiles(level);
        for (x, y) in (0..ty).flat_map(|y| (0..tx).map(move |x| (x, y))) {
            let id = tile_id(meta.zoom(level), x, y);
            let e = entries.iter().find(|e| e.tile_id <= id && id < e.tile_id + e.run_length).unwrap();
            total += past(header.data.0 + e.offset, e.length);
        }
    }
    prefix + total
}

/// The bytes opening `path` should fetch: the first 16 KiB (fewer in a shorter file),
/// then the root directory and the metadata where they lie past them.
fn opened(path: &Path) -> u64 {
    let archive = Archive::open(path).unwrap();
    let prefix = archive.file_len().min(16384);
    let h = archive.header();
    let past = |(start, len): (u64, u64)| if start + len <= prefix { 0 } else { len };
    prefix + past(h.root) + past(h.metadata)
}

/// The leaf directories' entries of a repacked archive (see [`repack`]), read from its
/// root directory, which [`repack`] writes uncompressed; none in a gzip'd archive.
fn leaf_entries(path: &Path) -> Vec<DirEntry> {
    let archive = Archive::open(path).unwrap();
    if archive.header().internal_compression != 1 {
        return Vec::new();
    }
    let (off, len) = archive.header().root;
    let bytes = std::fs::read(path).unwrap();
    parse_directory(&bytes[off as usize..(off + len) as usize]).into_iter().filter(|e| e.run_length == 0).collect()
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn parse_directory(bytes: &[u8]) -> Vec<DirEntry> {
    let mut at = 0;
    let mut next = || {
        let (mut v, mut shift) = (0u64, 0);
        loop {
            let b = bytes[at];
            at += 1;
            v |= u64::from(b & 0x7f) << shift;
            shift += 7;
            if b & 0x80 == 0 {
                return v;
            }
        }
    };
    let n = next() as usize;
    let mut e = vec![DirEntry { tile_id: 0, offset: 0, length: 0, run_length: 0 }; n];
    let mut id = 0;
    for d in e.iter_mut() {
        id += next();
        d.tile_id = id;
    }
    for d in e.iter_mut() {
        d.run_length = next();
    }
    for d in e.iter_mut() {
        d.length = next();
    }
    for k in 0..n {
        let v = next();
        e[k].offset = if v == 0 { e[k - 1].offset + e[k - 1].length } else { v - 1 };
    }
    e
}

/// A directory's bytes as PMTiles v3 lays them out.
fn directory(entries: &[DirEntry]) -> Vec<u8> {
    let mut out = Vec::new();
    varint(&mut out, entries.len() as u64);
    let mut prev = 0;
    for e in entries {
        varint(&mut out, e.tile_id - prev);
        prev = e.tile_id;
    }
    for e in entries {
        varint(&mut out, e.run_length);
    }
    for e in entries {
        varint(&mut out, e.length);
    }
    for (k, e) in entries.iter().enumerate() {
        let contiguous = k > 0 && entries[k - 1].offset + entries[k - 1].length == e.offset;
        varint(&mut out, if contiguous { 0 } else { e.offset + 1 });
    }
    out
}

/// Rewrites the archive at `src` into `out` by hand: its tiles in leaf directories of
/// `leaf_entries` entries each, internal compression none, the metadata as `edit`
/// leaves it, laid out header, root, metadata, tile data, leaves (so the leaves lie past
/// the first read), with `root` (if given) in place of the root directory's bytes.
fn repack(src: &Path, out: &Path, leaf_entries: usize, edit: &dyn Fn(&mut Value), root: Option<Vec<u8>>) {
    let archive = Archive::open(src).unwrap();
    let entries = archive.entries().unwrap();
    let mut data = Vec::new();
    let mut tiles = Vec::new();
    for e in &entries {
        let bytes = archive.entry_bytes(e).unwrap();
        tiles.push(DirEntry { offset: data.len() as u64, ..*e });
        data.extend_from_slice(&bytes);
    }
    let mut leaves = Vec::new();
    let mut root_entries = Vec::new();
    for chunk in tiles.chunks(leaf_entries) {
        let bytes = directory(chunk);
        root_entries.push(DirEntry {
            tile_id: chunk[0].tile_id,
            offset: leaves.len() as u64,
            length: bytes.len() as u64,
            run_length: 0,
        });
        leaves.extend_from_slice(&bytes);
    }
    let root = root.unwrap_or_else(|| directory(&root_entries));
    let mut meta = serde_json::to_value(archive.meta()).unwrap();
    edit(&mut meta);
    let meta = serde_json::to_vec(&meta).unwrap();
    let h = PMTILES_HEADER_BYTES as u64;
    let (root_at, meta_at) = (h, h + root.len() as u64);
    let data_at = meta_at + meta.len() as u64;
    let leaves_at = data_at + data.len() as u64;
    let mut file = b"PMTiles\x03".to_vec();
    for v in [
        root_at,
        root.len() as u64,
        meta_at,
        meta.len() as u64,
        leaves_at,
        leaves.len() as u64,
        data_at,
        data.len() as u64,
    ] {
        file.extend_from_slice(&v.to_le_bytes());
    }
    let n = entries.len() as u64;
    for v in [n, n, n] {
        file.extend_from_slice(&v.to_le_bytes());
    }
    let (z0, z1) = archive.header().zooms;
    file.extend_from_slice(&[1, 1, 1, 0, z0, z1]); // clustered, internal none, tiles none, type, zooms
    file.resize(PMTILES_HEADER_BYTES, 0);
    for part in [&root, &meta, &data, &leaves] {
        file.extend_from_slice(part);
    }
    std::fs::write(out, file).unwrap();
}

/// The archives of a test, built in a temporary folder that is the served site.
struct Site {
    dir: tempdir::Dir,
}

impl Site {
    fn new(what: &str) -> Self {
        let dir = tempdir::Dir::new(what);
        write_site(dir.path());
        Site { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

#[test]
fn lossless_tiles_build_the_same_slot_layers_as_rust() {
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let Some(chromium) = chromium() else { return };
    let site = Site::new("lossless");
    build(&site.path("lossless.pmtiles"), 5, AREA, 32, 2, ColourCodec::Lossless);
    // The same tiles in leaf directories of 4 entries, internal compression none.
    repack(&site.path("lossless.pmtiles"), &site.path("leaves.pmtiles"), 4, &|_| {}, None);
    let reopened = Archive::open(&site.path("leaves.pmtiles")).expect("Rust reads the repacked archive");
    assert_eq!(
        reopened.entries().unwrap().len(),
        Archive::open(&site.path("lossless.pmtiles")).unwrap().entries().unwrap().len()
    );
    let server = Server::start(site.dir.path(), 0).expect("server");
    let cases = json!([
        { "archive": "lossless.pmtiles", "read": "all" },
        { "archive": "leaves.pmtiles", "read": "all" },
        { "archive": "lossless.pmtiles", "read": "one" },
    ]);
    let results = page_report(&chromium, &server.url(), &|t| server.next_report(t), &cases);
    let rust = rust_tiles(&site.path("lossless.pmtiles"));
    for (r, name) in results.iter().zip(["lossless", "leaves"]) {
        assert_eq!(r["ok"], json!(true), "{name}: {r}");
        assert_eq!(r["warning"], Value::Null, "{name}");
        check_tiles(r, &rust, true);
        assert_eq!(r["outside"], json!([null, null, null, null]), "{name}: tiles outside the tileset are none");
    }
    let file_len = std::fs::metadata(site.path("lossless.pmtiles")).unwrap().len();
    // Reading every tile fetches each byte once: the first 16 KiB, then each tile (and
    // each leaf directory, once) past them.
    for (r, name) in results.iter().zip(["lossless.pmtiles", "leaves.pmtiles"]) {
        assert_eq!(r["bytesFetched"], json!(expected_fetch(&site.path(name))), "{name}: bytes fetched");
        assert_eq!(r["fileLength"], json!(std::fs::metadata(site.path(name)).unwrap().len()), "{name}");
    }
    // One tile after opening: the first read and that tile.
    let one = &results[2];
    let (after_open, fetched) = (one["bytesAfterOpen"].as_u64().unwrap(), one["bytesFetched"].as_u64().unwrap());
    let tile_len = one["tiles"][0]["length"].as_u64().unwrap();
    eprintln!("  archive {file_len} bytes; opening fetched {after_open}, one tile {tile_len} more: {fetched}");
    assert_eq!(
        after_open,
        opened(&site.path("lossless.pmtiles")),
        "opening reads the first 16 KiB, the root and the metadata"
    );
    assert!(
        fetched <= after_open + tile_len && fetched * 4 < file_len,
        "{fetched} bytes fetched for one tile of a {file_len}-byte archive"
    );
}

#[test]
fn jpeg_tiles_match_rust_but_for_the_decoders_colour() {
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let Some(chromium) = chromium() else { return };
    let site = Site::new("jpeg");
    build(&site.path("jpeg.pmtiles"), 23, AREA, 32, 1, ColourCodec::Jpeg(85));
    // One 512-texel tile, to time decoding and building its layers.
    build(&site.path("big.pmtiles"), 7, (512, 512), 512, 1, ColourCodec::Jpeg(85));
    let server = Server::start(site.dir.path(), 0).expect("server");
    let cases = json!([
        { "archive": "jpeg.pmtiles", "read": "all", "colour0": true },
        { "archive": "big.pmtiles", "read": "one", "repeat": 5, "colour0": true },
    ]);
    let results = page_report(&chromium, &server.url(), &|t| server.next_report(t), &cases);
    let mut pairs = Vec::new();
    for (r, name) in results.iter().zip(["jpeg", "big"]) {
        assert_eq!(r["ok"], json!(true), "{name}: {r}");
        let rust = rust_tiles(&site.path(&format!("{name}.pmtiles")));
        let rust = if name == "big" { &rust[..1] } else { &rust[..] };
        pairs.extend(check_tiles(r, rust, false));
    }
    // Colour level 0: the browser's JPEG decoder against the image crate's.
    let (mut worst, mut within, mut channels, mut alpha_ok) = (0u8, 0usize, 0usize, true);
    let mut histogram = [0usize; 256];
    for (page, rust) in &pairs {
        assert_eq!(page.len(), rust.len(), "colour level 0 sizes");
        for (p, q) in page.chunks(4).zip(rust.chunks(4)) {
            alpha_ok &= p[3] == 255 && q[3] == 255;
            for c in 0..3 {
                let d = p[c].abs_diff(q[c]);
                histogram[d as usize] += 1;
                worst = worst.max(d);
                within += usize::from(d <= 2);
                channels += 1;
            }
        }
    }
    let share = within as f64 / channels as f64;
    eprintln!(
        "  JPEG colour, Chromium against Rust: worst {worst}/255, {:.3} % of {channels} channels within 2 (difference histogram {:?})",
        share * 100.0,
        &histogram[..=worst as usize]
    );
    assert!(alpha_ok, "colour alpha is 255");
    assert!(share >= 0.99 && worst <= 8, "JPEG colour: worst {worst}, {:.3} % within 2", share * 100.0);
    let ms: Vec<f64> = results[1]["tiles"][0]["ms"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let best = ms.iter().copied().fold(f64::MAX, f64::min);
    eprintln!("  a 512-texel JPEG tile decoded and built in {ms:.1?} ms");
    assert!(best < 100.0, "a 512-texel tile takes {best:.1} ms to decode and build at best");
}

#[test]
fn broken_archives_are_clear_errors() {
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let Some(chromium) = chromium() else { return };
    let site = Site::new("broken");
    let good = site.path("good.pmtiles");
    build(&good, 11, AREA, 32, 1, ColourCodec::Lossless);
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(site.path("half.pmtiles"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(site.path("hundred.pmtiles"), &bytes[..100]).unwrap();
    std::fs::write(site.path("empty.pmtiles"), b"").unwrap();
    std::fs::write(site.path("page.pmtiles"), TEST_PAGE.repeat(4)).unwrap();
    let mut v2 = bytes.clone();
    v2[7] = 2;
    std::fs::write(site.path("v2.pmtiles"), v2).unwrap();
    repack(
        &good,
        &site.path("shard.pmtiles"),
        8,
        &|m| m["shard"] = json!({"index": 1, "count": 4, "block_level": 1}),
        None,
    );
    repack(&good, &site.path("other.pmtiles"), 8, &|m| m["format"] = json!("something-else"), None);
    repack(&good, &site.path("side.pmtiles"), 8, &|m| m["tile_side"] = json!(48), None);
    repack(&good, &site.path("rootless.pmtiles"), 8, &|_| {}, Some(vec![3, 1, 1]));
    // A corrupted tile: bytes flipped inside the heights of one level-0 tile no other
    // tile shares.
    let archive = Archive::open(&good).unwrap();
    let entries = archive.entries().unwrap();
    let victim = tile_id(archive.meta().zoom(0), 2, 1);
    let e = *entries.iter().find(|e| e.tile_id == victim).unwrap();
    assert!(e.run_length == 1 && entries.iter().filter(|o| o.offset == e.offset).count() == 1);
    let mut corrupt = bytes.clone();
    let at = (archive.header().data.0 + e.offset) as usize + 24 + 8 + 20;
    for b in &mut corrupt[at..at + 6] {
        *b ^= 0x5a;
    }
    std::fs::write(site.path("corrupt.pmtiles"), &corrupt).unwrap();
    let rust_err = Archive::open(&site.path("corrupt.pmtiles")).unwrap().tile(0, 2, 1).unwrap_err().to_string();
    let server = Server::start(site.dir.path(), 0).expect("server");
    let expect = [
        ("missing.pmtiles", "Tileset not found", "404"),
        ("half.pmtiles", "Truncated tileset", "past the file's end"),
        ("hundred.pmtiles", "Truncated tileset", "100 bytes, shorter than a PMTiles header"),
        ("empty.pmtiles", "Truncated tileset", "HTTP 416"),
        ("page.pmtiles", "Not a PMTiles archive", "no PMTiles magic"),
        ("v2.pmtiles", "Not a PMTiles archive", "PMTiles version 2"),
        ("shard.pmtiles", "Unmerged tileset shard", "protrude tiles merge"),
        ("other.pmtiles", "Not a protrude tileset", "format is 'something-else'"),
        ("side.pmtiles", "Not a protrude tileset", "tile side 48"),
        ("rootless.pmtiles", "Damaged tileset", "root directory: "),
        ("good.pmtiles", "Truncated tileset", "the server sent"),
        ("good.pmtiles", "Tileset unavailable", "cannot fetch (Failed to fetch)"),
        ("good.pmtiles", "Tileset unavailable", "no answer in 0.3 s"),
    ];
    let mut cases: Vec<Value> = expect.iter().map(|(name, _, _)| json!({ "archive": name, "read": "one" })).collect();
    let n = cases.len();
    for (case, fake) in cases[n - 3..].iter_mut().zip(["short", "fail", "hang"]) {
        case["fetch"] = json!(fake);
        case["options"] = json!({ "timeoutMs": 300 });
    }
    cases.push(json!({ "archive": "corrupt.pmtiles", "read": "all" }));
    let results = page_report(&chromium, &server.url(), &|t| server.next_report(t), &Value::Array(cases));
    for ((name, title, says), r) in expect.iter().zip(&results) {
        eprintln!("  {name}: {}: {}", r["error"]["title"], r["error"]["message"]);
        assert_eq!(r["ok"], json!(false), "{name}: {r}");
        assert_eq!(r["error"]["name"], json!("ArchiveError"), "{name}: {r}");
        assert_eq!(r["error"]["title"], json!(title), "{name}: {r}");
        let message = r["error"]["message"].as_str().unwrap();
        assert!(message.contains(name) && message.contains(says), "{name}: {message}");
    }
    let r = results.last().unwrap();
    assert_eq!(r["ok"], json!(true), "corrupt: {r}");
    let tiles = r["tiles"].as_array().unwrap();
    let failed: Vec<&Value> = tiles.iter().filter(|t| t.get("error").is_some()).collect();
    assert_eq!(failed.len(), 1, "one tile fails: {failed:?}");
    let (t, message) = (failed[0], failed[0]["error"]["message"].as_str().unwrap());
    eprintln!("  the corrupted tile: page: {message}; Rust: {rust_err}");
    assert_eq!((t["level"].as_u64(), t["x"].as_u64(), t["y"].as_u64()), (Some(0), Some(2), Some(1)));
    assert!(message.contains("heights"), "{message}");
    assert!(rust_err.contains("heights"), "{rust_err}");
    let mut rust = rust_tiles(&site.path("corrupt.pmtiles"));
    let k = rust.iter().position(|(at, _)| *at == (0, 2, 1)).unwrap();
    assert!(rust[k].1.is_none());
    let mut page = r.clone();
    page["tiles"].as_array_mut().unwrap().remove(k);
    rust.remove(k);
    check_tiles(&page, &rust, true);
}

/// A server that ignores `Range`: every GET is answered 200 with the whole file; `POST
/// /report` bodies go to the channel.
fn start_whole_file_server(root: PathBuf) -> (String, Receiver<Vec<u8>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let (root, tx) = (root.clone(), tx.clone());
            std::thread::spawn(move || {
                let _ = answer_whole(stream, &root, &tx);
            });
        }
    });
    (format!("http://127.0.0.1:{port}/"), rx)
}

fn answer_whole(stream: TcpStream, root: &Path, reports: &Sender<Vec<u8>>) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(20)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let Request { method, path, content_length: length, .. } = read_request(&mut reader)?;
    let name = match path.trim_start_matches('/') {
        "" => "index.html",
        name => name,
    };
    let (status, body) = match method.as_str() {
        "POST" => {
            let mut body = vec![0; length];
            reader.read_exact(&mut body)?;
            let _ = reports.send(body);
            ("204 No Content", Vec::new())
        }
        _ if !name.contains("..") && !name.contains('/') => match std::fs::read(root.join(name)) {
            Ok(bytes) => ("200 OK", bytes),
            Err(_) => ("404 Not Found", b"not found".to_vec()),
        },
        _ => ("404 Not Found", b"not found".to_vec()),
    };
    let ty = if name.ends_with(".js") {
        "text/javascript"
    } else if name.ends_with(".html") {
        "text/html"
    } else {
        "application/octet-stream"
    };
    let mut stream = stream;
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {ty}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    stream.write_all(&body)?;
    stream.flush()
}

#[test]
fn a_server_that_ignores_ranges_serves_a_small_archive_whole_and_refuses_a_large_one() {
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let Some(chromium) = chromium() else { return };
    let site = Site::new("whole");
    build(&site.path("t.pmtiles"), 3, AREA, 32, 1, ColourCodec::Lossless);
    let file_len = std::fs::metadata(site.path("t.pmtiles")).unwrap().len();
    let (url, reports) = start_whole_file_server(site.dir.path().to_owned());
    let cases = json!([
        { "archive": "t.pmtiles", "read": "all" },
        { "archive": "t.pmtiles", "read": "one", "options": { "maxWholeBytes": file_len / 2 } },
    ]);
    let results = page_report(&chromium, &url, &|t| reports.recv_timeout(t).ok(), &cases);
    let kept = &results[0];
    assert_eq!(kept["ok"], json!(true), "{kept}");
    let warning = kept["warning"].as_str().expect("a warning");
    eprintln!("  kept whole: {warning}");
    assert!(warning.contains("ignores HTTP range requests"), "{warning}");
    assert_eq!(kept["bytesFetched"], json!(file_len), "the file is read once");
    check_tiles(kept, &rust_tiles(&site.path("t.pmtiles")), true);
    let refused = &results[1];
    eprintln!("  too large: {}: {}", refused["error"]["title"], refused["error"]["message"]);
    assert_eq!(refused["ok"], json!(false), "{refused}");
    assert_eq!(refused["error"]["title"], json!("Server ignores range requests"));
    let message = refused["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("t.pmtiles") && message.contains("protrude web --serve") && message.contains("http.server"),
        "{message}"
    );
}
