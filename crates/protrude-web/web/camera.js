// The camera of protrude (crates/protrude/src/camera.rs), in JavaScript: a right-handed
// look-at view and glam's reverse, infinite perspective, so a URL's camera gives the
// page the matrix the native renderer uses. Matrices are column-major arrays of 16
// numbers, rounded to f32 where Rust holds f32; the uniform test holds the packed
// bytes against Rust's.

const f = Math.fround;

/** a - b, a x b, a . b, |a|, a / |a| on 3-vectors. */
export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const length = (a) => Math.sqrt(dot(a, a));
export const normalize = (a) => scale(a, 1 / length(a));

/** Mat4::look_at_rh(eye, target, up). */
function lookAt(eye, target, up) {
  const fw = normalize(sub(target, eye));
  const s = normalize(cross(fw, up));
  const u = cross(s, fw);
  return [s[0], u[0], -fw[0], 0, s[1], u[1], -fw[1], 0, s[2], u[2], -fw[2], 0, -dot(s, eye), -dot(u, eye), dot(fw, eye), 1];
}

/** Mat4::perspective_infinite_reverse_rh(fov_y, aspect, near). */
function perspective(fovYRad, aspect, near) {
  const g = 1 / Math.tan(0.5 * fovYRad);
  return [g / aspect, 0, 0, 0, 0, g, 0, 0, 0, 0, 0, -1, 0, 0, near, 0];
}

/** a * b for column-major 4x4 matrices. */
function mul(a, b) {
  const out = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
    out[c * 4 + r] = s;
  }
  return out;
}

/** The inverse of a column-major 4x4 matrix, in f64 (null when singular). */
function inverse(m) {
  const a = (c, r) => m[c * 4 + r];
  // Cofactor expansion on rows of the transposed layout.
  const inv = new Array(16);
  const s0 = a(0, 0) * a(1, 1) - a(1, 0) * a(0, 1), s1 = a(0, 0) * a(1, 2) - a(1, 0) * a(0, 2);
  const s2 = a(0, 0) * a(1, 3) - a(1, 0) * a(0, 3), s3 = a(0, 1) * a(1, 2) - a(1, 1) * a(0, 2);
  const s4 = a(0, 1) * a(1, 3) - a(1, 1) * a(0, 3), s5 = a(0, 2) * a(1, 3) - a(1, 2) * a(0, 3);
  const c5 = a(2, 2) * a(3, 3) - a(3, 2) * a(2, 3), c4 = a(2, 1) * a(3, 3) - a(3, 1) * a(2, 3);
  const c3 = a(2, 1) * a(3, 2) - a(3, 1) * a(2, 2), c2 = a(2, 0) * a(3, 3) - a(3, 0) * a(2, 3);
  const c1 = a(2, 0) * a(3, 2) - a(3, 0) * a(2, 2), c0 = a(2, 0) * a(3, 1) - a(3, 0) * a(2, 1);
  const det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
  if (!det) return null;
  const d = 1 / det;
  const set = (c, r, v) => { inv[c * 4 + r] = v * d; };
  set(0, 0, a(1, 1) * c5 - a(1, 2) * c4 + a(1, 3) * c3);
  set(0, 1, -a(0, 1) * c5 + a(0, 2) * c4 - a(0, 3) * c3);
  set(0, 2, a(3, 1) * s5 - a(3, 2) * s4 + a(3, 3) * s3);
  set(0, 3, -a(2, 1) * s5 + a(2, 2) * s4 - a(2, 3) * s3);
  set(1, 0, -a(1, 0) * c5 + a(1, 2) * c2 - a(1, 3) * c1);
  set(1, 1, a(0, 0) * c5 - a(0, 2) * c2 + a(0, 3) * c1);
  set(1, 2, -a(3, 0) * s5 + a(3, 2) * s2 - a(3, 3) * s1);
  set(1, 3, a(2, 0) * s5 - a(2, 2) * s2 + a(2, 3) * s1);
  set(2, 0, a(1, 0) * c4 - a(1, 1) * c2 + a(1, 3) * c0);
  set(2, 1, -a(0, 0) * c4 + a(0, 1) * c2 - a(0, 3) * c0);
  set(2, 2, a(3, 0) * s4 - a(3, 1) * s2 + a(3, 3) * s0);
  set(2, 3, -a(2, 0) * s4 + a(2, 1) * s2 - a(2, 3) * s0);
  set(3, 0, -a(1, 0) * c3 + a(1, 1) * c1 - a(1, 2) * c0);
  set(3, 1, a(0, 0) * c3 - a(0, 1) * c1 + a(0, 2) * c0);
  set(3, 2, -a(3, 0) * s3 + a(3, 1) * s1 - a(3, 2) * s0);
  set(3, 3, a(2, 0) * s3 - a(2, 1) * s1 + a(2, 2) * s0);
  return inv;
}

