//! Building a tileset from a region, out of core and on every core.
//!
//! The quadtree is built depth first from its root: a tile of level 0 is read from the
//! region as one block; a tile above is made from its four children ([`crate::levels`]),
//! which are built in parallel (above the segment level, [`segment_level`]; below it a
//! subtree is one thread's, in post-order, so that it can be written as a segment). A
//! finished tile is encoded and written out at once (`output.rs`), and handed up
//! only halved; the halves of the higher levels wait for their siblings on disk
//! (`spill.rs`), so a thread holds a few tiles of the lowest levels of its path:
//! memory is bounded by the tile side and the threads, not by the area.
//!
//! ## Shards
//! `--shard I/N` builds whole quadtree blocks: the tiles of the block level
//! ([`block_level`]) are taken in tile-id order and split into N runs of consecutive
//! blocks; shard I builds the subtrees under its run, and writes its block-level tiles
//! with lossless colour so that the merge ([`crate::merge()`]) makes the levels above
//! from exactly what one build would have. Merged, the parts give the same bytes as one
//! build.

use crate::levels::{assemble, halve, Quarter};
use crate::output::{Output, Segment};
use crate::quadtree::{children, subtree_tiles, tiles_in_id_order, valid_part};
use crate::spill::{Held, SPILL_LEVEL};
use crate::{BuildReport, TilesError};
use protrude::facade::NO_FACADE;
use protrude::region::{BlockRect, Region};
use protrude::tileset::meta::ShardMeta;
use protrude::tileset::{tile_id, ColourCodec, TileData, TilesetMeta};
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The default tile side, in height texels: GDAL's cloud-optimised GeoTIFF default, and
/// 2.5 MiB of decoded heights, colour and facade at a colour ratio of 1.
pub const DEFAULT_TILE_SIDE: u32 = 512;

/// The default JPEG quality of colour.
pub const DEFAULT_QUALITY: u8 = 90;

/// One shard of a build: `index` of `count`, counted from 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// The shard, `0..count`.
    pub index: u32,
    /// The number of shards.
    pub count: u32,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// Parses `I/N` with `I` counted from 1 (`1/4` .. `4/4`), as the command line takes it.
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("shard '{s}' is not I/N with 1 <= I <= N (e.g. 2/8)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (i, n): (u32, u32) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if i == 0 || n == 0 || i > n || n > 65536 {
            return Err(bad());
        }
        Ok(Shard { index: i - 1, count: n })
    }
}

/// How a tileset is built.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    /// Tile side in height texels, a power of two (16..=4096).
    pub tile_side: u32,
    /// How colour is stored.
    pub colour: ColourCodec,
    /// Threads; 0 means one per core.
    pub jobs: usize,
    /// Build only this shard.
    pub shard: Option<Shard>,
    /// Replace an existing output file.
    pub force: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            tile_side: DEFAULT_TILE_SIDE,
            colour: ColourCodec::Jpeg(DEFAULT_QUALITY),
            jobs: 0,
            shard: None,
            force: false,
        }
    }
}

/// Progress of a build or a merge: called with the tiles done and the total after each
/// tile. Returning `false` stops it (as GDAL's progress callbacks do): the build ends with
/// [`TilesError::Interrupted`] and removes everything it had written (a Ctrl-C handler
/// uses this).
pub type ProgressFn<'a> = &'a (dyn Fn(u64, u64) -> bool + Sync);

/// The block level of `count` shards in a tileset of `levels`: the finest level from
/// which the root is at least `log4(4 * count)` levels up, so there are about four
/// blocks a shard on a square area (level 0 where the area is too small for that).
pub fn block_level(levels: u8, count: u32) -> u8 {
    let mut k = 0u8;
    while 4u64.pow(k as u32) < 4 * count as u64 {
        k += 1;
    }
    (levels - 1).saturating_sub(k)
}

/// The segment level of a tileset of `levels`: each subtree of this level is built by
/// one thread, in post-order, into a segment of its own (see `output.rs`). Four
/// levels under the root: up to 256 subtrees to share among the threads.
pub fn segment_level(levels: u8) -> u8 {
    (levels - 1).saturating_sub(4)
}

/// Where a finished tile goes.
#[derive(Clone, Copy)]
pub(crate) enum Target<'a> {
    /// The shared spool (tiles above the segments, merges).
    Shared,
    /// A segment being written, in post-order, by one thread.
    Segment(&'a Mutex<Segment>),
}

/// The blocks of shard `shard`: its run of the block level's tiles.
pub fn shard_blocks(meta: &TilesetMeta, shard: Shard) -> (u8, Vec<(u32, u32)>) {
    let level = block_level(meta.levels, shard.count);
    let all = tiles_in_id_order(meta, level);
    let n = all.len() as u64;
    let (a, b) = (n * shard.index as u64 / shard.count as u64, n * (shard.index as u64 + 1) / shard.count as u64);
    (level, all[a as usize..b as usize].to_vec())
}

