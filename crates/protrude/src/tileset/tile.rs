//! One tile of a tileset: its bytes and what they decode to (`docs/tileset.md` is the
//! format's description for other readers; this module is its one implementation).
//!
//! A tile is a 24-byte header followed by sections, each `kind: u8, 3 zero bytes,
//! length: u32 LE, bytes`. Integers are little-endian. Readers skip sections of kinds
//! they do not know, so a later version can add a layer without breaking them.
//!
//! | offset | field |
//! |---|---|
//! | 0 | magic `PRTT` |
//! | 4 | format version, [`TILE_VERSION`] |
//! | 5 | level (0: full resolution) |
//! | 6 | colour texels per height texel along each axis |
//! | 7 | the number of sections that follow |
//! | 8 | side `s` in height texels (every tile of a tileset has the same) |
//! | 10 | valid columns (the tile's part inside the area; the rest is padding) |
//! | 12 | valid rows |
//! | 14 | the tallest quantised height in the tile |
//! | 16 | the lowest quantised height in its valid part |
//! | 18 | 6 zero bytes |
//!
//! | kind | section |
//! |---|---|
//! | 1 | heights: the tile's maximum heights, `s x s` u16, each row delta-coded (first value as is, then the wrapping difference to its left neighbour), zlib |
//! | 2 | mean heights (levels above 0 only), coded as kind 1 |
//! | 3 | colour, JPEG (baseline, RGB), `s·r x s·r` |
//! | 4 | colour, RGB8 rows, zlib (lossless) |
//! | 5 | facade map, RGBA8 rows, zlib |
//!
//! A tile has kind 1 and exactly one of 3 and 4; 2 and 5 are optional.
//!
//! The web page decodes tiles with its own twin of [`TileData::decode`],
//! `crates/protrude-web/web/tile.js` (`decodeTile`): keep the two in sync.

use flate2::read::ZlibDecoder;
use flate2::write::ZlibEncoder;
use std::io::{Read, Write};

/// The tile format's version, byte 4 of every tile.
pub const TILE_VERSION: u8 = 1;

/// The magic at the start of every tile.
pub const TILE_MAGIC: &[u8; 4] = b"PRTT";

/// Bytes of the fixed header.
pub const HEADER_BYTES: usize = 24;

/// Section kinds (see the module's table).
pub mod section {
    /// Maximum heights.
    pub const HEIGHTS: u8 = 1;
    /// Mean heights.
    pub const MEAN_HEIGHTS: u8 = 2;
    /// JPEG colour.
    pub const COLOUR_JPEG: u8 = 3;
    /// Lossless colour.
    pub const COLOUR_RAW: u8 = 4;
    /// Facade map.
    pub const FACADE: u8 = 5;
}

/// How a tile's colour is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourCodec {
    /// Baseline JPEG at this quality (1..=100).
    Jpeg(u8),
    /// RGB8, zlib: lossless.
    Lossless,
}

/// A tile decoded: every layer at full precision, padding included.
#[derive(Clone, Debug, PartialEq)]
pub struct TileData {
    /// The level (0: full resolution).
    pub level: u8,
    /// Side in height texels.
    pub side: u32,
    /// Colour texels per height texel.
    pub colour_ratio: u32,
    /// Columns inside the area.
    pub valid_width: u32,
    /// Rows inside the area.
    pub valid_height: u32,
    /// Maximum heights, `side²`, row-major, quantised as [`crate::region`] says.
    pub heights: Vec<u16>,
    /// Mean heights (levels above 0; `None` at level 0, where they equal `heights`).
    pub mean_heights: Option<Vec<u16>>,
    /// Colour, `(side·r)²`, row-major, RGB.
    pub colour: Vec<[u8; 3]>,
    /// Facade map, `side²`, where the tileset has one.
    pub facade: Option<Vec<[u8; 4]>>,
}

impl TileData {
    /// The tallest height (quantised) in the tile.
    pub fn tallest(&self) -> u16 {
        self.heights.iter().copied().max().unwrap_or(0)
    }

    /// The lowest height (quantised) in the tile's valid part.
    pub fn lowest(&self) -> u16 {
        let side = self.side as usize;
        (0..self.valid_height as usize)
            .flat_map(|j| self.heights[j * side..j * side + self.valid_width as usize].iter().copied())
            .min()
            .unwrap_or(0)
    }

