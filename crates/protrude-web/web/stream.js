// A tileset streamed into a GPU tile cache of fixed size: the page's twin of the native
// streaming renderer (protrude_gpu::stream, with protrude::tileset::{cache, table};
// keep in sync). Each frame:
// 1. lod.js selects the tiles to draw, each at the level its screen-space error allows;
// 2. those not resident are fetched (HTTP range requests, pmtiles.js), nearest first,
//    a few at a time, and decoded into a slot's layers (tile.js);
// 3. arrived tiles are written into cache slots (array layers), reclaimed by least
//    recent use; the root levels are pinned, so every tile has a resident ancestor;
// 4. the tile table says, per level-0 tile, which slot and level it is drawn from: its
//    own, or until it arrives its nearest resident ancestor's. The shaders (STREAMED)
//    read the ground through it, so a frame never has a hole and never waits.

import { keyName, levelTiles, parentOf, select, LodView } from './lod.js';
import { decodeTile, slotLayers } from './tile.js';

/** Slots of `slotBytes` that fit `cacheBytes`: cache::slots_for. */
export const slotsFor = (cacheBytes, slotBytes) => Math.floor(cacheBytes / Math.max(1, slotBytes));

/** Every tile of the root levels (the top `pinnedLevels`): stream.rs's root_keys. */
export function rootKeys(meta, pinnedLevels) {
  const keys = [];
  for (let level = Math.max(0, meta.levels - pinnedLevels); level < meta.levels; level++) {
    const [across, down] = levelTiles(meta, level);
    for (let y = 0; y < down; y++) for (let x = 0; x < across; x++) keys.push({ level, x, y });
  }
  return keys;
}

/** Every slot is pinned or used by the frame being drawn. */
export class CacheFull extends Error {
  constructor(capacity) { super(`the tile cache's ${capacity} slots are all pinned or in use by this frame`); this.capacity = capacity; }
}

/** A fixed-size cache's slots, by least-recent use (cache::SlotCache). */
export class SlotCache {
  constructor(capacity) {
    this.capacity = capacity;
    this.entries = new Map();
    this.free = [];
    for (let s = capacity - 1; s >= 0; s--) this.free.push(s);
    this.frame = 1;
  }

  get size() { return this.entries.size; }
  beginFrame() { this.frame += 1; }
  contains(key) { return this.entries.has(keyName(key)); }

  /** The slot of `key`, marking it used by this frame. */
  get(key) {
    const e = this.entries.get(keyName(key));
    if (!e) return undefined;
    e.lastUsed = this.frame;
    return e.slot;
  }

  /** The slot of `key`, without marking it used. */
  peek(key) { return this.entries.get(keyName(key))?.slot; }

  /** The nearest held of `key` and its ancestors, [key, slot], marking it used (`mark`) or not. */
  ancestor(key, levels, mark) {
    for (let k = key; k; k = parentOf(k, levels)) {
      const slot = mark ? this.get(k) : this.peek(k);
      if (slot !== undefined) return [k, slot];
    }
    return null;
  }

  /**
   * Gives `key` a slot (its own if held), used by this frame, pinned if asked: a free
   * slot, or the least recently used that is neither pinned nor used by this frame (the
   * lower key first among equals). Returns { slot, evicted } or throws CacheFull.
   */
  insert(key, pinned) {
    const name = keyName(key);
    const held = this.entries.get(name);
    if (held) {
      held.lastUsed = this.frame;
      held.pinned ||= pinned;
      return { slot: held.slot, evicted: null };
    }
    let slot = this.free.pop(), evicted = null;
    if (slot === undefined) {
      let victim = null;
      for (const e of this.entries.values()) {
        if (e.pinned || e.lastUsed >= this.frame) continue;
        if (!victim || e.lastUsed < victim.lastUsed || (e.lastUsed === victim.lastUsed && compareKeys(e.key, victim.key) < 0)) victim = e;
      }
      if (!victim) throw new CacheFull(this.capacity);
      this.entries.delete(keyName(victim.key));
      slot = victim.slot;
      evicted = victim.key;
    }
    this.entries.set(name, { key, slot, lastUsed: this.frame, pinned });
    return { slot, evicted };
  }
}

/** TileKey's order: level, then x, then y. */
const compareKeys = (a, b) => a.level - b.level || a.x - b.x || a.y - b.y;

/** The selected tiles not held, nearest first, then coarser, then by key: cache::load_order. */
export function loadOrder(tiles, cache) {
  return tiles.filter((t) => !cache.contains(t.key))
    .sort((a, b) => a.depth - b.depth || b.key.level - a.key.level || compareKeys(a.key, b.key))
    .map((t) => t.key);
}

