//! Streaming a tileset (issue 23): a region far larger than memory drawn by
//! `protruded-exact` from a GPU tile cache of fixed size, each tile at the level of
//! detail its distance allows.
//!
//! Each frame ([`TileStream::prepare`]):
//! 1. the tiles to draw are chosen by screen-space error ([`protrude::tileset::lod`]):
//!    the coarsest level whose texels cover at most `max_error_px` pixels in the tile's
//!    box, level 0 wherever the box reaches the near plane;
//! 2. those not resident are asked of the background loader, nearest first
//!    ([`protrude::tileset::loader`]), whose threads read, decode and turn them into the
//!    layers a slot holds ([`SlotLayers`]: the heights, the maximum pyramid, the colour's
//!    mip chain, the facade map), so none of that runs on the frame's thread;
//! 3. the tiles that have arrived are written into cache slots (array layers), reclaimed
//!    by least-recent use ([`protrude::tileset::cache`]); the root levels are pinned,
//!    so every tile always has a resident ancestor;
//! 4. the tile table ([`protrude::tileset::table`]) says, per level-0 tile, which slot
//!    and level it is drawn from: its own, or until it arrives its nearest resident
//!    ancestor's, so a frame never has a hole and never waits on the disk (`render` and
//!    `compare` ask for a complete frame, and wait for what it needs first).
//!
//! The shaders then walk the ground in level-0 terms whatever the level of the tile a
//! point lies in (`GroundSlot` in `shaders/shared/common.wgsl`): a tile of level L is a
//! grid of columns 2^L texels wide, so where tiles of two levels meet, the walk crosses
//! their common border like any cell boundary: no crack, no pixel drawn twice.
//!
//! Colour is filtered across tile borders as in a scene uploaded whole: each colour
//! layer carries an apron of its neighbours' texels, copied on the GPU from the
//! neighbours of the same level that are resident when a tile arrives (and into theirs
//! from it); toward a neighbour not resident, the apron repeats the tile's edge.
//!
//! The web page streams a tileset the same way in `crates/protrude-web/web/stream.js`
//! (`TileStream`, `apronCopy`): keep the two in sync.

use crate::bindings::SceneBindings;
use crate::context::GpuContext;
use crate::error::GpuError;
use crate::gpu_scene::GpuScene;
use crate::mips::{level_size, COLOR_APRON, COLOR_MIP_LEVELS};
use crate::slot::{slot_layers, SlotLayers};
use crate::upload_plan::{StreamShape, UploadPlan};
use protrude::region::height_value;
use protrude::tileset::cache::{load_order, CacheFull, SlotCache};
use protrude::tileset::loader::{Loaded, TileLoader};
use protrude::tileset::lod::{self, LodView, TileKey};
use protrude::tileset::table::TileTable;
use protrude::tileset::{Archive, TilesetMeta};
use protrude::{Camera, ImageSize};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The tile cache's size when none is given (`--cache-mib`), in MiB: Cesium's default.
pub const DEFAULT_CACHE_MIB: u64 = 512;

/// The default most pixels one drawn texel may cover (`--max-error`).
pub const DEFAULT_MAX_ERROR_PX: f32 = 1.0;

/// How long a complete frame waits for one tile before giving up.
const TILE_WAIT: Duration = Duration::from_secs(120);

/// How a tileset is streamed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamOptions {
    /// The GPU bytes the tile cache's layers may take.
    pub cache_bytes: u64,
    /// The most pixels one texel of a drawn tile may cover anywhere in its box.
    pub max_error_px: f32,
    /// Background loader threads.
    pub threads: usize,
}

impl Default for StreamOptions {
    fn default() -> Self {
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get()).clamp(1, 4);
        StreamOptions { cache_bytes: DEFAULT_CACHE_MIB << 20, max_error_px: DEFAULT_MAX_ERROR_PX, threads }
    }
}

