//! Test rasters: GeoTIFFs of every sample format, layout, compression and predictor the
//! GeoTIFF importer reads, georeferenced in a projected or geographic CRS, with nodata.
//!
//! Strips without a predictor or with the horizontal one are written by the `tiff`
//! crate's image encoder. It writes neither tiles nor the floating-point predictor, so
//! those files are assembled here with the crate's low-level directory encoder: the
//! chunks are laid out (tiles padded to full size), predicted by the code below
//! (horizontal differencing; the floating-point predictor's byte planes of Adobe's
//! TIFF Technical Note 3) and compressed with the crate's own compressors (LZW, Deflate,
//! PackBits row by row).

use std::io::{Cursor, Seek, Write};
use std::path::{Path, PathBuf};
use tiff::encoder::compression::{CompressionAlgorithm, Deflate, Lzw, Packbits};
use tiff::encoder::{colortype, Compression, DirectoryEncoder, Predictor, TiffEncoder, TiffKind};
use tiff::tags::Tag;

/// The sample formats of the test rasters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Unsigned 8-bit integers.
    U8,
    /// Signed 8-bit integers.
    I8,
    /// Unsigned 16-bit integers.
    U16,
    /// Signed 16-bit integers.
    I16,
    /// Unsigned 32-bit integers.
    U32,
    /// Signed 32-bit integers.
    I32,
    /// 32-bit floats.
    F32,
    /// 64-bit floats.
    F64,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 8] =
        [Format::U8, Format::I8, Format::U16, Format::I16, Format::U32, Format::I32, Format::F32, Format::F64];

    fn bits(self) -> u16 {
        match self {
            Format::U8 | Format::I8 => 8,
            Format::U16 | Format::I16 => 16,
            Format::U32 | Format::I32 | Format::F32 => 32,
            Format::F64 => 64,
        }
    }

    fn sample_format(self) -> u16 {
        match self {
            Format::U8 | Format::U16 | Format::U32 => 1,
            Format::I8 | Format::I16 | Format::I32 => 2,
            Format::F32 | Format::F64 => 3,
        }
    }

    /// Whether samples are floats.
    pub fn is_float(self) -> bool {
        self.sample_format() == 3
    }

    /// A nodata value the format can hold and the test terrain never takes.
    pub fn nodata(self) -> f64 {
        match self {
            Format::U8 => 255.0,
            Format::I8 => -128.0,
            Format::U16 => 65535.0,
            Format::I16 => -32768.0,
            Format::U32 => 4_000_000_000.0,
            Format::I32 => -9999.0,
            // GDAL's default nodata for float32 rasters.
            Format::F32 => -3.402_823_466_385_288_6e38,
            Format::F64 => -9999.0,
        }
    }

    /// The sample's bytes, little-endian (the encoder's native order here).
    fn bytes(self, v: f64) -> Vec<u8> {
        match self {
            Format::U8 => vec![v as u8],
            Format::I8 => (v as i8).to_le_bytes().to_vec(),
            Format::U16 => (v as u16).to_le_bytes().to_vec(),
            Format::I16 => (v as i16).to_le_bytes().to_vec(),
            Format::U32 => (v as u32).to_le_bytes().to_vec(),
            Format::I32 => (v as i32).to_le_bytes().to_vec(),
            Format::F32 => (v as f32).to_le_bytes().to_vec(),
            Format::F64 => v.to_le_bytes().to_vec(),
        }
    }
}

/// How the samples are cut into chunks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Strips of this many rows, by the image encoder.
    Strips(u32),
    /// Tiles of this size (multiples of 16, as the TIFF spec asks), by hand.
    Tiles(u32, u32),
    /// Strips of this many rows, by hand (for the floating-point predictor).
    HandStrips(u32),
}

/// The compressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Comp {
    /// Uncompressed.
    None,
    /// LZW.
    Lzw,
    /// Deflate (zlib).
    Deflate,
    /// PackBits, row by row.
    PackBits,
    /// Zstandard (tag 50000, as GDAL writes it; the tiff encoder does not, so these
    /// files are assembled by hand).
    Zstd,
}