/** A tile table entry: bit 31 set, the level in bits 24-28, the slot in 0-23 (table::TableEntry). */
const entry = (slot, level) => ((1 << 31) | ((level & 31) << 24) | (slot & 0xffffff)) >>> 0;

/**
 * The tile table of a selection (table::TileTable::build, then fill_empty): a word per
 * level-0 tile, row-major, each selected tile's cells pointing at its slot or its
 * nearest resident ancestor's (marked used); then cells still empty (outside the
 * frustum) at their nearest resident ancestor, unmarked, for shadow rays.
 */
export function tileTable(meta, selection, cache) {
  const [width, height] = levelTiles(meta, 0);
  const words = new Uint32Array(width * height);
  let fromAncestor = 0;
  for (const t of selection.tiles) {
    const found = cache.ancestor(t.key, meta.levels, true);
    if (!found) continue;
    const [drawn, slot] = found;
    if (keyName(drawn) !== keyName(t.key)) fromAncestor += 1;
    const e = entry(slot, drawn.level), span = 2 ** t.key.level;
    const [x0, y0] = [t.key.x * span, t.key.y * span];
    for (let cy = y0; cy < Math.min(y0 + span, height); cy++) words.fill(e, cy * width + x0, cy * width + Math.min(x0 + span, width));
  }
  for (let cy = 0; cy < height; cy++) for (let cx = 0; cx < width; cx++) {
    const i = cy * width + cx;
    if (words[i]) continue;
    const found = cache.ancestor({ level: 0, x: cx, y: cy }, meta.levels, false);
    if (found) words[i] = entry(found[1], found[0].level);
  }
  return { words, width, height, fromAncestor };
}

/** How far ahead a moving camera's tiles are asked for, in frames of its last motion (the viewer's PREFETCH_FRAMES). */
export const PREFETCH_FRAMES = 10;

/**
 * Where a camera that moved from `before` to `now` in one frame will be in
 * PREFETCH_FRAMES frames, going on as it went (the viewer's ahead_of); null where it did
 * not move or that camera would not be valid.
 */
export function aheadOf(before, now) {
  const step = now.eye.map((v, i) => v - before.eye[i]), turn = now.target.map((v, i) => v - before.target[i]);
  if (step.every((v) => v === 0) && turn.every((v) => v === 0)) return null;
  const ahead = Object.create(Object.getPrototypeOf(now));
  Object.assign(ahead, now, {
    eye: now.eye.map((v, i) => Math.fround(v + step[i] * PREFETCH_FRAMES)),
    target: now.target.map((v, i) => Math.fround(v + turn[i] * PREFETCH_FRAMES)),
  });
  return ahead.problem() ? null : ahead;
}

/** How many requests the page keeps in flight (a browser's connections to one host). */
const IN_FLIGHT = 6;

/**
 * A tileset drawn from a fixed-size GPU tile cache (the module's comment). `textures`
 * are the scene's ground textures, `slots` layers deep (heightmap with its pyramid, color,
 * facadeMap) and the tile table; `options` { maxErrorPx, slots, pinnedLevels, apron,
 * colourSide (a colour tile's side at mip 0, apron excluded), mipLevels }.
 */
export class TileStream {
  constructor(device, archive, textures, options) {
    Object.assign(this, { device, archive, textures, options });
    this.meta = archive.meta;
    this.cache = new SlotCache(options.slots);
    this.tallest = new Map();
    this.failed = new Map();
    this.pending = new Map();
    this.queue = [];
    this.arrived = [];
    this.waiters = [];
    this.onArrival = () => {};
  }

  /**
   * Loads the root tile, so a first frame can be drawn from it alone (on a slow link, a
   * tile's bytes rather than a level's); the rest of the pinned root levels are asked
   * for after each frame's own tiles until they are in. A root that fails is an error:
   * nothing would be left to fall back on.
   */
  async openRoot() {
    const keys = rootKeys(this.meta, this.options.pinnedLevels);
    this.pinned = new Set(keys.map(keyName));
    this.unpinned = keys.slice(0, -1);
    const root = await this.read(keys[keys.length - 1]);
    if (root.error) throw rootFailure(this.archive, root);
    this.accept(root);
  }

