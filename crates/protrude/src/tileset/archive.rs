//! Reading a PMTiles v3 archive: the header, the directories and the tiles, from a file,
//! with every offset and length checked against the file before it is used.
//!
//! This is a small synchronous reader of the published PMTiles v3 layout (a 127-byte
//! header; directories of varint-coded entries, gzip-compressed; tiles addressed by
//! Hilbert tile ids), enough for protrude's own archives. Writing is `protrude-tiles`'s
//! work, through the `pmtiles` crate. The web page reads the same layout with its own
//! reader, `crates/protrude-web/web/pmtiles.js`: keep the two in sync.

use super::meta::TilesetMeta;
use super::TilesetError;
use flate2::read::GzDecoder;
use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Bytes of a PMTiles v3 header.
pub const PMTILES_HEADER_BYTES: usize = 127;

/// The largest directory or metadata section accepted, decompressed.
const MAX_SECTION_BYTES: u64 = 256 << 20;

/// The header fields a reader needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PmHeader {
    /// Root directory offset and length.
    pub root: (u64, u64),
    /// Metadata offset and length.
    pub metadata: (u64, u64),
    /// Leaf directories' offset and length.
    pub leaves: (u64, u64),
    /// Tile data offset and length.
    pub data: (u64, u64),
    /// Internal compression (1 none, 2 gzip).
    pub internal_compression: u8,
    /// Tile compression (1 none).
    pub tile_compression: u8,
    /// Tile type (0 unknown/other).
    pub tile_type: u8,
    /// Lowest and highest zoom.
    pub zooms: (u8, u8),
}

/// One directory entry: tiles `tile_id..tile_id + run_length` share the bytes at
/// `offset..offset + length` of the data section; a run length of 0 points at a leaf
/// directory instead, in the leaf section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DirEntry {
    /// The first tile id.
    pub tile_id: u64,
    /// Offset in the data (or leaf) section.
    pub offset: u64,
    /// Bytes.
    pub length: u64,
    /// Tiles sharing the bytes; 0 for a leaf directory.
    pub run_length: u64,
}

/// A PMTiles archive open for reading, with the protrude metadata it holds, checked.
pub struct Archive {
    source: Source,
    root: Arc<Vec<DirEntry>>,
    leaves: Mutex<HashMap<u64, Arc<Vec<DirEntry>>>>,
    meta: TilesetMeta,
}

impl Archive {
    /// Opens `path`: reads and checks the header, the root directory and the metadata.
    pub fn open(path: &Path) -> Result<Archive, TilesetError> {
        let fail = |reason: String| TilesetError::Archive { path: path.to_owned(), reason };
        let mut file = File::open(path).map_err(|e| fail(format!("cannot open: {e}")))?;
        let file_len = file.metadata().map_err(|e| fail(e.to_string()))?.len();
        let mut bytes = [0u8; PMTILES_HEADER_BYTES];
        if file_len < PMTILES_HEADER_BYTES as u64 {
            return Err(fail(format!("{file_len} bytes, shorter than a PMTiles header")));
        }
        file.read_exact(&mut bytes).map_err(|e| fail(format!("cannot read the header: {e}")))?;
        let header = parse_header(&bytes).map_err(fail)?;
        for (name, (offset, len)) in [
            ("root directory", header.root),
            ("metadata", header.metadata),
            ("leaf directories", header.leaves),
            ("tile data", header.data),
        ] {
            if offset.checked_add(len).is_none_or(|end| end > file_len) {
                return Err(fail(format!(
                    "the {name} at {offset}+{len} lies past the file's end ({file_len} bytes): truncated?"
                )));
            }
        }
        let source = Source { path: path.to_owned(), file: Mutex::new(file), file_len, header };
        let root_bytes = source.read_section(header.root, "root directory")?;
        let root = parse_directory(&root_bytes).map_err(|r| fail(format!("root directory: {r}")))?;
        let meta_bytes = source.read_section(header.metadata, "metadata")?;
        let meta: TilesetMeta = serde_json::from_slice(&meta_bytes)
            .map_err(|e| fail(format!("metadata is not a protrude tileset's: {e}")))?;
        meta.validate().map_err(|r| fail(format!("metadata: {r}")))?;
        if header.tile_compression != 1 {
            return Err(fail(format!(
                "tile compression {} (protrude tiles compress their own sections: expected 1, none)",
                header.tile_compression
            )));
        }
        Ok(Archive { source, root: Arc::new(root), leaves: Mutex::new(HashMap::new()), meta })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.source.path
    }

