//! Mosaics: pieces of one raster, in every layout, give that raster's blocks texel for
//! texel; later files win where files overlap; gaps are filled; blocks are pure; bad
//! files and mismatched grids are errors naming the file.

use protrude::region::{height_value, BlockRect, Region, RegionBlock, RegionInfo};
use protrude_dsm::{no_progress, Error, Ground, Mosaic, MosaicOptions, Stage};
use protrude_test_support::geotiff::{terrain, Comp, Format, Georef, Layout, Pred, TestTiff};
use protrude_test_support::scratch;
use std::path::{Path, PathBuf};

/// The test raster's north-west corner and texel size (EPSG:25832, metres).
const CORNER: [f64; 2] = [386_000.0, 6_672_000.0];
const TEXEL: f64 = 0.5;

/// A `w x h` raster with holes (NaN): a wide one across piece borders, single texels,
/// a strip along the east edge.
fn raster(w: u32, h: u32) -> Vec<f64> {
    let mut v = terrain(w, h, false);
    for j in 0..h as usize {
        for i in 0..w as usize {
            let wide = (70..115).contains(&i) && (60..95).contains(&j);
            let single = (i * 7 + j * 13) % 97 == 0;
            let edge = i + 2 >= w as usize && j < 30;
            if wide || single || edge {
                v[j * w as usize + i] = f64::NAN;
            }
        }
    }
    v
}

/// The `pw x ph` piece of `values` (a `w`-wide raster) at `(x, y)`, as a GeoTIFF of
/// `format` georeferenced where it lies, holes as the format's nodata value.
fn piece(values: &[f64], w: u32, [x, y, pw, ph]: [u32; 4], format: Format, layout: Layout, comp: Comp) -> TestTiff {
    let mut t = TestTiff::new(format);
    (t.width, t.height, t.layout, t.comp) = (pw, ph, layout, comp);
    t.pred = match (layout, format.is_float()) {
        (Layout::Tiles(..) | Layout::HandStrips(_), true) => Pred::FloatingPoint,
        (Layout::Strips(_), false) if comp == Comp::Lzw || comp == Comp::Deflate => Pred::Horizontal,
        _ => Pred::None,
    };
    t.nodata_tag = true;
    t.values = (y..y + ph)
        .flat_map(|j| (x..x + pw).map(move |i| (i, j)))
        .map(|(i, j)| values[(j * w + i) as usize])
        .map(|v| if v.is_nan() { format.nodata() } else { v })
        .collect();
    let corner = [CORNER[0] + x as f64 * TEXEL, CORNER[1] - y as f64 * TEXEL];
    t.georef = Georef::Projected { epsg: 25832, texel: [TEXEL, TEXEL], corner, unit: None };
    t
}

fn open(paths: &[PathBuf], options: &MosaicOptions) -> Mosaic {
    Mosaic::open(paths, options, &mut no_progress).unwrap_or_else(|e| panic!("{paths:?}: {e}"))
}

fn error(paths: &[PathBuf], options: &MosaicOptions) -> String {
    match Mosaic::open(paths, options, &mut no_progress) {
        Ok(_) => panic!("{paths:?} opened"),
        Err(e) => e.to_string(),
    }
}

fn block(m: &Mosaic, [x, y, width, height]: [u32; 4]) -> RegionBlock {
    m.block(BlockRect { x, y, width, height }).unwrap_or_else(|e| panic!("block {x},{y} {width}x{height}: {e}"))
}

/// The info without what names the sources.
fn shape(info: &RegionInfo) -> RegionInfo {
    RegionInfo { name: String::new(), sources: Vec::new(), ..info.clone() }
}

/// Checks that `part`'s texels are those of `whole` (a block of the whole region).
fn same_texels(part: &RegionBlock, whole: &RegionBlock, ratio: u32, what: &str) {
    let (r, pw, ww) = (part.rect, part.rect.width as usize, whole.rect.width as usize);
    for j in 0..r.height as usize {
        for i in 0..pw {
            let (a, b) = (part.heights[j * pw + i], whole.heights[(r.y as usize + j) * ww + r.x as usize + i]);
            assert_eq!(a, b, "{what}: height of texel ({}, {})", r.x as usize + i, r.y as usize + j);
        }
    }
    let (cw, wcw, k) = (pw * ratio as usize, ww * ratio as usize, ratio as usize);
    for j in 0..r.height as usize * k {
        for i in 0..cw {
            let (x, y) = (r.x as usize * k + i, r.y as usize * k + j);
            assert_eq!(part.colour[j * cw + i], whole.colour[y * wcw + x], "{what}: colour texel ({x}, {y})");
        }
    }
}

