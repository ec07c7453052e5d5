//! Writing an archive: tiles are spooled to a file beside the output as they are made,
//! in whatever order the threads finish them; at the end they are written in tile-id
//! order into a staged `.partial` archive, renamed into place only when complete.
//!
//! So the memory a build holds for its output is one small index entry per tile, and a
//! half-written archive never sits where the finished one belongs.

use crate::TilesError;
use pmtiles::{PmTilesWriter, TileCoord, TileType};
use protrude::tileset::{tile_coord, Archive, TilesetMeta};
use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where a tile's bytes are, until the archive is written.
pub(crate) enum Stored {
    /// In the spool, at this offset and length.
    Spool(u64, u32),
    /// In part `k` of a merge, at this data-section offset and length.
    Part(usize, u64, u64),
}

struct Spool {
    file: BufWriter<File>,
    len: u64,
    index: Vec<(u64, Stored)>,
}

/// An archive being made (see the module's docs).
pub(crate) struct Output {
    target: PathBuf,
    partial: PathBuf,
    spool_path: PathBuf,
    spool: Mutex<Spool>,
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
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let partial = dir.join(format!(".{name}.partial"));
        let spool_path = dir.join(format!(".{name}.spool"));
        let file = File::create(&spool_path).map_err(|source| TilesError::Io { path: spool_path.clone(), source })?;
        Ok(Output {
            target: target.to_owned(),
            partial,
            spool_path,
            spool: Mutex::new(Spool { file: BufWriter::new(file), len: 0, index: Vec::new() }),
        })
    }

    /// Spools one tile's bytes under its tile id.
    pub fn push(&self, id: u64, bytes: &[u8]) -> Result<(), TilesError> {
        let mut spool = self.spool.lock().expect("spool");
        spool.file.write_all(bytes).map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
        let at = spool.len;
        spool.len += bytes.len() as u64;
        spool.index.push((id, Stored::Spool(at, bytes.len() as u32)));
        Ok(())
    }

    /// Records a tile that a merge copies from a part as it is.
    pub fn push_part(&self, id: u64, part: usize, offset: u64, length: u64) {
        self.spool.lock().expect("spool").index.push((id, Stored::Part(part, offset, length)));
    }

    /// Writes the archive in tile-id order and renames it into place; returns its bytes.
    pub fn finish(self, meta: &TilesetMeta, parts: &[Archive]) -> Result<u64, TilesError> {
        let result = self.write(meta, parts);
        let _ = std::fs::remove_file(&self.spool_path);
        if result.is_err() {
            let _ = std::fs::remove_file(&self.partial);
        }
        result
    }

    fn write(&self, meta: &TilesetMeta, parts: &[Archive]) -> Result<u64, TilesError> {
        let mut spool = self.spool.lock().expect("spool");
        spool.file.flush().map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
        let mut index = std::mem::take(&mut spool.index);
        index.sort_by_key(|(id, _)| *id);
        if index.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(TilesError::Invalid("two tiles with one tile id (overlapping parts?)".into()));
        }
        let mut reader = File::open(&self.spool_path).map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
        let json = serde_json::to_string(meta).expect("metadata serialises");
        let pm_fail = |e: pmtiles::PmtError| TilesError::Pmtiles { path: self.target.clone(), reason: e.to_string() };
        let mut writer = PmTilesWriter::new(TileType::Unknown).min_zoom(0).max_zoom(meta.levels - 1).metadata(json);
        if let Some(geo) = meta.geo_origin() {
            let (lat0, lon0) = geo.lat_lon(glam::Vec2::from_array(meta.base_min));
            let (lat1, lon1) = geo.lat_lon(glam::Vec2::from_array(meta.base_max));
            let (clat, clon) = geo.lat_lon((glam::Vec2::from_array(meta.base_min) + glam::Vec2::from_array(meta.base_max)) / 2.0);
            writer = writer.bounds(lon0, lat0, lon1, lat1).center(clon, clat).center_zoom(0);
        }
        let file = File::create(&self.partial).map_err(|source| TilesError::Io { path: self.partial.clone(), source })?;
        let mut out = writer.create(file).map_err(pm_fail)?;
        let mut buf = Vec::new();
        for (id, stored) in &index {
            buf.clear();
            match *stored {
                Stored::Spool(at, len) => {
                    buf.resize(len as usize, 0);
                    reader
                        .seek(SeekFrom::Start(at))
                        .and_then(|_| reader.read_exact(&mut buf))
                        .map_err(|source| TilesError::Io { path: self.spool_path.clone(), source })?;
                }
                Stored::Part(k, offset, length) => {
                    let entry = protrude::tileset::archive::DirEntry { tile_id: *id, offset, length, run_length: 1 };
                    buf = parts[k].entry_bytes(&entry)?;
                }
            }
            let (z, x, y) = tile_coord(*id);
            out.add_tile(TileCoord::new(z, x, y).map_err(pm_fail)?, &buf).map_err(pm_fail)?;
        }
        out.finalize().map_err(pm_fail)?;
        std::fs::rename(&self.partial, &self.target).map_err(|source| TilesError::Io { path: self.target.clone(), source })?;
        Ok(std::fs::metadata(&self.target).map(|m| m.len()).unwrap_or(0))
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // After `finish` both are gone already; after an error they must not stay.
        let _ = std::fs::remove_file(&self.spool_path);
        let _ = std::fs::remove_file(&self.partial);
    }
}
