//! The bookkeeping of a fixed-size tile cache: which tile holds which slot (a layer of
//! the GPU's array textures), handed out and reclaimed by least-recent use.
//!
//! The cache never holds more tiles than its slots, so the bytes a renderer keeps are
//! fixed by `--cache-mib` ([`slots_for`]) whatever the tileset's size. Pinned tiles (the
//! root levels, so every tile has a resident ancestor to be drawn from) are never
//! evicted; neither is a tile used in the current frame, so a frame never loses a tile it
//! is drawing. When every slot is pinned or in use, [`SlotCache::insert`] fails with
//! [`CacheFull`]: the cache is too small for the frame, which the caller reports naming
//! the option that sizes it.
//!
//! What a renderer does with this: each frame, [`SlotCache::begin_frame`]; for each
//! selected tile ([`super::lod::select`]) [`SlotCache::get`] its slot, or draw it from
//! [`SlotCache::resident_ancestor`] and queue it ([`load_order`]); as loaded tiles
//! arrive, [`SlotCache::insert`] them and upload into the slot returned.
//!
//! The web page's cache is this one's twin, `crates/protrude-web/web/stream.js`
//! (`SlotCache`, `loadOrder`): keep the two in sync.

use super::lod::{SelectedTile, TileKey};
use std::collections::HashMap;

/// Slots of `bytes_per_tile` that fit `cache_bytes` (at least 0).
pub fn slots_for(cache_bytes: u64, bytes_per_tile: u64) -> u32 {
    (cache_bytes / bytes_per_tile.max(1)).min(u32::MAX as u64) as u32
}

/// Every slot is pinned or used by the frame being drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the tile cache's {capacity} slots are all pinned or in use by this frame")]
pub struct CacheFull {
    /// The cache's slots.
    pub capacity: u32,
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    slot: u32,
    last_used: u64,
    pinned: bool,
}

/// Where a tile went, and which tile left to make room.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placed {
    /// Its slot.
    pub slot: u32,
    /// The tile evicted from that slot, if one was.
    pub evicted: Option<TileKey>,
}

/// The cache's slots and what holds them (see the module docs).
#[derive(Clone, Debug)]
pub struct SlotCache {
    capacity: u32,
    entries: HashMap<TileKey, Entry>,
    free: Vec<u32>,
    frame: u64,
}

impl SlotCache {
    /// An empty cache of `capacity` slots.
    pub fn new(capacity: u32) -> SlotCache {
        SlotCache { capacity, entries: HashMap::new(), free: (0..capacity).rev().collect(), frame: 1 }
    }

    /// Its slots.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Tiles held.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether it holds no tile.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Starts a frame: what the last one used may be evicted again.
    pub fn begin_frame(&mut self) {
        self.frame += 1;
    }

    /// Whether `key` is held.
    pub fn contains(&self, key: TileKey) -> bool {
        self.entries.contains_key(&key)
    }

    /// The slot of `key`, marking it used by this frame.
    pub fn get(&mut self, key: TileKey) -> Option<u32> {
        let frame = self.frame;
        self.entries.get_mut(&key).map(|e| {
            e.last_used = frame;
            e.slot
        })
    }

    /// The slot of `key`, if held, without marking it used.
    pub fn peek(&self, key: TileKey) -> Option<u32> {
        self.entries.get(&key).map(|e| e.slot)
    }

    /// The nearest of `key` and its ancestors that is held, with its slot, without
    /// marking it used (what a frame may fall back on but does not need to keep).
    pub fn peek_ancestor(&self, key: TileKey, levels: u8) -> Option<(TileKey, u32)> {
        let mut at = Some(key);
        while let Some(k) = at {
            if let Some(slot) = self.peek(k) {
                return Some((k, slot));
            }
            at = k.parent(levels);
        }
        None
    }

    /// The nearest of `key` and its ancestors that is held, with its slot, marking it
    /// used by this frame; `levels` is the tileset's.
    pub fn resident_ancestor(&mut self, key: TileKey, levels: u8) -> Option<(TileKey, u32)> {
        let mut at = Some(key);
        while let Some(k) = at {
            if let Some(slot) = self.get(k) {
                return Some((k, slot));
            }
            at = k.parent(levels);
        }
        None
    }

    /// Gives `key` a slot (its own, if it is held already), used by this frame and
    /// `pinned` if asked: a free slot, or the least recently used one that is neither
    /// pinned nor used by this frame (the lower key first among equals).
    pub fn insert(&mut self, key: TileKey, pinned: bool) -> Result<Placed, CacheFull> {
        let frame = self.frame;
        if let Some(e) = self.entries.get_mut(&key) {
            e.last_used = frame;
            e.pinned |= pinned;
            return Ok(Placed { slot: e.slot, evicted: None });
        }
        let (slot, evicted) = match self.free.pop() {
            Some(slot) => (slot, None),
            None => {
                let victim = self
                    .entries
                    .iter()
                    .filter(|(_, e)| !e.pinned && e.last_used < frame)
                    .min_by_key(|(k, e)| (e.last_used, **k))
                    .map(|(k, _)| *k)
                    .ok_or(CacheFull { capacity: self.capacity })?;
                let e = self.entries.remove(&victim).expect("the victim is held");
                (e.slot, Some(victim))
            }
        };
        self.entries.insert(key, Entry { slot, last_used: frame, pinned });
        Ok(Placed { slot, evicted })
    }

