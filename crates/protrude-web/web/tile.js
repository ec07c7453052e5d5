// One protrude tile: its bytes decoded (decodeTile) and the layers one GPU cache slot
// holds made of it (slotLayers), the same values the native streamer writes.
//
// Keep in sync with (each of those Rust files has a note pointing here):
// - decodeTile: TileData::decode in crates/protrude/src/tileset/tile.rs;
// - slotLayers: slot_layers in crates/protrude-gpu/src/slot.rs, with TileGrid::layer_texels
//   (crates/protrude-gpu/src/tiles.rs), pyramid::tile_layer and LayerLayout (pyramid.rs) and
//   mips::box_chain (mips.rs);
// - COLOR_MIP_LEVELS and COLOR_APRON: crates/protrude-gpu/src/mips.rs.

import { decompress } from './inflate.js';

/** The colour layers' mip levels, level 0 included (mips.rs's COLOR_MIP_LEVELS). */
export const COLOR_MIP_LEVELS = 5;
/** Texels of apron around each colour layer (mips.rs's COLOR_APRON). */
export const COLOR_APRON = 1 << (COLOR_MIP_LEVELS - 1);

const TILE_VERSION = 1;
const HEADER_BYTES = 24;
const SECTION = { heights: 1, meanHeights: 2, colourJpeg: 3, colourRaw: 4, facade: 5 };

/** A tile that does not decode: the message says what is wrong. */
export class TileError extends Error {
  constructor(message) { super(message); this.name = 'TileError'; }
}

/**
 * @typedef {object} Tile A decoded tile (TileData), padding included.
 * @property {number} level
 * @property {number} side height texels a side
 * @property {number} colourRatio colour texels per height texel
 * @property {number} validWidth columns inside the area
 * @property {number} validHeight rows inside the area
 * @property {Uint16Array} heights maximum heights, side², quantised
 * @property {Uint16Array|null} meanHeights mean heights (levels above 0), or null
 * @property {Uint8Array} colour RGBA, (side·ratio)², alpha 255 (Rust keeps RGB)
 * @property {Uint8Array|null} facade facade map RGBA, side², or null
 * @property {number} tallest the tallest quantised height
 */

/**
 * Decodes a tile; `side` and `colourRatio` are the tileset's, which every tile must
 * repeat. Mirrors TileData::decode (tile.rs): the same checks, in the same order.
 * @param {Uint8Array} bytes
 * @param {number} side
 * @param {number} colourRatio
 * @returns {Promise<Tile>}
 * @throws {TileError} any damage: magic, version, sizes, section lengths, inflated sizes, JPEG
 */
