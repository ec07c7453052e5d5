// Level of detail: which tiles of a tileset a frame draws, at which level. The page's
// twin of protrude::tileset::lod (crates/protrude/src/tileset/lod.rs; keep in sync):
// the quadtree is walked from the root and a tile kept at the coarsest level whose
// texels project to at most maxErrorPx pixels anywhere in its box (its ground
// rectangle from height 0 to its tallest column), seen at the box's least view depth;
// a box reaching the near plane is refined to level 0; a box wholly outside one
// frustum plane is dropped with everything under it. The arithmetic is f32 where Rust's
// is (Math.fround at each step), and the browser test holds this selection against
// Rust's on seeded random cameras, so the two cannot drift.

const f = Math.fround;

/** A tile's key as a string, "level/x/y" (a Map key). */
export const keyName = (k) => `${k.level}/${k.x}/${k.y}`;

/** Texels of level `level` across and down (each level halves, rounding up): TilesetMeta::level_size. */
export function levelSize(meta, level) {
  const d = 2 ** level;
  return [Math.ceil(meta.width / d), Math.ceil(meta.height / d)];
}

/** Tiles of `level` across and down: TilesetMeta::level_tiles. */
export function levelTiles(meta, level) {
  const [w, h] = levelSize(meta, level);
  return [Math.ceil(w / meta.tile_side), Math.ceil(h / meta.tile_side)];
}

/** Whether tile (level, x, y) holds any of the area: TilesetMeta::has_tile. */
export function hasTile(meta, level, x, y) {
  const [tx, ty] = levelTiles(meta, level);
  return level < meta.levels && x < tx && y < ty;
}

/** The tile one level up holding `k`, or null at the top: TileKey::parent. */
export function parentOf(k, levels) {
  return k.level + 1 < levels ? { level: k.level + 1, x: k.x >>> 1, y: k.y >>> 1 } : null;
}

/** A quantised height as a heightmap value: protrude::region::height_value (exact in f32). */
export const heightValue = (q) => f(q / 65535);

/** The world rectangle of a tile's ground, [min, max] in x and y: lod::tile_ground. */
export function tileGround(meta, key) {
  const span = meta.tile_side * 2 ** key.level;
  const u0 = Math.min(key.x * span, meta.width), u1 = Math.min((key.x + 1) * span, meta.width);
  const v0 = Math.min(key.y * span, meta.height), v1 = Math.min((key.y + 1) * span, meta.height);
  const [tx, ty] = meta.texel_size;
  const x = (u) => f(f(meta.base_min[0]) + u * tx);
  // Rows run north to south: row 0 is the base's north edge.
  const y = (v) => f(f(meta.base_max[1]) - v * ty);
  return [[x(u0), y(v1)], [x(u1), y(v0)]];
}

/** The world size of one texel of `level`, the larger of its sides: lod::texel_world_size. */
export const texelWorldSize = (meta, level) => f(Math.max(meta.texel_size[0], meta.texel_size[1]) * 2 ** level);

/** a . b in f32, summed left to right as glam does. */
const dot3 = (a, b) => f(f(f(a[0] * b[0]) + f(a[1] * b[1])) + f(a[2] * b[2]));

/** What the selection needs of the eye (LodView): eye, unit forward, near, focal length in pixels, frustum planes. */
export class LodView {
  /** The view of `camera` (camera.js's Camera) on an image of width x height. */
  constructor(camera, width, height) {
    const vp = camera.viewProj(width, height);
    const row = (i) => [vp[i], vp[4 + i], vp[8 + i], vp[12 + i]];
    const [r0, r1, r2, r3] = [row(0), row(1), row(2), row(3)];
    const plus = (a, b) => a.map((v, i) => f(v + b[i])), minus = (a, b) => a.map((v, i) => f(v - b[i]));
    // Clip space of a reverse, infinite projection: -w <= x, y <= w and 0 <= z <= w
    // (z = w on the near plane); no far plane.
    this.planes = [plus(r3, r0), minus(r3, r0), plus(r3, r1), minus(r3, r1), minus(r3, r2)];
    const radians = f(camera.fov * f(f(Math.PI) / 180));
    this.focalPx = f(height / f(2 * f(Math.tan(f(radians * 0.5)))));
    this.eye = camera.eye.map(f);
    const d = camera.target.map((t, i) => f(t - this.eye[i]));
    const inv = f(1 / f(Math.sqrt(dot3(d, d))));
    this.forward = d.map((v) => f(v * inv));
    this.near = f(camera.near);
  }

  /** Whether any of the box [min, max] may lie in the frustum (false only when all of it is outside one plane). */
  sees(min, max) {
    return this.planes.every((p) => {
      const c = [p[0] >= 0 ? max[0] : min[0], p[1] >= 0 ? max[1] : min[1], p[2] >= 0 ? max[2] : min[2]];
      return f(dot3(p, c) + p[3]) >= 0;
    });
  }

  /** The least view depth over the box. */
  minDepth(min, max) {
    const fw = this.forward;
    const c = [fw[0] >= 0 ? min[0] : max[0], fw[1] >= 0 ? min[1] : max[1], fw[2] >= 0 ? min[2] : max[2]];
    return dot3(fw, c.map((v, i) => f(v - this.eye[i])));
  }

  /** The most pixels a world length `size` covers anywhere in the box (Infinity for a box reaching the near plane). */
  projectedSize(size, min, max) {
    const depth = this.minDepth(min, max);
    return depth <= this.near ? Infinity : f(f(size * this.focalPx) / depth);
  }
}

/**
 * The tiles a frame draws (lod::select): [{ key, errorPx, depth }] in the quadtree's
 * depth-first order (north-west child first), and the count per level. `tallest(name)`
 * gives a tile's tallest quantised height where it is known (keyName), else undefined.
 */
export function select(meta, view, maxErrorPx, tallest) {
  const out = { tiles: [], perLevel: new Array(meta.levels).fill(0) };
  const scale = f(meta.height_scale);
  const visit = (key, bound) => {
    // A known tallest never exceeds its parent's, but a damaged header must not make a
    // box smaller than what its parent promises.
    const known = tallest(keyName(key));
    const top = known === undefined ? bound : Math.min(known, bound);
    const [g0, g1] = tileGround(meta, key);
    const min = [g0[0], g0[1], 0], max = [g1[0], g1[1], f(heightValue(top) * scale)];
    if (!view.sees(min, max)) return;
    const errorPx = view.projectedSize(texelWorldSize(meta, key.level), min, max);
    if (key.level > 0 && errorPx > maxErrorPx) {
      const [l, x, y] = [key.level - 1, 2 * key.x, 2 * key.y];
      for (const c of [{ level: l, x, y }, { level: l, x: x + 1, y }, { level: l, x, y: y + 1 }, { level: l, x: x + 1, y: y + 1 }]) {
        if (hasTile(meta, c.level, c.x, c.y)) visit(c, top);
      }
    } else {
      out.perLevel[key.level] += 1;
      out.tiles.push({ key, errorPx, depth: view.minDepth(min, max) });
    }
  };
  visit({ level: meta.levels - 1, x: 0, y: 0 }, meta.height_range[1]);
  return out;
}