  /** Reads, decodes and lays out one tile: { key, layers } or { key, error }. */
  async read(key) {
    try {
      const bytes = await this.archive.tileBytes(key.level, key.x, key.y);
      if (!bytes) return { key, error: 'missing from the archive' };
      const tile = await decodeTile(bytes, this.meta.tile_side, this.meta.colour_ratio);
      if (tile.level !== key.level) return { key, error: `the tile says it is of level ${tile.level}` };
      return { key, layers: slotLayers(tile, this.meta.tile_side, this.meta.colour_ratio) };
    } catch (e) {
      // An archive that cannot be read at all (a truncated file, a server gone) is the
      // caller's to show; one tile's bad bytes are that tile's failure.
      if (e.title) throw e;
      return { key, error: e.message ?? String(e) };
    }
  }

  /** Asks for `keys` (most needed first), replacing what was queued and not started. */
  want(keys) {
    this.queue = keys.filter((k) => !this.pending.has(keyName(k)) && !this.failed.has(keyName(k)) && !this.cache.contains(k));
    this.pump();
  }

  pump() {
    while (this.pending.size < IN_FLIGHT && this.queue.length) {
      const key = this.queue.shift();
      const name = keyName(key);
      if (this.pending.has(name) || this.cache.contains(key)) continue;
      const job = this.read(key).then((loaded) => {
        this.pending.delete(name);
        this.arrived.push(loaded);
        this.pump();
        this.onArrival();
        for (const w of this.waiters.splice(0)) w();
      }, (e) => {
        this.pending.delete(name);
        this.fatal = e;
        this.onArrival();
        for (const w of this.waiters.splice(0)) w();
      });
      this.pending.set(name, job);
    }
  }

  /**
   * Makes the scene ready to draw `camera` on a width x height image: selects, asks
   * for what is missing, writes at most `uploads` arrived tiles (all, waiting for every
   * selected tile, when `uploads` is 'complete'), and writes the tile table. Returns
   * what the frame drew: { perLevel, tiles (their names), fromAncestor, loaded, pending,
   * resident, failures }. With `fetch` false nothing is asked for (the first frame, drawn
   * from the roots before the page spends its time on anything else); `ahead`, a camera
   * where this one is going, has its tiles asked for after the frame's.
   */
  async prepare(camera, width, height, uploads, fetch = true, ahead = null) {
    if (this.fatal) throw this.fatal;
    this.cache.beginFrame();
    const view = new LodView(camera, width, height);
    const selection = select(this.meta, view, this.options.maxErrorPx, (name) => this.tallest.get(name));
    for (const t of selection.tiles) this.cache.ancestor(t.key, this.meta.levels, true);
    const missing = loadOrder(selection.tiles, this.cache).filter((k) => !this.failed.has(keyName(k)));
    // The pinned levels still missing come after the frame's own tiles, and after them
    // what the view `ahead` (where the camera is going) will need: prefetch along the
    // motion, as the viewer does (TileStream::prepare_ahead).
    this.unpinned = this.unpinned.filter((k) => !this.cache.contains(k));
    const later = ahead ? loadOrder(select(this.meta, new LodView(ahead, width, height), this.options.maxErrorPx, (name) => this.tallest.get(name)).tiles, this.cache) : [];
    const wanted = [...missing, ...this.unpinned, ...later.filter((k) => !this.failed.has(keyName(k)))]
      .filter((k) => !this.arrived.some((l) => keyName(l.key) === keyName(k)));
    if (fetch) this.want(wanted);
    const frame = { perLevel: selection.perLevel, loaded: 0, failures: [] };
    if (uploads === 'complete') {
      // Complete: the frame's tiles and the pinned levels, all in, as natively.
      const waiting = new Set([...missing, ...this.unpinned].map(keyName));
      for (;;) {
        for (const l of this.arrived.splice(0)) {
          waiting.delete(keyName(l.key));
          this.accept(l, frame);
        }
        if (this.fatal) throw this.fatal;
        if (!waiting.size) break;
        await new Promise((resolve) => this.waiters.push(resolve));
      }
    } else {
      for (const l of this.arrived.splice(0, uploads)) {
        try { this.accept(l, frame); } catch (e) { if (!(e instanceof CacheFull)) throw e; }
      }
    }
    const table = tileTable(this.meta, selection, this.cache);
    this.device.queue.writeTexture({ texture: this.textures.tileTable }, table.words, { bytesPerRow: table.width * 4, rowsPerImage: table.height }, [table.width, table.height, 1]);
    return {
      ...frame,
      tiles: selection.tiles.map((t) => keyName(t.key)),
      fromAncestor: table.fromAncestor,
      pending: this.pending.size + this.queue.length + this.arrived.length,
      resident: this.cache.size,
    };
  }