/// What a streamed frame drew and what getting it ready cost.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StreamFrame {
    /// Tiles selected per level (index 0: level 0).
    pub tiles_drawn: Vec<u32>,
    /// Selected tiles drawn from a resident ancestor, not yet their own.
    pub from_ancestor: u32,
    /// Tiles written into the cache for this frame.
    pub tiles_loaded: u32,
    /// Time spent on them on the frame's thread (waiting for them in a complete frame,
    /// writing them, the table), milliseconds.
    pub load_ms: f64,
    /// Tiles still queued or being read.
    pub pending: usize,
    /// Tiles resident in the cache.
    pub resident: usize,
    /// Bytes of the cache's textures on the GPU (every slot, filled or not, and the tile
    /// table): never more than the cache's budget.
    pub gpu_bytes: u64,
    /// Tiles that failed to read or decode this frame, each reported once, with why;
    /// they are drawn from their ancestors.
    pub failures: Vec<(TileKey, String)>,
}

/// A tileset drawn from a fixed-size GPU tile cache (see the module docs).
pub struct TileStream {
    path: PathBuf,
    meta: TilesetMeta,
    options: StreamOptions,
    loader: TileLoader<Result<SlotLayers, String>>,
    cache: SlotCache,
    scene: GpuScene,
    /// The tallest height of each tile loaded so far (tighter boxes for selection).
    tallest: HashMap<TileKey, u16>,
    /// Tiles that failed, never asked for again.
    failed: HashSet<TileKey>,
    /// The bytes one slot takes.
    slot_bytes: u64,
    /// The root tiles pinned.
    pinned: u32,
    /// Tiles read and prepared but not written yet (beyond a frame's upload budget).
    arrived: Vec<Loaded<Result<SlotLayers, String>>>,
}

/// How many of the tiles a frame lacks [`TileStream::prepare`] writes before it is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Uploads {
    /// Every one: the frame waits for them (a still image, a measurement).
    Complete,
    /// At most this many of those that have arrived, without waiting (a viewer's frame).
    AtMost(usize),
}

impl TileStream {
    /// Opens the tileset at `path` for streaming on `ctx` with `options`, and loads its
    /// root levels (pinned: every tile has them to fall back on). A cache too small for
    /// them and a frame is an error naming `--cache-mib`.
    pub(crate) fn open(
        ctx: &GpuContext,
        bindings: &SceneBindings,
        path: &Path,
        options: StreamOptions,
    ) -> Result<TileStream, GpuError> {
        let archive = Archive::open(path).map_err(protrude::Error::from)?;
        let meta = archive.meta().clone();
        let most = ctx.device.limits().max_texture_array_layers;
        let StreamPlan { shape, slot_bytes, pinned, .. } = StreamPlan::new(&meta, path, options.cache_bytes, most)?;
        let (side, slots) = (shape.side, shape.slots);
        let base = meta.base().map_err(GpuError::Invalid)?;
        let scene = GpuScene::streamed(ctx, bindings, base, meta.height_scale, &shape)?;
        let ratio = meta.colour_ratio;
        let loader = TileLoader::with_prepare(archive, options.threads, move |_, tile| slot_layers(&tile, side, ratio));
        let mut stream = TileStream {
            path: path.to_owned(),
            meta,
            options,
            loader,
            cache: SlotCache::new(slots),
            scene,
            tallest: HashMap::new(),
            failed: HashSet::new(),
            slot_bytes,
            pinned: pinned.len() as u32,
            arrived: Vec::new(),
        };
        stream.load_pinned(ctx, &pinned)?;
        Ok(stream)
    }

    /// The scene the renderer draws: pass it to [`crate::Renderer::render`] after
    /// [`TileStream::prepare`].
    pub fn scene(&self) -> &GpuScene {
        &self.scene
    }

    /// The tileset's metadata.
    pub fn meta(&self) -> &TilesetMeta {
        &self.meta
    }

