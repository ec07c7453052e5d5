//! Hardened loaders: every reader of outside files is fed a seeded corpus of mutated
//! inputs, at least [`PER_FORMAT`] per format: bit flips, bytes set to extremes,
//! truncations, junk inserted, ranges deleted or repeated, and absurd header values
//! (32-bit fields overwritten with huge, zero or negative values; PNG chunks re-sealed
//! with a valid CRC so the decoder proper sees them; TOML numbers replaced by extremes).
//!
//! Each input must give `Ok` or exactly one error whose message names the file, within
//! [`TIME_LIMIT`] (enforced: inputs run on a worker thread that the test waits for),
//! and never panic. The readers, each with its seeds:
//!
//! | format | reader |
//! |---|---|
//! | heightmap PNG (8, 16 bit) | `protrude::scene::file::load_heightmap` |
//! | colour PNG | `protrude::scene::file::load_texture` |
//! | colour JPEG | `protrude::scene::file::load_texture` |
//! | scene TOML | `protrude::scene::file::load` (with the images it names) |
//! | facade map PNG | `protrude::scene::file::load_facade_map`, then `Scene::set_facade_map` |
//! | OSM PBF | `protrude_osm::pbf::read`, then `protrude_osm::build_city` |
//! | GeoTIFF | `protrude_dsm::build_terrain` (strips, tiles, LZW, Deflate, PackBits, predictors, BigTIFF) |
//! | glTF (binary .glb, and JSON .gltf with an embedded buffer) | `protrude_gltf::load` |
//! | tileset (PMTiles) | `protrude::tileset::Archive`: every tile it lists, then `open_tileset` |
//!
//! The corpus is the same on every run (seeded from [`SEED`]). A failing input is written
//! to `target/test-output/mutation-corpus/` to reproduce it. The `cargo fuzz` targets in
//! `fuzz/` run the same readers unseeded, for longer; `PROTRUDE_FUZZ_SEEDS=fuzz/corpus`
//! makes this test write its seeds there as their starting corpus.

use protrude::random::Rng;
use protrude_test_support::{geotiff, gltf, pbf};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Mutated inputs per format.
const PER_FORMAT: usize = 4000;
/// The most one input may take (a hang is a failure).
const TIME_LIMIT: Duration = Duration::from_secs(10);
/// The corpus's seed.
const SEED: u64 = 0x5EED_C0DE;

/// A reader under test: loads `path`, `Ok` or the error's message.
type Reader = fn(&Path) -> Result<(), String>;

/// One format: its name, the file extension its inputs get, its seeds and its reader.
struct Format {
    name: &'static str,
    /// The `cargo fuzz` target of the same reader (`fuzz/fuzz_targets/`).
    target: &'static str,
    ext: &'static str,
    seeds: Vec<Vec<u8>>,
    reader: Reader,
    /// Whether mutations are of text (TOML) rather than of binary structure.
    text: bool,
}