impl Comp {
    /// Every compression.
    pub const ALL: [Comp; 5] = [Comp::None, Comp::Lzw, Comp::Deflate, Comp::PackBits, Comp::Zstd];

    fn tag(self) -> u16 {
        match self {
            Comp::None => 1,
            Comp::Lzw => 5,
            Comp::Deflate => 8,
            Comp::PackBits => 32773,
            Comp::Zstd => 50000,
        }
    }

    fn compress(self, raw: &[u8], row_bytes: usize) -> Vec<u8> {
        let mut out = Vec::new();
        match self {
            Comp::None => out.extend_from_slice(raw),
            Comp::Lzw => {
                Lzw.write_to(&mut out, raw).unwrap();
            }
            Comp::Deflate => {
                Deflate::default().write_to(&mut out, raw).unwrap();
            }
            Comp::PackBits => {
                for row in raw.chunks(row_bytes) {
                    Packbits.write_to(&mut out, row).unwrap();
                }
            }
            Comp::Zstd => out = zstd::bulk::compress(raw, 3).unwrap(),
        }
        out
    }
}

/// The predictors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pred {
    /// No predictor.
    None,
    /// Horizontal differencing of whole samples.
    Horizontal,
    /// The floating-point predictor (byte planes, then differences).
    FloatingPoint,
}

/// Where the raster lies.
#[derive(Clone, Debug, PartialEq)]
pub enum Georef {
    /// None at all.
    None,
    /// A projected CRS: EPSG code, texel size in its unit, the north-west corner, and
    /// the linear unit's EPSG code (none: not written).
    Projected {
        /// The projected CRS's EPSG code.
        epsg: u16,
        /// Texel size in the CRS's unit.
        texel: [f64; 2],
        /// The north-west corner.
        corner: [f64; 2],
        /// The linear unit's EPSG code.
        unit: Option<u16>,
    },
    /// EPSG:4326: texel size in degrees, the north-west corner (lon, lat).
    Geographic {
        /// Texel size, degrees.
        texel_deg: [f64; 2],
        /// The north-west corner (lon, lat).
        corner: [f64; 2],
    },
    /// A ModelTransformation (row-major 4x4) with a projected CRS in metres.
    Transform([f64; 16]),
    /// Pixel scale and tiepoint but no GeoKeys at all.
    NoKeys {
        /// Texel size.
        texel: [f64; 2],
        /// The north-west corner.
        corner: [f64; 2],
    },
}

/// A test GeoTIFF.
#[derive(Clone, Debug)]
pub struct TestTiff {
    /// Width, texels.
    pub width: u32,
    /// Height, texels.
    pub height: u32,
    /// Row-major values, in the format's range; NaN (or the format's nodata) for holes.
    pub values: Vec<f64>,
    /// The sample format.
    pub format: Format,
    /// Strips or tiles.
    pub layout: Layout,
    /// The compression.
    pub comp: Comp,
    /// The predictor.
    pub pred: Pred,
    /// Where the raster lies.
    pub georef: Georef,
    /// The VerticalUnitsGeoKey, if written.
    pub vertical_unit: Option<u16>,
    /// The VerticalCSTypeGeoKey, if written.
    pub vertical_crs: Option<u16>,
    /// Whether the GDAL_NODATA tag is written (with the format's nodata value).
    pub nodata_tag: bool,
    /// Whether the file is a BigTIFF (64-bit offsets; strips by the encoder only).
    pub big: bool,
}