    /// The archive's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The options it streams with.
    pub fn options(&self) -> StreamOptions {
        self.options
    }

    /// The cache's slots.
    pub fn slots(&self) -> u32 {
        self.cache.capacity()
    }

    /// The bytes one slot takes on the GPU.
    pub fn slot_bytes(&self) -> u64 {
        self.slot_bytes
    }

    /// Makes the scene ready to draw the view of `camera` on an image of `size`: selects
    /// the tiles, asks for those not resident, writes those that have arrived and the
    /// tile table. [`Uploads::Complete`] waits until every tile the frame selected is
    /// resident (or has failed), so the frame is drawn at its full level of detail
    /// (`render`, `compare`); [`Uploads::AtMost`] writes at most that many of the tiles
    /// that have arrived, without waiting, and draws the rest from their ancestors (a
    /// viewer's frame, which must not stall).
    pub fn prepare(
        &mut self,
        ctx: &GpuContext,
        camera: &Camera,
        size: ImageSize,
        uploads: Uploads,
    ) -> Result<StreamFrame, GpuError> {
        self.prepare_ahead(ctx, camera, None, size, uploads)
    }

    /// [`TileStream::prepare`], and where the camera is going (`ahead`: where it will be
    /// shortly, as a viewer extrapolates its motion), the tiles that view will need are
    /// asked for too, after the frame's own: prefetch along the motion, so a flight
    /// finds them resident.
    pub fn prepare_ahead(
        &mut self,
        ctx: &GpuContext,
        camera: &Camera,
        ahead: Option<&Camera>,
        size: ImageSize,
        uploads: Uploads,
    ) -> Result<StreamFrame, GpuError> {
        let started = Instant::now();
        self.cache.begin_frame();
        let view = LodView::new(camera, size);
        let tallest = &self.tallest;
        let selection = lod::select(&self.meta, &view, self.options.max_error_px, &|k| tallest.get(&k).copied());
        // What the frame draws from now is kept through its loads: each selected tile
        // or the ancestor it falls back on.
        for t in &selection.tiles {
            self.cache.resident_ancestor(t.key, self.meta.levels);
        }
        let missing: Vec<TileKey> =
            load_order(&selection.tiles, &self.cache).into_iter().filter(|k| !self.failed.contains(k)).collect();
        let arrived: HashSet<TileKey> = self.arrived.iter().map(|l| l.key).collect();
        let mut wanted: Vec<TileKey> = missing.iter().copied().filter(|k| !arrived.contains(k)).collect();
        if let Some(ahead) = ahead {
            let later = lod::select(&self.meta, &LodView::new(ahead, size), self.options.max_error_px, &|k| {
                tallest.get(&k).copied()
            });
            let soon = load_order(&later.tiles, &self.cache);
            wanted.extend(soon.into_iter().filter(|k| !self.failed.contains(k) && !arrived.contains(k)));
        }
        self.loader.want(&wanted);
        let mut frame = StreamFrame { tiles_drawn: selection.per_level.clone(), ..Default::default() };
        match uploads {
            Uploads::Complete => {
                // The slots the frame needs: the pinned root levels and its other tiles.
                let unpinned = selection.tiles.iter().filter(|t| !is_pinned(&self.meta, t.key)).count() as u32;
                let needs = self.pinned + unpinned;
                let mut waiting: HashSet<TileKey> = missing.into_iter().collect();
                for loaded in std::mem::take(&mut self.arrived) {
                    waiting.remove(&loaded.key);
                    self.accept(ctx, loaded, false, &mut frame).map_err(|full| self.too_small(full, needs))?;
                }
                while !waiting.is_empty() {
                    let Some(loaded) = self.loader.next(TILE_WAIT) else {
                        return Err(GpuError::Stream {
                            path: self.path.clone(),
                            reason: format!("{} tiles did not arrive within {} s", waiting.len(), TILE_WAIT.as_secs()),
                        });
                    };
                    waiting.remove(&loaded.key);
                    self.accept(ctx, loaded, false, &mut frame).map_err(|full| self.too_small(full, needs))?;
                }
            }
            Uploads::AtMost(n) => {
                self.arrived.extend(self.loader.take());
                let now: Vec<_> = self.arrived.drain(..n.min(self.arrived.len())).collect();
                for loaded in now {
                    // A tile with no slot free this frame is dropped; the frame draws its
                    // ancestor, and a later frame asks for it again.
                    let _no_slot = self.accept(ctx, loaded, false, &mut frame);
                }
            }
        }
        let mut table = TileTable::build(&self.meta, &selection, &mut self.cache);
        table.fill_empty(&self.meta, &self.cache);
        let words = table.words();
        self.scene.write_table(ctx, &words);
        frame.from_ancestor = table.from_ancestor;
        frame.pending = self.loader.pending() + self.arrived.len();
        frame.resident = self.cache.len();
        frame.gpu_bytes = self.scene.tiled_texture_bytes() + words.len() as u64 * 4;
        frame.load_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(frame)
    }