fn png_bytes(image: image::DynamicImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    image.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn jpeg_bytes(image: image::DynamicImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    image.write_to(&mut out, image::ImageFormat::Jpeg).unwrap();
    out.into_inner()
}

/// The folder the scene files are loaded in: the images they name lie beside them.
fn scene_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-mutation-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn formats() -> Vec<Format> {
    use image::{DynamicImage, ImageBuffer, Luma, Rgb, Rgba};
    let gray8 = DynamicImage::ImageLuma8(ImageBuffer::from_fn(16, 12, |x, y| Luma([(x * 13 + y * 7) as u8])));
    let gray16 = DynamicImage::ImageLuma16(ImageBuffer::from_fn(9, 7, |x, y| Luma([(x * 7000 + y) as u16])));
    let rgb = DynamicImage::ImageRgb8(ImageBuffer::from_fn(16, 8, |x, y| Rgb([x as u8 * 15, y as u8 * 30, 90])));
    let facade = protrude::facade::FacadeTexel::new(3, 3.2, 4).unwrap().encode();
    let facades = DynamicImage::ImageRgba8(ImageBuffer::from_fn(16, 12, |x, _| {
        Rgba(if x % 3 == 0 { facade } else { protrude::facade::NO_FACADE })
    }));

    // The scene files' images, written once beside them.
    let dir = scene_dir();
    std::fs::write(dir.join("h.png"), png_bytes(gray8.clone())).unwrap();
    std::fs::write(dir.join("c.png"), png_bytes(rgb.clone())).unwrap();
    std::fs::write(dir.join("f.png"), png_bytes(facades.clone())).unwrap();
    let toml = |s: &str| s.as_bytes().to_vec();

    // A small city: buildings with heights and levels, a street, a park, a multipolygon.
    let mut s = pbf::Extract::new();
    s.building(60.17, 24.94, 20.0, 15.0, &[("height", "12")]);
    s.building(60.1704, 24.9406, 12.0, 30.0, &[("building:levels", "5")]);
    let ring = s.rect(60.1696, 24.9392, 40.0, 40.0);
    s.way(&ring, &[("leisure", "park")]);
    let (a, b) = (s.node(60.1699, 24.938), s.node(60.1699, 24.942));
    s.way(&[a, b], &[("highway", "residential")]);
    let outer = s.rect(60.1708, 24.9384, 30.0, 30.0);
    let outer = s.way(&outer, &[]);
    let id = s.id();
    s.multipolygon(id, &[(outer, "outer")], &[("building", "yes")]);
    let pbf_dense = s.encode(true);
    let pbf_plain = s.encode(false);

    // GeoTIFFs: every sample width, strips and tiles, each compression and predictor.
    use geotiff::{Comp, Format as F, Georef, Layout, Pred, TestTiff};
    let tiff = |format: F, layout: Layout, comp: Comp, pred: Pred, geographic: bool, big: bool| {
        let mut t = TestTiff::coded(format, layout, comp, pred);
        t.width = 20;
        t.height = 16;
        t.values = geotiff::terrain(20, 16, format.is_float());
        t.big = big;
        if geographic {
            t.georef = Georef::Geographic { texel_deg: [1e-5, 1e-5], corner: [24.94, 60.17] };
        }
        t.nodata_tag = true;
        t.values[5] = format.nodata();
        t.to_bytes()
    };
    let tiffs = vec![
        tiff(F::U8, Layout::Strips(4), Comp::None, Pred::None, false, false),
        tiff(F::I16, Layout::Strips(5), Comp::Lzw, Pred::Horizontal, false, false),
        tiff(F::U16, Layout::Strips(16), Comp::PackBits, Pred::None, true, false),
        tiff(F::F32, Layout::Tiles(16, 16), Comp::Deflate, Pred::FloatingPoint, false, false),
        tiff(F::I32, Layout::Tiles(16, 16), Comp::Lzw, Pred::Horizontal, true, false),
        tiff(F::F64, Layout::Strips(8), Comp::Deflate, Pred::None, false, true),
        tiff(F::F32, Layout::Tiles(16, 16), Comp::Zstd, Pred::FloatingPoint, true, false),
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/rasterio-byte.tif")).unwrap(),
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/rasterio-float-nodata.tif")).unwrap(),
    ];

    // A cube as a .glb (JSON and binary chunks) and as a .gltf whose buffer is a
    // base64 data URI, so the JSON parser and the buffer decoding are both mutated.
    let cube = gltf::cube_bin();
    let glb = gltf::glb(&gltf::cube_json(None, cube.len(), [0.5, 0.0, 0.5]), &cube);
    let uri = format!("data:application/octet-stream;base64,{}", gltf::base64(&cube));
    let gltf_text = serde_json::to_vec(&gltf::cube_json(Some(&uri), cube.len(), [0.0; 3])).unwrap();
    // A quad whose base-colour texture is a PNG in the binary chunk, moved by
    // KHR_texture_transform, so the image decoding and the lookup are mutated too.
    let textured = gltf::quad_glb(|doc| {
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] =
            serde_json::json!({ "KHR_texture_transform": { "offset": [0.5, 0.0], "rotation": 0.3 } });
    });

    // Two small tilesets: lossless colour with a facade map, and JPEG colour.
    let tilesets = [protrude::tileset::ColourCodec::Lossless, protrude::tileset::ColourCodec::Jpeg(70)]
        .into_iter()
        .enumerate()
        .map(|(k, colour)| {
            let hf = protrude::Heightfield::from_fn(40, 30, |i, j| ((i * 7 + j * 3) % 11) as f32 / 10.0).unwrap();
            let tex = protrude::ColorTexture::from_fn(80, 60, |i, j| [i as u8 * 3, j as u8 * 4, 7, 255]).unwrap();
            let mut scene = protrude::Scene::new("corpus", protrude::BaseQuad::UNIT, hf, tex, 1.0).unwrap();
            if k == 0 {
                let map = protrude::ColorTexture::from_fn(40, 30, |i, _| {
                    if i % 3 == 0 {
                        facade
                    } else {
                        protrude::facade::NO_FACADE
                    }
                });
                scene.set_facade_map(Some(map.unwrap())).unwrap();
            }
            let region = protrude::region::SceneRegion::new(scene, vec!["corpus".into()]).unwrap();
            let out = dir.join(format!("seed-{k}.pmtiles"));
            let options = protrude_tiles::BuildOptions { tile_side: 16, colour, force: true, ..Default::default() };
            protrude_tiles::build(&region, &out, &options, &|_, _| true).unwrap();
            std::fs::read(&out).unwrap()
        })
        .collect();

    vec![
        Format {
            name: "tileset",
            target: "tileset",
            ext: "pmtiles",
            seeds: tilesets,
            reader: |p| {
                let archive = protrude::tileset::Archive::open(p).map_err(|e| e.to_string())?;
                let levels = archive.meta().levels;
                for entry in archive.entries().map_err(|e| e.to_string())? {
                    let (z, x, y) = protrude::tileset::tile_coord(entry.tile_id);
                    if z < levels {
                        archive.tile(levels - 1 - z, x, y).map_err(|e| e.to_string())?;
                    }
                }
                protrude::tileset::open_tileset(p).map(drop).map_err(|e| e.to_string())
            },
            text: false,
        },
        Format {
            name: "glTF binary",
            target: "gltf",
            ext: "glb",
            seeds: vec![glb, textured],
            reader: |p| protrude_gltf::load(p, glam::Mat4::IDENTITY).map(drop).map_err(|e| e.to_string()),
            text: false,
        },
        Format {
            name: "glTF JSON",
            target: "gltf",
            ext: "gltf",
            seeds: vec![gltf_text],
            reader: |p| protrude_gltf::load(p, glam::Mat4::IDENTITY).map(drop).map_err(|e| e.to_string()),
            text: true,
        },
        Format {
            name: "heightmap PNG",
            target: "heightmap_png",
            ext: "png",
            seeds: vec![png_bytes(gray8.clone()), png_bytes(gray16)],
            reader: |p| protrude::scene::file::load_heightmap(p).map(drop).map_err(|e| e.to_string()),
            text: false,
        },
        Format {
            name: "colour PNG",
            target: "colour_image",
            ext: "png",
            seeds: vec![png_bytes(rgb.clone()), png_bytes(facades.clone())],
            reader: |p| protrude::scene::file::load_texture(p).map(drop).map_err(|e| e.to_string()),
            text: false,
        },
        Format {
            name: "colour JPEG",
            target: "colour_image",
            ext: "jpg",
            seeds: vec![jpeg_bytes(rgb.clone()), jpeg_bytes(gray8.clone())],
            reader: |p| protrude::scene::file::load_texture(p).map(drop).map_err(|e| e.to_string()),
            text: false,
        },
        Format {
            name: "scene TOML",
            target: "scene_toml",
            ext: "toml",
            seeds: vec![
                toml(
                    "name = \"corpus\"\nheightmap = \"h.png\"\ntexture = \"c.png\"\nheight_scale = 0.5\n\
                      base_min = [-2.0, -1.5]\nbase_max = [2.0, 1.5]\nfacade_map = \"f.png\"\n\
                      attribution = \"test\"\n",
                ),
                toml(
                    "heightmap = \"h.png\"\nheight_scale = 70.0\nbase_min = [-525.5, -848]\nbase_max = [525.5, 848]\n",
                ),
            ],
            reader: |p| protrude::scene::file::load(p).map(drop).map_err(|e| e.to_string()),
            text: true,
        },
        Format {
            name: "facade map PNG",
            target: "facade_map",
            ext: "png",
            seeds: vec![png_bytes(facades)],
            reader: |p| {
                let map = protrude::scene::file::load_facade_map(p).map_err(|e| e.to_string())?;
                let (w, h) = (map.width(), map.height());
                let hf = protrude::Heightfield::flat(w, h, 0.5).unwrap();
                let tex = protrude::ColorTexture::from_fn(w, h, |_, _| [1, 2, 3, 255]).unwrap();
                let mut scene = protrude::Scene::new("f", protrude::BaseQuad::UNIT, hf, tex, 1.0).unwrap();
                // The loader names the file; the scene's check names the texel.
                scene.set_facade_map(Some(map)).map_err(|e| format!("{}: {e}", p.display()))
            },
            text: false,
        },
        Format {
            name: "OSM PBF",
            target: "osm_pbf",
            ext: "osm.pbf",
            seeds: vec![pbf_dense, pbf_plain],
            reader: |p| {
                let data = protrude_osm::pbf::read(p, &mut protrude_osm::no_progress).map_err(|e| e.to_string())?;
                let options = protrude_osm::ImportOptions::default();
                // What build_city reports names the data source, the file's name.
                protrude_osm::build_city(&data, &options, &mut protrude_osm::no_progress)
                    .map(drop)
                    .map_err(|e| e.to_string())
            },
            text: false,
        },
        Format {
            name: "GeoTIFF",
            target: "geotiff",
            ext: "tif",
            seeds: tiffs,
            reader: |p| {
                let options = protrude_dsm::ImportOptions::default();
                protrude_dsm::build_terrain(p, &options, &mut protrude_dsm::no_progress)
                    .map(drop)
                    .map_err(|e| e.to_string())
            },
            text: false,
        },
    ]
}