    /// The metadata, checked.
    pub fn meta(&self) -> &TilesetMeta {
        &self.meta
    }

    /// The header.
    pub fn header(&self) -> &PmHeader {
        &self.source.header
    }

    /// The file's size in bytes.
    pub fn file_len(&self) -> u64 {
        self.source.file_len
    }

    /// The bytes of tile `(level, x, y)`, or `None` where the archive has none (a level
    /// or a place outside the tileset included: its id would alias another tile's).
    pub fn tile_bytes(&self, level: u8, x: u32, y: u32) -> Result<Option<Vec<u8>>, TilesetError> {
        if !self.meta.has_tile(level, x, y) {
            return Ok(None);
        }
        let id = tile_id(self.meta.zoom(level), x, y);
        let mut dir = self.root.clone();
        for _depth in 0..4 {
            let Some(entry) = find(&dir, id) else { return Ok(None) };
            if entry.run_length > 0 {
                return self.entry_bytes(&entry).map(Some);
            }
            dir = self.leaf(&entry)?;
        }
        Err(self.source.fail("leaf directories nest deeper than 3".into()))
    }

    /// Decodes tile `(level, x, y)`, or `None` where the archive has none. A tile that
    /// does not decode is an error naming the file and the tile.
    pub fn tile(&self, level: u8, x: u32, y: u32) -> Result<Option<super::TileData>, TilesetError> {
        let Some(bytes) = self.tile_bytes(level, x, y)? else { return Ok(None) };
        let tile = super::TileData::decode(&bytes, self.meta.tile_side, self.meta.colour_ratio)
            .map_err(|reason| TilesetError::Tile { path: self.source.path.clone(), level, x, y, reason })?;
        if tile.level != level {
            return Err(TilesetError::Tile {
                path: self.source.path.clone(),
                level,
                x,
                y,
                reason: format!("the tile says it is of level {}", tile.level),
            });
        }
        Ok(Some(tile))
    }

    /// Every tile entry (leaf directories expanded), in tile-id order.
    pub fn entries(&self) -> Result<Vec<DirEntry>, TilesetError> {
        let mut out = Vec::new();
        self.collect(&self.root, 0, &mut out)?;
        let most: u64 = (0..self.meta.levels).map(|l| self.meta.level_tiles(l)).map(|(x, y)| x as u64 * y as u64).sum();
        let addressed = out.iter().try_fold(0u64, |n, e| n.checked_add(e.run_length));
        if addressed.is_none_or(|n| n > most) {
            return Err(self
                .source
                .fail(format!("the directories address more tiles than the {most} its levels hold")));
        }
        Ok(out)
    }

    /// The bytes of a tile entry (from [`Archive::entries`]).
    pub fn entry_bytes(&self, entry: &DirEntry) -> Result<Vec<u8>, TilesetError> {
        self.source.read_at(self.source.header.data.0, self.source.header.data.1, entry.offset, entry.length, "tile")
    }

    fn collect(&self, dir: &[DirEntry], depth: u32, out: &mut Vec<DirEntry>) -> Result<(), TilesetError> {
        if depth > 3 {
            return Err(self.source.fail("leaf directories nest deeper than 3".into()));
        }
        for entry in dir {
            if entry.run_length > 0 {
                out.push(*entry);
            } else {
                let leaf = self.leaf(entry)?;
                self.collect(&leaf, depth + 1, out)?;
            }
        }
        Ok(())
    }

