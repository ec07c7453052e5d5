//! GeoTIFF reading: the elevation samples, one strip or tile at a time, into one grid.
//!
//! The `tiff` crate decodes each chunk (uncompressed, LZW, Deflate, PackBits or ZSTD, with the
//! horizontal or floating-point predictor; 8-, 16-, 32- and 64-bit integers, signed or
//! not, and 16-, 32- and 64-bit floats). Each chunk's samples are converted to `f32`
//! metres as they are decoded and the chunk is dropped, so the file is never decoded
//! whole beside the grid. Nodata samples (GDAL's value, NaN, ±infinity) become NaN.
//!
//! A raster wider or taller than the largest side asked for is reduced while it is read,
//! by the smallest whole factor `k` that fits: each grid texel is the mean of the valid
//! samples in its `k x k` block (NaN where all are nodata).

use crate::error::{Error, Result};
use crate::georef::GeoInfo;
use crate::limits::{MAX_ABS_SAMPLE, MAX_CHUNK_BYTES, MAX_FACTOR, MAX_SOURCE_SIDE};
use crate::progress::{Progress, Stage};
use protrude::import::Error as ImportError;
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;
use tiff::decoder::{ChunkType, Decoder, DecodingResult, Limits};
use tiff::ColorType;

/// The elevation grid read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Elevation {
    /// Grid width, texels.
    pub width: u32,
    /// Grid height, texels.
    pub height: u32,
    /// Row-major elevations in the file's vertical unit, row 0 the raster's first row
    /// (north for a north-up raster); NaN where there is no data.
    pub values: Vec<f32>,
    /// The file's raster size, texels.
    pub source_size: [u32; 2],
    /// The reduction factor (1: one grid texel per sample).
    pub factor: u32,
    /// Source samples that were nodata.
    pub nodata_samples: u64,
    /// What the samples were, e.g. "32-bit float, tiles of 256x256, LZW, floating-point predictor".
    pub layout: String,
    /// What the reader had to assume or leave out.
    pub warnings: Vec<String>,
}

/// Opens a TIFF and reads its first image's GeoTIFF tags.
pub fn open(path: &Path) -> Result<(Decoder<BufReader<File>>, GeoInfo)> {
    let file = File::open(path).map_err(|error| Error::from(ImportError::Io { path: path.to_owned(), error }))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    if len == 0 {
        return Err(Error::NotTiff { path: path.to_owned(), reason: "the file is empty".into() });
    }
    let mut limits = Limits::default();
    limits.decoding_buffer_size = MAX_CHUNK_BYTES;
    limits.intermediate_buffer_size = MAX_CHUNK_BYTES;
    let mut decoder = Decoder::new(BufReader::new(file)).map_err(|e| Error::from_tiff(path, e))?.with_limits(limits);
    let geo = GeoInfo::read(&mut decoder, path)?;
    Ok((decoder, geo))
}

/// The number of samples per pixel and the bits of each, for the elevation reader.
fn sample_layout(colortype: ColorType) -> Option<(u16, u8)> {
    match colortype {
        ColorType::Gray(b) => Some((1, b)),
        ColorType::GrayA(b) => Some((2, b)),
        ColorType::Multiband { bit_depth, num_samples } => Some((num_samples, bit_depth)),
        ColorType::RGB(b) => Some((3, b)),
        ColorType::RGBA(b) => Some((4, b)),
        _ => None,
    }
}

/// One decoded chunk: where it lies in the raster and its samples.
pub(crate) struct Chunk {
    /// Column of its first texel.
    pub x0: u32,
    /// Row of its first texel.
    pub y0: u32,
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// Texels per row of `data` (the chunk's full width: edge tiles are padded).
    pub stride: u32,
    /// Samples per texel in `data`.
    pub samples: usize,
    /// The samples, row-major, `stride * samples` per row.
    pub data: DecodingResult,
}

