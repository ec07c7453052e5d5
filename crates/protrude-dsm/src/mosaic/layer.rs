//! A layer of files on one grid, read a window at a time: the chunks a window needs are
//! decoded (each file's strips or tiles by index) and kept in a cache bounded in bytes,
//! shared by the threads asking for blocks; open files are kept in a small pool and
//! reopened on demand, so thousands of files never hold thousands of handles.
//!
//! Where files overlap, the later file's texels win where they hold data; where it has
//! none (nodata, a transparent pixel) an earlier file's show through.

use super::grid::Rect;
use crate::error::{Error, Result};
use crate::read::{open, Chunk, ChunkGrid};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};
use tiff::decoder::{Decoder, DecodingResult};

/// The most files a layer keeps open at a time.
pub const MAX_OPEN_FILES: usize = 32;

/// What a layer's texels are: elevations in metres or colours.
pub(crate) trait Texel: Copy + Send + Sync + 'static {
    /// What a file says about turning its chunks into texels.
    type Format: Send + Sync;
    /// A texel without data.
    const NONE: Self;
    /// Whether the texel holds data.
    fn is_data(&self) -> bool;
    /// The chunk's texels, row-major over its `width x height`.
    fn decode(format: &Self::Format, chunk: &Chunk) -> Vec<Self>;
}

/// One file of a layer.
pub(crate) struct Source<T: Texel> {
    /// The file.
    pub path: PathBuf,
    /// How its first plane is cut into chunks.
    pub grid: ChunkGrid,
    /// Where it lies on the layer's grid.
    pub rect: Rect,
    /// How its chunks become texels.
    pub format: T::Format,
    /// Its texels, for a source held whole in memory (an image that is not a TIFF),
    /// whose `grid` is then one chunk the size of the image.
    pub memory: Option<Arc<Vec<T>>>,
}

type TiffDecoder = Decoder<BufReader<File>>;

/// A chunk: its file's index in the layer and its own index in the file.
type ChunkKey = (u32, u32);

/// A decoded chunk and when it was last used.
type Cached<T> = (Arc<Vec<T>>, u64);

/// Decoded chunks, least recently used first out, within a budget of bytes.
struct Cache<T> {
    map: HashMap<ChunkKey, Cached<T>>,
    order: BTreeMap<u64, ChunkKey>,
    tick: u64,
    bytes: usize,
    budget: usize,
}

impl<T> Cache<T> {
    fn get(&mut self, key: ChunkKey) -> Option<Arc<Vec<T>>> {
        self.tick += 1;
        let tick = self.tick;
        let (data, used) = self.map.get_mut(&key)?;
        self.order.remove(used);
        *used = tick;
        self.order.insert(tick, key);
        Some(data.clone())
    }

    fn insert(&mut self, key: ChunkKey, data: Arc<Vec<T>>) {
        let size = data.len() * std::mem::size_of::<T>();
        if size > self.budget || self.map.contains_key(&key) {
            return;
        }
        while self.bytes + size > self.budget {
            let Some((_, old)) = self.order.pop_first() else { break };
            if let Some((d, _)) = self.map.remove(&old) {
                self.bytes -= d.len() * std::mem::size_of::<T>();
            }
        }
        self.tick += 1;
        self.order.insert(self.tick, key);
        self.map.insert(key, (data, self.tick));
        self.bytes += size;
    }
}