  /**
   * Takes one finished read: writes it into a slot (pinned if it is of the root levels)
   * and shares aprons, or records its failure; a root level's failure is the stream's.
   */
  accept(loaded, frame) {
    const name = keyName(loaded.key);
    const pinned = this.pinned.has(name);
    if (loaded.error && pinned) {
      this.fatal = rootFailure(this.archive, loaded);
      throw this.fatal;
    }
    if (loaded.error) {
      if (!this.failed.has(name)) frame?.failures.push({ key: loaded.key, error: loaded.error });
      this.failed.set(name, loaded.error);
      return;
    }
    const placed = this.cache.insert(loaded.key, pinned);
    if (placed.evicted) this.tallest.delete(keyName(placed.evicted));
    this.writeSlot(placed.slot, loaded.layers);
    this.tallest.set(name, loaded.layers.tallest);
    this.shareAprons(loaded.key, placed.slot);
    if (frame) frame.loaded += 1;
  }

  /** Writes a tile's layers into slot `slot` (gpu_scene.rs's write_slot). */
  writeSlot(slot, layers) {
    const q = this.device.queue, T = this.textures, side = this.meta.tile_side;
    const layer = (texture, data, w, h, bytes, mipLevel = 0) => q.writeTexture({ texture, mipLevel, origin: [0, 0, slot] }, data,
      { bytesPerRow: w * bytes, rowsPerImage: h }, [w, h, 1]);
    layer(T.heightmap, layers.heights, T.heightmap.width, T.heightmap.height, 4);
    layers.colour.forEach((m, level) => layer(T.color, m.bytes, m.width, m.height, 4, level));
    if (layers.facade) layer(T.facadeMap, layers.facade, side, side, 4);
  }

  /**
   * Copies each resident neighbour's texels of the same level into the apron of `key`'s
   * colour layer, and `key`'s into theirs, at every mip level (stream.rs's share_aprons
   * and ApronCopy): the aprons a whole upload fills from the whole texture.
   */
  shareAprons(key, slot) {
    const [across, down] = levelTiles(this.meta, key.level);
    const { apron, colourSide: side, mipLevels } = this.options;
    const texture = this.textures.color;
    const encoder = this.device.createCommandEncoder({ label: 'aprons' });
    const edges = (x, y) => ({ west: x === 0, east: x + 1 === across, north: y === 0, south: y + 1 === down });
    for (const [dx, dy] of [[-1, -1], [0, -1], [1, -1], [-1, 0], [1, 0], [-1, 1], [0, 1], [1, 1]]) {
      const [nx, ny] = [key.x + dx, key.y + dy];
      if (nx < 0 || ny < 0 || nx >= across || ny >= down) continue;
      const other = this.cache.peek({ level: key.level, x: nx, y: ny });
      if (other === undefined) continue;
      for (let level = 0; level < mipLevels; level++) {
        apronCopy(encoder, texture, side, apron, level, other, slot, dx, dy, edges(key.x, key.y));
        apronCopy(encoder, texture, side, apron, level, slot, other, -dx, -dy, edges(nx, ny));
      }
    }
    this.device.queue.submit([encoder.finish()]);
  }

  /** The GPU bytes of the cache's textures (every slot, filled or not) and the table. */
  gpuBytes() {
    const [w, h] = levelTiles(this.meta, 0);
    return this.options.slots * this.options.slotBytes + w * h * 4;
  }
}

/** The error of a root-level tile that failed (a panel: nothing is left to fall back on). */
function rootFailure(archive, loaded) {
  return Object.assign(new Error(`root tile ${keyName(loaded.key)} (level/x/y) of ${archive.url}: ${loaded.error}`), { title: 'Tileset unreadable' });
}

/**
 * One apron copy (ApronCopy::record): the texels of layer `from` next to layer `to`
 * (`from` lying (dx, dy) tiles from `to`, which lies on the area's `edges`) into `to`'s
 * apron on that side, at mip `level`. Along a shared axis the strip takes the apron
 * beyond an edge of the area as well.
 */
function apronCopy(encoder, texture, side, apron, level, from, to, dx, dy, edges) {
  const a = apron >> level, t = Math.max(1, side >> level);
  const span = (d, lowEdge, highEdge) => {
    if (d === -1) return [t, 0, a];
    if (d === 1) return [a, a + t, a];
    const start = lowEdge ? 0 : a, end = highEdge ? 2 * a + t : a + t;
    return [start, start, end - start];
  };
  const [sx, tx, w] = span(dx, edges.west, edges.east), [sy, ty, h] = span(dy, edges.north, edges.south);
  encoder.copyTextureToTexture({ texture, mipLevel: level, origin: [sx, sy, from] }, { texture, mipLevel: level, origin: [tx, ty, to] }, [w, h, 1]);
}