/// How the first plane of an image is cut into strips or tiles: found once per file,
/// then any chunk is read by its index ([`ChunkGrid::read`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ChunkGrid {
    /// The raster's width, texels.
    pub width: u32,
    /// The raster's height, texels.
    pub height: u32,
    /// A chunk's width (the raster's for strips), texels.
    pub chunk_width: u32,
    /// A chunk's height (rows per strip), texels.
    pub chunk_height: u32,
    /// Chunks across.
    pub across: u32,
    /// Chunks down.
    pub down: u32,
    /// Samples per texel in a chunk's data (1 for separate planes).
    pub samples: usize,
    /// Bytes of one decoded chunk row, padding included.
    pub row_bytes: usize,
}

impl ChunkGrid {
    /// The chunk grid of `decoder`'s image.
    pub fn of<R: Read + Seek>(decoder: &mut Decoder<R>, path: &Path) -> Result<Self> {
        let tiff_err = |e| Error::from_tiff(path, e);
        let (width, height) = decoder.dimensions().map_err(tiff_err)?;
        let (samples, bits) = sample_layout(decoder.colortype().map_err(tiff_err)?).unwrap_or((1, 8));
        let planar = matches!(
            decoder.find_tag_unsigned::<u16>(tiff::tags::Tag::PlanarConfiguration).map_err(tiff_err)?,
            Some(2)
        );
        let (cw, ch) = decoder.chunk_dimensions();
        if cw == 0 || ch == 0 {
            return Err(Error::Corrupt { path: path.to_owned(), reason: "its strips or tiles have no size".into() });
        }
        let (count, across) = match decoder.get_chunk_type() {
            ChunkType::Strip => (decoder.strip_count().map_err(tiff_err)?, 1),
            ChunkType::Tile => (decoder.tile_count().map_err(tiff_err)?, width.div_ceil(cw)),
        };
        let down = height.div_ceil(ch);
        let per_plane = across as u64 * down as u64;
        if (count as u64) < per_plane {
            return Err(Error::Corrupt {
                path: path.to_owned(),
                reason: format!("it lists {count} strips or tiles where its size needs {per_plane}"),
            });
        }
        let samples = if planar { 1 } else { samples as usize };
        // Whole chunk rows, padding included: the decoder then reads each chunk in one go
        // (its row-by-row path for padded edge tiles can miss the end of an LZW stream).
        let row_bytes = cw as usize * samples * (bits as usize).div_ceil(8);
        Ok(ChunkGrid { width, height, chunk_width: cw, chunk_height: ch, across, down, samples, row_bytes })
    }

    /// The grid of an image held whole in memory: one chunk of `width x height`.
    pub fn whole(width: u32, height: u32) -> Self {
        ChunkGrid {
            width,
            height,
            chunk_width: width,
            chunk_height: height,
            across: 1,
            down: 1,
            samples: 4,
            row_bytes: width as usize * 4,
        }
    }

    /// The chunks of the first plane.
    pub fn count(&self) -> u32 {
        self.across * self.down
    }

    /// Decodes chunk `index` (row-major over the grid) into `data`'s storage, checking
    /// that it holds the samples its size needs.
    pub fn read<R: Read + Seek>(
        &self,
        decoder: &mut Decoder<R>,
        path: &Path,
        index: u32,
        mut data: DecodingResult,
    ) -> Result<Chunk> {
        decoder.read_chunk_to_buffer(&mut data, index, self.row_bytes).map_err(|e| Error::from_tiff(path, e))?;
        let (x0, y0) = ((index % self.across) * self.chunk_width, (index / self.across) * self.chunk_height);
        let w = self.chunk_width.min(self.width - x0);
        let h = self.chunk_height.min(self.height - y0);
        let expected = (self.chunk_width as usize * (h as usize - 1) + w as usize) * self.samples;
        if result_len(&data) < expected {
            return Err(Error::Corrupt {
                path: path.to_owned(),
                reason: format!(
                    "chunk {index} decoded to {} samples where {expected} were expected",
                    result_len(&data)
                ),
            });
        }
        Ok(Chunk { x0, y0, width: w, height: h, stride: self.chunk_width, samples: self.samples, data })
    }
}