/// The test terrain in metres: a ground sloping from 10 to about 17 m eastwards, three
/// flat-roofed buildings of 20 to 60 m, whole numbers plus, for floats, a quarter.
pub fn terrain(width: u32, height: u32, fractional: bool) -> Vec<f64> {
    let (w, h) = (width as f64, height as f64);
    (0..height)
        .flat_map(|j| (0..width).map(move |i| (i as f64, j as f64)))
        .map(|(i, j)| {
            let ground = 10.0 + (i / w * 7.0).floor();
            let inside = |x0: f64, y0: f64, x1: f64, y1: f64| i >= x0 * w && i < x1 * w && j >= y0 * h && j < y1 * h;
            let building = if inside(0.1, 0.1, 0.3, 0.4) {
                60.0
            } else if inside(0.5, 0.2, 0.8, 0.5) {
                35.0
            } else if inside(0.3, 0.6, 0.6, 0.9) {
                20.0
            } else {
                0.0
            };
            let v = if building > 0.0 { building } else { ground };
            if fractional {
                v + 0.25
            } else {
                v
            }
        })
        .collect()
}

impl TestTiff {
    /// A 64x48 terrain raster of `format` in strips of 8 rows, uncompressed, with a
    /// projected georeference (EPSG:25832, 0.5 m texels) and no holes.
    pub fn new(format: Format) -> Self {
        let (width, height) = (64, 48);
        TestTiff {
            width,
            height,
            values: terrain(width, height, format.is_float()),
            format,
            layout: Layout::Strips(8),
            comp: Comp::None,
            pred: Pred::None,
            georef: Georef::Projected { epsg: 25832, texel: [0.5, 0.5], corner: [386_000.0, 6_672_000.0], unit: None },
            vertical_unit: None,
            vertical_crs: None,
            nodata_tag: false,
            big: false,
        }
    }

    /// [`TestTiff::new`] cut into `layout`, its chunks run through `pred`, then
    /// compressed with `comp`.
    pub fn coded(format: Format, layout: Layout, comp: Comp, pred: Pred) -> Self {
        TestTiff { layout, comp, pred, ..TestTiff::new(format) }
    }

    /// Punches holes (nodata, NaN for floats without a nodata tag) into a few texels:
    /// a 3x2 block and a single texel. Returns their indices.
    pub fn with_holes(&mut self) -> Vec<usize> {
        let w = self.width as usize;
        let holes: Vec<usize> = [(40, 30), (41, 30), (42, 30), (40, 31), (41, 31), (42, 31), (5, 44)]
            .iter()
            .map(|&(i, j)| j * w + i)
            .collect();
        let hole = if self.nodata_tag || !self.format.is_float() { self.format.nodata() } else { f64::NAN };
        for &k in &holes {
            self.values[k] = hole;
        }
        holes
    }

