// Uniform packing from the layout Rust exports (scene.json's layout.frame and
// layout.tiles: each field's name, offset, scalar type and count, read by naga from
// shaders/shared/common.wgsl). Nothing here knows the struct: a field added in Rust and
// WGSL is packed from its exported default unless frameValues computes it.

import { Camera, rayBasis, auxFaceEdges, extendedQuad } from './camera.js';

/** Byte offset of scalar i of a field (layout.rs's scalar_offset). */
export const scalarOffset = (field, i) => field.offset + Math.floor(i / field.rows) * field.column_stride + (i % field.rows) * 4;

/**
 * Packs a uniform block: each field from values[name] (a number or an array) if given,
 * else from block.defaults[name]. Returns an ArrayBuffer of block.size bytes.
 */
export function pack(block, values) {
  const buffer = new ArrayBuffer(block.size);
  const view = new DataView(buffer);
  for (const field of block.fields) {
    let v = values[field.name] ?? block.defaults[field.name];
    if (typeof v === 'number' || typeof v === 'boolean') v = [Number(v)];
    for (let i = 0; i < field.count; i++) {
      const at = scalarOffset(field, i), x = v[i] ?? 0;
      if (field.scalar === 'f32') view.setFloat32(at, x, true);
      else if (field.scalar === 'i32') view.setInt32(at, x, true);
      else view.setUint32(at, x >>> 0, true);
    }
  }
  return buffer;
}

/**
 * The FrameUniforms fields that depend on the camera, the image size, the method and
 * the page's settings, computed as uniforms.rs's FrameUniforms::new does. Everything
 * else (base quad, facade panel, steep threshold, iteration cap, and any field added
 * later) comes from the exported defaults.
 */
export function frameValues(scene, camera, width, height, method, settings) {
  const vp = camera.viewProj(width, height);
  const rays = rayBasis(vp);
  const top = Math.fround(scene.max_value * settings.heightScale);
  const drawn = method.name === 'protruded-extended'
    ? extendedQuad(scene.base_min, scene.base_max, top, camera.eye, scene.max_extension)
    : { min: scene.base_min, max: scene.base_max };
  return {
    view_proj: vp,
    ray_x: rays.x,
    ray_y: rays.y,
    ray_0: rays.origin,
    eye: [...camera.eye, 1],
    draw_min: drawn.min,
    draw_max: drawn.max,
    viewport: [width, height],
    height_scale: settings.heightScale,
    linear_steps: settings.linearSteps,
    binary_steps: settings.binarySteps,
    aux_edges: method.aux_faces ? auxFaceEdges(scene.base_min, scene.base_max, camera.eye) : 0,
    repeat_textures: 0,
    // protrude::light and uniforms.rs's light_bits, with the bits scene.json gives.
    sun: sunDirection(settings.light.sun),
    light: (settings.light.lit ? scene.light.lit : 0) | (settings.light.shadows ? scene.light.shadows : 0),
    texture_filter: scene.filters[settings.filter],
  };
}

/** The unit world direction toward a sun at [azimuth, elevation] degrees (protrude::light::Sun::direction). */
export function sunDirection([azimuth, elevation]) {
  const a = Math.fround(azimuth * Math.PI / 180), e = Math.fround(elevation * Math.PI / 180);
  const v = [Math.sin(a) * Math.cos(e), Math.cos(a) * Math.cos(e), Math.sin(e)];
  const n = Math.hypot(...v);
  return [v[0] / n, v[1] / n, v[2] / n, 0];
}

/** The camera a URL's eye/target/fov give, fitted to the scene's bounds. */
export function cameraOf(scene, eye, target, fov) {
  return new Camera(eye, target, fov).fitNear(scene.bounds_min, scene.bounds_max);
}