/// Rectangles across the pieces' borders, at the edges and in the gap.
const RECTS: [[u32; 4]; 6] =
    [[85, 70, 20, 15], [200, 150, 100, 50], [0, 0, 1, 1], [299, 199, 1, 1], [100, 0, 150, 200], [3, 180, 297, 20]];

#[test]
fn a_mosaic_of_the_pieces_of_a_geotiff_gives_its_blocks() {
    let dir = scratch("mosaic-pieces");
    let (w, h) = (300, 200);
    let mut values = raster(w, h);
    // The bottom of the middle piece is left out: a gap, nodata in the one file.
    for j in 177..200 {
        for i in 90..213 {
            values[(j * w + i) as usize] = f64::NAN;
        }
    }
    let whole = piece(&values, w, [0, 0, w, h], Format::F32, Layout::Tiles(64, 48), Comp::Deflate);
    let one = vec![whole.write(&dir, "whole.tif")];
    let cuts = [
        ([0, 0, 90, 77], Format::I16, Layout::Strips(8), Comp::Deflate),
        ([90, 0, 123, 77], Format::F32, Layout::Tiles(64, 48), Comp::Lzw),
        ([213, 0, 87, 77], Format::U16, Layout::Strips(5), Comp::PackBits),
        ([0, 77, 90, 123], Format::I32, Layout::Tiles(32, 32), Comp::Zstd),
        ([90, 77, 123, 100], Format::F64, Layout::HandStrips(7), Comp::Deflate),
        ([213, 77, 87, 123], Format::U8, Layout::Strips(16), Comp::None),
    ];
    // In an order that is not row-major: no overlaps, so the order must not matter.
    let pieces: Vec<PathBuf> = [4, 0, 5, 2, 1, 3]
        .iter()
        .map(|&k| {
            let (rect, format, layout, comp) = cuts[k];
            piece(&values, w, rect, format, layout, comp).write(&dir, &format!("piece-{k}.tif"))
        })
        .collect();
    for halo in [64, 4] {
        let options = MosaicOptions { fill_halo: halo, ..Default::default() };
        let (a, b) = (open(&one, &options), open(&pieces, &options));
        assert_eq!(shape(a.info()), shape(b.info()), "halo {halo}");
        assert_eq!((a.info().width, a.info().height, a.info().colour_ratio), (w, h, 1));
        let (ra, rb) = (a.report(), b.report());
        assert_eq!(
            (ra.ground_m, ra.height_scale_m, ra.elevation_texels),
            (rb.ground_m, rb.height_scale_m, rb.elevation_texels)
        );
        assert_eq!(rb.files.len(), 6);
        assert_eq!(rb.files[0].offset, [90, 77]);
        assert_eq!(ra.empty_texels, values.iter().filter(|v| v.is_nan()).count() as u64);
        let text = rb.to_string();
        assert!(text.contains("6 elevation file(s): 300x200") && text.contains("EPSG:25832"), "{text}");
        let (whole_a, whole_b) = (block(&a, [0, 0, w, h]), block(&b, [0, 0, w, h]));
        assert_eq!(whole_a, whole_b, "halo {halo}: the whole region");
        assert!(whole_a.heights.contains(&65535) && whole_a.heights.contains(&0));
        for rect in RECTS {
            let (pa, pb) = (block(&a, rect), block(&b, rect));
            assert_eq!(pa, pb, "halo {halo}: block {rect:?}");
            same_texels(&pb, &whole_b, 1, &format!("halo {halo}: block {rect:?} in the whole"));
        }
        // The gap's far texels: filled with a wide halo, at the ground with a narrow one.
        let deep = whole_a.heights[(199 * w + 150) as usize];
        if halo == 4 {
            assert_eq!(deep, 0, "23 rows from any elevation, beyond a halo of 4");
        } else {
            assert!(deep > 0, "23 rows from the rim, within a halo of 64");
        }
    }
}

/// A `w x h` GeoTIFF of constant `value` with its corner at texel `(x, y)` of the test
/// grid; `hole` texels (in its own coordinates) nodata.
fn flat(dir: &Path, name: &str, [x, y, w, h]: [u32; 4], value: f64, holes: &[(u32, u32)]) -> PathBuf {
    let mut values = vec![value; (w * h) as usize];
    for &(i, j) in holes {
        values[(j * w + i) as usize] = f64::NAN;
    }
    piece(&values, w, [0, 0, w, h], Format::F32, Layout::Strips(8), Comp::None).with_corner(x, y).write(dir, name)
}

