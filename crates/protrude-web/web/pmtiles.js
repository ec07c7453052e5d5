// A PMTiles v3 reader over HTTP range requests, for protrude's tilesets: the header,
// the directories (root and leaves, varint-coded, gzip'd or not), the JSON metadata
// and the tiles' bytes, each fetched with a `Range` header as the page needs it.
//
// Keep in sync with the Rust reader, crates/protrude/src/tileset/archive.rs (the
// layout, every check it makes) and TilesetMeta in crates/protrude/src/tileset/meta.rs
// (validate, level_tiles, has_tile, zoom); archive.rs has a note pointing here.
//
// Every failure is an ArchiveError whose title the error panel shows and whose message
// names the URL and what is wrong: never a hang (every request has a time limit) and
// never a silent blank.

import { concat, decompress } from './inflate.js';

/** Bytes of a PMTiles v3 header. */
export const HEADER_BYTES = 127;

/** The first read: the header and, in most archives, the root directory. */
const FIRST_READ_BYTES = 16384;

/** The largest directory or metadata section accepted, decompressed (archive.rs's MAX_SECTION_BYTES). */
const MAX_SECTION_BYTES = 256 * 1024 * 1024;

/** Leaf directories kept before the cache is emptied (as archive.rs does). */
const MAX_CACHED_LEAVES = 256;

/** meta.rs's FORMAT_NAME, META_VERSION, TILE_VERSION, MAX_TILE_SIDE, MAX_AREA_SIDE and HEIGHT_STEPS. */
const FORMAT_NAME = 'protrude-tileset';
const META_VERSION = 1;
const TILE_VERSION = 1;
const MAX_TILE_SIDE = 4096;
const MAX_AREA_SIDE = 1 << 24;
const HEIGHT_STEPS = 65535;

/** An archive that cannot be read: `title` is the error panel's title, the message says what is wrong and names the URL. */
export class ArchiveError extends Error {
  /** @param {string} title @param {string} message */
  constructor(title, message) {
    super(message);
    this.name = 'ArchiveError';
    this.title = title;
  }
}

const TITLE = {
  notFound: 'Tileset not found',
  unavailable: 'Tileset unavailable',
  notPmtiles: 'Not a PMTiles archive',
  truncated: 'Truncated tileset',
  noRanges: 'Server ignores range requests',
  damaged: 'Damaged tileset',
  notProtrude: 'Not a protrude tileset',
  shard: 'Unmerged tileset shard',
};

/**
 * Opens the PMTiles archive at `url`: reads and checks its header, root directory and
 * metadata (Rust's `Archive::open`).
 * @param {string} url
 * @param {{maxWholeBytes?: number, fetch?: typeof fetch, timeoutMs?: number}} [options]
 *   maxWholeBytes: the largest file kept whole when the server ignores `Range` (default 32 MiB);
 *   fetch: the fetch function (default globalThis.fetch); timeoutMs: each request's time limit (default 30 s).
 * @returns {Promise<Archive>}
 * @throws {ArchiveError} the file cannot be fetched, is not a PMTiles v3 archive, is truncated or damaged,
 *   is not a protrude tileset, is a shard's part, or the server ignores ranges and the file is larger than maxWholeBytes.
 */
export async function openArchive(url, options = {}) {
  const source = new Source(url, options);
  const first = await source.first();
  if (first.length < HEADER_BYTES) {
    throw new ArchiveError(TITLE.truncated, `${url}: ${first.length} bytes, shorter than a PMTiles header (${HEADER_BYTES}): truncated?`);
  }
  const header = parseHeader(first, url);
  if (source.length !== null) {
    for (const [name, s] of [['root directory', header.root], ['metadata', header.metadata], ['leaf directories', header.leaves], ['tile data', header.data]]) {
      if (s.offset + s.length > source.length) {
        throw new ArchiveError(TITLE.truncated, `${url}: the ${name} at ${s.offset}+${s.length} lies past the file's end (${source.length} bytes): truncated?`);
      }
    }
  }
  const rootBytes = await source.section(header.root, 'root directory', header.internalCompression);
  const root = parseDirectory(rootBytes, url, 'root directory');
  const metaBytes = await source.section(header.metadata, 'metadata', header.internalCompression);
  const meta = parseMeta(metaBytes, url);
  if (header.tileCompression !== 1) {
    throw new ArchiveError(TITLE.notProtrude, `${url}: tile compression ${header.tileCompression} (protrude tiles compress their own sections: expected 1, none)`);
  }
  return new Archive(source, header, root, meta);
}

