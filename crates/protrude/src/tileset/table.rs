//! The tile table: for every level-0 tile of a tileset, which cache slot and which level
//! a frame draws it from. It is what a streaming walk reads (one small 2D texture of
//! `u32`s, a texel per level-0 tile): the ray's top-level DDA crosses level-0 tile cells
//! as the one-scene walk crosses its tiles, and in each cell the table says which array
//! layer holds the heights there and at what resolution, so tiles of different levels
//! meet with no crack (every level-0 cell is drawn once, from exactly one tile).
//!
//! ## An entry
//! - `0` ([`TableEntry::EMPTY`]): nothing drawn there (its tile is outside the frustum,
//!   so no ray of the frame reaches it);
//! - else bit 31 set, the level in bits 24-28, the slot in bits 0-23. The cell's place
//!   inside a coarser tile needs no bits: cell `(cx, cy)` of a level-`L` tile is at
//!   `(cx mod 2^L, cy mod 2^L)` of its `2^L x 2^L` cells.
//!
//! The web page builds the same table in `crates/protrude-web/web/stream.js`
//! (`tileTable`): keep the two in sync.

use super::cache::SlotCache;
use super::lod::{Selection, TileKey};
use super::meta::TilesetMeta;

/// One cell of a [`TileTable`] (see the module docs for its bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TableEntry(pub u32);

impl TableEntry {
    /// Nothing drawn in the cell.
    pub const EMPTY: TableEntry = TableEntry(0);
    /// The largest slot an entry holds.
    pub const MAX_SLOT: u32 = (1 << 24) - 1;

    /// The cell drawn from `slot`, which holds a tile of `level`.
    pub fn new(slot: u32, level: u8) -> TableEntry {
        debug_assert!(slot <= Self::MAX_SLOT && level < 32);
        TableEntry(1 << 31 | u32::from(level & 31) << 24 | (slot & Self::MAX_SLOT))
    }

    /// The slot and level, unless the cell is empty.
    pub fn get(self) -> Option<(u32, u8)> {
        (self.0 >> 31 == 1).then_some((self.0 & Self::MAX_SLOT, ((self.0 >> 24) & 31) as u8))
    }
}

/// The table of one frame: a cell per level-0 tile, row-major, row 0 north.
#[derive(Clone, Debug, PartialEq)]
pub struct TileTable {
    /// Level-0 tiles across.
    pub width: u32,
    /// Level-0 tiles down.
    pub height: u32,
    /// The cells.
    pub entries: Vec<TableEntry>,
    /// Selected tiles drawn from an ancestor because they are not resident yet.
    pub from_ancestor: u32,
}

impl TileTable {
    /// The table of `selection`: each selected tile's cells point at its slot in `cache`
    /// (marked used), or, where it is not resident, at its nearest resident ancestor's
    /// (the cell then shows that coarser level until the tile arrives). A selected tile
    /// with no resident ancestor at all leaves its cells empty (a cache that pins the
    /// root levels never does).
    pub fn build(meta: &TilesetMeta, selection: &Selection, cache: &mut SlotCache) -> TileTable {
        let (width, height) = meta.level_tiles(0);
        let mut table = TileTable {
            width,
            height,
            entries: vec![TableEntry::EMPTY; width as usize * height as usize],
            from_ancestor: 0,
        };
        for t in &selection.tiles {
            let Some((drawn, slot)) = cache.resident_ancestor(t.key, meta.levels) else { continue };
            table.from_ancestor += u32::from(drawn != t.key);
            let entry = TableEntry::new(slot, drawn.level);
            // The level-0 cells under the selected tile (not under the ancestor drawn:
            // the ancestor's other cells belong to other selected tiles).
            let span = 1u32 << t.key.level;
            let (x0, y0) = (t.key.x * span, t.key.y * span);
            for cy in y0..(y0 + span).min(height) {
                for cx in x0..(x0 + span).min(width) {
                    table.entries[(cy * width + cx) as usize] = entry;
                }
            }
        }
        table
    }

    /// Fills every empty cell (a tile outside the frustum, or one no resident ancestor
    /// covered) with its nearest resident ancestor in `cache`, without marking it used:
    /// no ray of the frame's own reaches those cells, but a shadow ray toward the sun
    /// may, and should meet the coarse buildings there rather than nothing. Call it after
    /// the frame's last insert into the cache, so no slot it names is reused before the
    /// frame is drawn. Cells no resident tile covers stay empty (a cache that pins the
    /// root never leaves one).
    pub fn fill_empty(&mut self, meta: &TilesetMeta, cache: &SlotCache) {
        for cy in 0..self.height {
            for cx in 0..self.width {
                let i = (cy * self.width + cx) as usize;
                if self.entries[i] != TableEntry::EMPTY {
                    continue;
                }
                let key = TileKey { level: 0, x: cx, y: cy };
                if let Some((drawn, slot)) = cache.peek_ancestor(key, meta.levels) {
                    self.entries[i] = TableEntry::new(slot, drawn.level);
                }
            }
        }
    }

    /// The words of the table as the GPU reads them, row-major.
    pub fn words(&self) -> Vec<u32> {
        self.entries.iter().map(|e| e.0).collect()
    }

    /// The entry of level-0 tile `(cx, cy)`.
    pub fn at(&self, cx: u32, cy: u32) -> TableEntry {
        self.entries[(cy * self.width + cx) as usize]
    }