    /// Encodes the tile (see the module's layout). Deterministic: the same tile gives
    /// the same bytes.
    pub fn encode(&self, colour: ColourCodec) -> Vec<u8> {
        let side = self.side as usize;
        let cside = side * self.colour_ratio as usize;
        debug_assert_eq!(self.heights.len(), side * side);
        debug_assert_eq!(self.colour.len(), cside * cside);
        let mut out = Vec::with_capacity(side * side);
        out.extend_from_slice(TILE_MAGIC);
        out.extend_from_slice(&[TILE_VERSION, self.level, self.colour_ratio as u8, 0]); // byte 7: the count, set below
        for v in [self.side as u16, self.valid_width as u16, self.valid_height as u16, self.tallest(), self.lowest()] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&[0; 6]);
        push_section(&mut out, section::HEIGHTS, &zlib(&delta_rows(&self.heights, side)));
        if let Some(mean) = &self.mean_heights {
            push_section(&mut out, section::MEAN_HEIGHTS, &zlib(&delta_rows(mean, side)));
        }
        match colour {
            ColourCodec::Jpeg(quality) => {
                push_section(&mut out, section::COLOUR_JPEG, &jpeg(&self.colour, cside, quality))
            }
            ColourCodec::Lossless => push_section(&mut out, section::COLOUR_RAW, &zlib(self.colour.as_flattened())),
        }
        if let Some(facade) = &self.facade {
            let bytes: Vec<u8> = facade.iter().flatten().copied().collect();
            push_section(&mut out, section::FACADE, &zlib(&bytes));
        }
        out[7] = 2 + u8::from(self.mean_heights.is_some()) + u8::from(self.facade.is_some());
        out
    }

    /// Decodes a tile; `side` and `colour_ratio` are the tileset's, which every tile
    /// must repeat. Any damage is the reason, which [`super::Archive::tile`] puts in a
    /// [`super::TilesetError::Tile`] naming the file and the tile.
    pub fn decode(bytes: &[u8], side: u32, colour_ratio: u32) -> Result<TileData, String> {
        let header = TileHeader::read(bytes)?;
        if header.side != side || header.colour_ratio != colour_ratio {
            return Err(format!(
                "tile of side {} and colour ratio {} in a tileset of side {side} and ratio {colour_ratio}",
                header.side, header.colour_ratio
            ));
        }
        let side = side as usize;
        let cside = side * colour_ratio as usize;
        let mut tile = TileData {
            level: header.level,
            side: header.side,
            colour_ratio,
            valid_width: header.valid_width,
            valid_height: header.valid_height,
            heights: Vec::new(),
            mean_heights: None,
            colour: Vec::new(),
            facade: None,
        };
        let mut colour_seen = false;
        let sections = sections(bytes)?;
        if sections.len() != bytes[7] as usize {
            return Err(format!("{} sections where the header says {}: truncated?", sections.len(), bytes[7]));
        }
        for (kind, body) in sections {
            match kind {
                section::HEIGHTS => tile.heights = undelta_rows(&unzlib(body, side * side * 2, "heights")?, side),
                section::MEAN_HEIGHTS => {
                    tile.mean_heights = Some(undelta_rows(&unzlib(body, side * side * 2, "mean heights")?, side))
                }
                section::COLOUR_JPEG | section::COLOUR_RAW if colour_seen => {
                    return Err("two colour sections".into());
                }
                section::COLOUR_JPEG => {
                    tile.colour = unjpeg(body, cside)?;
                    colour_seen = true;
                }
                section::COLOUR_RAW => {
                    let raw = unzlib(body, cside * cside * 3, "colour")?;
                    tile.colour = raw.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
                    colour_seen = true;
                }
                section::FACADE => {
                    let raw = unzlib(body, side * side * 4, "facade map")?;
                    tile.facade = Some(raw.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect());
                }
                _ => {} // a later version's layer
            }
        }
        if tile.heights.is_empty() {
            return Err("no heights section".into());
        }
        if !colour_seen {
            return Err("no colour section".into());
        }
        if tile.tallest() != header.tallest {
            return Err(format!(
                "header says tallest {} but the heights' tallest is {}",
                header.tallest,
                tile.tallest()
            ));
        }
        Ok(tile)
    }
}