export async function decodeTile(bytes, side, colourRatio) {
  if (bytes.length < HEADER_BYTES) throw new TileError(`${bytes.length} bytes, shorter than a tile header (${HEADER_BYTES})`);
  if (bytes[0] !== 0x50 || bytes[1] !== 0x52 || bytes[2] !== 0x54 || bytes[3] !== 0x54) throw new TileError('not a protrude tile (no PRTT magic)');
  if (bytes[4] !== TILE_VERSION) throw new TileError(`tile format version ${bytes[4]}, this reader knows ${TILE_VERSION}`);
  const u16 = (k) => bytes[k] | (bytes[k + 1] << 8);
  const h = { level: bytes[5], colourRatio: bytes[6], side: u16(8), validWidth: u16(10), validHeight: u16(12), tallest: u16(14) };
  if (h.side === 0 || h.colourRatio === 0) throw new TileError('zero side or colour ratio');
  if (h.validWidth === 0 || h.validHeight === 0 || h.validWidth > h.side || h.validHeight > h.side) {
    throw new TileError(`valid part ${h.validWidth}x${h.validHeight} does not fit a tile of side ${h.side}`);
  }
  if (h.side !== side || h.colourRatio !== colourRatio) {
    throw new TileError(`tile of side ${h.side} and colour ratio ${h.colourRatio} in a tileset of side ${side} and ratio ${colourRatio}`);
  }
  const cs = side * colourRatio;
  const sections = tileSections(bytes);
  if (sections.length !== bytes[7]) throw new TileError(`${sections.length} sections where the header says ${bytes[7]}: truncated?`);
  const tile = {
    level: h.level, side, colourRatio, validWidth: h.validWidth, validHeight: h.validHeight,
    heights: null, meanHeights: null, colour: null, facade: null, tallest: 0,
  };
  // Every section decodes at once; the results are taken in order, so the error is
  // the first section's, as in Rust.
  const steps = [];
  let colourSeen = false;
  for (const [kind, body] of sections) {
    let step = null;
    if (kind === SECTION.heights) {
      step = unzlib(body, side * side * 2, 'heights').then((raw) => (t) => { t.heights = undeltaRows(raw, side); });
    } else if (kind === SECTION.meanHeights) {
      step = unzlib(body, side * side * 2, 'mean heights').then((raw) => (t) => { t.meanHeights = undeltaRows(raw, side); });
    } else if ((kind === SECTION.colourJpeg || kind === SECTION.colourRaw) && colourSeen) {
      step = Promise.reject(new TileError('two colour sections'));
    } else if (kind === SECTION.colourJpeg) {
      colourSeen = true;
      step = unjpeg(body, cs).then((rgba) => (t) => { t.colour = rgba; });
    } else if (kind === SECTION.colourRaw) {
      colourSeen = true;
      step = unzlib(body, cs * cs * 3, 'colour').then((raw) => (t) => { t.colour = rgbToRgba(raw); });
    } else if (kind === SECTION.facade) {
      step = unzlib(body, side * side * 4, 'facade map').then((raw) => (t) => { t.facade = raw; });
    } // else a later version's layer
    if (step !== null) {
      step.catch(() => {}); // taken below, in order
      steps.push(step);
    }
  }
  for (const step of steps) (await step)(tile);
  if (tile.heights === null) throw new TileError('no heights section');
  if (tile.colour === null) throw new TileError('no colour section');
  let tallest = 0;
  for (let k = 0; k < tile.heights.length; k++) if (tile.heights[k] > tallest) tallest = tile.heights[k];
  if (tallest !== h.tallest) throw new TileError(`header says tallest ${h.tallest} but the heights' tallest is ${tallest}`);
  tile.tallest = tallest;
  return tile;
}

/** The sections of a tile, [kind, body], checked to lie inside the bytes (tile.rs's sections). */
function tileSections(bytes) {
  const out = [];
  let at = HEADER_BYTES;
  while (at < bytes.length) {
    if (bytes.length - at < 8) throw new TileError(`a section header at byte ${at} is cut short`);
    const kind = bytes[at];
    const len = (bytes[at + 4] | (bytes[at + 5] << 8) | (bytes[at + 6] << 16) | (bytes[at + 7] << 24)) >>> 0;
    at += 8;
    if (len > bytes.length - at) throw new TileError(`section ${kind} of ${len} bytes runs past the tile's end`);
    out.push([kind, bytes.subarray(at, at + len)]);
    at += len;
  }
  return out;
}

/** Inflates a zlib body to exactly `expected` bytes (tile.rs's unzlib); more or fewer is damage. */
async function unzlib(body, expected, what) {
  let out;
  try {
    out = await decompress(body, 'deflate', expected);
  } catch (e) {
    throw new TileError(`${what} do not inflate: ${e.message}`);
  }
  if (out.length !== expected) throw new TileError(`${what} inflate to ${out.length > expected ? `more than ${expected}` : out.length} bytes, expected ${expected}`);
  return out;
}

/** Rows of little-endian u16 deltas (each row's first value as is) back to values (tile.rs's undelta_rows). */
function undeltaRows(raw, side) {
  const out = new Uint16Array(side * side);
  for (let j = 0; j < side; j++) {
    let prev = 0;
    const row = j * side;
    for (let i = 0; i < side; i++) {
      const k = (row + i) * 2;
      prev = (prev + (raw[k] | (raw[k + 1] << 8))) & 0xffff;
      out[row + i] = prev;
    }
  }
  return out;
}

function rgbToRgba(rgb) {
  const n = rgb.length / 3;
  const out = new Uint8Array(n * 4);
  for (let k = 0, s = 0, d = 0; k < n; k++, s += 3, d += 4) {
    out[d] = rgb[s]; out[d + 1] = rgb[s + 1]; out[d + 2] = rgb[s + 2]; out[d + 3] = 255;
  }
  return out;
}