/// What every level of a build shares.
pub(crate) struct Builder<'a> {
    pub meta: &'a TilesetMeta,
    pub codec: ColourCodec,
    pub out: &'a Output,
    pub done: AtomicU64,
    pub total: u64,
    pub progress: ProgressFn<'a>,
    pub lowest: AtomicU32,
    pub tallest: AtomicU32,
}

impl Builder<'_> {
    /// Encodes and spools a finished tile.
    pub fn emit(&self, tile: &TileData, x: u32, y: u32, codec: ColourCodec, target: Target) -> Result<(), TilesError> {
        let bytes = tile.encode(codec);
        let id = tile_id(self.meta.zoom(tile.level), x, y);
        match target {
            Target::Shared => self.out.push(id, &bytes)?,
            Target::Segment(segment) => segment.lock().expect("segment").push(id, &bytes)?,
        }
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if (self.progress)(done, self.total) {
            Ok(())
        } else {
            Err(TilesError::Interrupted)
        }
    }

    /// Holds the quarter of a finished child of `level` until its parent is assembled:
    /// in memory, or on disk from [`SPILL_LEVEL`] up (see `spill.rs`).
    fn hold(&self, level: u8, quarter: Quarter) -> Result<Held, TilesError> {
        if level >= SPILL_LEVEL {
            Held::spill(quarter, self.out.work_file("quarter"))
        } else {
            Ok(Held::Memory(quarter))
        }
    }

    /// A parent from its children, each made by `child` (in parallel, unless `target`
    /// is a segment, which takes its tiles in post-order), then emitted to `target`.
    pub fn parent(
        &self,
        level: u8,
        x: u32,
        y: u32,
        codec: ColourCodec,
        target: Target,
        child: &(dyn Fn(u32, u32) -> Result<Quarter, TilesError> + Sync),
    ) -> Result<Quarter, TilesError> {
        let make = |&(cx, cy): &(u32, u32)| {
            if self.meta.has_tile(level - 1, cx, cy) {
                child(cx, cy).and_then(|quarter| self.hold(level - 1, quarter)).map(Some)
            } else {
                Ok(None)
            }
        };
        let kids: Vec<Option<Held>> = match target {
            Target::Shared => children(x, y).par_iter().map(make).collect::<Result<_, _>>()?,
            Target::Segment(_) => children(x, y).iter().map(make).collect::<Result<_, _>>()?,
        };
        let mut quarters = [None, None, None, None];
        for (quarter, kid) in quarters.iter_mut().zip(kids) {
            *quarter = kid.map(Held::into_quarter).transpose()?;
        }
        let tile = assemble(
            level,
            self.meta.tile_side,
            self.meta.colour_ratio,
            valid_part(self.meta, level, x, y),
            self.meta.has_facade,
            quarters,
        );
        self.emit(&tile, x, y, codec, target)?;
        Ok(halve(&tile))
    }
}

/// Builds the tileset of `region` into `out` (see the module's docs); with
/// `options.shard`, only that shard's part.
pub fn build(
    region: &dyn Region,
    out: &Path,
    options: &BuildOptions,
    progress: ProgressFn,
) -> Result<BuildReport, TilesError> {
    let start = Instant::now();
    let info = region.info();
    let quality = match options.colour {
        ColourCodec::Jpeg(q) if (1..=100).contains(&q) => Some(q),
        ColourCodec::Jpeg(q) => return Err(TilesError::Invalid(format!("JPEG quality {q} (1..=100)"))),
        ColourCodec::Lossless => None,
    };
    let mut meta = TilesetMeta::for_region(info, options.tile_side, quality);
    meta.validate().map_err(|reason| TilesError::Invalid(format!("region {}: {reason}", info.name)))?;
    let output = Output::create(out, options.force)?;
    let (block_lvl, blocks) = match options.shard {
        Some(shard) => {
            let (level, blocks) = shard_blocks(&meta, shard);
            meta.shard = Some(ShardMeta { index: shard.index, count: shard.count, block_level: level });
            (level, blocks)
        }
        None => (meta.levels - 1, vec![(0, 0)]),
    };
    let total = blocks.iter().map(|&(x, y)| subtree_tiles(&meta, block_lvl, x, y)).sum();
    let builder = Builder {
        meta: &meta,
        codec: options.colour,
        out: &output,
        done: AtomicU64::new(0),
        total,
        progress,
        lowest: AtomicU32::new(u32::MAX),
        tallest: AtomicU32::new(0),
    };
    let top_codec = if options.shard.is_some() { ColourCodec::Lossless } else { options.colour };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .map_err(|e| TilesError::Invalid(format!("cannot start {} threads: {e}", options.jobs)))?;
    pool.install(|| {
        blocks
            .par_iter()
            .try_for_each(|&(x, y)| subtree(&builder, region, block_lvl, x, y, top_codec, None).map(|_| ()))
    })?;
    let lowest = builder.lowest.load(Ordering::Relaxed);
    let tallest = builder.tallest.load(Ordering::Relaxed);
    let tiles = builder.done.load(Ordering::Relaxed);
    meta.height_range = [if lowest == u32::MAX { 0 } else { lowest as u16 }, tallest as u16];
    let bytes = output.finish(&meta, &[])?;
    let level0_texels = if options.shard.is_some() {
        blocks.iter().map(|&(x, y)| block_texels(&meta, block_lvl, x, y)).sum()
    } else {
        info.width as u64 * info.height as u64
    };
    Ok(BuildReport::new(out, &meta, tiles, level0_texels, bytes, start.elapsed().as_secs_f64()))
}