/// A tile's fixed header, read without decoding its sections.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileHeader {
    /// The level.
    pub level: u8,
    /// Side in height texels.
    pub side: u32,
    /// Colour texels per height texel.
    pub colour_ratio: u32,
    /// Columns inside the area.
    pub valid_width: u32,
    /// Rows inside the area.
    pub valid_height: u32,
    /// The tallest quantised height.
    pub tallest: u16,
    /// The lowest quantised height in the valid part.
    pub lowest: u16,
}

impl TileHeader {
    /// Reads and checks the fixed header.
    pub fn read(bytes: &[u8]) -> Result<TileHeader, String> {
        if bytes.len() < HEADER_BYTES {
            return Err(format!("{} bytes, shorter than a tile header ({HEADER_BYTES})", bytes.len()));
        }
        if &bytes[0..4] != TILE_MAGIC {
            return Err("not a protrude tile (no PRTT magic)".into());
        }
        if bytes[4] != TILE_VERSION {
            return Err(format!("tile format version {}, this reader knows {TILE_VERSION}", bytes[4]));
        }
        let u16_at = |k: usize| u16::from_le_bytes([bytes[k], bytes[k + 1]]) as u32;
        let header = TileHeader {
            level: bytes[5],
            colour_ratio: bytes[6] as u32,
            side: u16_at(8),
            valid_width: u16_at(10),
            valid_height: u16_at(12),
            tallest: u16_at(14) as u16,
            lowest: u16_at(16) as u16,
        };
        if header.side == 0 || header.colour_ratio == 0 {
            return Err("zero side or colour ratio".into());
        }
        if header.valid_width == 0
            || header.valid_height == 0
            || header.valid_width > header.side
            || header.valid_height > header.side
        {
            return Err(format!(
                "valid part {}x{} does not fit a tile of side {}",
                header.valid_width, header.valid_height, header.side
            ));
        }
        Ok(header)
    }
}

/// The sections of a tile: (kind, body), checked to lie inside the bytes.
pub fn sections(bytes: &[u8]) -> Result<Vec<(u8, &[u8])>, String> {
    let mut at = HEADER_BYTES;
    let mut out = Vec::new();
    while at < bytes.len() {
        if bytes.len() - at < 8 {
            return Err(format!("a section header at byte {at} is cut short"));
        }
        let kind = bytes[at];
        let len = u32::from_le_bytes([bytes[at + 4], bytes[at + 5], bytes[at + 6], bytes[at + 7]]) as usize;
        at += 8;
        if len > bytes.len() - at {
            return Err(format!("section {kind} of {len} bytes runs past the tile's end"));
        }
        out.push((kind, &bytes[at..at + len]));
        at += len;
    }
    Ok(out)
}

fn push_section(out: &mut Vec<u8>, kind: u8, body: &[u8]) {
    out.extend_from_slice(&[kind, 0, 0, 0]);
    out.extend_from_slice(&(body.len() as u32).to_le_bytes());
    out.extend_from_slice(body);
}

fn delta_rows(values: &[u16], side: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(values.len() * 2);
    for row in values.chunks_exact(side) {
        let mut prev = 0u16;
        for &v in row {
            out.extend_from_slice(&v.wrapping_sub(prev).to_le_bytes());
            prev = v;
        }
    }
    out
}

fn undelta_rows(bytes: &[u8], side: usize) -> Vec<u16> {
    let mut out = Vec::with_capacity(bytes.len() / 2);
    for row in bytes.chunks_exact(side * 2) {
        let mut prev = 0u16;
        for d in row.chunks_exact(2) {
            prev = prev.wrapping_add(u16::from_le_bytes([d[0], d[1]]));
            out.push(prev);
        }
    }
    out
}

/// zlib at a fixed level, so the same input always gives the same bytes.
fn zlib(bytes: &[u8]) -> Vec<u8> {
    let mut encoder = ZlibEncoder::new(Vec::with_capacity(bytes.len() / 4), flate2::Compression::new(6));
    encoder.write_all(bytes).expect("writing to a Vec cannot fail");
    encoder.finish().expect("writing to a Vec cannot fail")
}