trait WithCorner {
    fn with_corner(self, x: u32, y: u32) -> Self;
}

impl WithCorner for TestTiff {
    fn with_corner(mut self, x: u32, y: u32) -> Self {
        let corner = [CORNER[0] + x as f64 * TEXEL, CORNER[1] - y as f64 * TEXEL];
        self.georef = Georef::Projected { epsg: 25832, texel: [TEXEL, TEXEL], corner, unit: None };
        self
    }
}

fn metres(m: &Mosaic, b: &RegionBlock, i: u32, j: u32) -> f64 {
    let q = b.heights[((j - b.rect.y) * b.rect.width + i - b.rect.x) as usize];
    m.report().ground_m + height_value(q) as f64 * m.report().height_scale_m
}

#[test]
fn where_files_overlap_the_later_one_wins_where_it_has_data() {
    let dir = scratch("mosaic-overlap");
    let a = flat(&dir, "a.tif", [0, 0, 50, 40], 20.0, &[]);
    // B's hole at (5, 5) lies over A (which shows through), its hole at (40, 35) not.
    let b = flat(&dir, "b.tif", [25, 10, 50, 40], 30.0, &[(5, 5), (40, 35)]);
    let options = MosaicOptions { ground: Ground::Metres(0.0), ..Default::default() };
    let ab = open(&[a.clone(), b.clone()], &options);
    let ba = open(&[b, a], &options);
    assert_eq!((ab.info().width, ab.info().height), (75, 50));
    // Each texel counted once: 75x50 less the two gaps of 25x10 and B's hole beside A.
    assert_eq!(ab.report().elevation_texels, 75 * 50 - 2 * 25 * 10 - 1);
    assert_eq!(ab.report().files[1].nodata_samples, 2);
    let (x, y) = (ab.block(BlockRect { x: 0, y: 0, width: 75, height: 50 }).unwrap(), block(&ba, [0, 0, 75, 50]));
    let near = |m: &Mosaic, blk: &RegionBlock, i, j, want: f64| {
        let got = metres(m, blk, i, j);
        assert!((got - want).abs() < 1e-3, "texel ({i}, {j}): {got} m, not {want} m");
    };
    near(&ab, &x, 40, 30, 30.0);
    near(&ba, &y, 40, 30, 20.0);
    near(&ab, &x, 30, 15, 20.0); // B's hole over A
    near(&ab, &x, 65, 45, 30.0); // B's hole filled from B
    near(&ab, &x, 10, 5, 20.0);
    near(&ba, &y, 70, 45, 30.0);
}

#[test]
fn gaps_between_files_are_filled_within_the_halo_and_lie_at_the_ground_beyond() {
    let dir = scratch("mosaic-gap");
    let a = flat(&dir, "a.tif", [0, 0, 40, 40], 10.0, &[]);
    let b = flat(&dir, "b.tif", [60, 0, 40, 40], 20.0, &[]);
    let paths = [a, b];
    for halo in [64, 5] {
        let options = MosaicOptions { ground: Ground::Metres(0.0), fill_halo: halo, ..Default::default() };
        let m = open(&paths, &options);
        assert_eq!(m.report().empty_texels, 20 * 40);
        let blk = block(&m, [0, 0, 100, 40]);
        assert!((metres(&m, &blk, 40, 20) - 10.0).abs() < 1e-3);
        let mid = metres(&m, &blk, 50, 20);
        if halo == 64 {
            // Each rim's value spreads inwards until the fronts meet in the middle.
            assert!((metres(&m, &blk, 49, 20) - 10.0).abs() < 1e-3 && (mid - 20.0).abs() < 1e-3, "{mid}");
        } else {
            assert_eq!(mid, 0.0, "beyond the halo: the ground");
        }
        // The same texels as parts of other blocks.
        for rect in [[45, 0, 10, 40], [38, 17, 30, 5], [50, 20, 1, 1]] {
            same_texels(&block(&m, rect), &blk, 1, &format!("halo {halo}: {rect:?}"));
        }
    }
}