/// Which files cover which cells of the grid, for finding the files a window touches.
struct Index {
    cell: i64,
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl Index {
    fn new(rects: &[Rect]) -> Self {
        // Cells of about a typical file, and large enough that the largest file
        // covers at most 64 x 64 of them.
        let mut sides: Vec<i64> = rects.iter().map(|r| r.width().max(r.height())).collect();
        sides.sort_unstable();
        let median = sides.get(sides.len() / 2).copied().unwrap_or(256);
        let largest = sides.last().copied().unwrap_or(256);
        let cell = median.max((largest + 63) / 64).clamp(256, 1 << 20);
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (k, r) in rects.iter().enumerate() {
            for cy in r.y0.div_euclid(cell)..=(r.y1 - 1).div_euclid(cell) {
                for cx in r.x0.div_euclid(cell)..=(r.x1 - 1).div_euclid(cell) {
                    cells.entry((cx, cy)).or_default().push(k as u32);
                }
            }
        }
        Index { cell, cells }
    }

    /// The files whose cells `rect` touches, in list order.
    fn query(&self, rect: &Rect) -> Vec<usize> {
        let c = self.cell;
        let mut found = Vec::new();
        for cy in rect.y0.div_euclid(c)..=(rect.y1 - 1).div_euclid(c) {
            for cx in rect.x0.div_euclid(c)..=(rect.x1 - 1).div_euclid(c) {
                if let Some(list) = self.cells.get(&(cx, cy)) {
                    found.extend(list.iter().map(|&k| k as usize));
                }
            }
        }
        found.sort_unstable();
        found.dedup();
        found
    }
}

/// Files on one grid, read a window at a time (see the module docs).
pub(crate) struct Layer<T: Texel> {
    /// The files, in list order (later ones win where they overlap).
    pub sources: Vec<Source<T>>,
    index: Index,
    pool: Mutex<Vec<(usize, TiffDecoder)>>,
    cache: Mutex<Cache<T>>,
}

/// Locks a mutex, taking the data of one a panicking thread left behind (the cache
/// and the pool stay consistent between their statements).
fn lock<M>(m: &Mutex<M>) -> MutexGuard<'_, M> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl<T: Texel> Layer<T> {
    /// The layer of `sources`, caching up to `cache_bytes` of decoded chunks.
    pub fn new(sources: Vec<Source<T>>, cache_bytes: usize) -> Self {
        let rects: Vec<Rect> = sources.iter().map(|s| s.rect).collect();
        let cache = Cache { map: HashMap::new(), order: BTreeMap::new(), tick: 0, bytes: 0, budget: cache_bytes };
        Layer { index: Index::new(&rects), sources, pool: Mutex::new(Vec::new()), cache: Mutex::new(cache) }
    }

    /// Hands a decoder that `open` made back to the pool.
    pub fn keep_open(&self, source: usize, decoder: TiffDecoder) {
        let mut pool = lock(&self.pool);
        pool.push((source, decoder));
        if pool.len() > MAX_OPEN_FILES {
            pool.remove(0);
        }
    }

    /// Calls `f` with an open decoder of `source`, from the pool or opened anew.
    pub fn with_decoder<R>(&self, source: usize, f: impl FnOnce(&mut TiffDecoder) -> Result<R>) -> Result<R> {
        let taken = {
            let mut pool = lock(&self.pool);
            pool.iter().position(|(s, _)| *s == source).map(|p| pool.remove(p).1)
        };
        let mut decoder = match taken {
            Some(d) => d,
            None => {
                let src = &self.sources[source];
                let (mut d, _) = open(&src.path)?;
                if ChunkGrid::of(&mut d, &src.path)? != src.grid {
                    return Err(Error::Corrupt {
                        path: src.path.clone(),
                        reason: "its raster or chunks changed since the mosaic was opened".into(),
                    });
                }
                d
            }
        };
        let result = f(&mut decoder);
        if result.is_ok() {
            self.keep_open(source, decoder);
        }
        result
    }

    /// Chunk `index` of `source`, decoded (from the cache when it is there).
    fn chunk(&self, source: usize, index: u32) -> Result<Arc<Vec<T>>> {
        let src = &self.sources[source];
        if let Some(m) = &src.memory {
            return Ok(m.clone());
        }
        let key = (source as u32, index);
        if let Some(data) = lock(&self.cache).get(key) {
            return Ok(data);
        }
        let chunk =
            self.with_decoder(source, |d| src.grid.read(d, &src.path, index, DecodingResult::U8(Vec::new())))?;
        let data = Arc::new(T::decode(&src.format, &chunk));
        lock(&self.cache).insert(key, data.clone());
        Ok(data)
    }