    /// Drops `key` (a tile that failed to load), freeing its slot.
    pub fn remove(&mut self, key: TileKey) -> Option<u32> {
        let e = self.entries.remove(&key)?;
        self.free.push(e.slot);
        Some(e.slot)
    }
}

/// The selected tiles that are not held, in the order to load them: nearest first (by
/// their boxes' least view depth), then coarser first, then by key, so the order is the
/// same however the selection was made.
pub fn load_order(selected: &[SelectedTile], cache: &SlotCache) -> Vec<TileKey> {
    let mut missing: Vec<&SelectedTile> = selected.iter().filter(|t| !cache.contains(t.key)).collect();
    missing.sort_by(|a, b| a.depth.total_cmp(&b.depth).then(b.key.level.cmp(&a.key.level)).then(a.key.cmp(&b.key)));
    missing.into_iter().map(|t| t.key).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Rng;

    fn key(level: u8, x: u32, y: u32) -> TileKey {
        TileKey { level, x, y }
    }

    #[test]
    fn the_least_recently_used_tile_makes_room_but_never_a_pinned_one_or_one_in_use() {
        let mut c = SlotCache::new(3);
        let root = key(2, 0, 0);
        assert_eq!(c.insert(root, true).unwrap().evicted, None);
        c.insert(key(1, 0, 0), false).unwrap();
        c.begin_frame();
        c.insert(key(1, 1, 0), false).unwrap();
        // Full: the one unused this frame and unpinned goes.
        c.begin_frame();
        c.get(key(1, 1, 0));
        let placed = c.insert(key(0, 0, 0), false).unwrap();
        assert_eq!(placed.evicted, Some(key(1, 0, 0)));
        assert!(c.contains(root) && !c.contains(key(1, 0, 0)));
        // Everything pinned or used by this frame: too small.
        assert_eq!(c.insert(key(0, 1, 0), false), Err(CacheFull { capacity: 3 }));
        assert_eq!(c.len(), 3);
        // Next frame the older unpinned tile goes first.
        c.begin_frame();
        c.get(key(0, 0, 0));
        assert_eq!(c.insert(key(0, 1, 0), false).unwrap().evicted, Some(key(1, 1, 0)));
    }

    #[test]
    fn a_missing_tile_is_drawn_from_its_nearest_resident_ancestor() {
        let mut c = SlotCache::new(4);
        let root = c.insert(key(3, 0, 0), true).unwrap().slot;
        let mid = c.insert(key(2, 1, 0), false).unwrap().slot;
        assert_eq!(c.resident_ancestor(key(0, 5, 2), 4), Some((key(2, 1, 0), mid)));
        assert_eq!(c.resident_ancestor(key(0, 1, 1), 4), Some((key(3, 0, 0), root)));
        assert_eq!(c.resident_ancestor(key(2, 1, 0), 4), Some((key(2, 1, 0), mid)));
        // A tile that failed is dropped; its slot is free again.
        assert_eq!(c.remove(key(2, 1, 0)), Some(mid));
        assert_eq!(c.resident_ancestor(key(0, 5, 2), 4), Some((key(3, 0, 0), root)));
        assert_eq!(c.insert(key(1, 2, 1), false).unwrap(), Placed { slot: mid, evicted: None });
    }

    #[test]
    fn random_use_never_exceeds_the_slots_and_keeps_slots_unique() {
        let mut rng = Rng::new(5);
        let mut c = SlotCache::new(16);
        for k in 0..4 {
            c.insert(key(3, k % 2, k / 2), true).unwrap();
        }
        for _ in 0..200 {
            c.begin_frame();
            for _ in 0..rng.int(1, 14) {
                let k = key(rng.int(0, 2) as u8, rng.int(0, 7) as u32, rng.int(0, 7) as u32);
                if c.get(k).is_none() {
                    let _ = c.insert(k, false);
                }
            }
            assert!(c.len() <= 16);
            let mut slots: Vec<u32> = c.entries.values().map(|e| e.slot).collect();
            slots.sort_unstable();
            slots.dedup();
            assert_eq!(slots.len(), c.len(), "each slot held once");
            assert!(slots.iter().all(|&s| s < 16));
            assert!((0..4).all(|k| c.contains(key(3, k % 2, k / 2))), "the pinned roots stay");
        }
    }

    #[test]
    fn the_nearest_missing_tiles_load_first() {
        let t = |level, x, depth| SelectedTile { key: key(level, x, 0), error_px: 1.0, depth };
        let selected = [t(0, 0, 50.0), t(1, 1, 10.0), t(0, 2, 10.0), t(0, 3, 5.0)];
        let mut c = SlotCache::new(4);
        c.insert(key(0, 3, 0), false).unwrap();
        assert_eq!(load_order(&selected, &c), [key(1, 1, 0), key(0, 2, 0), key(0, 0, 0)]);
        assert_eq!(slots_for(512 << 20, 3 << 20), 170);
        assert_eq!(slots_for(1, 0), 1);
    }
}