#[test]
fn blocks_are_pure_from_any_thread() {
    let dir = scratch("mosaic-pure");
    let (w, h) = (160, 120);
    let values = raster(w, h);
    let paths: Vec<PathBuf> = [[0, 0, 70, 120], [70, 0, 90, 50], [70, 50, 90, 70]]
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            piece(&values, w, r, Format::F32, Layout::Tiles(32, 16), Comp::Lzw).write(&dir, &format!("{k}.tif"))
        })
        .collect();
    let options = MosaicOptions { fill_halo: 6, cache_bytes: 64 << 10, ..Default::default() };
    let mut reports = Vec::new();
    let m = Mosaic::open(&paths, &options, &mut |p| reports.push((p.stage, p.done, p.total))).unwrap();
    // Tiles of 32x16: 3 across each file, 8, 4 and 5 down.
    let chunks = 3 * 8 + 3 * 4 + 3 * 5;
    assert_eq!(reports.len(), chunks);
    assert!(reports
        .iter()
        .enumerate()
        .all(|(k, &(s, d, t))| s == Stage::ReadRaster && d == k as u64 + 1 && t == chunks as u64));
    let whole = block(&m, [0, 0, w, h]);
    std::thread::scope(|s| {
        for t in 0..4u32 {
            let (m, whole) = (&m, &whole);
            s.spawn(move || {
                for k in 0..12u32 {
                    let (x, y) = ((k * 37 + t * 11) % (w - 20), (k * 23 + t * 7) % (h - 16));
                    let rect = [x, y, 1 + (k * 5 + t) % 20, 1 + (k * 3 + t) % 16];
                    same_texels(&block(m, rect), whole, 1, &format!("thread {t}: {rect:?}"));
                }
            });
        }
    });
    assert!(m.block(BlockRect { x: 150, y: 0, width: 11, height: 1 }).is_err());
}

/// An RGB GeoTIFF of `w x h` pixels of `texel` metres with its corner at `corner`.
fn rgb_geotiff(path: &Path, w: u32, h: u32, texel: f64, corner: [f64; 2], pixel: impl Fn(u32, u32) -> [u8; 3]) {
    use tiff::encoder::{colortype::RGB8, TiffEncoder};
    use tiff::tags::Tag;
    let data: Vec<u8> = (0..h).flat_map(|j| (0..w).map(move |i| (i, j))).flat_map(|(i, j)| pixel(i, j)).collect();
    let mut file = std::fs::File::create(path).unwrap();
    let mut tiff = TiffEncoder::new(&mut file).unwrap();
    let mut image = tiff.new_image::<RGB8>(w, h).unwrap();
    image.rows_per_strip(16).unwrap();
    let dir = image.encoder();
    dir.write_tag(Tag::ModelPixelScaleTag, &[texel, texel, 0.0][..]).unwrap();
    dir.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, corner[0], corner[1], 0.0][..]).unwrap();
    dir.write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 25832][..])
        .unwrap();
    image.write_data(&data).unwrap();
}

fn ortho_pixel(i: u32, j: u32) -> [u8; 3] {
    [(i * 3 % 256) as u8, (j * 5 % 256) as u8, ((i + j) % 7 * 30) as u8]
}