/** An open archive: its header, its metadata, and its tiles' bytes on request. */
export class Archive {
  /** @param {Source} source @param {object} header @param {Entry[]} root @param {object} meta */
  constructor(source, header, root, meta) {
    /** @type {string} the archive's URL, as given */
    this.url = source.url;
    /** The header: {root, metadata, leaves, data} each {offset, length}; internalCompression, tileCompression, tileType, minZoom, maxZoom. */
    this.header = header;
    /** The metadata (TilesetMeta's JSON), checked. */
    this.meta = meta;
    this._source = source;
    this._root = root;
    /** @type {Map<number, Promise<Entry[]>>} leaf directories by offset */
    this._leaves = new Map();
  }

  /** @returns {string|null} a sentence when the server ignored `Range` and the whole file is kept in memory, else null */
  get warning() { return this._source.warning; }

  /** Every body byte fetched so far (header, directories, metadata, tiles). */
  get bytesFetched() { return this._source.bytesFetched; }

  /** The file's length in bytes, where the server said it (Content-Range), else null. */
  get fileLength() { return this._source.length; }

  /** Tiles along x and y at `level` (TilesetMeta::level_tiles). @returns {[number, number]} */
  levelTiles(level) {
    const m = this.meta, d = 2 ** level;
    return [Math.ceil(Math.ceil(m.width / d) / m.tile_side), Math.ceil(Math.ceil(m.height / d) / m.tile_side)];
  }

  /** Whether tile `(level, x, y)` holds any of the area (TilesetMeta::has_tile). */
  hasTile(level, x, y) {
    if (!Number.isInteger(level) || !Number.isInteger(x) || !Number.isInteger(y) || level < 0 || x < 0 || y < 0) return false;
    if (level >= this.meta.levels) return false;
    const [tx, ty] = this.levelTiles(level);
    return x < tx && y < ty;
  }

  /** The PMTiles zoom of `level` (TilesetMeta::zoom): the coarsest level is zoom 0. */
  zoom(level) { return this.meta.levels - 1 - level; }

  /**
   * The bytes of tile `(level, x, y)` (Rust's `Archive::tile_bytes`).
   * @returns {Promise<Uint8Array|null>} null where the archive has no tile there (outside the tileset included)
   * @throws {ArchiveError} a fetch fails, a leaf directory is damaged, or a range lies past the file's end
   */
  async tileBytes(level, x, y) {
    if (!this.hasTile(level, x, y)) return null;
    const id = tileId(this.zoom(level), x, y);
    let dir = this._root;
    for (let depth = 0; depth < 4; depth++) {
      const entry = findEntry(dir, id);
      if (entry === null) return null;
      if (entry.runLength > 0) return this._source.read(this.header.data, entry.offset, entry.length, 'tile');
      dir = await this._leaf(entry);
    }
    throw new ArchiveError(TITLE.damaged, `${this.url}: leaf directories nest deeper than 3`);
  }

  /** The leaf directory of `entry`, fetched once. @returns {Promise<Entry[]>} */
  _leaf(entry) {
    let dir = this._leaves.get(entry.offset);
    if (dir === undefined) {
      if (this._leaves.size >= MAX_CACHED_LEAVES) this._leaves.clear();
      dir = this._source.read(this.header.leaves, entry.offset, entry.length, 'leaf directory')
        .then((raw) => this._source.inflate(raw, 'leaf directory', this.header.internalCompression))
        .then((bytes) => parseDirectory(bytes, this.url, 'leaf directory'));
      // A failed fetch is not kept: a later call tries again.
      dir.catch(() => { if (this._leaves.get(entry.offset) === dir) this._leaves.delete(entry.offset); });
      this._leaves.set(entry.offset, dir);
    }
    return dir;
  }
}

