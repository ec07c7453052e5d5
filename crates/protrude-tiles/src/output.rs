//! Writing an archive without holding it, and without needing its size twice on disk.
//!
//! Tiles are stored in the archive's data section in one fixed order, the quadtree's
//! **post-order** (a tile after the four subtrees under it, children top-left,
//! top-right, bottom-left, bottom-right); the directories are sorted by tile id as
//! PMTiles asks. The order depends on nothing but the area, so the same input gives the
//! same bytes however many threads or shards built it.
//!
//! While a build runs, each subtree of the segment level (`build::segment_level`)
//! is built by one thread, in post-order, into a **segment** file of its own beside the
//! output; the few tiles above the segments (and, in a merge, the re-encoded block
//! tiles) go to a shared spool. At the end the tiles are written, in post-order, into a
//! staged `.partial` archive renamed into place when complete; each segment is deleted
//! as soon as it has been copied, so the disk holds the archive and one segment at most
//! beyond it, and the memory one small index entry per tile.

use crate::TilesError;
use pmtiles::{PmTilesWriter, TileCoord, TileType};
use protrude::tileset::archive::DirEntry;
use protrude::tileset::{tile_coord, tile_id, Archive, TilesetMeta};
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Where a tile's bytes are, until the archive is written.
enum Stored {
    /// In the shared spool, at this offset and length.
    Spool(u64, u32),
    /// In part `k` of a merge, at this data-section offset and length.
    Part(usize, u64, u64),
}

/// A subtree's tiles in post-order, in a file of their own (see the module's docs).
/// One that is dropped without being closed ([`Output::close`]: an error or an
/// interruption stopped its subtree) removes its file.
pub(crate) struct Segment {
    /// `None` once closed.
    file: Option<BufWriter<File>>,
    path: PathBuf,
    tiles: Vec<(u64, u32)>,
}

impl Segment {
    /// Appends one tile; tiles must come in post-order.
    pub fn push(&mut self, id: u64, bytes: &[u8]) -> Result<(), TilesError> {
        let file = self.file.as_mut().expect("a segment is written only while open");
        file.write_all(bytes).map_err(|source| TilesError::Io { path: self.path.clone(), source })?;
        self.tiles.push((id, bytes.len() as u32));
        Ok(())
    }
}