#[test]
fn an_ortho_mosaic_colours_blocks_at_its_finer_ratio_as_one_ortho_file_does() {
    let dir = scratch("mosaic-ortho");
    let (w, h) = (120, 80);
    let values = raster(w, h);
    let dem = vec![piece(&values, w, [0, 0, w, h], Format::F32, Layout::Strips(8), Comp::None).write(&dir, "dem.tif")];
    // Quarter-metre pixels over all but the east 10 texels, in one file and in two.
    let (ow, oh) = (2 * (w - 10), 2 * h);
    let at = |x: u32| [CORNER[0] + x as f64 * 0.25, CORNER[1]];
    rgb_geotiff(&dir.join("ortho.tif"), ow, oh, 0.25, at(0), ortho_pixel);
    rgb_geotiff(&dir.join("west.tif"), 101, oh, 0.25, at(0), ortho_pixel);
    rgb_geotiff(&dir.join("east.tif"), ow - 101, oh, 0.25, at(101), |i, j| ortho_pixel(i + 101, j));
    let one = MosaicOptions { ortho: vec![dir.join("ortho.tif")], ..Default::default() };
    let two = MosaicOptions { ortho: vec![dir.join("west.tif"), dir.join("east.tif")], ..Default::default() };
    let (a, b, plain) = (open(&dem, &one), open(&dem, &two), open(&dem, &MosaicOptions::default()));
    assert_eq!(a.info().colour_ratio, 2);
    assert_eq!(shape(a.info()), shape(b.info()));
    let (wa, wb, wp) = (block(&a, [0, 0, w, h]), block(&b, [0, 0, w, h]), block(&plain, [0, 0, w, h]));
    assert_eq!(wa, wb);
    assert_eq!(wa.colour.len(), (4 * w * h) as usize);
    // Pixels aligned with the colour grid are copied; beyond the ortho, the hillshade.
    let cw = 2 * w as usize;
    assert_eq!(wa.colour[3 * cw + 7], {
        let p = ortho_pixel(7, 3);
        [p[0], p[1], p[2], 255]
    });
    assert_eq!(wa.colour[(2 * 5) * cw + 2 * 115], wp.colour[5 * w as usize + 115]);
    for rect in [[40, 10, 30, 30], [49, 0, 3, 80], [110, 70, 10, 10]] {
        same_texels(&block(&b, rect), &wa, 2, &format!("ortho block {rect:?}"));
    }
    // One PNG is stretched over the mosaic.
    let png = dir.join("ortho.png");
    image::RgbImage::from_fn(240, 160, |x, _| image::Rgb([if x < 120 { 200 } else { 20 }, 90, 40])).save(&png).unwrap();
    let p = open(&dem, &MosaicOptions { ortho: vec![png], ..Default::default() });
    assert_eq!(p.info().colour_ratio, 2);
    let c = block(&p, [0, 0, w, h]).colour;
    assert_eq!((c[0], c[cw - 1]), ([200, 90, 40, 255], [20, 90, 40, 255]));
    // An ortho beside the elevations is refused, naming it.
    rgb_geotiff(&dir.join("away.tif"), 16, 16, 0.25, [CORNER[0] + 500.0, CORNER[1]], ortho_pixel);
    let e = error(&dem, &MosaicOptions { ortho: vec![dir.join("away.tif")], ..Default::default() });
    assert!(e.contains("away.tif") && e.contains("does not overlap"), "{e}");
}

#[test]
fn mismatched_grids_and_bad_files_are_errors_naming_the_file() {
    let dir = scratch("mosaic-bad");
    let good = flat(&dir, "good.tif", [0, 0, 32, 32], 12.0, &[]);
    let with = |name: &str, f: &dyn Fn(&mut TestTiff)| {
        let mut t = TestTiff::new(Format::F32);
        f(&mut t);
        vec![good.clone(), t.write(&dir, name)]
    };
    let options = MosaicOptions::default();
    let georef =
        |epsg, texel, x: f64| Georef::Projected { epsg, texel, corner: [CORNER[0] + x, CORNER[1]], unit: None };
    let e = error(&with("utm33.tif", &|t| t.georef = georef(25833, [0.5, 0.5], 16.0)), &options);
    assert!(e.contains("utm33.tif") && e.contains("EPSG:25833") && e.contains("EPSG:25832"), "{e}");
    let e = error(&with("coarse.tif", &|t| t.georef = georef(25832, [1.0, 1.0], 16.0)), &options);
    assert!(e.contains("coarse.tif") && e.contains("texel size") && e.contains("0.5"), "{e}");
    let e = error(&with("shifted.tif", &|t| t.georef = georef(25832, [0.5, 0.5], 16.2)), &options);
    assert!(e.contains("shifted.tif") && e.contains("one grid"), "{e}");
    let e = error(&with("far.tif", &|t| t.georef = georef(25832, [0.5, 0.5], 1e5)), &options);
    assert!(e.contains("far.tif") && e.contains("gaps"), "{e}");
    // Without a georeference, a file stands alone (1 m texels assumed) or not at all.
    let bare = with("bare.tif", &|t| t.georef = Georef::None);
    let alone = open(&bare[1..], &options);
    assert_eq!((alone.report().texel_m, alone.info().width), ([1.0, 1.0], 64));
    assert!(alone.report().warnings.iter().any(|w| w.contains("1 x 1 m")), "{:?}", alone.report().warnings);
    let e = error(&bare, &options);
    assert!(e.contains("bare.tif") && e.contains("no georeference"), "{e}");
    let rotated = |t: &mut TestTiff| {
        let mut m = [0.0; 16];
        (m[0], m[1], m[3], m[4], m[5], m[7], m[15]) = (0.5, 0.1, CORNER[0], 0.1, -0.5, CORNER[1], 1.0);
        t.georef = Georef::Transform(m);
    };
    let e = error(&with("rotated.tif", &rotated), &options);
    assert!(e.contains("rotated.tif") && e.contains("rotated"), "{e}");

    let bytes = |name: &str, b: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, b).unwrap();
        vec![good.clone(), p]
    };
    let e = error(&bytes("photo.tif", b"\x89PNG\r\n\x1a\nrest"), &options);
    assert!(e.contains("photo.tif") && e.contains("not a TIFF"), "{e}");
    let mut big = TestTiff::new(Format::F32);
    (big.comp, big.layout) = (Comp::Deflate, Layout::Tiles(32, 16));
    let full = big.to_bytes();
    let e = error(&bytes("cut.tif", &full[..full.len() / 2]), &options);
    assert!(e.contains("cut.tif") && (e.contains("truncated") || e.contains("corrupt")), "{e}");
    let e = error(&[good.clone(), dir.join("missing.tif")], &options);
    assert!(e.contains("missing.tif"), "{e}");
    std::fs::create_dir(dir.join("empty")).unwrap();
    let e = error(&[dir.join("empty")], &options);
    assert!(e.contains("empty") && e.contains("no GeoTIFF"), "{e}");
    // All nodata everywhere.
    let void = |name: &str| flat(&dir, name, [0, 0, 8, 8], 1.0, &(0..64).map(|k| (k % 8, k / 8)).collect::<Vec<_>>());
    let e = error(&[void("void-a.tif"), void("void-b.tif")], &options);
    assert!(e.contains("void-a.tif") && e.contains("none of the 2 files"), "{e}");
    let e = error(&[void("void-c.tif")], &options);
    assert!(e.contains("void-c.tif") && e.contains("no elevation"), "{e}");
    assert!(matches!(Mosaic::open(&[], &options, &mut no_progress), Err(Error::Import(_))));
    // A folder is its GeoTIFFs, sorted by name.
    let folder = dir.join("folder");
    std::fs::create_dir(&folder).unwrap();
    for (name, x) in [("b.TIF", 0), ("a.tif", 16), ("c.tiff", 8)] {
        flat(&folder, name, [x, 0, 16, 16], 5.0, &[]);
    }
    std::fs::write(folder.join("notes.txt"), "not a raster").unwrap();
    let m = open(&[folder], &options);
    let names: Vec<String> = m.files().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["a.tif", "b.TIF", "c.tiff"]);
    assert_eq!(m.info().width, 32);
}