/**
 * The PMTiles tile id of `(zoom, x, y)` (archive.rs's tile_id): the tiles of lower
 * zooms first, then the zoom's tiles along a Hilbert curve.
 */
export function tileId(zoom, x, y) {
  const base = (4 ** zoom - 1) / 3;
  const n = 2 ** zoom;
  let d = 0;
  for (let s = n / 2; s >= 1; s /= 2) {
    const rx = (x & s) > 0 ? 1 : 0, ry = (y & s) > 0 ? 1 : 0;
    d += s * s * ((3 * rx) ^ ry);
    if (ry === 0) {
      if (rx === 1) { x = n - 1 - x; y = n - 1 - y; }
      [x, y] = [y, x];
    }
  }
  return base + d;
}

/**
 * @typedef {{tileId: number, offset: number, length: number, runLength: number}} Entry
 * Tiles `tileId .. tileId + runLength` share the bytes at `offset .. offset + length` of the data section; a run length of 0
 * points at a leaf directory instead.
 */

/** The entry holding `id` (archive.rs's find), or null. @param {Entry[]} dir */
function findEntry(dir, id) {
  let lo = 0, hi = dir.length; // the first entry whose id is above `id`
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (dir[mid].tileId <= id) lo = mid + 1; else hi = mid;
  }
  if (lo === 0) return null;
  const e = dir[lo - 1];
  return e.runLength === 0 || id < e.tileId + e.runLength ? e : null;
}

/** The header (archive.rs's parse_header); lengths past 2^53 count as damage. */
function parseHeader(b, url) {
  const magic = String.fromCharCode(...b.subarray(0, 7));
  if (magic !== 'PMTiles') throw new ArchiveError(TITLE.notPmtiles, `${url}: not a PMTiles archive (no PMTiles magic)`);
  if (b[7] !== 3) throw new ArchiveError(TITLE.notPmtiles, `${url}: PMTiles version ${b[7]} (this reader knows 3)`);
  const view = new DataView(b.buffer, b.byteOffset, HEADER_BYTES);
  const u64 = (k) => {
    const v = view.getUint32(k, true) + view.getUint32(k + 4, true) * 2 ** 32;
    if (!Number.isSafeInteger(v)) throw new ArchiveError(TITLE.damaged, `${url}: a header offset or length of ${v} bytes`);
    return v;
  };
  const section = (k) => ({ offset: u64(k), length: u64(k + 8) });
  return {
    root: section(8), metadata: section(24), leaves: section(40), data: section(56),
    internalCompression: b[97], tileCompression: b[98], tileType: b[99], minZoom: b[100], maxZoom: b[101],
  };
}

/** A directory's entries (archive.rs's parse_directory). @returns {Entry[]} */
function parseDirectory(bytes, url, what) {
  const fail = (reason) => new ArchiveError(TITLE.damaged, `${url}: ${what}: ${reason}`);
  let at = 0;
  const next = () => {
    let value = 0;
    for (let scale = 1, k = 0; k < 10; k++, scale *= 128) {
      if (at >= bytes.length) throw fail('a varint runs past the directory\'s end');
      const byte = bytes[at++];
      value += (byte & 0x7f) * scale;
      if ((byte & 0x80) === 0) {
        if (!Number.isSafeInteger(value)) throw fail(`a value of ${value}, too large for this reader`);
        return value;
      }
    }
    throw fail('a varint longer than 10 bytes');
  };
  const n = next();
  // Each entry takes at least four bytes.
  if (n * 4 > bytes.length) throw fail(`${n} entries in ${bytes.length} bytes`);
  const entries = Array.from({ length: n }, () => ({ tileId: 0, offset: 0, length: 0, runLength: 0 }));
  let id = 0;
  for (const e of entries) {
    id += next();
    if (!Number.isSafeInteger(id)) throw fail('tile ids overflow');
    e.tileId = id;
  }
  for (const e of entries) e.runLength = next();
  for (const e of entries) e.length = next();
  for (let k = 0; k < n; k++) {
    const v = next();
    if (v === 0 && k > 0) {
      entries[k].offset = entries[k - 1].offset + entries[k - 1].length;
      if (!Number.isSafeInteger(entries[k].offset)) throw fail('offsets overflow');
    } else if (v === 0) {
      throw fail('the first entry\'s offset is 0');
    } else {
      entries[k].offset = v - 1;
    }
  }
  return entries;
}

