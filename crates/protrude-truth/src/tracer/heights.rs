//! What the exact walk reads: a grid of heightfield values, held whole ([`Heightfield`])
//! or read a tile at a time from a tileset's level 0 ([`TilesetHeights`]), so the truth
//! of an area larger than memory is still traced against its full resolution.

use protrude::region::height_value;
use protrude::tileset::{Archive, TilesetError};
use protrude::Heightfield;
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// A `width x height` grid of `0..=1` heightfield values, texel `(i, j)` with `j` from the
/// north edge, as a scene's heightfield.
pub trait Heights: Sync {
    /// Texels along x.
    fn width(&self) -> u32;
    /// Texels along y.
    fn height(&self) -> u32;
    /// The value of texel `(i, j)`, which lies inside the grid.
    fn value(&self, i: u32, j: u32) -> f32;
    /// The largest value (the volume's top).
    fn max_value(&self) -> f32;
}

impl Heights for Heightfield {
    fn width(&self) -> u32 {
        Heightfield::width(self)
    }

    fn height(&self) -> u32 {
        Heightfield::height(self)
    }

    #[inline]
    fn value(&self, i: u32, j: u32) -> f32 {
        self.values()[j as usize * Heightfield::width(self) as usize + i as usize]
    }

    fn max_value(&self) -> f32 {
        Heightfield::max_value(self)
    }
}

/// One decoded level-0 tile's heights, `side x side`.
type TileHeightsData = Arc<Vec<u16>>;

/// A source's id, so a thread's last tile is never taken from another source.
static NEXT_SOURCE: AtomicU64 = AtomicU64::new(1);

thread_local! {
    /// Per thread, the last tile read: `(source, tile x, tile y, heights)`. A ray walks
    /// cell after cell of the same tile, so most reads stop here, with no lock.
    static LAST: RefCell<Option<(u64, u32, u32, TileHeightsData)>> = const { RefCell::new(None) };
}

/// A tileset's level 0, read on demand through a cache of at most `capacity` decoded
/// tiles (least recently used out first), so tracing holds a bounded number of tiles
/// whatever the area. A tile that cannot be read counts as flat ground, and the first
/// such error is kept for [`TilesetHeights::take_error`]; a caller reports it after
/// tracing. Besides the cache, each thread keeps the last tile it read (one more per
/// thread).
pub struct TilesetHeights {
    archive: Archive,
    id: u64,
    capacity: usize,
    cache: Mutex<Cache>,
    error: Mutex<Option<TilesetError>>,
}

#[derive(Default)]
struct Cache {
    tiles: HashMap<(u32, u32), (TileHeightsData, u64)>,
    clock: u64,
    reads: u64,
}

impl TilesetHeights {
    /// Level 0 of `archive`, holding at most `capacity` (at least 1) decoded tiles.
    pub fn new(archive: Archive, capacity: usize) -> TilesetHeights {
        TilesetHeights {
            archive,
            id: NEXT_SOURCE.fetch_add(1, Ordering::Relaxed),
            capacity: capacity.max(1),
            cache: Mutex::new(Cache::default()),
            error: Mutex::new(None),
        }
    }

    /// The archive read.
    pub fn archive(&self) -> &Archive {
        &self.archive
    }

    /// The first tile that could not be read, if one could not (taken: a second call
    /// gives `None` unless another has failed since).
    pub fn take_error(&self) -> Option<TilesetError> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    /// Tiles decoded so far (each cache miss counts).
    pub fn reads(&self) -> u64 {
        self.cache.lock().unwrap_or_else(|e| e.into_inner()).reads
    }

    /// Tiles held now.
    pub fn held(&self) -> usize {
        self.cache.lock().unwrap_or_else(|e| e.into_inner()).tiles.len()
    }

    /// Tile `(x, y)` of level 0, from the cache or decoded now.
    fn tile(&self, x: u32, y: u32) -> TileHeightsData {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        cache.clock += 1;
        let clock = cache.clock;
        if let Some((data, used)) = cache.tiles.get_mut(&(x, y)) {
            *used = clock;
            return data.clone();
        }
        // Decoded under the lock: two threads never decode the same tile, and the cache
        // never holds more than its capacity.
        cache.reads += 1;
        let side = self.archive.meta().tile_side as usize;
        let data = match self.archive.tile(0, x, y) {
            Ok(Some(tile)) => Arc::new(tile.heights),
            Ok(None) => Arc::new(vec![0; side * side]),
            Err(e) => {
                self.error.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(e);
                Arc::new(vec![0; side * side])
            }
        };
        if cache.tiles.len() >= self.capacity {
            let oldest = cache.tiles.iter().min_by_key(|(_, (_, used))| *used).map(|(k, _)| *k);
            if let Some(k) = oldest {
                cache.tiles.remove(&k);
            }
        }
        cache.tiles.insert((x, y), (data.clone(), clock));
        data
    }
}

impl Heights for TilesetHeights {
    fn width(&self) -> u32 {
        self.archive.meta().width
    }

    fn height(&self) -> u32 {
        self.archive.meta().height
    }

    #[inline]
    fn value(&self, i: u32, j: u32) -> f32 {
        let side = self.archive.meta().tile_side;
        let (tx, ty) = (i / side, j / side);
        let k = (j % side) as usize * side as usize + (i % side) as usize;
        LAST.with(|last| {
            let mut last = last.borrow_mut();
            if let Some((id, x, y, data)) = last.as_ref() {
                if *id == self.id && *x == tx && *y == ty {
                    return height_value(data[k]);
                }
            }
            let data = self.tile(tx, ty);
            let v = height_value(data[k]);
            *last = Some((self.id, tx, ty, data));
            v
        })
    }

    fn max_value(&self) -> f32 {
        height_value(self.archive.meta().height_range[1])
    }
}