#[test]
fn a_mosaic_of_pieces_builds_the_one_files_tileset_tile_for_tile() {
    let dir = scratch("mosaic-tileset");
    let (w, h) = (300, 200);
    let values = raster(w, h);
    let one = vec![
        piece(&values, w, [0, 0, w, h], Format::F32, Layout::Tiles(64, 48), Comp::Deflate).write(&dir, "whole.tif")
    ];
    let cuts = [
        ([0, 0, 150, 120], Format::I32, Layout::Strips(8), Comp::Lzw),
        ([150, 0, 150, 120], Format::F32, Layout::Tiles(32, 32), Comp::Zstd),
        ([0, 120, 300, 80], Format::F64, Layout::Strips(16), Comp::Deflate),
    ];
    let pieces: Vec<PathBuf> = cuts
        .iter()
        .enumerate()
        .map(|(k, &(rect, format, layout, comp))| {
            piece(&values, w, rect, format, layout, comp).write(&dir, &format!("p{k}.tif"))
        })
        .collect();
    let options = MosaicOptions::default();
    let build = |paths: &[PathBuf], name: &str| {
        let mosaic = open(paths, &options);
        let out = dir.join(name);
        let o = protrude_tiles::BuildOptions { tile_side: 32, force: true, ..Default::default() };
        protrude_tiles::build(&mosaic, &out, &o, &|_, _| true).unwrap();
        protrude::tileset::Archive::open(&out).unwrap()
    };
    let (a, b) = (build(&one, "one.pmtiles"), build(&pieces, "pieces.pmtiles"));
    let strip = |m: &protrude::tileset::TilesetMeta| {
        (m.width, m.height, m.levels, m.height_scale, m.height_range, m.base_min, m.base_max)
    };
    assert_eq!(strip(a.meta()), strip(b.meta()));
    let (ea, eb) = (a.entries().unwrap(), b.entries().unwrap());
    assert_eq!(ea.len(), eb.len());
    assert!(ea.len() > 60, "several levels of tiles: {}", ea.len());
    for (x, y) in ea.iter().zip(&eb) {
        assert_eq!(x.tile_id, y.tile_id);
        assert!(
            a.entry_bytes(x).unwrap() == b.entry_bytes(y).unwrap(),
            "tile {:?} differs",
            protrude::tileset::tile_coord(x.tile_id)
        );
    }
}