/** The metadata JSON, checked as TilesetMeta::validate checks the fields the page relies on. */
function parseMeta(bytes, url) {
  const fail = (reason) => new ArchiveError(TITLE.notProtrude, `${url}: metadata: ${reason}`);
  let meta;
  try {
    meta = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(bytes));
  } catch (e) {
    throw new ArchiveError(TITLE.notProtrude, `${url}: the metadata is not a protrude tileset's (not JSON: ${e.message})`);
  }
  if (meta === null || typeof meta !== 'object' || Array.isArray(meta)) throw fail('not a JSON object');
  const uint = (v, most) => Number.isInteger(v) && v >= 0 && v <= most;
  if (meta.format !== FORMAT_NAME) throw fail(`metadata format is '${meta.format}', not '${FORMAT_NAME}'`);
  if (!uint(meta.version, 2 ** 32 - 1) || meta.version === 0 || meta.version > META_VERSION) {
    throw fail(`metadata version ${meta.version} (this reader knows 1..=${META_VERSION})`);
  }
  if (meta.tile_version !== TILE_VERSION) throw fail(`tile version ${meta.tile_version} (this reader knows ${TILE_VERSION})`);
  const side = meta.tile_side;
  if (!uint(side, MAX_TILE_SIDE) || side < 16 || (side & (side - 1)) !== 0) {
    throw fail(`tile side ${side} (a power of two in 16..=${MAX_TILE_SIDE})`);
  }
  if (!uint(meta.width, MAX_AREA_SIDE) || !uint(meta.height, MAX_AREA_SIDE) || meta.width === 0 || meta.height === 0) {
    throw fail(`area ${meta.width}x${meta.height} texels (each side 1..=${MAX_AREA_SIDE})`);
  }
  const levels = levelsFor(meta.width, meta.height, side);
  if (meta.levels !== levels) throw fail(`${meta.levels} levels for ${meta.width}x${meta.height} texels in tiles of ${side} (expected ${levels})`);
  if (!uint(meta.colour_ratio, 8) || meta.colour_ratio === 0 || side * meta.colour_ratio > 8192) {
    throw fail(`colour ratio ${meta.colour_ratio} (1..=8, and tiles of at most 8192 colour texels)`);
  }
  if (meta.height_steps !== HEIGHT_STEPS) throw fail(`height steps ${meta.height_steps} (expected ${HEIGHT_STEPS})`);
  const range = meta.height_range;
  if (!Array.isArray(range) || range.length !== 2 || !range.every((v) => uint(v, 65535))) {
    throw fail(`height range ${JSON.stringify(range)} (two quantised heights, 0..=65535)`);
  }
  if (range[0] > range[1]) throw fail(`height range [${range}] runs backwards`);
  const corner = (c) => Array.isArray(c) && c.length === 2 && c.every(Number.isFinite);
  const [lo, hi] = [meta.base_min, meta.base_max];
  if (!corner(lo) || !corner(hi) || !(lo[0] < hi[0] && lo[1] < hi[1])) {
    throw fail(`base quad ${JSON.stringify(lo)} .. ${JSON.stringify(hi)}: corners must be finite with min < max on both axes`);
  }
  if (!Number.isFinite(meta.height_scale) || meta.height_scale <= 0) {
    throw fail(`height scale ${meta.height_scale}: must be a finite number greater than 0`);
  }
  if (typeof meta.has_facade !== 'boolean') throw fail(`has_facade ${meta.has_facade} (true or false)`);
  if (meta.shard !== undefined && meta.shard !== null) {
    const s = meta.shard;
    throw new ArchiveError(TITLE.shard, `${url}: this is part ${s.index}/${s.count} of a sharded build, not a whole tileset: `
      + 'run `protrude tiles merge` on its parts and serve the merged archive');
  }
  return meta;
}