    /// The level-0 tile cell under which `key` lies, at the cell's top-left.
    pub fn first_cell(key: TileKey) -> (u32, u32) {
        (key.x << key.level, key.y << key.level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tileset::lod::{SelectedTile, TileKey};

    fn meta(side: u32) -> TilesetMeta {
        crate::tileset::lod::tests::meta(side, 0.0)
    }

    fn selected(keys: &[TileKey]) -> Selection {
        Selection {
            tiles: keys.iter().map(|&key| SelectedTile { key, error_px: 1.0, depth: 1.0 }).collect(),
            per_level: vec![],
        }
    }

    #[test]
    fn entries_round_trip() {
        for (slot, level) in [(0, 0), (1, 3), (TableEntry::MAX_SLOT, 31), (12345, 7)] {
            assert_eq!(TableEntry::new(slot, level).get(), Some((slot, level)));
        }
        assert_eq!(TableEntry::EMPTY.get(), None);
    }

    #[test]
    fn every_cell_of_a_mixed_selection_points_at_its_tile_or_the_nearest_resident_ancestor() {
        // 2560 texels: 5x5 level-0 tiles, levels 0-3.
        let m = meta(2560);
        assert_eq!((m.levels, m.level_tiles(0)), (4, (5, 5)));
        let k = |level, x, y| TileKey { level, x, y };
        // Level 1 over the north-west 2x2 cells, level 0 for two cells beside it,
        // level 2 over the south-east (clipped to the area: cells 4 of 4..8).
        let sel = selected(&[k(1, 0, 0), k(0, 2, 0), k(0, 2, 1), k(2, 1, 1)]);
        let mut cache = SlotCache::new(8);
        let root = cache.insert(k(3, 0, 0), true).unwrap().slot;
        let nw = cache.insert(k(1, 0, 0), false).unwrap().slot;
        let c20 = cache.insert(k(0, 2, 0), false).unwrap().slot;
        // (0, 2, 1) is not resident, nor its parent (1, 1, 0); its grandparent is the
        // level-2 tile (2, 0, 0), resident.
        let l2 = cache.insert(k(2, 0, 0), false).unwrap().slot;
        let t = TileTable::build(&m, &sel, &mut cache);
        assert_eq!(t.at(0, 0).get(), Some((nw, 1)));
        assert_eq!(t.at(1, 1).get(), Some((nw, 1)));
        assert_eq!(t.at(2, 0).get(), Some((c20, 0)));
        assert_eq!(t.at(2, 1).get(), Some((l2, 2)), "drawn from its level-2 ancestor");
        // The level-2 tile (2, 1, 1) is not resident: the root draws it.
        assert_eq!(t.at(4, 4).get(), Some((root, 3)));
        assert_eq!(t.from_ancestor, 2);
        // Cells no selected tile covers stay empty.
        assert_eq!(t.at(3, 0), TableEntry::EMPTY);
        assert_eq!(t.at(0, 3), TableEntry::EMPTY);
        assert_eq!(TileTable::first_cell(k(2, 1, 1)), (4, 4));
        // Filled, they show the nearest resident tile over them, and nothing else moves.
        let mut filled = t.clone();
        filled.fill_empty(&m, &cache);
        assert_eq!(filled.at(3, 0).get(), Some((l2, 2)), "under the resident level-2 tile (2, 0, 0)");
        assert_eq!(filled.at(0, 3).get(), Some((l2, 2)));
        assert_eq!((t.at(4, 0), filled.at(4, 0).get()), (TableEntry::EMPTY, Some((root, 3))), "only the root over it");
        assert!(filled.entries.iter().all(|e| *e != TableEntry::EMPTY));
        let kept = t.entries.iter().zip(&filled.entries).filter(|(a, _)| **a != TableEntry::EMPTY);
        assert!(kept.clone().all(|(a, b)| a == b) && kept.count() > 0);
        assert_eq!(filled.words()[0], filled.at(0, 0).0);
    }

    #[test]
    fn a_selection_from_lod_covers_each_visible_cell_once() {
        use crate::camera::Camera;
        use crate::frame::ImageSize;
        use crate::tileset::lod::{select, LodView};
        use glam::Vec3;
        let m = meta(8192);
        let camera = Camera::new(Vec3::new(-3000.0, -3500.0, 600.0), Vec3::new(500.0, 800.0, 0.0), 50.0).unwrap();
        let view = LodView::new(&camera, ImageSize { width: 800, height: 600 });
        let sel = select(&m, &view, 1.0, &|_| None);
        let mut cache = SlotCache::new(sel.tiles.len() as u32);
        for t in &sel.tiles {
            cache.insert(t.key, false).unwrap();
        }
        let table = TileTable::build(&m, &sel, &mut cache);
        assert_eq!(table.from_ancestor, 0);
        // Every selected tile's cells hold its own level, and the cells drawn are
        // exactly the level-0 tiles under the selection.
        let mut drawn = 0usize;
        for t in &sel.tiles {
            let span = 1u32 << t.key.level;
            let (x0, y0) = TileTable::first_cell(t.key);
            for cy in y0..(y0 + span).min(table.height) {
                for cx in x0..(x0 + span).min(table.width) {
                    assert_eq!(table.at(cx, cy).get().map(|e| e.1), Some(t.key.level));
                    drawn += 1;
                }
            }
        }
        assert_eq!(drawn, table.entries.iter().filter(|e| e.get().is_some()).count(), "no cell drawn twice");
        assert!(sel.per_level.iter().filter(|&&n| n > 0).count() >= 2, "a mixed selection: {:?}", sel.per_level);
    }
}