/// Calls `f` with every chunk of the first plane of the image, in file order. `stage`
/// names the step for progress.
pub(crate) fn for_each_chunk<R: Read + Seek>(
    decoder: &mut Decoder<R>,
    path: &Path,
    stage: Stage,
    progress: &mut dyn FnMut(Progress),
    mut f: impl FnMut(&Chunk) -> Result<()>,
) -> Result<()> {
    let grid = ChunkGrid::of(decoder, path)?;
    let total = grid.count() as u64;
    let mut data = DecodingResult::U8(Vec::new());
    for index in 0..grid.count() {
        let chunk = grid.read(decoder, path, index, data)?;
        f(&chunk)?;
        data = chunk.data;
        progress(Progress { stage, done: index as u64 + 1, total });
    }
    Ok(())
}

fn result_len(r: &DecodingResult) -> usize {
    match r {
        DecodingResult::U8(v) => v.len(),
        DecodingResult::U16(v) => v.len(),
        DecodingResult::U32(v) => v.len(),
        DecodingResult::U64(v) => v.len(),
        DecodingResult::F16(v) => v.len(),
        DecodingResult::F32(v) => v.len(),
        DecodingResult::F64(v) => v.len(),
        DecodingResult::I8(v) => v.len(),
        DecodingResult::I16(v) => v.len(),
        DecodingResult::I32(v) => v.len(),
        DecodingResult::I64(v) => v.len(),
    }
}

/// Calls `f(k, value)` for sample `k` of the decoded chunk, as `f64`, for every
/// `step`-th sample starting at the first.
fn for_each_sample(data: &DecodingResult, step: usize, mut f: impl FnMut(usize, f64)) {
    macro_rules! each {
        ($v:expr, $conv:expr) => {
            for (k, s) in $v.iter().step_by(step).enumerate() {
                f(k, $conv(*s));
            }
        };
    }
    match data {
        DecodingResult::U8(v) => each!(v, f64::from),
        DecodingResult::U16(v) => each!(v, f64::from),
        DecodingResult::U32(v) => each!(v, f64::from),
        DecodingResult::U64(v) => each!(v, |s: u64| s as f64),
        DecodingResult::F16(v) => {
            for (k, s) in v.iter().step_by(step).enumerate() {
                f(k, f64::from(s.to_f32()));
            }
        }
        DecodingResult::F32(v) => each!(v, f64::from),
        DecodingResult::F64(v) => each!(v, |s: f64| s),
        DecodingResult::I8(v) => each!(v, f64::from),
        DecodingResult::I16(v) => each!(v, f64::from),
        DecodingResult::I32(v) => each!(v, f64::from),
        DecodingResult::I64(v) => each!(v, |s: i64| s as f64),
    }
}

/// What an elevation file's samples are: checked once when the file is opened (a
/// colour image, odd bit depths and absurd sizes are refused here), then used to tell
/// elevations from holes in every chunk.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ElevationFormat {
    /// The raster's width, texels.
    pub width: u32,
    /// The raster's height, texels.
    pub height: u32,
    /// The nodata value as the samples hold it (f32 files compare in f32).
    pub nodata: Option<f64>,
    /// What the samples are, e.g. "32-bit float, tiles of 256x256, LZW, floating-point predictor".
    pub layout: String,
    /// What had to be assumed (extra bands).
    pub warnings: Vec<String>,
}