impl Drop for Segment {
    fn drop(&mut self) {
        if let Some(file) = self.file.take() {
            drop(file);
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// A closed segment: its file and its tiles (id, bytes) in order.
type SegmentFile = (PathBuf, Vec<(u64, u32)>);

/// Where the walk hands each tile: to the archive's writer.
type AddTile<'a> = dyn FnMut(u64, &[u8]) -> Result<(), TilesError> + 'a;

struct Spool {
    file: BufWriter<File>,
    len: u64,
}

/// An archive being made (see the module's docs).
pub(crate) struct Output {
    target: PathBuf,
    partial: PathBuf,
    spool_path: PathBuf,
    /// The folder and the prefix of the hidden working files.
    work: (PathBuf, String),
    spool: Mutex<Spool>,
    index: Mutex<HashMap<u64, Stored>>,
    /// Closed segments by the tile id of their root: the file and its tiles in order.
    segments: Mutex<HashMap<u64, SegmentFile>>,
    /// The number of the next working file.
    next_file: AtomicU64,
}

impl Output {
    /// Starts an archive at `target`; an existing file there is refused unless `force`.
    pub fn create(target: &Path, force: bool) -> Result<Output, TilesError> {
        if target.exists() && !force {
            return Err(TilesError::Exists { path: target.to_owned() });
        }
        if target.is_dir() {
            return Err(TilesError::Invalid(format!("{} is a folder, not an archive's path", target.display())));
        }
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_owned();
        let partial = dir.join(format!(".{name}.partial"));
        let spool_path = dir.join(format!(".{name}.spool"));
        let file = File::create(&spool_path).map_err(|source| TilesError::Io { path: spool_path.clone(), source })?;
        Ok(Output {
            target: target.to_owned(),
            partial,
            spool_path,
            work: (dir, format!(".{name}")),
            spool: Mutex::new(Spool { file: BufWriter::new(file), len: 0 }),
            index: Mutex::new(HashMap::new()),
            segments: Mutex::new(HashMap::new()),
            next_file: AtomicU64::new(0),
        })
    }

    /// Spools one tile's bytes under its tile id.
    pub fn push(&self, id: u64, bytes: &[u8]) -> Result<(), TilesError> {
        let mut spool = self.spool.lock().expect("spool");
        spool.file.write_all(bytes).map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
        let at = spool.len;
        spool.len += bytes.len() as u64;
        drop(spool);
        self.index.lock().expect("index").insert(id, Stored::Spool(at, bytes.len() as u32));
        Ok(())
    }

    /// Records a tile that a merge copies from a part as it is.
    pub fn push_part(&self, id: u64, part: usize, offset: u64, length: u64) {
        self.index.lock().expect("index").insert(id, Stored::Part(part, offset, length));
    }

    /// A new hidden working file beside the output, `.<name>.<kind>-<k>`.
    pub fn work_file(&self, kind: &str) -> PathBuf {
        let k = self.next_file.fetch_add(1, Ordering::Relaxed);
        self.work.0.join(format!("{}.{kind}-{k}", self.work.1))
    }

    /// Opens a segment for the subtree under tile id `root`.
    pub fn segment(&self) -> Result<Segment, TilesError> {
        let path = self.work_file("segment");
        let file = File::create(&path).map_err(|source| TilesError::Io { path: path.clone(), source })?;
        Ok(Segment { file: Some(BufWriter::new(file)), path, tiles: Vec::new() })
    }

    /// Closes a segment: its tiles are the subtree under tile id `root`, in post-order.
    pub fn close(&self, root: u64, mut segment: Segment) -> Result<(), TilesError> {
        let file = segment.file.take().expect("a segment is closed once");
        let (path, tiles) = (segment.path.clone(), std::mem::take(&mut segment.tiles));
        if let Err(e) = file.into_inner() {
            let _ = std::fs::remove_file(&path);
            return Err(TilesError::Io { path, source: e.into_error() });
        }
        self.segments.lock().expect("segments").insert(root, (path, tiles));
        Ok(())
    }

    /// Writes the archive in post-order and renames it into place; returns its bytes.
    pub fn finish(self, meta: &TilesetMeta, parts: &[Archive]) -> Result<u64, TilesError> {
        self.write(meta, parts)?;
        std::fs::rename(&self.partial, &self.target)
            .map_err(|source| TilesError::Io { path: self.target.clone(), source })?;
        Ok(std::fs::metadata(&self.target).map(|m| m.len()).unwrap_or(0))
    }

    fn write(&self, meta: &TilesetMeta, parts: &[Archive]) -> Result<(), TilesError> {
        let mut spool = self.spool.lock().expect("spool");
        spool.file.flush().map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
        drop(spool);
        let json = serde_json::to_string(meta).expect("metadata serialises");
        let pm_fail = |e: pmtiles::PmtError| TilesError::Pmtiles { path: self.target.clone(), reason: e.to_string() };
        let mut writer = PmTilesWriter::new(TileType::Unknown).min_zoom(0).max_zoom(meta.levels - 1).metadata(json);
        if let Some(geo) = meta.geo_origin() {
            let (min, max) = (glam::Vec2::from_array(meta.base_min), glam::Vec2::from_array(meta.base_max));
            let ((lat0, lon0), (lat1, lon1)) = (geo.lat_lon(min), geo.lat_lon(max));
            let (clat, clon) = geo.lat_lon((min + max) / 2.0);
            writer = writer.bounds(lon0, lat0, lon1, lat1).center(clon, clat).center_zoom(0);
        }
        let file =
            File::create(&self.partial).map_err(|source| TilesError::Io { path: self.partial.clone(), source })?;
        let mut out = writer.create(file).map_err(pm_fail)?;
        let mut add = |id: u64, bytes: &[u8]| -> Result<(), TilesError> {
            let (z, x, y) = tile_coord(id);
            out.add_tile(TileCoord::new(z, x, y).map_err(pm_fail)?, bytes).map_err(pm_fail)
        };
        let mut writing = Writing {
            output: self,
            meta,
            parts,
            spool: File::open(&self.spool_path)
                .map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?,
            index: std::mem::take(&mut *self.index.lock().expect("index")),
            segments: std::mem::take(&mut *self.segments.lock().expect("segments")),
        };
        if meta.levels > 0 && !(writing.index.is_empty() && writing.segments.is_empty()) {
            writing.visit(meta.levels - 1, 0, 0, &mut add)?;
        }
        if !writing.index.is_empty() || !writing.segments.is_empty() {
            return Err(TilesError::Invalid(format!(
                "{} tiles lie outside the area's quadtree (overlapping or foreign parts?)",
                writing.index.len() + writing.segments.len()
            )));
        }
        out.finalize().map_err(pm_fail)
    }
}

/// The post-order walk that writes the archive.
struct Writing<'a> {
    output: &'a Output,
    meta: &'a TilesetMeta,
    parts: &'a [Archive],
    spool: File,
    index: HashMap<u64, Stored>,
    segments: HashMap<u64, SegmentFile>,
}

impl Writing<'_> {
    fn visit(&mut self, level: u8, x: u32, y: u32, add: &mut AddTile) -> Result<(), TilesError> {
        let id = tile_id(self.meta.zoom(level), x, y);
        if let Some((path, tiles)) = self.segments.remove(&id) {
            let mut file =
                BufReader::new(File::open(&path).map_err(|source| TilesError::Io { path: path.clone(), source })?);
            let mut buf = Vec::new();
            for (tile, len) in tiles {
                buf.resize(len as usize, 0);
                file.read_exact(&mut buf).map_err(|source| TilesError::Io { path: path.clone(), source })?;
                add(tile, &buf)?;
            }
            let _ = std::fs::remove_file(&path);
            return Ok(());
        }
        if level > 0 {
            for (cx, cy) in crate::quadtree::children(x, y) {
                if self.meta.has_tile(level - 1, cx, cy) {
                    self.visit(level - 1, cx, cy, add)?;
                }
            }
        }
        let bytes = match self.index.remove(&id) {
            None => return Ok(()), // a shard's part holds only some subtrees
            Some(Stored::Spool(at, len)) => {
                let mut buf = vec![0u8; len as usize];
                self.spool
                    .seek(SeekFrom::Start(at))
                    .and_then(|_| self.spool.read_exact(&mut buf))
                    .map_err(|source| TilesError::Io { path: self.output.spool_path.clone(), source })?;
                buf
            }
            Some(Stored::Part(k, offset, length)) => {
                self.parts[k].entry_bytes(&DirEntry { tile_id: id, offset, length, run_length: 1 })?
            }
        };
        add(id, &bytes)?;
        Ok(())
    }
}

impl Drop for Writing<'_> {
    fn drop(&mut self) {
        // Segments not copied when an error stopped the walk.
        for (path, _) in self.segments.values() {
            let _ = std::fs::remove_file(path);
        }
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // After `finish` the partial archive is renamed already; after an error nothing
        // of the work may stay.
        let _ = std::fs::remove_file(&self.spool_path);
        let _ = std::fs::remove_file(&self.partial);
        for (path, _) in
            self.segments.lock().map(|mut s| s.drain().map(|(_, v)| v).collect::<Vec<_>>()).unwrap_or_default()
        {
            let _ = std::fs::remove_file(path);
        }
    }
}