    /// Calls `f` with every chunk of `source` in file order, decoded once and not
    /// cached, with its rectangle on the layer's grid.
    pub fn each_chunk(&self, source: usize, mut f: impl FnMut(Rect, &[T]) -> Result<()>) -> Result<()> {
        let src = &self.sources[source];
        if let Some(m) = &src.memory {
            return f(src.rect, m);
        }
        self.with_decoder(source, |d| {
            let mut data = DecodingResult::U8(Vec::new());
            for index in 0..src.grid.count() {
                let chunk = src.grid.read(d, &src.path, index, data)?;
                let texels = T::decode(&src.format, &chunk);
                let r = Rect::at(
                    src.rect.x0 + chunk.x0 as i64,
                    src.rect.y0 + chunk.y0 as i64,
                    chunk.width as i64,
                    chunk.height as i64,
                );
                f(r, &texels)?;
                data = chunk.data;
            }
            Ok(())
        })
    }

    /// Whether any file after `source` overlaps `rect`.
    pub fn later_overlap(&self, source: usize, rect: &Rect) -> bool {
        self.index.query(rect).into_iter().any(|k| k > source && self.sources[k].rect.intersect(rect).is_some())
    }

    /// Writes the texels of `rect` into `out` (row-major, `rect`-sized) from the files
    /// `keep` accepts, in list order, each file's data over what is there; texels no
    /// such file holds are left as they are.
    pub fn window(&self, rect: &Rect, keep: impl Fn(usize) -> bool, out: &mut [T]) -> Result<()> {
        let stride = rect.width() as usize;
        for k in self.index.query(rect) {
            if !keep(k) {
                continue;
            }
            let src = &self.sources[k];
            let Some(part) = src.rect.intersect(rect) else { continue };
            let g = &src.grid;
            let (cw, ch) = (g.chunk_width as i64, g.chunk_height as i64);
            // The part in the file's own texels, and the chunks it touches.
            let (fx0, fy0) = (part.x0 - src.rect.x0, part.y0 - src.rect.y0);
            let (fx1, fy1) = (part.x1 - src.rect.x0, part.y1 - src.rect.y0);
            let (across, down) = (g.across as i64, g.down as i64);
            for cy in fy0 / ch..=((fy1 - 1) / ch).min(down - 1) {
                for cx in fx0 / cw..=((fx1 - 1) / cw).min(across - 1) {
                    let data = self.chunk(k, (cy * across + cx) as u32)?;
                    // The chunk's texels (edge chunks are cut to the raster).
                    let (x0, y0) = (cx * cw, cy * ch);
                    let w = cw.min(src.rect.width() - x0);
                    let h = ch.min(src.rect.height() - y0);
                    if data.len() < (w * h) as usize {
                        return Err(Error::Corrupt {
                            path: src.path.clone(),
                            reason: format!("chunk {} decoded to fewer texels than its size", cy * across + cx),
                        });
                    }
                    let (ix0, ix1) = (fx0.max(x0), fx1.min(x0 + w));
                    for fy in fy0.max(y0)..fy1.min(y0 + h) {
                        let row = &data[((fy - y0) * w) as usize..((fy - y0 + 1) * w) as usize];
                        let oy = (src.rect.y0 + fy - rect.y0) as usize * stride;
                        for fx in ix0..ix1 {
                            let v = row[(fx - x0) as usize];
                            if v.is_data() {
                                out[oy + (src.rect.x0 + fx - rect.x0) as usize] = v;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// The core's error for a failure to read a block from `path`'s layer.
pub(crate) fn block_error(e: Error) -> protrude::Error {
    use protrude::import::Error as ImportError;
    let (path, reason): (&Path, String) = match &e {
        Error::Import(ImportError::Io { path, error }) => {
            return protrude::Error::Io {
                path: path.clone(),
                source: std::io::Error::new(error.kind(), error.to_string()),
            }
        }
        Error::Import(ImportError::Truncated { path, reason }) => (path, format!("it is truncated: {reason}")),
        Error::NotTiff { path, reason }
        | Error::Corrupt { path, reason }
        | Error::Unsupported { path, reason }
        | Error::TooLarge { path, reason }
        | Error::Georeference { path, reason }
        | Error::Ortho { path, reason }
        | Error::Mosaic { path, reason } => (path, reason.clone()),
        other => (Path::new("mosaic"), other.to_string()),
    };
    protrude::Error::Decode { path: path.to_owned(), what: "GeoTIFF of the mosaic", reason }
}