/// Level-0 texels under tile `(level, x, y)`.
fn block_texels(meta: &TilesetMeta, level: u8, x: u32, y: u32) -> u64 {
    let span = meta.tile_side as u64 * (1u64 << level);
    let (x0, y0) = (x as u64 * span, y as u64 * span);
    let w = (x0 + span).min(meta.width as u64).saturating_sub(x0);
    let h = (y0 + span).min(meta.height as u64).saturating_sub(y0);
    w * h
}

/// Builds and emits tile `(level, x, y)` and everything under it; the tile itself with
/// `codec`, those under it with the build's. `segment` is the segment being written,
/// if one is; at the segment level (or at a subtree's root below it) one is opened.
fn subtree(
    builder: &Builder,
    region: &dyn Region,
    level: u8,
    x: u32,
    y: u32,
    codec: ColourCodec,
    segment: Option<&Mutex<Segment>>,
) -> Result<Quarter, TilesError> {
    if segment.is_none() && level <= segment_level(builder.meta.levels) {
        let open = Mutex::new(builder.out.segment()?);
        let quarter = subtree(builder, region, level, x, y, codec, Some(&open))?;
        let root = tile_id(builder.meta.zoom(level), x, y);
        builder.out.close(root, open.into_inner().expect("segment"))?;
        return Ok(quarter);
    }
    let target = segment.map_or(Target::Shared, Target::Segment);
    if level == 0 {
        let tile = ground_tile(builder, region, x, y)?;
        builder.emit(&tile, x, y, codec, target)?;
        return Ok(halve(&tile));
    }
    builder.parent(level, x, y, codec, target, &|cx, cy| {
        subtree(builder, region, level - 1, cx, cy, builder.codec, segment)
    })
}

/// Tile `(0, x, y)` read from the region, padded to the tile side.
fn ground_tile(builder: &Builder, region: &dyn Region, x: u32, y: u32) -> Result<TileData, TilesError> {
    let meta = builder.meta;
    let s = meta.tile_side;
    let (vw, vh) = valid_part(meta, 0, x, y);
    let rect = BlockRect { x: x * s, y: y * s, width: vw, height: vh };
    let block = region.block(rect)?;
    let r = meta.colour_ratio as usize;
    let (su, vwu, vhu) = (s as usize, vw as usize, vh as usize);
    let bad =
        |what: &str| TilesError::Invalid(format!("region {} gave a block of the wrong {what} for {rect:?}", meta.name));
    if block.heights.len() != vwu * vhu {
        return Err(bad("height count"));
    }
    if block.colour.len() != vwu * vhu * r * r {
        return Err(bad("colour count"));
    }
    if block.facade.is_some() != meta.has_facade || block.facade.as_ref().is_some_and(|f| f.len() != vwu * vhu) {
        return Err(bad("facade map"));
    }
    let mut tile = TileData {
        level: 0,
        side: s,
        colour_ratio: meta.colour_ratio,
        valid_width: vw,
        valid_height: vh,
        heights: vec![0; su * su],
        mean_heights: None,
        colour: vec![[0; 3]; su * su * r * r],
        facade: meta.has_facade.then(|| vec![NO_FACADE; su * su]),
    };
    for j in 0..vhu {
        tile.heights[j * su..j * su + vwu].copy_from_slice(&block.heights[j * vwu..(j + 1) * vwu]);
        if let (Some(out), Some(f)) = (tile.facade.as_mut(), block.facade.as_ref()) {
            out[j * su..j * su + vwu].copy_from_slice(&f[j * vwu..(j + 1) * vwu]);
        }
    }
    let (cs, cw) = (su * r, vwu * r);
    for j in 0..vhu * r {
        for i in 0..cw {
            let c = block.colour[j * cw + i];
            tile.colour[j * cs + i] = [c[0], c[1], c[2]];
        }
    }
    builder.lowest.fetch_min(tile.lowest() as u32, Ordering::Relaxed);
    builder.tallest.fetch_max(tile.tallest() as u32, Ordering::Relaxed);
    Ok(tile)
}