/// Re-seals every PNG chunk with its correct CRC, so a mutation inside a chunk reaches
/// the decoder instead of stopping at the checksum.
fn reseal_png(bytes: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let end = at + 8 + len;
        if end + 4 > bytes.len() {
            break;
        }
        let crc = crc32(&bytes[at + 4..end]);
        bytes[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}

fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// Values that break naive header arithmetic.
const ABSURD_U32: [u32; 8] = [0, 1, 0xFFFF_FFFF, 0x7FFF_FFFF, 0x8000_0000, 0x0001_0000, 0x00FF_FFFF, 0xFFFF];

/// TOML values that break naive range checks.
const ABSURD_NUMBERS: [&str; 12] =
    ["0", "-0.0", "1e30", "-1e30", "1e39", "nan", "inf", "-inf", "3.4e38", "1e-45", "99999999999999999999", "-1"];

/// One mutation of `seed`, by the seeded `rng`; says what it did.
fn mutate(seed: &[u8], rng: &mut Rng, format: &Format) -> (Vec<u8>, String) {
    let mut b = seed.to_vec();
    let pos = |rng: &mut Rng, len: usize| if len == 0 { 0 } else { rng.next_u64() as usize % len };
    let kind = rng.next_u64() % if format.text { 9 } else { 8 };
    let what = match kind {
        0 => {
            let flips = 1 + rng.next_u64() % 8;
            for _ in 0..flips {
                let i = pos(rng, b.len());
                if let Some(byte) = b.get_mut(i) {
                    *byte ^= 1 << (rng.next_u64() % 8);
                }
            }
            format!("{flips} bit flips")
        }
        1 => {
            let i = pos(rng, b.len());
            let v = [0x00, 0xFF, 0x7F, 0x80][rng.next_u64() as usize % 4];
            if let Some(byte) = b.get_mut(i) {
                *byte = v;
            }
            format!("byte {i} set to {v:#x}")
        }
        2 => {
            let keep = pos(rng, b.len());
            b.truncate(keep);
            format!("truncated to {keep} bytes")
        }
        3 => {
            let i = pos(rng, b.len() + 1);
            let n = 1 + rng.next_u64() as usize % 64;
            let junk: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
            b.splice(i..i, junk);
            format!("{n} junk bytes inserted at {i}")
        }
        4 => {
            let i = pos(rng, b.len());
            let n = (1 + rng.next_u64() as usize % 32).min(b.len() - i.min(b.len()));
            b.drain(i..i + n);
            format!("{n} bytes deleted at {i}")
        }
        5 => {
            let i = pos(rng, b.len());
            let n = (1 + rng.next_u64() as usize % 256).min(b.len() - i.min(b.len()));
            let copy = b[i..i + n].to_vec();
            for _ in 0..1 + rng.next_u64() % 8 {
                b.splice(i..i, copy.iter().copied());
            }
            format!("{n} bytes at {i} repeated")
        }
        6 | 7 => {
            // An absurd 32-bit value, mostly in the header (sizes, offsets, counts).
            let span = if kind == 6 { b.len().min(64) } else { b.len() };
            let i = pos(rng, span.saturating_sub(3));
            let v = ABSURD_U32[rng.next_u64() as usize % ABSURD_U32.len()];
            let bytes = if rng.chance(0.5) { v.to_be_bytes() } else { v.to_le_bytes() };
            if i + 4 <= b.len() {
                b[i..i + 4].copy_from_slice(&bytes);
            }
            format!("{v:#x} written at {i}")
        }
        _ => {
            // A number in the text replaced by an extreme one.
            let text = String::from_utf8_lossy(&b).into_owned();
            let numbers: Vec<(usize, usize)> = number_spans(&text);
            let value = ABSURD_NUMBERS[rng.next_u64() as usize % ABSURD_NUMBERS.len()];
            if numbers.is_empty() {
                return (b, "no number to replace".into());
            }
            let (s, e) = numbers[rng.next_u64() as usize % numbers.len()];
            let out = format!("{}{value}{}", &text[..s], &text[e..]);
            return (out.into_bytes(), format!("number at {s} replaced by {value}"));
        }
    };
    if format.ext == "png" && rng.chance(0.5) {
        reseal_png(&mut b);
        return (b, format!("{what}, CRCs resealed"));
    }
    (b, what)
}

/// The byte spans of the numbers in a text.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b".eE-+".contains(&bytes[i])) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// What one input came to.
enum Outcome {
    Ok,
    Err(String),
    Panic(String),
}

fn run_one(reader: Reader, path: &Path) -> Outcome {
    match catch_unwind(AssertUnwindSafe(|| reader(path))) {
        Ok(Ok(())) => Outcome::Ok,
        Ok(Err(e)) => Outcome::Err(e),
        Err(payload) => Outcome::Panic(
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into()),
        ),
    }
}