    /// Writes the file into `dir` under `name` and returns its path.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, self.to_bytes()).unwrap();
        path
    }

    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut cursor = Cursor::new(Vec::new());
        match (self.layout, self.pred) {
            (Layout::Strips(rows), Pred::None | Pred::Horizontal) if self.big && self.comp != Comp::Zstd => {
                self.encode_strips(TiffEncoder::new_big(&mut cursor).unwrap(), rows)
            }
            (Layout::Strips(rows), Pred::None | Pred::Horizontal) if self.comp != Comp::Zstd => {
                self.encode_strips(TiffEncoder::new(&mut cursor).unwrap(), rows)
            }
            _ => self.assemble(&mut cursor),
        }
        cursor.into_inner()
    }

    fn encode_strips<W: Write + Seek, K: TiffKind>(&self, tiff: TiffEncoder<W, K>, rows: u32) {
        let compression = match self.comp {
            Comp::None => Compression::Uncompressed,
            Comp::Lzw => Compression::Lzw,
            Comp::Deflate => Compression::Deflate(Default::default()),
            Comp::PackBits => Compression::Packbits,
            Comp::Zstd => unreachable!("assembled by hand"),
        };
        let predictor = if self.pred == Pred::Horizontal { Predictor::Horizontal } else { Predictor::None };
        let mut tiff = tiff.with_compression(compression).with_predictor(predictor);
        macro_rules! encode {
            ($color:ty, $t:ty) => {{
                let data: Vec<$t> = self.values.iter().map(|&v| v as $t).collect();
                let mut image = tiff.new_image::<$color>(self.width, self.height).unwrap();
                if self.comp != Comp::PackBits {
                    image.rows_per_strip(rows).unwrap();
                }
                self.write_geo(image.encoder());
                image.write_data(&data).unwrap();
            }};
        }
        match self.format {
            Format::U8 => encode!(colortype::Gray8, u8),
            Format::I8 => encode!(colortype::GrayI8, i8),
            Format::U16 => encode!(colortype::Gray16, u16),
            Format::I16 => encode!(colortype::GrayI16, i16),
            Format::U32 => encode!(colortype::Gray32, u32),
            Format::I32 => encode!(colortype::GrayI32, i32),
            Format::F32 => encode!(colortype::Gray32Float, f32),
            Format::F64 => encode!(colortype::Gray64Float, f64),
        }
    }

    /// Builds the file from its parts (tiles, or the floating-point predictor).
    fn assemble(&self, cursor: &mut Cursor<Vec<u8>>) {
        let (cw, ch, tiled) = match self.layout {
            Layout::Tiles(tw, th) => (tw, th, true),
            Layout::Strips(rows) | Layout::HandStrips(rows) => (self.width, rows, false),
        };
        let bytes = (self.format.bits() / 8) as usize;
        let (across, down) = (self.width.div_ceil(cw), self.height.div_ceil(ch));
        let mut tiff = TiffEncoder::new(cursor).unwrap();
        let mut dir = tiff.image_directory().unwrap();
        let (mut offsets, mut counts) = (Vec::new(), Vec::new());
        for ty in 0..down {
            for tx in 0..across {
                // Tiles are full-size (padded with zeros); the last strip is short.
                let rows = if tiled { ch } else { ch.min(self.height - ty * ch) };
                let mut raw = Vec::with_capacity(cw as usize * rows as usize * bytes);
                for r in 0..rows {
                    let mut row: Vec<u8> = Vec::with_capacity(cw as usize * bytes);
                    for c in 0..cw {
                        let (i, j) = (tx * cw + c, ty * ch + r);
                        let v = if i < self.width && j < self.height {
                            self.values[(j * self.width + i) as usize]
                        } else {
                            0.0
                        };
                        row.extend(self.format.bytes(v));
                    }
                    raw.extend(self.predict(row, bytes));
                }
                let data = self.comp.compress(&raw, cw as usize * bytes);
                offsets.push(dir.write_data(&data[..]).unwrap() as u32);
                counts.push(data.len() as u32);
            }
        }
        dir.write_tag(Tag::ImageWidth, self.width).unwrap();
        dir.write_tag(Tag::ImageLength, self.height).unwrap();
        dir.write_tag(Tag::BitsPerSample, self.format.bits()).unwrap();
        dir.write_tag(Tag::SampleFormat, self.format.sample_format()).unwrap();
        dir.write_tag(Tag::SamplesPerPixel, 1u16).unwrap();
        dir.write_tag(Tag::PhotometricInterpretation, 1u16).unwrap();
        dir.write_tag(Tag::Compression, self.comp.tag()).unwrap();
        let predictor: u16 = match self.pred {
            Pred::None => 1,
            Pred::Horizontal => 2,
            Pred::FloatingPoint => 3,
        };
        dir.write_tag(Tag::Predictor, predictor).unwrap();
        if tiled {
            dir.write_tag(Tag::TileWidth, cw).unwrap();
            dir.write_tag(Tag::TileLength, ch).unwrap();
            dir.write_tag(Tag::TileOffsets, &offsets[..]).unwrap();
            dir.write_tag(Tag::TileByteCounts, &counts[..]).unwrap();
        } else {
            dir.write_tag(Tag::RowsPerStrip, ch).unwrap();
            dir.write_tag(Tag::StripOffsets, &offsets[..]).unwrap();
            dir.write_tag(Tag::StripByteCounts, &counts[..]).unwrap();
        }
        self.write_geo(&mut dir);
        dir.finish().unwrap();
    }

    /// One row's bytes after the predictor.
    fn predict(&self, row: Vec<u8>, bytes: usize) -> Vec<u8> {
        match self.pred {
            Pred::None => row,
            Pred::Horizontal => {
                // Differences of whole samples, wrapping, from the right.
                let n = row.len() / bytes;
                let mut out = row.clone();
                for s in (1..n).rev() {
                    let get = |k: usize| {
                        let mut b = [0u8; 8];
                        b[..bytes].copy_from_slice(&row[k * bytes..(k + 1) * bytes]);
                        u64::from_le_bytes(b)
                    };
                    let d = get(s).wrapping_sub(get(s - 1));
                    out[s * bytes..(s + 1) * bytes].copy_from_slice(&d.to_le_bytes()[..bytes]);
                }
                out
            }
            Pred::FloatingPoint => {
                // Byte planes, most significant first, then byte-wise differences.
                let n = row.len() / bytes;
                let mut planes = vec![0u8; row.len()];
                for s in 0..n {
                    for b in 0..bytes {
                        // Little-endian sample: its most significant byte is the last.
                        planes[b * n + s] = row[s * bytes + (bytes - 1 - b)];
                    }
                }
                for k in (1..planes.len()).rev() {
                    planes[k] = planes[k].wrapping_sub(planes[k - 1]);
                }
                planes
            }
        }
    }

    /// The GeoTIFF tags, and GDAL_NODATA.
    fn write_geo<W: Write + Seek, K: TiffKind>(&self, dir: &mut DirectoryEncoder<'_, W, K>) {
        let mut keys: Vec<[u16; 4]> = Vec::new();
        match &self.georef {
            Georef::None => {}
            Georef::Projected { epsg, texel, corner, unit } => {
                dir.write_tag(Tag::ModelPixelScaleTag, &[texel[0], texel[1], 0.0][..]).unwrap();
                dir.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, corner[0], corner[1], 0.0][..]).unwrap();
                keys.push([1024, 0, 1, 1]);
                keys.push([1025, 0, 1, 1]);
                keys.push([3072, 0, 1, *epsg]);
                if let Some(u) = unit {
                    keys.push([3076, 0, 1, *u]);
                }
            }
            Georef::Geographic { texel_deg, corner } => {
                dir.write_tag(Tag::ModelPixelScaleTag, &[texel_deg[0], texel_deg[1], 0.0][..]).unwrap();
                dir.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, corner[0], corner[1], 0.0][..]).unwrap();
                keys.push([1024, 0, 1, 2]);
                keys.push([1025, 0, 1, 1]);
                keys.push([2048, 0, 1, 4326]);
                keys.push([2054, 0, 1, 9102]);
            }
            Georef::Transform(m) => {
                dir.write_tag(Tag::ModelTransformationTag, &m[..]).unwrap();
                keys.push([1024, 0, 1, 1]);
                keys.push([3072, 0, 1, 32633]);
            }
            Georef::NoKeys { texel, corner } => {
                dir.write_tag(Tag::ModelPixelScaleTag, &[texel[0], texel[1], 0.0][..]).unwrap();
                dir.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, corner[0], corner[1], 0.0][..]).unwrap();
            }
        }
        if let Some(v) = self.vertical_crs {
            keys.push([4096, 0, 1, v]);
        }
        if let Some(v) = self.vertical_unit {
            keys.push([4099, 0, 1, v]);
        }
        if !keys.is_empty() {
            let mut dir_keys: Vec<u16> = vec![1, 1, 0, keys.len() as u16];
            dir_keys.extend(keys.iter().flatten());
            dir.write_tag(Tag::GeoKeyDirectoryTag, &dir_keys[..]).unwrap();
        }
        if self.nodata_tag {
            let text = format!("{}", self.format.nodata());
            dir.write_tag(Tag::Unknown(42113), &text[..]).unwrap();
        }
    }
}