    /// Loads the pinned root tiles before the first frame.
    fn load_pinned(&mut self, ctx: &GpuContext, keys: &[TileKey]) -> Result<(), GpuError> {
        self.loader.want(keys);
        let mut frame = StreamFrame::default();
        for _ in keys {
            let Some(loaded) = self.loader.next(TILE_WAIT) else {
                return Err(GpuError::Stream {
                    path: self.path.clone(),
                    reason: "the root tiles did not arrive".into(),
                });
            };
            let needs = keys.len() as u32 + 1;
            self.accept(ctx, loaded, true, &mut frame).map_err(|full| self.too_small(full, needs))?;
        }
        // A root tile that fails leaves nothing to fall back on: the tileset cannot be
        // drawn.
        if let Some((key, why)) = frame.failures.first() {
            return Err(GpuError::Stream {
                path: self.path.clone(),
                reason: format!("root tile {}/{} of level {}: {why}", key.x, key.y, key.level),
            });
        }
        Ok(())
    }

    /// The error of a cache `full` for a frame that needs `needs` slots.
    fn too_small(&self, full: CacheFull, needs: u32) -> GpuError {
        GpuError::CacheTooSmall {
            cache_mib: self.options.cache_bytes as f64 / f64::from(1 << 20),
            slots: full.capacity,
            needed: needs,
            slot_mib: self.slot_bytes as f64 / f64::from(1 << 20),
        }
    }

    /// Takes one finished read: writes the tile into a slot (`pinned` for the root
    /// levels) and shares aprons with its resident neighbours, or records its failure.
    /// Where the cache has no slot left for it (every one pinned or used by this frame),
    /// the read is dropped and the refusal returned.
    fn accept(
        &mut self,
        ctx: &GpuContext,
        loaded: Loaded<Result<SlotLayers, String>>,
        pinned: bool,
        frame: &mut StreamFrame,
    ) -> Result<(), CacheFull> {
        let key = loaded.key;
        let layers = match loaded.result {
            Ok(Some(Ok(layers))) => Ok(layers),
            Ok(Some(Err(why))) => Err(why),
            Ok(None) => Err("missing from the archive".to_owned()),
            Err(e) => Err(e.to_string()),
        };
        let layers = match layers {
            Ok(layers) => layers,
            Err(why) => {
                self.failed.insert(key);
                frame.failures.push((key, why));
                return Ok(());
            }
        };
        let placed = self.cache.insert(key, pinned)?;
        if let Some(evicted) = placed.evicted {
            self.tallest.remove(&evicted);
        }
        self.scene.write_slot(ctx, placed.slot, &layers);
        self.tallest.insert(key, layers.tallest);
        self.share_aprons(ctx, key, placed.slot);
        frame.tiles_loaded += 1;
        Ok(())
    }