/** Levels of a `width x height` area in tiles of `side` (meta.rs's levels_for). */
function levelsFor(width, height, side) {
  let levels = 1;
  for (;;) {
    const d = 2 ** (levels - 1);
    if (Math.ceil(width / d) <= side && Math.ceil(height / d) <= side) return levels;
    levels++;
  }
}

/** The file behind an archive: range reads with every length checked, counted in bytesFetched. */
class Source {
  constructor(url, options) {
    this.url = url;
    this.maxWholeBytes = options.maxWholeBytes ?? 32 * 1024 * 1024;
    this.fetch = options.fetch ?? globalThis.fetch.bind(globalThis);
    this.timeoutMs = options.timeoutMs ?? 30000;
    /** @type {number|null} the file's length, once a response said it */
    this.length = null;
    this.bytesFetched = 0;
    /** The first bytes read (the header, usually the root directory and metadata), kept. */
    this.prefix = new Uint8Array(0);
    /** The whole file, where the server ignored `Range` and it was small enough to keep. */
    this.whole = null;
    /** @type {string|null} set when the server ignored `Range` and the whole file is kept */
    this.warning = null;
  }

  /** The first read: bytes 0..16383 (fewer in a shorter file). */
  async first() {
    this.prefix = await this.get(0, FIRST_READ_BYTES, 'header', true);
    return this.prefix;
  }

  /** `length` bytes at `offset` of `section` ({offset, length}), checked to lie inside it. */
  async read(section, offset, length, what) {
    if (offset + length > section.length || length > MAX_SECTION_BYTES) {
      throw new ArchiveError(TITLE.damaged, `${this.url}: a ${what} at ${offset}+${length} lies outside its section of ${section.length} bytes`);
    }
    return this.bytes(section.offset + offset, length, what);
  }

  /** A whole section, decompressed. */
  async section(s, what, compression) {
    return this.inflate(await this.bytes(s.offset, s.length, what), what, compression);
  }

  /** `length` bytes of the file at `start`, from memory where they were read already. */
  async bytes(start, length, what) {
    if (length === 0) return new Uint8Array(0);
    if (this.length !== null && start + length > this.length) {
      throw new ArchiveError(TITLE.truncated, `${this.url}: the ${what} at byte ${start}+${length} lies past the file's end (${this.length} bytes): truncated?`);
    }
    const held = this.whole ?? this.prefix;
    if (start + length <= held.length) return held.subarray(start, start + length);
    const body = await this.get(start, length, what, false);
    if (body.length < length) {
      throw new ArchiveError(TITLE.truncated, `${this.url}: the ${what} at byte ${start}+${length}: the server sent ${body.length} bytes: truncated?`);
    }
    return body.subarray(0, length);
  }

