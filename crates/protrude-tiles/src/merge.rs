//! Joining the parts of a sharded build (`protrude tiles merge`).
//!
//! The parts must be every shard of one build, once each: the same metadata but for
//! their shard and height range, the same shard count and block level. Their tiles
//! below the block level are copied as they are; their block-level tiles (stored with
//! lossless colour) are re-encoded with the tileset's codec, and the few levels above
//! are made from them as one build makes them, so the result is the same, byte for
//! byte, as building the whole tileset at once.

use crate::build::{Builder, Target};
use crate::levels::{halve, Quarter};
use crate::output::Output;
use crate::quadtree::{children, tiles_in_id_order};
use crate::{BuildReport, TilesError};
use protrude::tileset::archive::DirEntry;
use protrude::tileset::{tile_coord, Archive, ColourCodec, TilesetMeta};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::Instant;

/// Merges `parts` into `out` (see the module's docs), with `jobs` threads (0: all).
pub fn merge(
    parts: &[PathBuf],
    out: &Path,
    force: bool,
    jobs: usize,
    progress: crate::build::ProgressFn,
) -> Result<BuildReport, TilesError> {
    let start = Instant::now();
    if parts.is_empty() {
        return Err(TilesError::Invalid("no parts to merge".into()));
    }
    let archives: Vec<Archive> = parts.iter().map(|p| Archive::open(p)).collect::<Result<_, _>>()?;
    let entries: Vec<Vec<DirEntry>> = archives.iter().map(Archive::entries).collect::<Result<_, _>>()?;
    let meta = whole_meta(&archives, &entries)?;
    let block_level = archives[0].meta().shard.expect("checked by whole_meta").block_level;
    let output = Output::create(out, force)?;

    // Which part holds each block-level tile, and every tile below it to copy.
    let block_zoom = meta.zoom(block_level);
    let mut blocks: HashMap<(u32, u32), usize> = HashMap::new();
    let mut copied = 0u64;
    for (k, (archive, entries)) in archives.iter().zip(&entries).enumerate() {
        for entry in entries {
            for id in entry.tile_id..entry.tile_id + entry.run_length {
                let (z, x, y) = tile_coord(id);
                if z == block_zoom {
                    if blocks.insert((x, y), k).is_some() {
                        return Err(TilesError::Invalid(format!(
                            "{} and another part both hold block {x}/{y}: overlapping shards",
                            archive.path().display()
                        )));
                    }
                } else if z > block_zoom {
                    output.push_part(id, k, entry.offset, entry.length);
                    copied += 1;
                } else {
                    return Err(TilesError::Invalid(format!(
                        "{} holds tile {x}/{y} at zoom {z}, above its block level",
                        archive.path().display()
                    )));
                }
            }
        }
    }
    let expected = tiles_in_id_order(&meta, block_level);
    if let Some(&(x, y)) = expected.iter().find(|t| !blocks.contains_key(t)) {
        return Err(TilesError::Invalid(format!(
            "no part holds block {x}/{y} of level {block_level}: a shard is missing"
        )));
    }
    let above: u64 =
        (block_level + 1..meta.levels).map(|l| meta.level_tiles(l)).map(|(a, b)| a as u64 * b as u64).sum();
    let total = expected.len() as u64 + above;
    let codec = match meta.colour_quality {
        Some(q) => ColourCodec::Jpeg(q),
        None => ColourCodec::Lossless,
    };
    let builder = Builder {
        meta: &meta,
        codec,
        out: &output,
        done: AtomicU64::new(0),
        total,
        progress,
        lowest: AtomicU32::new(0),
        tallest: AtomicU32::new(0),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| TilesError::Invalid(format!("cannot start {jobs} threads: {e}")))?;
    let from_parts = |level: u8, x: u32, y: u32| above_blocks(&builder, &archives, &blocks, block_level, level, x, y);
    pool.install(|| from_parts(meta.levels - 1, 0, 0))?;
    let tiles = builder.done.load(Ordering::Relaxed) + copied;
    let bytes = output.finish(&meta, &archives)?;
    let texels = meta.width as u64 * meta.height as u64;
    Ok(BuildReport::new(out, &meta, tiles, texels, bytes, start.elapsed().as_secs_f64()))
}

/// Tile `(level, x, y)` at or above the block level: a block from its part, re-encoded,
/// or a parent of such tiles.
fn above_blocks(
    builder: &Builder,
    archives: &[Archive],
    blocks: &HashMap<(u32, u32), usize>,
    block_level: u8,
    level: u8,
    x: u32,
    y: u32,
) -> Result<Quarter, TilesError> {
    if level == block_level {
        let archive = &archives[blocks[&(x, y)]];
        let tile = archive.tile(level, x, y)?.ok_or_else(|| {
            TilesError::Invalid(format!("{}: block {x}/{y} listed but unreadable", archive.path().display()))
        })?;
        builder.emit(&tile, x, y, builder.codec, Target::Shared)?;
        return Ok(halve(&tile));
    }
    debug_assert!(children(x, y).iter().any(|&(cx, cy)| builder.meta.has_tile(level - 1, cx, cy)));
    builder.parent(level, x, y, builder.codec, Target::Shared, &|cx, cy| {
        above_blocks(builder, archives, blocks, block_level, level - 1, cx, cy)
    })
}

/// The metadata of the whole tileset, from its parts, checking they belong together.
fn whole_meta(archives: &[Archive], entries: &[Vec<DirEntry>]) -> Result<TilesetMeta, TilesError> {
    let first = archives[0].meta();
    let Some(shard) = first.shard else {
        return Err(TilesError::Invalid(format!(
            "{} is a whole tileset, not a shard's part",
            archives[0].path().display()
        )));
    };
    let strip = |m: &TilesetMeta| TilesetMeta { shard: None, height_range: [0, 0], ..m.clone() };
    let common = strip(first);
    let mut seen = vec![false; shard.count as usize];
    let (mut lo, mut hi) = (u16::MAX, 0u16);
    for (archive, entries) in archives.iter().zip(entries) {
        let m = archive.meta();
        let path = archive.path().display();
        let Some(s) = m.shard else {
            return Err(TilesError::Invalid(format!("{path} is a whole tileset, not a shard's part")));
        };
        if s.count != shard.count || s.block_level != shard.block_level || strip(m) != common {
            return Err(TilesError::Invalid(format!(
                "{path} is a part of another build than {} (its metadata or shard count differ)",
                archives[0].path().display()
            )));
        }
        if std::mem::replace(&mut seen[s.index as usize], true) {
            return Err(TilesError::Invalid(format!("{path} repeats shard {}/{}", s.index + 1, s.count)));
        }
        if !entries.is_empty() {
            lo = lo.min(m.height_range[0]);
            hi = hi.max(m.height_range[1]);
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(TilesError::Invalid(format!("shard {}/{} is missing from the parts", missing + 1, shard.count)));
    }
    Ok(TilesetMeta { height_range: [lo.min(hi), hi], ..common })
}
