//! What the exact image reads: a grid of heightfield values ([`Heights`]: the walk), and
//! besides it the colour texture, the facade map and the models ([`Surface`]: the
//! colouring); held whole (a [`Scene`]) or read a tile at a time from a tileset's level 0
//! ([`TilesetSurface`]), so the truth of an area larger than memory is still traced
//! against its full resolution.

use protrude::region::height_value;
use protrude::tileset::{Archive, TilesetError};
use protrude::{BaseQuad, Heightfield, Model, Scene};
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

/// A heightfield's surface as the exact image colours it: the volume's place, its colour
/// texture and facade map texel by texel, and the models standing on it.
pub trait Surface: Heights {
    /// The base quad.
    fn base(&self) -> BaseQuad;
    /// World height of a value of 1.
    fn height_scale(&self) -> f32;
    /// The colour texture's size in texels.
    fn colour_size(&self) -> (u32, u32);
    /// Colour texel `(i, j)`, which lies inside the texture.
    fn colour_texel(&self, i: u32, j: u32) -> [u8; 4];
    /// Facade map texel `(i, j)` (heightmap-sized, inside it), where there is a map.
    fn facade_texel(&self, i: u32, j: u32) -> Option<[u8; 4]>;
    /// The models standing in the scene.
    fn models(&self) -> &[Model];
}

impl Heights for Scene {
    fn width(&self) -> u32 {
        self.heightfield.width()
    }

    fn height(&self) -> u32 {
        self.heightfield.height()
    }

    #[inline]
    fn value(&self, i: u32, j: u32) -> f32 {
        Heights::value(&self.heightfield, i, j)
    }

    fn max_value(&self) -> f32 {
        self.heightfield.max_value()
    }
}

impl Surface for Scene {
    fn base(&self) -> BaseQuad {
        self.base
    }

    fn height_scale(&self) -> f32 {
        Scene::height_scale(self)
    }

    fn colour_size(&self) -> (u32, u32) {
        (self.texture.width(), self.texture.height())
    }

    fn colour_texel(&self, i: u32, j: u32) -> [u8; 4] {
        self.texture.texels()[j as usize * self.texture.width() as usize + i as usize]
    }

    fn facade_texel(&self, i: u32, j: u32) -> Option<[u8; 4]> {
        self.facade_map.as_ref().map(|m| m.texels()[j as usize * m.width() as usize + i as usize])
    }

    fn models(&self) -> &[Model] {
        Scene::models(self)
    }
}

/// One decoded level-0 tile: its heights (`side x side`), colour (`side·r` a side) and
/// facade map, as stored.
struct Level0Tile {
    heights: Vec<u16>,
    colour: Vec<[u8; 3]>,
    facade: Option<Vec<[u8; 4]>>,
}

type CachedTile = Arc<Level0Tile>;

/// A source's id, so a thread's last tile is never taken from another source.
static NEXT_SOURCE: AtomicU64 = AtomicU64::new(1);

thread_local! {
    /// Per thread, the last tile read: `(source, tile x, tile y, tile)`. A ray walks
    /// cell after cell of the same tile, so most reads stop here, with no lock.
    static LAST: RefCell<Option<(u64, u32, u32, CachedTile)>> = const { RefCell::new(None) };
}

/// A tileset's level 0, read on demand through a cache of at most `capacity` decoded
/// tiles (least recently used out first), so tracing holds a bounded number of tiles
/// whatever the area. A tile that cannot be read counts as flat ground, and the first
/// such error is kept for [`TilesetSurface::take_error`]; a caller reports it after
/// tracing. Besides the cache, each thread keeps the last tile it read (one more per
/// thread).
pub struct TilesetSurface {
    archive: Archive,
    base: BaseQuad,
    id: u64,
    capacity: usize,
    cache: Mutex<Cache>,
    error: Mutex<Option<TilesetError>>,
}

#[derive(Default)]
struct Cache {
    tiles: HashMap<(u32, u32), (CachedTile, u64)>,
    clock: u64,
    reads: u64,
}

impl TilesetSurface {
    /// Level 0 of `archive`, holding at most `capacity` (at least 1) decoded tiles; fails
    /// only on metadata whose base quad is not one.
    pub fn new(archive: Archive, capacity: usize) -> protrude::Result<TilesetSurface> {
        let base = archive.meta().base()?;
        Ok(TilesetSurface {
            archive,
            base,
            id: NEXT_SOURCE.fetch_add(1, Ordering::Relaxed),
            capacity: capacity.max(1),
            cache: Mutex::new(Cache::default()),
            error: Mutex::new(None),
        })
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
    fn tile(&self, x: u32, y: u32) -> CachedTile {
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
        let meta = self.archive.meta();
        let side = meta.tile_side as usize;
        let r = meta.colour_ratio as usize;
        let blank = || Level0Tile {
            heights: vec![0; side * side],
            colour: vec![[0; 3]; side * side * r * r],
            facade: meta.has_facade.then(|| vec![protrude::facade::NO_FACADE; side * side]),
        };
        let data = Arc::new(match self.archive.tile(0, x, y) {
            Ok(Some(tile)) => Level0Tile { heights: tile.heights, colour: tile.colour, facade: tile.facade },
            Ok(None) => blank(),
            Err(e) => {
                self.error.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(e);
                blank()
            }
        });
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

impl TilesetSurface {
    /// `f` of level-0 tile `(x, y)`: this thread's last tile, or the cache's.
    #[inline]
    fn with_tile<T>(&self, x: u32, y: u32, f: impl FnOnce(&Level0Tile) -> T) -> T {
        LAST.with(|last| {
            let mut last = last.borrow_mut();
            if let Some((id, lx, ly, data)) = last.as_ref() {
                if *id == self.id && *lx == x && *ly == y {
                    return f(data);
                }
            }
            let data = self.tile(x, y);
            let out = f(&data);
            *last = Some((self.id, x, y, data));
            out
        })
    }
}

impl Surface for TilesetSurface {
    fn base(&self) -> BaseQuad {
        self.base
    }

    fn height_scale(&self) -> f32 {
        self.archive.meta().height_scale
    }

    fn colour_size(&self) -> (u32, u32) {
        let m = self.archive.meta();
        (m.width * m.colour_ratio, m.height * m.colour_ratio)
    }

    fn colour_texel(&self, i: u32, j: u32) -> [u8; 4] {
        let m = self.archive.meta();
        let cs = m.tile_side * m.colour_ratio;
        let k = (j % cs) as usize * cs as usize + (i % cs) as usize;
        let c = self.with_tile(i / cs, j / cs, |t| t.colour[k]);
        [c[0], c[1], c[2], 255]
    }

    fn facade_texel(&self, i: u32, j: u32) -> Option<[u8; 4]> {
        let side = self.archive.meta().tile_side;
        let k = (j % side) as usize * side as usize + (i % side) as usize;
        self.with_tile(i / side, j / side, |t| t.facade.as_ref().map(|f| f[k]))
    }

    fn models(&self) -> &[Model] {
        &[]
    }
}

impl Heights for TilesetSurface {
    fn width(&self) -> u32 {
        self.archive.meta().width
    }

    fn height(&self) -> u32 {
        self.archive.meta().height
    }

    #[inline]
    fn value(&self, i: u32, j: u32) -> f32 {
        let side = self.archive.meta().tile_side;
        let k = (j % side) as usize * side as usize + (i % side) as usize;
        self.with_tile(i / side, j / side, |t| height_value(t.heights[k]))
    }

    fn max_value(&self) -> f32 {
        height_value(self.archive.meta().height_range[1])
    }
}