/**
 * A camera as protrude's: eye, target, vertical field of view in degrees, +z up, and
 * the near plane fitted to the scene's bounds (Camera::fit_near_plane).
 */
export class Camera {
  constructor(eye, target, fovDeg) {
    this.eye = eye.map(f);
    this.target = target.map(f);
    this.fov = f(fovDeg);
    this.near = 0.01;
  }

  /** Camera::validate's checks; a message, or null when the camera is usable. */
  problem() {
    const all = [...this.eye, ...this.target, this.fov];
    if (!all.every(Number.isFinite)) return 'the eye, target and field of view must be finite numbers';
    const d = sub(this.target, this.eye);
    if (length(d) <= 1e-6) return 'the eye is on the target';
    if (length(cross(normalize(d), [0, 0, 1])) < 1e-4) return 'the view looks straight up or down (along +z, the up vector)';
    if (!(this.fov > 0 && this.fov < 180)) return 'the field of view must lie strictly between 0 and 180 degrees';
    return null;
  }

  /** Camera::fit_near_plane. */
  fitNear(min, max) {
    const centre = scale(add(min, max), 0.5);
    const radius = length(sub(max, min)) * 0.5;
    this.near = f(Math.max(f(f(length(sub(this.eye, centre)) + radius) * 1e-4), 1e-5));
    return this;
  }

  /** World to clip for an image of width x height (Camera::view_proj), f32 entries. */
  viewProj(width, height) {
    const aspect = f(width / height);
    const view = lookAt(this.eye, this.target, [0, 0, 1]).map(f);
    const proj = perspective(f(this.fov * Math.PI / 180), aspect, this.near).map(f);
    return mul(proj, view).map(f);
  }
}

/**
 * The pixel rays' basis of uniforms.rs's PixelRayBasis: columns x, y and w of the
 * inverse of the (f32) view_proj, taken in f64, scaled so the centre ray is unit.
 */
export function rayBasis(viewProj) {
  const inv = inverse(viewProj);
  const col = (c) => [inv[c * 4], inv[c * 4 + 1], inv[c * 4 + 2]];
  const origin = col(3);
  const s = 1 / length(origin);
  const out = (v) => [...scale(v, s).map(f), 0];
  return { x: out(col(0)), y: out(col(1)), origin: out(origin) };
}

/** overflow.rs's aux_face_edges: the border edges the eye is inside of. */
export function auxFaceEdges(baseMin, baseMax, eye) {
  let mask = 0;
  if (eye[0] > baseMin[0]) mask |= 1;
  if (eye[0] < baseMax[0]) mask |= 2;
  if (eye[1] > baseMin[1]) mask |= 4;
  if (eye[1] < baseMax[1]) mask |= 8;
  return mask;
}

/** overflow.rs's extended_quad (§3.2.1): the base quad grown toward overflowing edges. */
export function extendedQuad(baseMin, baseMax, top, eye, maxExtension) {
  const limit = f(maxExtension * Math.max(baseMax[0] - baseMin[0], baseMax[1] - baseMin[1]));
  const reach = (p) => {
    const d = sub(p, eye);
    if (d[2] >= -1e-6) return [limit, limit];
    const t = -p[2] / d[2];
    return [Math.min(Math.abs(d[0] * t), limit), Math.min(Math.abs(d[1] * t), limit)];
  };
  const mask = auxFaceEdges(baseMin, baseMax, eye);
  const min = [...baseMin], max = [...baseMax];
  for (const [cx, cy] of [[baseMin[0], baseMin[1]], [baseMax[0], baseMin[1]], [baseMin[0], baseMax[1]], [baseMax[0], baseMax[1]]]) {
    const r = reach([cx, cy, top]);
    if (mask & 1 && cx === baseMin[0]) min[0] = Math.min(min[0], baseMin[0] - r[0]);
    if (mask & 2 && cx === baseMax[0]) max[0] = Math.max(max[0], baseMax[0] + r[0]);
    if (mask & 4 && cy === baseMin[1]) min[1] = Math.min(min[1], baseMin[1] - r[1]);
    if (mask & 8 && cy === baseMax[1]) max[1] = Math.max(max[1], baseMax[1] + r[1]);
  }
  return { min: min.map(f), max: max.map(f) };
}