/// Keeps a failing input for a person to reproduce.
fn keep(name: &str, k: usize, ext: &str, bytes: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/mutation-corpus");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}-{k}.{ext}", name.replace(' ', "-")));
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn every_reader_survives_its_mutation_corpus() {
    // Panics are caught and counted; keep their messages out of the test's output.
    std::panic::set_hook(Box::new(|_| {}));
    let formats = formats();
    let dir = scene_dir();
    // Asked for, the seeds become the fuzz targets' starting corpus.
    if let Some(root) = std::env::var_os("PROTRUDE_FUZZ_SEEDS") {
        for format in &formats {
            let folder = Path::new(&root).join(format.target);
            std::fs::create_dir_all(&folder).unwrap();
            for (k, seed) in format.seeds.iter().enumerate() {
                std::fs::write(folder.join(format!("{}-{k}.{}", format.name.replace(' ', "-"), format.ext)), seed)
                    .unwrap();
            }
        }
    }
    // One worker reads the inputs; this thread holds it to the time limit.
    let (jobs, inbox) = mpsc::channel::<(Reader, PathBuf)>();
    let (outbox, results) = mpsc::channel::<Outcome>();
    std::thread::spawn(move || {
        for (reader, path) in inbox {
            if outbox.send(run_one(reader, &path)).is_err() {
                break;
            }
        }
    });
    let mut failures = Vec::new();
    let mut rng = Rng::new(SEED);
    let start = Instant::now();
    for format in &formats {
        let (mut ok, mut errors) = (0, 0);
        let t0 = Instant::now();
        for k in 0..PER_FORMAT {
            let seed = &format.seeds[k % format.seeds.len()];
            let (bytes, what) = mutate(seed, &mut rng, format);
            // The scene files load in the folder of their images; the rest in their own.
            let name = format!("input-{k}.{}", format.ext);
            let path = dir.join(&name);
            std::fs::write(&path, &bytes).unwrap();
            jobs.send((format.reader, path.clone())).unwrap();
            let fail = |why: String| {
                format!(
                    "{} #{k} ({what}): {why}; kept as {}",
                    format.name,
                    keep(format.name, k, format.ext, &bytes).display()
                )
            };
            match results.recv_timeout(TIME_LIMIT) {
                Ok(Outcome::Ok) => ok += 1,
                Ok(Outcome::Err(message)) => {
                    errors += 1;
                    if !message.contains(&name) {
                        failures.push(fail(format!("the error does not name the file: {message}")));
                    }
                }
                Ok(Outcome::Panic(message)) => failures.push(fail(format!("panicked: {message}"))),
                Err(_) => {
                    failures.push(fail(format!("took longer than {TIME_LIMIT:?}")));
                    // The worker is stuck on it: stop here.
                    let _ = std::panic::take_hook();
                    panic!("{}", failures.join("\n"));
                }
            }
            let _ = std::fs::remove_file(&path);
        }
        eprintln!(
            "{:<16} {PER_FORMAT} inputs from {} seeds: {ok} read, {errors} refused, in {:.1} s",
            format.name,
            format.seeds.len(),
            t0.elapsed().as_secs_f64()
        );
    }
    let _ = std::panic::take_hook();
    eprintln!("{} inputs in {:.1} s", formats.len() * PER_FORMAT, start.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "{} of the mutated inputs failed:\n{}", failures.len(), failures.join("\n"));
}