/** A JPEG colour section as RGBA, `cs` texels a side (tile.rs's unjpeg): the browser's decoder, no colour management. */
async function unjpeg(body, cs) {
  let bitmap;
  try {
    bitmap = await createImageBitmap(new Blob([body], { type: 'image/jpeg' }), { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  } catch (e) {
    throw new TileError(`colour does not decode as JPEG: ${e.message}`);
  }
  try {
    if (bitmap.width !== cs || bitmap.height !== cs) throw new TileError(`colour is ${bitmap.width}x${bitmap.height}, expected ${cs}x${cs}`);
    const ctx = new OffscreenCanvas(cs, cs).getContext('2d', { willReadFrequently: true });
    ctx.drawImage(bitmap, 0, 0);
    const data = ctx.getImageData(0, 0, cs, cs).data;
    return new Uint8Array(data.buffer, data.byteOffset, data.length);
  } finally {
    bitmap.close();
  }
}

/**
 * @typedef {object} SlotLayers One tile's layers as a cache slot holds them (slot.rs's SlotLayers).
 * @property {Float32Array} heights the heightmap layer, (side + side/2) x side: heightmap units, side² (a short
 *   tile's padding repeats its last column and row), with the maximum pyramid beside them (pyramid.rs's tile_layer)
 * @property {{bytes: Uint8Array, width: number, height: number}[]} colour RGBA: level 0 with its apron, then its box-filtered mip levels
 * @property {Uint8Array|null} facade the facade map RGBA, side², or null
 * @property {number} tallest the tile's tallest quantised height
 */

/**
 * The layers of decoded `tile` in a tileset of `side`-texel tiles with `colourRatio`
 * colour texels per height texel; mirrors slot_layers (slot.rs), the same values.
 * @param {Tile} tile
 * @param {number} side
 * @param {number} colourRatio
 * @returns {SlotLayers}
 * @throws {Error} a tile whose sizes disagree with the tileset's
 */
export function slotLayers(tile, side, colourRatio) {
  const vw = tile.validWidth, vh = tile.validHeight;
  if (tile.side !== side || tile.colourRatio !== colourRatio || vw === 0 || vh === 0 || vw > side || vh > side) {
    throw new TileError(`a ${tile.side}x${tile.side} texel tile (${vw}x${vh} valid, colour ratio ${tile.colourRatio}) in a tileset of ${side}-texel tiles, ratio ${colourRatio}`);
  }
  const q = tile.heights;
  // Heights: the valid part, its last column and row repeated (TileGrid::layer_texels, no
  // apron), in a layer with room for the pyramid to their right.
  const values = heightValues();
  const width = side + (side >> 1);
  const heights = new Float32Array(width * side);
  for (let y = 0; y < side; y++) {
    const src = Math.min(y, vh - 1) * side, dst = y * width;
    for (let x = 0; x < vw; x++) heights[dst + x] = values[q[src + x]];
    const edge = values[q[src + vw - 1]];
    for (let x = vw; x < side; x++) heights[dst + x] = edge;
  }
  writePyramid(heights, width, q, side, vw, vh);
  const cs = side * colourRatio;
  const colour = [apronLayer(tile.colour, cs, vw * colourRatio, vh * colourRatio, COLOR_APRON)];
  colour.push(...boxChain(colour[0].bytes, colour[0].width, colour[0].height, COLOR_MIP_LEVELS));
  const facade = tile.facade === null ? null : apronLayer(tile.facade, side, vw, vh, 0).bytes;
  return { heights, colour, facade, tallest: tile.tallest };
}

let HEIGHT_VALUES = null;
/** height_value(q) = q / 65535 as an f32, for every q (region.rs). */
function heightValues() {
  if (HEIGHT_VALUES === null) {
    HEIGHT_VALUES = new Float32Array(65536);
    for (let v = 0; v < 65536; v++) HEIGHT_VALUES[v] = v / 65535;
  }
  return HEIGHT_VALUES;
}

/**
 * Writes the maximum pyramid of a tile into its heightmap layer `out` (`width` texels a
 * row; pyramid.rs's tile_layer of a grid of the valid part in one tile): level 1 to the
 * right of the heights, the others in a row below it (LayerLayout); padding counts as
 * height 0. Heights are compared as quantised values (height_value is increasing), so
 * each cell's maximum and minimum are exact; a cell holds its maximum's value, negated
 * where it is flat (the sign bit: PyramidCell::encode; flat open ground is -0).
 */
function writePyramid(out, width, q, side, vw, vh) {
  const half = side >> 1;
  if (half === 0) return;
  const values = heightValues();
  // Level 1 from the heights, padding 0.
  let n = half;
  let max = new Uint16Array(n * n), min = new Uint16Array(n * n);
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      let hi = 0, lo = 65535;
      for (let dy = 0; dy < 2; dy++) {
        const y = 2 * j + dy;
        for (let dx = 0; dx < 2; dx++) {
          const x = 2 * i + dx;
          const v = x < vw && y < vh ? q[y * side + x] : 0;
          if (v > hi) hi = v;
          if (v < lo) lo = v;
        }
      }
      max[j * n + i] = hi;
      min[j * n + i] = lo;
    }
  }
  for (let level = 1; ; level++) {
    const [ox, oy] = level === 1 ? [side, 0] : [side + half - (side >> (level - 1)), half];
    for (let j = 0; j < n; j++) {
      for (let i = 0; i < n; i++) {
        const k = j * n + i;
        const v = values[max[k]];
        out[(oy + j) * width + ox + i] = max[k] === min[k] ? -v : v;
      }
    }
    if (n === 1) break;
    const m = n >> 1;
    const nmax = new Uint16Array(m * m), nmin = new Uint16Array(m * m);
    for (let j = 0; j < m; j++) {
      for (let i = 0; i < m; i++) {
        const a = 2 * j * n + 2 * i, b = a + n;
        nmax[j * m + i] = Math.max(max[a], max[a + 1], max[b], max[b + 1]);
        nmin[j * m + i] = Math.min(min[a], min[a + 1], min[b], min[b + 1]);
      }
    }
    [max, min, n] = [nmax, nmin, m];
  }
}