impl ElevationFormat {
    /// Checks `decoder`'s image as an elevation raster; `geo` gives the nodata value.
    pub fn of<R: Read + Seek>(decoder: &mut Decoder<R>, geo: &GeoInfo, path: &Path) -> Result<Self> {
        let tiff_err = |e| Error::from_tiff(path, e);
        let (width, height) = decoder.dimensions().map_err(tiff_err)?;
        if width == 0 || height == 0 {
            return Err(Error::Corrupt { path: path.to_owned(), reason: format!("its raster is {width}x{height}") });
        }
        if width > MAX_SOURCE_SIDE || height > MAX_SOURCE_SIDE {
            return Err(Error::TooLarge {
                path: path.to_owned(),
                reason: format!("its raster is {width}x{height}; at most {MAX_SOURCE_SIDE} texels on a side are read"),
            });
        }
        let colortype = decoder.colortype().map_err(tiff_err)?;
        if matches!(colortype, ColorType::RGB(_) | ColorType::RGBA(_)) {
            return Err(Error::Unsupported {
                path: path.to_owned(),
                reason: format!(
                    "its pixels are {colortype:?}: a colour image, not elevations (lay it over a DSM with --ortho)"
                ),
            });
        }
        let (samples, bits) = sample_layout(colortype).ok_or_else(|| Error::Unsupported {
            path: path.to_owned(),
            reason: format!("its pixels are {colortype:?}; an elevation raster has one band of numbers"),
        })?;
        if !matches!(bits, 8 | 16 | 32 | 64) {
            return Err(Error::Unsupported {
                path: path.to_owned(),
                reason: format!("its samples have {bits} bits; elevations of 8, 16, 32 or 64 bits are read"),
            });
        }
        let mut warnings = Vec::new();
        if samples > 1 {
            warnings.push(format!("the raster has {samples} bands; the first is taken as the elevation"));
        }
        let sample_format = decoder
            .find_tag_unsigned_vec::<u16>(tiff::tags::Tag::SampleFormat)
            .map_err(tiff_err)?
            .and_then(|v| v.first().copied())
            .unwrap_or(1);
        let nodata =
            geo.nodata
                .filter(|v| !v.is_nan())
                .map(|v| if bits == 32 && sample_format == 3 { v as f32 as f64 } else { v });
        let layout = describe_layout(decoder, bits, sample_format);
        Ok(ElevationFormat { width, height, nodata, layout, warnings })
    }

    /// Whether a sample is an elevation: finite, within [`MAX_ABS_SAMPLE`] and not the
    /// nodata value.
    pub fn valid(&self, v: f64) -> bool {
        v.is_finite() && v.abs() <= MAX_ABS_SAMPLE && Some(v) != self.nodata
    }

    /// The chunk's elevations, row-major over its `width x height` texels (padding
    /// left out), each times `unit` (metres per sample unit), NaN where it is a hole;
    /// and the number of holes.
    pub fn values(&self, chunk: &Chunk, unit: f64) -> (Vec<f32>, u64) {
        let (w, h, stride) = (chunk.width as usize, chunk.height as usize, chunk.stride as usize);
        let mut out = vec![f32::NAN; w * h];
        let mut holes = 0u64;
        for_each_sample(&chunk.data, chunk.samples, |k, v| {
            let (ci, cj) = (k % stride, k / stride);
            if ci >= w || cj >= h {
                return;
            }
            if self.valid(v) {
                // As the whole-file reader: the sample in f32, then converted to metres.
                let s = v as f32;
                out[cj * w + ci] = if unit == 1.0 { s } else { (s as f64 * unit) as f32 };
            } else {
                holes += 1;
            }
        });
        (out, holes)
    }
}

