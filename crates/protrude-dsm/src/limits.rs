//! The documented limits of the importer: how large a raster, a chunk and a sample may
//! be. Here, apart from the reader that enforces them, so that the error messages that
//! quote them need not import the reader.

/// The most bytes one decoded strip or tile may take. Files written by GDAL have strips
/// of a few rows or tiles of 256 or 512 texels; a larger chunk is refused with advice.
pub const MAX_CHUNK_BYTES: usize = 512 << 20;

/// The largest magnitude a sample may have and still be an elevation (in any unit:
/// millimetres of the highest mountain are under 10⁷). Anything beyond is a hole, like
/// nodata: an undeclared nodata value such as GDAL's -3.4e38, or garbage; kept, it would
/// overflow the f32 grid or swamp the height scale.
pub const MAX_ABS_SAMPLE: f64 = 1e9;

/// The largest raster side read, texels (before any reduction).
pub const MAX_SOURCE_SIDE: u32 = 1 << 20;

/// The largest reduction factor (a block's sample count must fit the `u16` counters).
pub const MAX_FACTOR: u32 = 255;