    fn leaf(&self, entry: &DirEntry) -> Result<Arc<Vec<DirEntry>>, TilesetError> {
        if let Some(dir) = self.leaves.lock().expect("leaf cache").get(&entry.offset) {
            return Ok(dir.clone());
        }
        let raw = self.source.read_at(
            self.source.header.leaves.0,
            self.source.header.leaves.1,
            entry.offset,
            entry.length,
            "leaf directory",
        )?;
        let bytes = self.source.inflate(&raw, "leaf directory")?;
        let dir = Arc::new(parse_directory(&bytes).map_err(|r| self.source.fail(format!("leaf directory: {r}")))?);
        let mut cache = self.leaves.lock().expect("leaf cache");
        if cache.len() > 256 {
            cache.clear();
        }
        cache.insert(entry.offset, dir.clone());
        Ok(dir)
    }
}

/// The file under an archive: its header, and checked reads of its sections.
struct Source {
    path: PathBuf,
    file: Mutex<File>,
    file_len: u64,
    header: PmHeader,
}

impl Source {
    fn read_section(&self, (offset, len): (u64, u64), what: &str) -> Result<Vec<u8>, TilesetError> {
        let raw = self.read_at(0, self.file_len, offset, len, what)?;
        self.inflate(&raw, what)
    }

    fn inflate(&self, raw: &[u8], what: &str) -> Result<Vec<u8>, TilesetError> {
        match self.header.internal_compression {
            1 => Ok(raw.to_vec()),
            2 => {
                let mut out = Vec::new();
                GzDecoder::new(raw)
                    .take(MAX_SECTION_BYTES + 1)
                    .read_to_end(&mut out)
                    .map_err(|e| self.fail(format!("the {what} does not decompress: {e}")))?;
                if out.len() as u64 > MAX_SECTION_BYTES {
                    return Err(self.fail(format!("the {what} decompresses to more than {MAX_SECTION_BYTES} bytes")));
                }
                Ok(out)
            }
            c => Err(self.fail(format!("internal compression {c} (this reader knows 1, none, and 2, gzip)"))),
        }
    }

    /// Reads `len` bytes at `offset` within the section `[start, start + section_len)`.
    fn read_at(
        &self,
        start: u64,
        section_len: u64,
        offset: u64,
        len: u64,
        what: &str,
    ) -> Result<Vec<u8>, TilesetError> {
        if offset.checked_add(len).is_none_or(|end| end > section_len) || len > MAX_SECTION_BYTES {
            return Err(
                self.fail(format!("a {what} at {offset}+{len} lies outside its section of {section_len} bytes"))
            );
        }
        let mut buf = vec![0u8; len as usize];
        let mut file = self.file.lock().expect("archive file");
        file.seek(SeekFrom::Start(start + offset))
            .and_then(|_| file.read_exact(&mut buf))
            .map_err(|e| self.fail(format!("cannot read a {what}: {e}")))?;
        Ok(buf)
    }

    fn fail(&self, reason: String) -> TilesetError {
        TilesetError::Archive { path: self.path.clone(), reason }
    }
}

/// The PMTiles tile id of `(zoom, x, y)`: the tiles of lower zooms first, then the
/// zoom's tiles along a Hilbert curve.
pub fn tile_id(zoom: u8, x: u32, y: u32) -> u64 {
    let base: u64 = (0..zoom).map(|z| 1u64 << (2 * z as u64)).sum();
    base + hilbert_index(zoom, x, y)
}

/// The zoom, x and y of a tile id (the inverse of [`tile_id`]).
pub fn tile_coord(id: u64) -> (u8, u32, u32) {
    let mut base = 0u64;
    let mut zoom = 0u8;
    while zoom < 31 && id >= base + (1u64 << (2 * zoom as u64)) {
        base += 1u64 << (2 * zoom as u64);
        zoom += 1;
    }
    let (x, y) = hilbert_point(zoom, id - base);
    (zoom, x, y)
}