/// The sample type, chunking, compression and predictor of `decoder`'s image, as the
/// report prints them.
fn describe_layout<R: Read + Seek>(decoder: &mut Decoder<R>, bits: u8, sample_format: u16) -> String {
    let format = match sample_format {
        2 => "signed integer",
        3 => "float",
        _ => "unsigned integer",
    };
    let chunking = {
        let (cw, ch) = decoder.chunk_dimensions();
        match decoder.get_chunk_type() {
            ChunkType::Strip => format!("strips of {ch} rows"),
            ChunkType::Tile => format!("tiles of {cw}x{ch}"),
        }
    };
    let compression = decoder
        .find_tag_unsigned::<u16>(tiff::tags::Tag::Compression)
        .ok()
        .flatten()
        .map(|c| match c {
            1 => "uncompressed".to_string(),
            5 => "LZW".into(),
            8 | 32946 => "Deflate".into(),
            32773 => "PackBits".into(),
            50000 => "ZSTD".into(),
            other => format!("compression {other}"),
        })
        .unwrap_or_else(|| "uncompressed".into());
    let predictor = match decoder.find_tag_unsigned::<u16>(tiff::tags::Tag::Predictor).ok().flatten() {
        Some(2) => ", horizontal predictor",
        Some(3) => ", floating-point predictor",
        _ => "",
    };
    format!("{bits}-bit {format}, {chunking}, {compression}{predictor}")
}

/// Reads the elevation samples of `decoder`'s image (see the module docs) into a grid no
/// side of which exceeds `max_side`. `geo` gives the nodata value.
pub fn read_elevation<R: Read + Seek>(
    decoder: &mut Decoder<R>,
    geo: &GeoInfo,
    path: &Path,
    max_side: u32,
    progress: &mut dyn FnMut(Progress),
) -> Result<Elevation> {
    let format = ElevationFormat::of(decoder, geo, path)?;
    let (width, height) = (format.width, format.height);
    let factor = width.max(height).div_ceil(max_side).max(1);
    if factor > MAX_FACTOR {
        return Err(Error::TooLarge {
            path: path.to_owned(),
            reason: format!(
                "its raster is {width}x{height}; fitting it in {max_side} texels would need a reduction by {factor}, \
                 more than {MAX_FACTOR}"
            ),
        });
    }
    let (gw, gh) = (width.div_ceil(factor), height.div_ceil(factor));
    let n = gw as usize * gh as usize;
    let too_large = |what: &str| Error::TooLarge {
        path: path.to_owned(),
        reason: format!("a {gw}x{gh} grid does not fit in memory ({what})"),
    };
    let mut values: Vec<f32> = Vec::new();
    values.try_reserve_exact(n).map_err(|_| too_large("elevations"))?;
    values.resize(n, 0.0);
    let mut counts: Vec<u16> = Vec::new();
    if factor > 1 {
        counts.try_reserve_exact(n).map_err(|_| too_large("sample counts"))?;
        counts.resize(n, 0);
    }

    let mut nodata_samples = 0u64;
    let gw_usize = gw as usize;
    for_each_chunk(decoder, path, Stage::ReadRaster, progress, |chunk| {
        let stride = chunk.stride as usize;
        for_each_sample(&chunk.data, chunk.samples, |k, v| {
            let (ci, cj) = (k % stride, k / stride);
            if ci >= chunk.width as usize || cj >= chunk.height as usize {
                return;
            }
            let (i, j) = (chunk.x0 as usize + ci, chunk.y0 as usize + cj);
            let valid = format.valid(v);
            if !valid {
                nodata_samples += 1;
            }
            if factor == 1 {
                values[j * gw_usize + i] = if valid { v as f32 } else { f32::NAN };
            } else if valid {
                let g = (j / factor as usize) * gw_usize + i / factor as usize;
                values[g] += v as f32;
                counts[g] += 1;
            }
        });
        Ok(())
    })?;
    if factor > 1 {
        for (v, &c) in values.iter_mut().zip(&counts) {
            *v = if c > 0 { *v / c as f32 } else { f32::NAN };
        }
    }
    Ok(Elevation {
        width: gw,
        height: gh,
        values,
        source_size: [width, height],
        factor,
        nodata_samples,
        layout: format.layout,
        warnings: format.warnings,
    })
}