    /// Copies, on the GPU, each resident neighbour's texels of the same level into the
    /// apron of `key`'s colour layer (`slot`), and `key`'s into theirs, at every mip
    /// level: the aprons a whole upload fills from the whole texture.
    fn share_aprons(&self, ctx: &GpuContext, key: TileKey, slot: u32) {
        let (across, down) = self.meta.level_tiles(key.level);
        let texture = self.scene.color_layers();
        let side = self.scene.plan().color.tile[0];
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("aprons") });
        for (dx, dy) in [(-1i64, -1i64), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
            let (nx, ny) = (i64::from(key.x) + dx, i64::from(key.y) + dy);
            if nx < 0 || ny < 0 || nx >= i64::from(across) || ny >= i64::from(down) {
                continue;
            }
            let neighbour = TileKey { level: key.level, x: nx as u32, y: ny as u32 };
            let Some(other) = self.cache.peek(neighbour) else { continue };
            // A strip along the area's edge takes the corner beyond it too: there the
            // whole texture repeats its edge, which the neighbour's own apron holds.
            let edges =
                |x: u32, y: u32| Edges { west: x == 0, east: x + 1 == across, north: y == 0, south: y + 1 == down };
            for level in 0..COLOR_MIP_LEVELS {
                let into_key = ApronCopy { from: other, to: slot, dx, dy, edges: edges(key.x, key.y) };
                let into_other =
                    ApronCopy { from: slot, to: other, dx: -dx, dy: -dy, edges: edges(neighbour.x, neighbour.y) };
                into_key.record(&mut encoder, texture, side, level);
                into_other.record(&mut encoder, texture, side, level);
            }
        }
        ctx.queue.submit([encoder.finish()]);
    }
}

/// What streaming a tileset takes on a device, worked out before anything is created:
/// the ground textures' shape (their layers are the cache's slots), the bytes of one
/// slot, and the root tiles pinned. The native stream ([`TileStream`]) and the web page
/// (`protrude web`, which plans for WebGPU's limits) plan the same way.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamPlan {
    /// The ground textures' shape, `slots` layers deep.
    pub shape: StreamShape,
    /// The GPU bytes one slot takes (every ground texture's layer).
    pub slot_bytes: u64,
    /// The tiles pinned in the cache: every tile of the root levels ([`PINNED_LEVELS`]).
    pub pinned: Vec<TileKey>,
    /// The tileset's tiles, every level.
    pub tiles: u64,
}

impl StreamPlan {
    /// The plan for the tileset of `meta` (at `path`, for errors) with a cache of
    /// `cache_bytes` on a device of `max_layers` array layers: no more slots than the
    /// budget buys, the device holds, or the tileset has tiles. A shard's part, too many
    /// levels for the tile side, and a cache too small for the root levels and one tile
    /// more are errors saying what to do.
    pub fn new(meta: &TilesetMeta, path: &Path, cache_bytes: u64, max_layers: u32) -> Result<StreamPlan, GpuError> {
        let refuse = |reason: String| GpuError::Stream { path: path.to_owned(), reason };
        if meta.shard.is_some() {
            return Err(refuse(
                "this is one shard's part of a build; join the parts with `protrude tiles merge`".into(),
            ));
        }
        let side = meta.tile_side;
        // A tile of level L draws columns 2^L texels wide inside each level-0 tile it
        // covers; the walk's top cell is one level-0 tile, so L is at most log2(side).
        let deepest = side.trailing_zeros();
        if u32::from(meta.levels) > deepest + 1 {
            return Err(refuse(format!(
                "{} levels of {side}-texel tiles: streaming draws at most {} levels with tiles of that side; \
                 rebuild it with a larger --tile-side",
                meta.levels,
                deepest + 1
            )));
        }
        let mut shape = StreamShape {
            size: [meta.width, meta.height],
            side,
            colour_ratio: meta.colour_ratio,
            has_facade: meta.has_facade,
            slots: 1,
            top: height_value(meta.height_range[1]),
        };
        let slot_bytes = UploadPlan::streamed(&shape).tiled_texture_bytes();
        let tiles: u64 = (0..meta.levels).map(|l| meta.level_tiles(l)).map(|(x, y)| u64::from(x) * u64::from(y)).sum();
        let most_tiles = u32::try_from(tiles).unwrap_or(u32::MAX);
        let slots = protrude::tileset::cache::slots_for(cache_bytes, slot_bytes)
            .min(max_layers.saturating_sub(1))
            .min(most_tiles);
        let pinned = root_keys(meta);
        // The root levels, and a slot to load into beside them (unless they are all).
        let needed = (pinned.len() as u32 + 1).min(most_tiles);
        if slots < needed {
            return Err(GpuError::CacheTooSmall {
                cache_mib: cache_bytes as f64 / f64::from(1 << 20),
                slots,
                needed,
                slot_mib: slot_bytes as f64 / f64::from(1 << 20),
            });
        }
        shape.slots = slots;
        Ok(StreamPlan { shape, slot_bytes, pinned, tiles })
    }
}