/**
 * The RGBA layer of a tile's `vw x vh` valid part (`texels`, `stride` texels a row) in
 * a layer of `stride + 2 apron` texels a side, its edges repeated into the apron and the
 * padding (TileGrid::layer_texels of layer 0).
 */
function apronLayer(texels, stride, vw, vh, apron) {
  const side = stride + 2 * apron;
  const n = stride * stride;
  const src = texels.byteOffset % 4 === 0 ? new Uint32Array(texels.buffer, texels.byteOffset, n)
    : new Uint32Array(texels.slice(0, n * 4).buffer);
  const out = new Uint32Array(side * side);
  const xs = new Int32Array(side);
  for (let x = 0; x < side; x++) xs[x] = Math.min(Math.max(x - apron, 0), vw - 1);
  for (let y = 0, o = 0; y < side; y++) {
    const row = Math.min(Math.max(y - apron, 0), vh - 1) * stride;
    for (let x = 0; x < side; x++) out[o++] = src[row + xs[x]];
  }
  return { bytes: new Uint8Array(out.buffer), width: side, height: side };
}

/**
 * Levels 1 to `levels - 1` of an RGBA8 image (`width x height`): each the 2x2 box filter
 * of the level above, rounded to nearest; a level whose side is odd above drops the last
 * texel, a side of 1 repeats it (mips.rs's box_chain).
 * @returns {{bytes: Uint8Array, width: number, height: number}[]}
 */
export function boxChain(texels, width, height, levels) {
  const out = [];
  let above = texels, w = width, h = height;
  for (let level = 1; level < levels; level++) {
    const nw = Math.max(1, width >> level), nh = Math.max(1, height >> level);
    const next = new Uint8Array(nw * nh * 4);
    for (let y = 0, o = 0; y < nh; y++) {
      const r0 = Math.min(2 * y, h - 1) * w * 4, r1 = Math.min(2 * y + 1, h - 1) * w * 4;
      for (let x = 0; x < nw; x++, o += 4) {
        const c0 = Math.min(2 * x, w - 1) * 4, c1 = Math.min(2 * x + 1, w - 1) * 4;
        const a = r0 + c0, b = r0 + c1, c = r1 + c0, d = r1 + c1;
        next[o] = (above[a] + above[b] + above[c] + above[d] + 2) >> 2;
        next[o + 1] = (above[a + 1] + above[b + 1] + above[c + 1] + above[d + 1] + 2) >> 2;
        next[o + 2] = (above[a + 2] + above[b + 2] + above[c + 2] + above[d + 2] + 2) >> 2;
        next[o + 3] = (above[a + 3] + above[b + 3] + above[c + 3] + above[d + 3] + 2) >> 2;
      }
    }
    out.push({ bytes: next, width: nw, height: nh });
    above = next; w = nw; h = nh;
  }
  return out;
}