/// Inflates exactly `expected` bytes; more or fewer is damage.
fn unzlib(body: &[u8], expected: usize, what: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let read = ZlibDecoder::new(body)
        .take(expected as u64 + 1)
        .read_to_end(&mut out)
        .map_err(|e| format!("{what} do not inflate: {e}"))?;
    if read != expected {
        return Err(format!("{what} inflate to {read} bytes, expected {expected}"));
    }
    Ok(out)
}

fn jpeg(colour: &[[u8; 3]], side: usize, quality: u8) -> Vec<u8> {
    let mut out = Vec::new();
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality.clamp(1, 100));
    encoder
        .encode(colour.as_flattened(), side as u32, side as u32, image::ExtendedColorType::Rgb8)
        .expect("encoding RGB8 of the stated size to a Vec cannot fail");
    out
}

fn unjpeg(body: &[u8], side: usize) -> Result<Vec<[u8; 3]>, String> {
    let image = image::load_from_memory_with_format(body, image::ImageFormat::Jpeg)
        .map_err(|e| format!("colour does not decode as JPEG: {e}"))?;
    if image.width() as usize != side || image.height() as usize != side {
        return Err(format!("colour is {}x{}, expected {side}x{side}", image.width(), image.height()));
    }
    Ok(image.into_rgb8().pixels().map(|p| p.0).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Rng;

    fn sample(side: u32, ratio: u32, level: u8, seed: u64) -> TileData {
        let mut rng = Rng::new(seed);
        let n = (side * side) as usize;
        let c = n * (ratio * ratio) as usize;
        TileData {
            level,
            side,
            colour_ratio: ratio,
            valid_width: side - 3,
            valid_height: side,
            heights: (0..n).map(|_| (rng.next_u64() >> 48) as u16).collect(),
            mean_heights: (level > 0).then(|| (0..n).map(|_| (rng.next_u64() >> 50) as u16).collect()),
            colour: (0..c).map(|k| [(k % 251) as u8, (k / 7 % 256) as u8, 40]).collect(),
            facade: Some((0..n).map(|k| [(k % 9) as u8, 30, 2, 255]).collect()),
        }
    }

    #[test]
    fn lossless_tiles_round_trip_exactly() {
        for (level, ratio) in [(0, 1), (1, 2), (3, 1)] {
            let tile = sample(32, ratio, level, 7 + level as u64);
            let bytes = tile.encode(ColourCodec::Lossless);
            assert_eq!(tile.encode(ColourCodec::Lossless), bytes, "deterministic");
            assert_eq!(TileData::decode(&bytes, 32, ratio).unwrap(), tile);
        }
    }

    #[test]
    fn jpeg_tiles_keep_heights_exact_and_colour_close() {
        let mut tile = sample(64, 2, 0, 3);
        tile.colour = (0..128 * 128).map(|k| [(k % 128) as u8 * 2, (k / 128) as u8, 90]).collect();
        let back = TileData::decode(&tile.encode(ColourCodec::Jpeg(90)), 64, 2).unwrap();
        assert_eq!(back.heights, tile.heights);
        assert_eq!(back.facade, tile.facade);
        let worst =
            back.colour.iter().zip(&tile.colour).flat_map(|(a, b)| (0..3).map(move |c| a[c].abs_diff(b[c]))).max();
        assert!(worst.unwrap() <= 12, "JPEG at 90 on a smooth ramp: {worst:?}");
    }

    #[test]
    fn every_truncation_and_many_corruptions_are_errors_not_panics() {
        let bytes = sample(16, 1, 1, 11).encode(ColourCodec::Lossless);
        for cut in 0..bytes.len() {
            assert!(TileData::decode(&bytes[..cut], 16, 1).is_err(), "cut at {cut}");
        }
        let mut rng = Rng::new(5);
        for _ in 0..400 {
            let mut bad = bytes.clone();
            let k = (rng.next_u64() % bad.len() as u64) as usize;
            bad[k] ^= 1 << (rng.next_u64() % 8);
            let _ = TileData::decode(&bad, 16, 1); // any result but a panic
        }
        assert!(TileData::decode(&bytes, 32, 1).unwrap_err().contains("side"));
    }
}