/// The levels a cache pins, counted from the top: the root, and the level below it.
pub const PINNED_LEVELS: u8 = 2;

/// Whether `key` lies in the pinned root levels.
fn is_pinned(meta: &TilesetMeta, key: TileKey) -> bool {
    key.level + PINNED_LEVELS >= meta.levels
}

/// The tiles a cache pins: every tile of the root levels.
fn root_keys(meta: &TilesetMeta) -> Vec<TileKey> {
    (meta.levels.saturating_sub(PINNED_LEVELS)..meta.levels)
        .flat_map(|level| {
            let (across, down) = meta.level_tiles(level);
            (0..down).flat_map(move |y| (0..across).map(move |x| TileKey { level, x, y }))
        })
        .collect()
}

/// Which edges of the area a tile lies on.
#[derive(Clone, Copy, Debug)]
struct Edges {
    west: bool,
    east: bool,
    north: bool,
    south: bool,
}

/// One apron shared between colour layers: `from`'s texels next to layer `to` copied
/// into `to`'s apron on that side; `from` lies `(dx, dy)` tiles from `to`, which lies
/// on the area's `edges`.
#[derive(Clone, Copy, Debug)]
struct ApronCopy {
    from: u32,
    to: u32,
    dx: i64,
    dy: i64,
    edges: Edges,
}

impl ApronCopy {
    /// Records the copy at mip level `level`; `side` is a colour tile's side at level 0
    /// (aprons are [`COLOR_APRON`] texels there, halving with each level).
    fn record(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, side: u32, level: u32) {
        let a = COLOR_APRON >> level;
        let [t, _] = level_size(side, side, level);
        // Per axis: where the strip starts in the neighbour, where it goes in this layer,
        // and how wide it is (a layer's interior is [a, a + t)). Along the axis the two
        // tiles share, the strip takes the apron beyond an edge of the area as well.
        let span = |d: i64, low_edge: bool, high_edge: bool| match d {
            -1 => (t, 0, a),
            1 => (a, a + t, a),
            _ => {
                let start = if low_edge { 0 } else { a };
                let end = if high_edge { 2 * a + t } else { a + t };
                (start, start, end - start)
            }
        };
        let e = self.edges;
        let ((sx, tx, w), (sy, ty, h)) = (span(self.dx, e.west, e.east), span(self.dy, e.north, e.south));
        let at = |layer: u32, x: u32, y: u32| wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: level,
            origin: wgpu::Origin3d { x, y, z: layer },
            aspect: wgpu::TextureAspect::All,
        };
        let extent = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        encoder.copy_texture_to_texture(at(self.from, sx, sy), at(self.to, tx, ty), extent);
    }
}