fn hilbert_index(zoom: u8, x: u32, y: u32) -> u64 {
    let n = 1u64 << zoom;
    let (mut x, mut y) = (x as u64, y as u64);
    let mut d = 0u64;
    let mut s = n / 2;
    while s > 0 {
        let rx = u64::from(x & s > 0);
        let ry = u64::from(y & s > 0);
        d += s * s * ((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                x = n - 1 - x;
                y = n - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

fn hilbert_point(zoom: u8, d: u64) -> (u32, u32) {
    let n = 1u64 << zoom;
    let (mut x, mut y) = (0u64, 0u64);
    let mut t = d;
    let mut s = 1u64;
    while s < n {
        let rx = 1 & (t / 2);
        let ry = 1 & (t ^ rx);
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
        s *= 2;
    }
    (x as u32, y as u32)
}

fn find(dir: &[DirEntry], id: u64) -> Option<DirEntry> {
    let k = dir.partition_point(|e| e.tile_id <= id);
    let entry = *dir.get(k.checked_sub(1)?)?;
    if entry.run_length == 0 || id < entry.tile_id + entry.run_length {
        Some(entry)
    } else {
        None
    }
}

fn parse_header(b: &[u8; PMTILES_HEADER_BYTES]) -> Result<PmHeader, String> {
    if &b[0..7] != b"PMTiles" {
        return Err("not a PMTiles archive (no PMTiles magic)".into());
    }
    if b[7] != 3 {
        return Err(format!("PMTiles version {} (this reader knows 3)", b[7]));
    }
    let u = |k: usize| u64::from_le_bytes(b[k..k + 8].try_into().expect("8 bytes"));
    Ok(PmHeader {
        root: (u(8), u(16)),
        metadata: (u(24), u(32)),
        leaves: (u(40), u(48)),
        data: (u(56), u(64)),
        internal_compression: b[97],
        tile_compression: b[98],
        tile_type: b[99],
        zooms: (b[100], b[101]),
    })
}

fn parse_directory(bytes: &[u8]) -> Result<Vec<DirEntry>, String> {
    let mut at = 0usize;
    let mut next = || -> Result<u64, String> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = *bytes.get(at).ok_or("a varint runs past the directory's end")?;
            at += 1;
            value |= u64::from(byte & 0x7f) << shift;
            if byte & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a varint longer than 10 bytes".into())
    };
    let n = next()?;
    // Each entry takes at least four bytes.
    if n > bytes.len() as u64 {
        return Err(format!("{n} entries in {} bytes", bytes.len()));
    }
    let n = n as usize;
    let mut entries = vec![DirEntry { tile_id: 0, offset: 0, length: 0, run_length: 0 }; n];
    let mut id = 0u64;
    for e in entries.iter_mut() {
        id = id.checked_add(next()?).ok_or("tile ids overflow")?;
        e.tile_id = id;
    }
    for e in entries.iter_mut() {
        e.run_length = next()?;
    }
    for e in entries.iter_mut() {
        e.length = next()?;
    }
    for k in 0..n {
        let v = next()?;
        entries[k].offset = if v == 0 && k > 0 {
            entries[k - 1].offset.checked_add(entries[k - 1].length).ok_or("offsets overflow")?
        } else {
            v.checked_sub(1).ok_or("the first entry's offset is 0")?
        };
    }
    Ok(entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_ids_follow_the_pmtiles_numbering() {
        // Values of the PMTiles specification's examples.
        assert_eq!(tile_id(0, 0, 0), 0);
        assert_eq!(tile_id(1, 0, 0), 1);
        assert_eq!(tile_id(1, 0, 1), 2);
        assert_eq!(tile_id(1, 1, 1), 3);
        assert_eq!(tile_id(1, 1, 0), 4);
        assert_eq!(tile_id(2, 0, 0), 5);
        for z in 0..6u8 {
            for y in 0..1u32 << z {
                for x in 0..1u32 << z {
                    assert_eq!(tile_coord(tile_id(z, x, y)), (z, x, y));
                }
            }
        }
    }

    #[test]
    fn damaged_directories_are_errors() {
        assert!(parse_directory(&[]).is_err());
        assert!(parse_directory(&[200]).is_err());
        assert!(parse_directory(&[3, 1, 1]).is_err());
        assert_eq!(
            parse_directory(&[1, 5, 1, 9, 1]).unwrap(),
            vec![DirEntry { tile_id: 5, offset: 0, length: 9, run_length: 1 }]
        );
    }
}