  /** Fetches bytes `start .. start + length` (fewer at the file's end, or all of it from a server that ignores ranges). */
  async get(start, length, what, first) {
    const url = this.url;
    const controller = new AbortController();
    const timer = setTimeout(() => controller.abort(), this.timeoutMs);
    try {
      let r;
      try {
        r = await this.fetch(url, { headers: { Range: `bytes=${start}-${start + length - 1}` }, signal: controller.signal });
      } catch (e) {
        throw new ArchiveError(TITLE.unavailable, `${url}: ${controller.signal.aborted ? `no answer in ${this.timeoutMs / 1000} s` : `cannot fetch (${e.message})`}`);
      }
      if (r.status === 416) {
        const len = /\/(\d+)\s*$/.exec(r.headers.get('Content-Range') ?? '');
        if (len) this.length = Number(len[1]);
        const size = len ? `the file is ${len[1]} bytes` : 'the file is shorter';
        throw new ArchiveError(TITLE.truncated, `${url}: the ${what} at byte ${start} lies past the file's end (HTTP 416: ${size}): truncated?`);
      }
      if (r.status === 404 || r.status === 410) throw new ArchiveError(TITLE.notFound, `${url}: HTTP ${r.status} ${r.statusText}`.trimEnd());
      if (!r.ok) throw new ArchiveError(TITLE.unavailable, `${url}: HTTP ${r.status} ${r.statusText}`.trimEnd());
      if (r.status === 200) return this.keepWhole(r, start, length, first);
      if (r.status !== 206) throw new ArchiveError(TITLE.unavailable, `${url}: HTTP ${r.status} to a range request (expected 206)`);
      const range = /^bytes (\d+)-(\d+)\/(\d+|\*)$/.exec((r.headers.get('Content-Range') ?? '').trim());
      if (range && range[3] !== '*') this.length = Number(range[3]);
      if (range && Number(range[1]) !== start) {
        throw new ArchiveError(TITLE.unavailable, `${url}: asked for bytes from ${start}, the server sent ${range[0]}`);
      }
      const body = await this.body(r, length);
      if (body.length > length) throw new ArchiveError(TITLE.unavailable, `${url}: asked for ${length} bytes at ${start}, the server sent more`);
      return body;
    } catch (e) {
      if (e instanceof ArchiveError) throw e;
      throw new ArchiveError(TITLE.unavailable, `${url}: reading the ${what}: ${controller.signal.aborted ? `no answer in ${this.timeoutMs / 1000} s` : e.message}`);
    } finally {
      clearTimeout(timer);
    }
  }

  /** A 200 answer to a range request: the whole file, kept when small enough. */
  async keepWhole(r, start, length, first) {
    const refuse = (size) => new ArchiveError(TITLE.noRanges, `${this.url}: this server ignores HTTP range requests and the file is ${size}, `
      + `more than the ${this.maxWholeBytes} bytes this page keeps whole; serve the archive from a host that answers them, `
      + 'e.g. `protrude web --serve`, any object store, nginx; Python\'s http.server does not');
    const declared = Number(r.headers.get('Content-Length') ?? NaN);
    if (declared > this.maxWholeBytes) {
      r.body?.cancel().catch(() => {});
      throw refuse(`${declared} bytes`);
    }
    const whole = await this.body(r, this.maxWholeBytes);
    if (whole.length > this.maxWholeBytes) throw refuse('larger');
    this.whole = whole;
    this.length = whole.length;
    this.warning = `${this.url}: this server ignores HTTP range requests, so the whole archive (${whole.length} bytes) was read and kept; `
      + 'larger tilesets need a host that answers them (e.g. `protrude web --serve`, an object store, nginx)';
    if (start + length > whole.length && !first) {
      throw new ArchiveError(TITLE.truncated, `${this.url}: bytes ${start}+${length} lie past the file's end (${whole.length} bytes): truncated?`);
    }
    return whole.subarray(start, Math.min(start + length, whole.length));
  }

  /** A response's body, read until its end or until it passes `most` bytes (then more than `most` are returned, and the rest cancelled). */
  async body(r, most) {
    const chunks = [];
    let total = 0;
    if (r.body === null) return new Uint8Array(0);
    const reader = r.body.getReader();
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      chunks.push(value);
      total += value.length;
      this.bytesFetched += value.length;
      if (total > most) { reader.cancel().catch(() => {}); break; }
    }
    return concat(chunks, total);
  }

  /** A directory or metadata section decompressed as the header's internal compression says. */
  async inflate(raw, what, compression) {
    if (compression === 1) return raw;
    if (compression !== 2) {
      throw new ArchiveError(TITLE.damaged, `${this.url}: internal compression ${compression} (this reader knows 1, none, and 2, gzip)`);
    }
    let out;
    try {
      out = await decompress(raw, 'gzip', MAX_SECTION_BYTES);
    } catch (e) {
      throw new ArchiveError(TITLE.damaged, `${this.url}: the ${what} does not decompress: ${e.message}`);
    }
    if (out.length > MAX_SECTION_BYTES) throw new ArchiveError(TITLE.damaged, `${this.url}: the ${what} decompresses to more than ${MAX_SECTION_BYTES} bytes`);
    return out;
  }
}

