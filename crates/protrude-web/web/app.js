// protrude's page: the native renderer's method shaders (resolved at export by its own
// #import resolver) drawn with WebGPU, with the bind group layout, uniform layout,
// targets and primitive states read from scene.json, which Rust wrote.
//
// URL: ?method=NAME&eye=x,y,z&target=x,y,z&fov=deg&size=WxH, and the light as on the
// command line: &light=lit|unlit&sun=AZIMUTH,ELEVATION&shadows=0|1, and &filter=nearest|mip.
// A tileset's page (scene.json has a `tileset`) streams the archive with range requests
// (stream.js): &tiles=URL reads another archive of the same shape, &cache-mib=N and
// &max-error=PX set the tile cache and the level of detail as --cache-mib and --max-error do.
// With &test=1 one frame is
// rendered into a texture, read back and drawn into a plain 2D canvas filling the page
// (headless browsers present no WebGPU canvas); &report=1 also posts the pixels and
// the uniform bytes to the server's /report, where the browser test reads them.

import { decodePng } from './png.js';
import { pack, frameValues, cameraOf, scalarOffset } from './uniforms.js';
import { add, sub, scale, normalize, cross, length, Camera } from './camera.js';
import { openArchive } from './pmtiles.js';
import { LodView, select, keyName } from './lod.js';
import { TileStream, rootKeys, slotsFor, CacheFull, aheadOf } from './stream.js';

const params = new URLSearchParams(location.search);
const TEST = params.get('test') === '1';
const REPORT = params.get('report') === '1';
const OFFSCREEN = params.get('offscreen') === '1';
const $ = (id) => document.getElementById(id);

let reported = false;
/** Posts the test result once (report mode only). */
async function report(body) {
  if (!REPORT || reported) return;
  reported = true;
  await fetch('report', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
}

/** Shows the error panel (never a blank canvas) and reports the error in test mode. */
function fail(title, message) {
  $('error-title').textContent = title;
  $('error-text').textContent = message;
  $('error').hidden = false;
  document.title = `protrude: ${title}`;
  document.body.dataset.state = 'error';
  report({ ok: false, error: `${title}: ${message}` });
}

/** Shows a warning that does not stop the page (a server that ignored ranges, a tile that failed). */
function notice(message) {
  const n = $('notice');
  n.hidden = false;
  n.textContent = n.textContent ? `${n.textContent}\n${message}` : message;
}

async function fetchOk(url, kind) {
  let r;
  try { r = await fetch(url); } catch (e) { throw new PageError('Failed to fetch', `${url}: ${e.message}`); }
  if (!r.ok) throw new PageError('Failed to fetch', `${url}: HTTP ${r.status} ${r.statusText}`);
  return kind === 'json' ? r.json() : kind === 'text' ? r.text() : new Uint8Array(await r.arrayBuffer());
}

class PageError extends Error {
  constructor(title, message) { super(message); this.title = title; }
}

/** The light the URL asks for (&light=lit|unlit&sun=AZ,EL&shadows=0|1), as `--light` and `--sun` do natively: lit by default, as in the viewer. */
function lightOf(scene) {
  const mode = params.get('light') ?? 'lit';
  if (mode !== 'lit' && mode !== 'unlit') throw new PageError('Bad URL', `light=${mode}: expected lit or unlit`);
  let sun = [...scene.light.sun];
  if (params.has('sun')) {
    const parts = params.get('sun').split(',').map(Number);
    if (parts.length !== 2 || !parts.every(Number.isFinite)) throw new PageError('Bad URL', `sun=${params.get('sun')}: expected AZIMUTH,ELEVATION in degrees, e.g. 225,35`);
    if (!(parts[1] > 0 && parts[1] <= 90)) throw new PageError('Bad URL', `sun=${params.get('sun')}: the elevation must be above the horizon: more than 0 and at most 90 degrees`);
    sun = [((parts[0] % 360) + 360) % 360, parts[1]];
  }
  const shadows = params.get('shadows') ?? '1';
  if (shadows !== '0' && shadows !== '1') throw new PageError('Bad URL', `shadows=${shadows}: expected 0 or 1`);
  return { lit: mode === 'lit', shadows: shadows === '1', sun };
}

/** The texture filter the URL asks for (&filter=nearest|mip, as --filter natively): mip by default, as natively. */
function filterOf(scene) {
  const name = params.get('filter') ?? 'mip';
  if (!(name in scene.filters)) throw new PageError('Bad URL', `filter=${name}: expected one of ${Object.keys(scene.filters).join(', ')}`);
  return name;
}

const parseVec3 = (name, text) => {
  const v = text.split(',').map(Number);
  if (v.length !== 3 || !v.every(Number.isFinite)) throw new PageError('Bad URL', `${name}=${text}: expected three numbers x,y,z`);
  return v;
};

// ---- Resources -------------------------------------------------------------------

/**
 * Levels 1 to `levels - 1` of an RGBA8 image (`width x height`): each the 2x2 box filter
 * of the level above, rounded to nearest, a level's odd last texel dropped and a side
 * of 1 repeated; protrude-gpu's mips.rs box_chain, the same bytes.
 */
function boxChain(texels, width, height, levels) {
  const out = [];
  let above = texels, [w, h] = [width, height];
  for (let level = 1; level < levels; level++) {
    const nw = Math.max(1, width >> level), nh = Math.max(1, height >> level);
    const next = new Uint8Array(nw * nh * 4);
    const at = (x, y) => (Math.min(y, h - 1) * w + Math.min(x, w - 1)) * 4;
    for (let y = 0; y < nh; y++) for (let x = 0; x < nw; x++) {
      const a = at(2 * x, 2 * y), b = at(2 * x + 1, 2 * y), c = at(2 * x, 2 * y + 1), d = at(2 * x + 1, 2 * y + 1);
      for (let k = 0; k < 4; k++) next[(y * nw + x) * 4 + k] = (above[a + k] + above[b + k] + above[c + k] + above[d + k] + 2) >> 2;
    }
    out.push({ bytes: next, width: nw, height: nh });
    [above, w, h] = [next, nw, nh];
  }
  return out;
}

/** Uploads one exported texture (all its layer PNGs, and the mip levels the renderer builds from each) as the renderer does. */
async function loadTexture(device, tex, label) {
  const pngs = await Promise.all(tex.files.map(async (f) => decodePng(await fetchOk(f, 'bytes'), f)));
  const is3d = tex.encoding === 'grey8-slices';
  const [w, h, d] = tex.size;
  const levels = tex.mip_levels ?? 1;
  const texture = device.createTexture({
    label, size: [w, h, is3d ? d : tex.files.length], format: tex.format, dimension: is3d ? '3d' : '2d', mipLevelCount: levels,
    usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
  });
  const texel = { r32float: 4, rgba8unorm: 4, r8unorm: 1 }[tex.format];
  pngs.forEach((png, layer) => {
    // Every encoding is stored as uploaded (f32-rgba8: the f32's little-endian bytes as r, g, b, a).
    const bytes = png.data;
    const rows = is3d ? h : png.height;
    device.queue.writeTexture({ texture, origin: [0, 0, is3d ? 0 : layer] }, bytes,
      { bytesPerRow: w * texel, rowsPerImage: rows }, [w, rows, is3d ? d : 1]);
    if (levels > 1) {
      boxChain(bytes, w, rows, levels).forEach((m, i) => device.queue.writeTexture({ texture, mipLevel: i + 1, origin: [0, 0, layer] }, m.bytes,
        { bytesPerRow: m.width * 4, rowsPerImage: m.height }, [m.width, m.height, 1]));
    }
  });
  return texture;
}

/**
 * Whether the frame of the packed `uniforms` runs protruded-exact's beams pass: where
 * the eye is inside the volume's box (protrude-gpu's beams::pays, read from the same
 * uniforms through the exported layout `frameLayout`).
 */
function beamsPay(frameLayout, uniforms) {
  const view = new DataView(uniforms);
  const get = (name, i = 0) => {
    const f = frameLayout.fields.find((x) => x.name === name);
    return view.getFloat32(scalarOffset(f, i), true);
  };
  const eye = [get('eye', 0), get('eye', 1), get('eye', 2)];
  const top = Math.fround(get('volume_top') * get('height_scale'));
  return [0, 1].every((i) => eye[i] >= get('base_min', i) && eye[i] <= get('base_max', i)) && eye[2] >= 0 && eye[2] <= top;
}

/** The bind group layout of scene.json's layout.bindings (protrude-gpu's bindings.rs). */
function bindGroupLayout(device, bindings) {
  const stages = { vertex: GPUShaderStage.VERTEX, fragment: GPUShaderStage.FRAGMENT, compute: GPUShaderStage.COMPUTE };
  return device.createBindGroupLayout({
    label: 'scene',
    entries: bindings.map((b) => {
      const e = { binding: b.binding, visibility: b.visibility.reduce((m, s) => m | stages[s], 0) };
      if (b.kind === 'buffer') e.buffer = { type: b.type };
      else if (b.kind === 'texture') e.texture = { sampleType: b.type, viewDimension: b.view_dimension };
      else e.sampler = { type: b.type };
      return e;
    }),
  });
}

/** Compiles one shader file; a compile error is shown with Tint's messages. */
async function compileShader(device, file) {
  const code = await fetchOk(file, 'text');
  // Tint's messages come through the compilation info; the error scope keeps the
  // same failure from also reaching the uncaptured-error handler.
  device.pushErrorScope('validation');
  const module = device.createShaderModule({ label: file, code });
  const info = await module.getCompilationInfo();
  const scoped = await device.popErrorScope();
  const errors = info.messages.filter((msg) => msg.type === 'error');
  if (errors.length) {
    const lines = code.split('\n');
    const text = errors.map((e) => `${file}:${e.lineNum}:${e.linePos}: ${e.message}\n    ${lines[e.lineNum - 1] ?? ''}`).join('\n');
    throw new PageError('Shader compile error', text);
  }
  if (scoped) throw new PageError('Shader compile error', `${file}: ${scoped.message}`);
  return module;
}

// ---- The renderer ----------------------------------------------------------------

class Renderer {
  /**
   * `moduleFor(method)` gives the method's shader module (a promise); `resourcesFor(method)`
   * resolves once what its frames bind is on the GPU (the distance field, the mesh) and
   * gives { bindGroup, mesh }. Pipelines need only the module, so they may be built
   * while the textures download.
   */
  constructor(device, scene, layout, moduleFor, resourcesFor) {
    Object.assign(this, { device, scene, layout, moduleFor, resourcesFor });
    this.pipelineLayout = device.createPipelineLayout({ bindGroupLayouts: [layout] });
    // protruded-exact's beams (protrude-gpu's beams.rs, shaders/shared/beam.wgsl): group 1
    // holds the blocks' starts, written by the pass (binding 1), read by the pixels (2).
    const startsLayout = (binding, visibility, type) => device.createBindGroupLayout({
      label: 'beams', entries: [{ binding, visibility, buffer: { type } }],
    });
    this.beamsWrite = startsLayout(1, GPUShaderStage.COMPUTE, 'storage');
    this.beamsRead = startsLayout(2, GPUShaderStage.FRAGMENT, 'read-only-storage');
    this.beamsPassLayout = device.createPipelineLayout({ bindGroupLayouts: [layout, this.beamsWrite] });
    this.afterBeamsLayout = device.createPipelineLayout({ bindGroupLayouts: [layout, this.beamsRead] });
    this.pipelines = new Map();
    this.frameBuffer = null;
    this.timestamps = device.features.has('timestamp-query');
    if (this.timestamps) {
      this.querySet = device.createQuerySet({ type: 'timestamp', count: 2 });
      this.resolveBuf = device.createBuffer({ size: 16, usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC });
      this.readBuf = device.createBuffer({ size: 16, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
      this.reading = false;
    }
  }

  /** The method's pipelines (main draw, auxiliary faces), built on first use (one build, however many ask). */
  pipelinesOf(method) {
    if (!this.pipelines.has(method.name)) this.pipelines.set(method.name, this.buildPipelines(method));
    return this.pipelines.get(method.name);
  }

  async buildPipelines(method) {
    const L = this.scene.layout;
    const module = await this.moduleFor(method);
    const build = (vertex, fragment, geometry, layout = this.pipelineLayout) => {
      const p = L.primitives[geometry];
      const buffers = geometry === 'mesh' ? [{
        arrayStride: L.mesh_vertex.array_stride,
        attributes: L.mesh_vertex.attributes.map((a) => ({ shaderLocation: a.shader_location, offset: a.offset, format: a.format })),
      }] : [];
      return this.device.createRenderPipelineAsync({
        label: method.name,
        layout,
        vertex: { module, entryPoint: vertex, buffers, constants: method.constants },
        primitive: { topology: p.topology, frontFace: p.front_face, cullMode: p.cull_mode },
        depthStencil: { format: L.depth_format, depthWriteEnabled: true, depthCompare: 'greater' },
        fragment: { module, entryPoint: fragment, constants: method.constants, targets: L.targets.map((format) => ({ format })) },
      });
    };
    this.device.pushErrorScope('validation');
    let pipes;
    try {
      pipes = {
        base: await build(method.vertex, method.fragment, method.geometry),
        aux: method.aux ? await build(method.aux[0], method.aux[1], 'base-polygon') : null,
        // The beams pass and the main draw that reads it, where the method has them.
        beams: method.beams ? await this.device.createComputePipelineAsync({
          label: 'beams', layout: this.beamsPassLayout,
          compute: { module, entryPoint: method.beams.entry, constants: method.constants },
        }) : null,
        afterBeams: method.beams ? await build(method.vertex, method.beams.fragment, method.geometry, this.afterBeamsLayout) : null,
      };
    } catch (e) {
      await this.device.popErrorScope();
      throw new PageError('Pipeline error', `${method.name}: ${e.message}`);
    }
    const err = await this.device.popErrorScope();
    if (err) throw new PageError('Pipeline error', `${method.name}: ${err.message}`);
    return pipes;
  }

  /**
   * The scene's models (pipelines.rs's overlay pipeline): plain triangles, two-sided,
   * with the methods' depth test and every target, composited with the method by
   * depth. Built on first use.
   */
  modelsPipeline() {
    this.models ??= this.buildModels();
    return this.models;
  }

  async buildModels() {
    const L = this.scene.layout, M = this.scene.models;
    const module = await compileShader(this.device, M.shader);
    const v = L.model_vertex;
    return this.device.createRenderPipelineAsync({
      label: 'models',
      layout: this.pipelineLayout,
      vertex: { module, entryPoint: M.vertex, buffers: [{ arrayStride: v.array_stride, attributes: v.attributes.map((a) => ({ shaderLocation: a.shader_location, offset: a.offset, format: a.format })) }] },
      primitive: { topology: 'triangle-list', cullMode: 'none' },
      depthStencil: { format: L.depth_format, depthWriteEnabled: true, depthCompare: 'greater' },
      fragment: { module, entryPoint: M.fragment, targets: L.targets.map((format) => ({ format })) },
    });
  }

  /**
   * The sky behind lit frames (pipelines.rs's overlay pipeline): one triangle at depth
   * 0 with an equal depth test and no depth write, so it covers only the pixels nothing
   * was drawn in, writing the colour target only. Built on first use.
   */
  skyPipeline() {
    this.sky ??= this.buildSky();
    return this.sky;
  }

  async buildSky() {
    const L = this.scene.layout, S = this.scene.light.sky;
    const module = await compileShader(this.device, S.shader);
    return this.device.createRenderPipelineAsync({
      label: 'sky',
      layout: this.pipelineLayout,
      vertex: { module, entryPoint: S.vertex, buffers: [] },
      primitive: { topology: 'triangle-list' },
      depthStencil: { format: L.depth_format, depthWriteEnabled: false, depthCompare: 'equal' },
      fragment: { module, entryPoint: S.fragment, targets: L.targets.map((format, i) => ({ format, writeMask: i === 0 ? GPUColorWrite.ALL : 0 })) },
    });
  }

  /**
   * The beams' blocks across and down a frame of width x height, their starts buffer
   * (beams.rs's starts_buffer: one { t, level } of 8 bytes a block) and its two bind
   * groups, made on first use.
   */
  beamStarts(width, height, block) {
    const key = `${width}x${height}`;
    if (this.beamsKey !== key) {
      const blocks = [Math.ceil(width / block), Math.ceil(height / block)];
      const buffer = this.device.createBuffer({ label: 'beam starts', size: blocks[0] * blocks[1] * 8, usage: GPUBufferUsage.STORAGE });
      const group = (layout, binding) => this.device.createBindGroup({ label: 'beams', layout, entries: [{ binding, resource: { buffer } }] });
      this.beamGroups = { blocks, write: group(this.beamsWrite, 1), read: group(this.beamsRead, 2) };
      this.beamsKey = key;
    }
    return this.beamGroups;
  }

  /** The render targets of one size (draw's `colorView` replaces the colour target's). */
  targets(width, height, readable) {
    const key = `${width}x${height}`;
    if (this.targetsKey !== key) {
      const L = this.scene.layout;
      const usage = GPUTextureUsage.RENDER_ATTACHMENT | (readable ? GPUTextureUsage.COPY_SRC : 0);
      this.targetTextures = L.targets.map((format, i) => this.device.createTexture({ label: `target ${i}`, size: [width, height], format, usage }));
      this.depth = this.device.createTexture({ size: [width, height], format: L.depth_format, usage: GPUTextureUsage.RENDER_ATTACHMENT });
      this.targetsKey = key;
    }
    return this.targetTextures;
  }

  /** Draws one frame (renderer.rs's draw, every tile, no culling: the same image); `lit` adds the sky. */
  async draw(method, uniforms, width, height, colorView, lit) {
    const pipes = await this.pipelinesOf(method);
    const sky = lit ? await this.skyPipeline() : null;
    const models = this.modelVertices ? await this.modelsPipeline() : null;
    const { bindGroup, mesh } = await this.resourcesFor(method);
    const targets = this.targets(width, height, !colorView);
    const device = this.device;
    device.queue.writeBuffer(this.frameBuffer, 0, uniforms);
    const encoder = device.createCommandEncoder();
    // protruded-exact's beams first, where the eye is inside the volume's box (as
    // renderer.rs records them): each block's rays walked together to where its
    // pixels' walks start.
    const beams = pipes.beams && beamsPay(this.scene.layout.frame, uniforms) ? this.beamStarts(width, height, method.beams.block) : null;
    this.lastBeams = beams !== null;
    if (beams) {
      const compute = encoder.beginComputePass({
        label: 'beams',
        timestampWrites: this.timestamps ? { querySet: this.querySet, beginningOfPassWriteIndex: 0 } : undefined,
      });
      compute.setPipeline(pipes.beams);
      compute.setBindGroup(0, bindGroup);
      compute.setBindGroup(1, beams.write);
      const w = method.beams.workgroup;
      compute.dispatchWorkgroups(Math.ceil(beams.blocks[0] / w), Math.ceil(beams.blocks[1] / w));
      compute.end();
    }
    const attachments = targets.map((t, i) => ({
      view: i === 0 && colorView ? colorView : t.createView(),
      loadOp: 'clear', storeOp: 'store',
      clearValue: i === 0 ? { r: 0, g: 0, b: 0, a: 1 } : { r: 0, g: 0, b: 0, a: 0 },
    }));
    const pass = encoder.beginRenderPass({
      colorAttachments: attachments,
      depthStencilAttachment: { view: this.depth.createView(), depthClearValue: 0, depthLoadOp: 'clear', depthStoreOp: 'store' },
      timestampWrites: !this.timestamps ? undefined
        : beams ? { querySet: this.querySet, endOfPassWriteIndex: 1 }
          : { querySet: this.querySet, beginningOfPassWriteIndex: 0, endOfPassWriteIndex: 1 },
    });
    pass.setBindGroup(0, bindGroup);
    if (beams) pass.setBindGroup(1, beams.read);
    pass.setPipeline(beams ? pipes.afterBeams : pipes.base);
    const tiles = this.scene.ground_tile_count;
    if (method.geometry === 'mesh') {
      for (const c of mesh) {
        if (!c.count) continue;
        pass.setVertexBuffer(0, c.vertices);
        pass.setIndexBuffer(c.indices, 'uint32');
        pass.drawIndexed(c.count);
      }
    } else if (method.geometry === 'volume-box') {
      // One box, its fragments walk every tile (protruded_exact.wgsl).
      pass.draw(36, 1);
    } else {
      pass.draw(4, tiles);
    }
    if (pipes.aux) {
      // One instance per border edge; the vertex stage drops the unchosen ones.
      pass.setPipeline(pipes.aux);
      pass.draw(4, 4);
    }
    if (models) {
      // The scene's models, composited with the method by depth (renderer.rs's order).
      pass.setPipeline(models);
      pass.setVertexBuffer(0, this.modelVertices);
      pass.draw(this.scene.models.vertex_count);
    }
    if (sky) {
      pass.setPipeline(sky);
      pass.draw(3);
    }
    pass.end();
    const timed = this.timestamps && !this.reading;
    if (timed) {
      encoder.resolveQuerySet(this.querySet, 0, 2, this.resolveBuf, 0);
      encoder.copyBufferToBuffer(this.resolveBuf, 0, this.readBuf, 0, 16);
    }
    device.queue.submit([encoder.finish()]);
    return timed;
  }

  /** The last timed frame's GPU milliseconds (from timestamp queries). */
  async gpuMs() {
    this.reading = true;
    await this.readBuf.mapAsync(GPUMapMode.READ);
    const t = new BigUint64Array(this.readBuf.getMappedRange().slice(0));
    this.readBuf.unmap();
    this.reading = false;
    return Number(t[1] - t[0]) * 1e-6;
  }

  /** Reads the colour and class targets back: RGBA with background pixels black. */
  async readPixels(width, height, lit) {
    const device = this.device;
    const rowColor = Math.ceil(width * 4 / 256) * 256, rowClass = Math.ceil(width / 256) * 256;
    const color = device.createBuffer({ size: rowColor * height, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const klass = device.createBuffer({ size: rowClass * height, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const encoder = device.createCommandEncoder();
    encoder.copyTextureToBuffer({ texture: this.targetTextures[0] }, { buffer: color, bytesPerRow: rowColor }, [width, height]);
    encoder.copyTextureToBuffer({ texture: this.targetTextures[1] }, { buffer: klass, bytesPerRow: rowClass }, [width, height]);
    device.queue.submit([encoder.finish()]);
    await Promise.all([color.mapAsync(GPUMapMode.READ), klass.mapAsync(GPUMapMode.READ)]);
    const c = new Uint8Array(color.getMappedRange()), k = new Uint8Array(klass.getMappedRange());
    const out = new Uint8ClampedArray(width * height * 4);
    for (let y = 0; y < height; y++) for (let x = 0; x < width; x++) {
      const i = (y * width + x) * 4, s = y * rowColor + x * 4;
      // Frame::background: pixels that show nothing are opaque black, as natively; in a
      // lit frame they show the sky.
      const hit = lit || k[y * rowClass + x] !== 0;
      out[i] = hit ? c[s] : 0; out[i + 1] = hit ? c[s + 1] : 0; out[i + 2] = hit ? c[s + 2] : 0; out[i + 3] = 255;
    }
    color.unmap(); klass.unmap();
    return out;
  }
}

// ---- Cameras ---------------------------------------------------------------------

/** Orbit and fly cameras like the viewer's: both keep an eye and a target. */
class Controls {
  /** `stride`: the fly camera's step per frame, world units. */
  constructor(canvas, view, stride, onChange) {
    this.mode = 'orbit';
    this.stride = stride;
    this.set(view);
    this.keys = new Set();
    let drag = null;
    canvas.addEventListener('pointerdown', (e) => { drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey }; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener('pointerup', () => { drag = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan && this.mode === 'orbit') this.pan(dx, dy); else this.turn(dx, dy);
      onChange();
    });
    canvas.addEventListener('wheel', (e) => { e.preventDefault(); this.zoom(Math.exp(e.deltaY * 0.001)); onChange(); }, { passive: false });
    addEventListener('keydown', (e) => { this.keys.add(e.key.toLowerCase()); onChange(); });
    addEventListener('keyup', (e) => this.keys.delete(e.key.toLowerCase()));
  }

  set(view) { this.eye = [...view.eye]; this.target = [...view.target]; this.fov = view.fov; }

  /** Orbit: turn the eye about the target; fly: turn the target about the eye. */
  turn(dx, dy) {
    const orbit = this.mode === 'orbit';
    const pivot = orbit ? this.target : this.eye;
    const r = sub(orbit ? this.eye : this.target, pivot), dist = length(r);
    // Dragging right turns the view right in both modes; dragging down lowers the
    // eye (orbit) or the gaze (fly).
    const az = Math.atan2(r[1], r[0]) + (orbit ? -dx : dx) * 0.005;
    const el = Math.max(-1.5, Math.min(1.5, Math.asin(Math.max(-1, Math.min(1, r[2] / dist))) - dy * 0.005 * (orbit ? -1 : 1)));
    const p = add(pivot, scale([Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)], dist));
    if (orbit) this.eye = p; else this.target = p;
  }

  /** Orbit: scale the distance to the target by k; fly: move forward (1 - k) x 20 strides. */
  zoom(k) {
    if (this.mode === 'orbit') this.eye = add(this.target, scale(sub(this.eye, this.target), k));
    else this.move([(1 - k) * this.stride * 20, 0, 0]);
  }

  pan(dx, dy) {
    const fwd = normalize(sub(this.target, this.eye)), right = normalize(cross(fwd, [0, 0, 1])), up = cross(right, fwd);
    const k = length(sub(this.eye, this.target)) * 0.0015;
    const d = add(scale(right, -dx * k), scale(up, dy * k));
    this.eye = add(this.eye, d); this.target = add(this.target, d);
  }

  /** Fly: moves eye and target together by [forward, right, up] world units. */
  move(dir) {
    const fwd = normalize(sub(this.target, this.eye)), right = normalize(cross(fwd, [0, 0, 1]));
    const d = add(add(scale(fwd, dir[0]), scale(right, dir[1])), [0, 0, dir[2]]);
    this.eye = add(this.eye, d); this.target = add(this.target, d);
  }

  /** Applies held fly keys, one stride a frame; true when the camera moved. */
  step() {
    const speed = this.stride;
    if (this.mode !== 'fly' || !this.keys.size) return false;
    const k = this.keys, f = (k.has('w') ? 1 : 0) - (k.has('s') ? 1 : 0), r = (k.has('d') ? 1 : 0) - (k.has('a') ? 1 : 0);
    const u = (k.has('e') ? 1 : 0) - (k.has('q') ? 1 : 0);
    if (!f && !r && !u) return false;
    this.move([f * speed, r * speed, u * speed]);
    return true;
  }
}

// ---- The page --------------------------------------------------------------------

/**
 * What the scene needs of the GPU beyond WebGPU's default limits, from scene.json alone: the
 * renderer's colour targets (more than the default 32 bytes a pixel once aligned), its
 * textures' sides and layers, its uniform blocks.
 */
function neededLimits(scene) {
  const need = {
    maxColorAttachmentBytesPerSample: scene.layout.color_bytes_per_sample,
    maxTextureDimension2D: 1, maxTextureArrayLayers: 1, maxTextureDimension3D: 1,
    maxUniformBufferBindingSize: Math.max(scene.layout.tiles.size, scene.layout.frame.size),
  };
  for (const t of Object.values(scene.textures)) {
    const [w, h, d] = t.size;
    if (t.encoding === 'grey8-slices') {
      need.maxTextureDimension3D = Math.max(need.maxTextureDimension3D, w, h, d);
    } else if (t.encoding === 'slots') {
      // A tileset's ground: its layers are the cache's slots, as many as the adapter
      // allows; it needs the pinned root tiles and one more, and one layer spare.
      need.maxTextureDimension2D = Math.max(need.maxTextureDimension2D, w, h);
    } else {
      need.maxTextureDimension2D = Math.max(need.maxTextureDimension2D, w, h);
      need.maxTextureArrayLayers = Math.max(need.maxTextureArrayLayers, d);
    }
  }
  if (scene.tileset) {
    const roots = rootKeys(scene.tileset.meta, scene.tileset.pinned_levels).length;
    need.maxTextureArrayLayers = Math.max(need.maxTextureArrayLayers, Math.min(roots + 1, scene.tileset.tile_count) + 1);
  }
  return need;
}

/**
 * Checks the adapter's limits against what the scene needs before anything is fetched or
 * uploaded, and returns the limits to ask the device for (the adapter's own, for each one
 * needed). A limit too small is a panel naming it. In test mode `&limits=NAME:VALUE,...`
 * makes the adapter look smaller, for the browser test of that panel.
 */
function checkLimits(scene, adapter) {
  const needed = neededLimits(scene), allowed = {};
  for (const name of Object.keys(needed)) allowed[name] = adapter.limits[name];
  if (TEST && params.get('limits')) {
    for (const pair of params.get('limits').split(',')) {
      const [name, value] = pair.split(':');
      if (name in allowed) allowed[name] = Math.min(allowed[name], Number(value));
    }
  }
  const short = Object.entries(needed).filter(([name, need]) => allowed[name] < need)
    .map(([name, need]) => `${name}: the scene needs ${need}, this adapter allows ${allowed[name]}`);
  if (short.length) {
    throw new PageError('GPU too small', `This GPU's WebGPU limits are too small for the scene: ${short.join('; ')}. `
      + 'protrude web --tile-texels sets the side and the number of its texture layers; or open it on a larger GPU.');
  }
  return allowed;
}

// ---- A tileset, streamed -----------------------------------------------------------

/** The tileset fields the page's scene.json was exported for; another archive must agree on each. */
const SHAPE = ['width', 'height', 'tile_side', 'levels', 'colour_ratio', 'has_facade', 'height_scale', 'base_min', 'base_max', 'texel_size'];

/** A positive number from the URL, or `fallback` where it is absent. */
function positive(name, fallback, allowZero = false) {
  if (!params.has(name)) return fallback;
  const v = Number(params.get(name));
  if (!Number.isFinite(v) || v < 0 || (!allowZero && v === 0)) throw new PageError('Bad URL', `${name}=${params.get(name)}: expected a number ${allowZero ? '0 or more' : 'above 0'}`);
  return v;
}

/**
 * Opens scene.json's tileset (or &tiles=URL's), creates its slot textures for the cache
 * the URL asks for (&cache-mib=, as many slots as the adapter's layers allow) and loads
 * the pinned root tiles: a TileStream ready for its first frame.
 */
async function openStream(device, scene, maxLayers) {
  const S = scene.tileset;
  const url = new URL(params.get('tiles') ?? S.archive, location.href).href;
  const archive = await openArchive(url);
  const openedMs = performance.now();
  const differs = SHAPE.filter((k) => JSON.stringify(archive.meta[k]) !== JSON.stringify(S.meta[k]));
  if (differs.length) {
    throw new PageError('Another tileset', `${url} is not the tileset this page was exported for (${differs.map((k) => `${k}: ${JSON.stringify(archive.meta[k])}, not ${JSON.stringify(S.meta[k])}`).join('; ')}). `
      + `Export a page for it: protrude web --scene FILE.pmtiles --out DIR.`);
  }
  const cacheMiB = positive('cache-mib', S.cache_mib);
  const maxErrorPx = positive('max-error', S.max_error_px, true);
  const roots = rootKeys(archive.meta, S.pinned_levels).length;
  const slots = Math.min(slotsFor(cacheMiB * 2 ** 20, S.slot_bytes), maxLayers - 1, S.tile_count);
  const needed = Math.min(roots + 1, S.tile_count);
  if (slots < needed) {
    throw new PageError('Tile cache too small', `a cache of ${cacheMiB} MiB holds ${slots} tiles of ${(S.slot_bytes / 2 ** 20).toFixed(1)} MiB; `
      + `the tileset's root levels and one tile more need ${needed}: raise &cache-mib=`);
  }
  const T = scene.textures;
  const usage = GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC;
  const layers = (t, label) => device.createTexture({ label, size: [t.size[0], t.size[1], slots], format: t.format, mipLevelCount: t.mip_levels, usage });
  const hasFacade = archive.meta.has_facade;
  const textures = {
    heightmap: layers(T.heightmap, 'heightmap slots'),
    color: layers(T.color, 'colour slots'),
    facadeMap: hasFacade ? layers(T.facade_map, 'facade map slots') : device.createTexture({ label: 'no facade map', size: [1, 1, 1], format: T.facade_map.format, usage }),
    tileTable: device.createTexture({ label: 'tile table', size: T.tile_table.size, format: T.tile_table.format, usage }),
  };
  // No facade map: one texel of "none", as natively.
  if (!hasFacade) device.queue.writeTexture({ texture: textures.facadeMap }, new Uint8Array(4), { bytesPerRow: 4 }, [1, 1, 1]);
  const stream = new TileStream(device, archive, textures, {
    maxErrorPx, slots, slotBytes: S.slot_bytes, pinnedLevels: S.pinned_levels, apron: S.colour_apron,
    colourSide: archive.meta.tile_side * archive.meta.colour_ratio, mipLevels: T.color.mip_levels,
  });
  await stream.openRoot();
  stream.timings = { archive_open_ms: openedMs, root_ms: performance.now() };
  return stream;
}

/** A complete streamed frame (every selected tile resident or failed); a cache too small for it is a panel. */
async function prepareComplete(stream, camera, width, height) {
  try {
    return await stream.prepare(camera, width, height, 'complete');
  } catch (e) {
    if (!(e instanceof CacheFull)) throw e;
    throw new PageError('Tile cache too small', `${e.message}: this view needs more tiles at once than ${stream.options.slots} slots hold; raise &cache-mib= or &max-error=`);
  }
}

/** One line on a streamed frame: tiles by level, pending, cache use, bytes fetched. */
function streamLine(stream, r) {
  const levels = r.perLevel.map((n, l) => (n ? `${n} at L${l}` : null)).filter(Boolean).join(', ');
  const mib = (b) => (b / 2 ** 20).toFixed(0);
  return `tiles ${levels || 'none'}; ${r.fromAncestor} from an ancestor, ${r.pending} pending; cache ${r.resident}/${stream.options.slots} slots `
    + `(${mib(stream.gpuBytes())} MiB); fetched ${(stream.archive.bytesFetched / 1e6).toFixed(1)} MB`;
}

/**
 * &lodtest=FILE (the browser test): the selection of lod.js for each case of FILE
 * ({ cases: [{ meta, eye, target, fov, near, width, height, max_error, tallest }] }),
 * reported to be held against Rust's lod::select.
 */
async function lodTest(file) {
  const { cases, motion } = await fetchOk(file, 'json');
  const selections = cases.map((c) => {
    const meta = c.meta;
    const camera = new Camera(c.eye, c.target, c.fov);
    camera.near = Math.fround(c.near);
    const tallest = new Map(Object.entries(c.tallest));
    const s = select(meta, new LodView(camera, c.width, c.height), c.max_error, (name) => tallest.get(name));
    return s.tiles.map((t) => keyName(t.key));
  });
  // Where a moving camera is going (the prefetch's view): the file's `motion` pairs.
  const ahead = (motion ?? []).map(([a, b]) => {
    const cam = (c) => Object.assign(new Camera(c.eye, c.target, c.fov), { near: Math.fround(c.near) });
    const next = aheadOf(cam(a), cam(b));
    return next && { eye: next.eye, target: next.target };
  });
  document.body.dataset.state = 'done';
  await report({ ok: true, selections, ahead });
}

async function main() {
  if (!navigator.gpu) {
    throw new PageError('No WebGPU', 'This browser has no WebGPU (navigator.gpu is missing). Use a recent Chrome, Edge or Opera, '
      + 'Safari 26, or Firefox 141+ on Windows; on Linux, Chromium with --enable-unsafe-webgpu (or chrome://flags#enable-unsafe-webgpu).');
  }
  if (params.has('lodtest')) return lodTest(params.get('lodtest'));
  const scene = await fetchOk('scene.json', 'json');
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new PageError('No WebGPU adapter', 'navigator.gpu.requestAdapter() found no adapter (WebGPU is disabled or the GPU is blocklisted).');
  const features = adapter.features.has('timestamp-query') && !TEST ? ['timestamp-query'] : [];
  const device = await adapter.requestDevice({ requiredFeatures: features, requiredLimits: checkLimits(scene, adapter) });
  device.lost.then((info) => { if (info.reason !== 'destroyed') fail('WebGPU device lost', info.message); });
  device.addEventListener('uncapturederror', (e) => fail('WebGPU error', e.error.message));

  const methods = scene.methods;
  const methodName = params.get('method') ?? scene.default_method;
  const method = methods.find((m) => m.name === methodName);
  if (!method) throw new PageError('Bad URL', `unknown method '${methodName}' (expected one of: ${methods.map((m) => m.name).join(', ')})`);

  // The renderer first, so the first frame's pipelines compile (in the GPU process) while
  // the textures, or a tileset's root tiles, download.
  const layout = bindGroupLayout(device, scene.layout.bindings);
  const shaders = new Map();
  const moduleFor = (m) => {
    if (!shaders.has(m.shader)) shaders.set(m.shader, compileShader(device, m.shader));
    return shaders.get(m.shader);
  };
  let resourcesFor = null;
  const renderer = new Renderer(device, scene, layout, moduleFor, (m) => resourcesFor(m));
  const early = Promise.all([renderer.pipelinesOf(method), lightOf(scene).lit ? renderer.skyPipeline() : null]);
  early.catch(() => {}); // awaited below, before the first frame

  const T = scene.textures;
  const facadeAtlas = await loadTexture(device, T.facade_atlas, 'facade atlas');
  // A tileset streams its ground into textures of the cache's slots; a scene's textures
  // are downloaded whole.
  const stream = scene.tileset ? await openStream(device, scene, device.limits.maxTextureArrayLayers) : null;
  const [heightmap, color, facadeMap] = stream
    ? [stream.textures.heightmap, stream.textures.color, stream.textures.facadeMap]
    : await Promise.all([
      loadTexture(device, T.heightmap, 'heightmap'), loadTexture(device, T.color, 'colour texture'), loadTexture(device, T.facade_map, 'facade map'),
    ]);
  // As natively: a 1x1x1 distance texture until the distance method first draws, and
  // the mesh loaded the first time the mesh method does.
  const placeholder = device.createTexture({ size: [1, 1, 1], dimension: '3d', format: T.distance.format, usage: GPUTextureUsage.TEXTURE_BINDING });
  // The tile table: a streamed tileset's (written each frame); a scene uploaded whole
  // has pipelines that never read it (STREAMED is false), so a 1x1 placeholder.
  const tileTable = stream ? stream.textures.tileTable
    : device.createTexture({ label: 'tile table', size: [1, 1, 1], format: 'r32uint', usage: GPUTextureUsage.TEXTURE_BINDING });
  const make = async (file, usage) => {
    // zlib-compressed buffers (export.rs): DecompressionStream's "deflate" is zlib.
    const packed = await fetchOk(file, 'bytes');
    const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream('deflate'));
    const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
    const b = device.createBuffer({ size: Math.max(4, Math.ceil(bytes.length / 4) * 4), usage: usage | GPUBufferUsage.COPY_DST });
    if (bytes.length) device.queue.writeBuffer(b, 0, bytes);
    return b;
  };
  const loadMesh = () => Promise.all(scene.mesh.map(async (c) => (
    { vertices: await make(c.vertices, GPUBufferUsage.VERTEX), indices: await make(c.indices, GPUBufferUsage.INDEX), count: c.index_count })));
  const tiles = device.createBuffer({ label: 'scene tiles', size: scene.layout.tiles.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  device.queue.writeBuffer(tiles, 0, pack(scene.layout.tiles, {}));
  const frameBuffer = device.createBuffer({ label: 'frame uniforms', size: scene.layout.frame.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  // The native renderer's colour sampler (protrude-gpu's bindings.rs): clamped, bilinear, trilinear between mip levels.
  const sampler = device.createSampler({ addressModeU: 'clamp-to-edge', addressModeV: 'clamp-to-edge', addressModeW: 'clamp-to-edge', magFilter: 'linear', minFilter: 'linear', mipmapFilter: 'linear' });
  const array = { dimension: '2d-array' };
  const resources = {
    frame: { buffer: frameBuffer }, heightmap: heightmap.createView(array), color_map: color.createView(array), color_sampler: sampler,
    distance_map: placeholder.createView(), facade_atlas: facadeAtlas.createView(), facade_map: facadeMap.createView(array),
    tiles: { buffer: tiles }, tile_table: tileTable.createView(),
  };
  const bindGroupWith = (distanceView) => device.createBindGroup({
    label: 'scene', layout,
    entries: scene.layout.bindings.map((b) => {
      const resource = b.name === 'distance_map' ? distanceView : resources[b.name];
      if (!resource) throw new PageError('Layout mismatch', `scene.json binds '${b.name}', which this page does not know`);
      return { binding: b.binding, resource };
    }),
  });
  const plainGroup = bindGroupWith(resources.distance_map);
  const once = (f) => { let p = null; return () => (p ??= f()); };
  const distanceGroup = once(async () => bindGroupWith((await loadTexture(device, T.distance, 'distance field')).createView()));
  const meshChunks = once(loadMesh);
  resourcesFor = async (m) => ({
    bindGroup: m.name === 'distance' ? await distanceGroup() : plainGroup,
    mesh: m.geometry === 'mesh' ? await meshChunks() : null,
  });
  renderer.frameBuffer = frameBuffer;
  await early;
  // The models are in every frame: loaded before the first.
  renderer.modelVertices = scene.models ? await make(scene.models.vertices, GPUBufferUsage.VERTEX) : null;

  const settings = { heightScale: scene.height_scale, linearSteps: scene.linear_steps, binarySteps: scene.binary_steps, light: lightOf(scene), filter: filterOf(scene) };
  const boundsNow = () => [scene.bounds_min, [scene.bounds_max[0], scene.bounds_max[1], Math.fround(scene.max_value * settings.heightScale)]];
  const urlView = () => {
    const d = scene.views[0];
    return {
      eye: params.has('eye') ? parseVec3('eye', params.get('eye')) : d.eye,
      target: params.has('target') ? parseVec3('target', params.get('target')) : d.target,
      fov: params.has('fov') ? Number(params.get('fov')) : d.fov,
    };
  };
  const cameraFor = (v) => {
    const [min, max] = boundsNow();
    const c = cameraOf({ bounds_min: min, bounds_max: max }, v.eye, v.target, v.fov);
    const problem = c.problem();
    if (problem) throw new PageError('Bad camera', problem);
    return c;
  };

  if (TEST) {
    const m = /^(\d+)x(\d+)$/.exec(params.get('size') ?? '96x72');
    if (!m || +m[1] < 1 || +m[2] < 1 || +m[1] > 4096 || +m[2] > 4096) throw new PageError('Bad URL', `size=${params.get('size')}: expected WxH, 1 to 4096 each`);
    const [width, height] = [+m[1], +m[2]];
    const camera = cameraFor(urlView());
    const uniforms = pack(scene.layout.frame, frameValues(scene, camera, width, height, method, settings));
    device.pushErrorScope('validation');
    let streamed = null;
    if (stream) {
      // The first frame from the root tiles (as an interactive page shows it while the
      // rest arrive), timed from the navigation's start; then the settled frame, every
      // tile the view selects resident, which is what is read back.
      await stream.prepare(camera, width, height, 0, false);
      const drawStart = performance.now();
      await renderer.draw(method, uniforms, width, height, null, settings.light.lit);
      await device.queue.onSubmittedWorkDone();
      const firstFrameMs = performance.now();
      stream.timings.first_draw_ms = firstFrameMs - drawStart;
      const fetchedFirst = stream.archive.bytesFetched;
      const r = await prepareComplete(stream, camera, width, height);
      await renderer.draw(method, uniforms, width, height, null, settings.light.lit);
      await device.queue.onSubmittedWorkDone();
      streamed = {
        ...stream.timings, first_frame_ms: firstFrameMs, settled_ms: performance.now(), bytes_first_frame: fetchedFirst,
        bytes_fetched: stream.archive.bytesFetched, per_level: r.perLevel, tiles: r.tiles, from_ancestor: r.fromAncestor,
        resident: r.resident, slots: stream.options.slots, failures: r.failures.map((x) => `${keyName(x.key)}: ${x.error}`),
        warning: stream.archive.warning, line: streamLine(stream, r),
      };
    } else {
      await renderer.draw(method, uniforms, width, height, null, settings.light.lit);
    }
    const pixels = await renderer.readPixels(width, height, settings.light.lit);
    const err = await device.popErrorScope();
    if (err) throw new PageError('WebGPU error', err.message);
    const canvas = $('view');
    canvas.remove();
    const test = document.createElement('canvas');
    test.id = 'test'; test.width = width; test.height = height;
    document.body.prepend(test);
    test.getContext('2d').putImageData(new ImageData(pixels, width, height), 0, 0);
    document.body.dataset.state = 'done';
    const info = adapter.info ?? {};
    await report({ ok: true, width, height, method: method.name, adapter: `${info.vendor ?? ''} ${info.architecture ?? ''} ${info.description ?? ''}`.trim(),
      pixels: Array.from(pixels), uniforms: Array.from(new Uint8Array(uniforms)), beams: renderer.lastBeams, streamed });
    return;
  }

  // Interactive: draw straight into the canvas (rgba8unorm, as the native colour target).
  const canvas = $('view');
  const context = OFFSCREEN ? null : canvas.getContext('webgpu');
  context?.configure({ device, format: scene.layout.targets[0], alphaMode: 'opaque' });
  $('panel').hidden = false;
  $('title').textContent = `protrude: ${scene.name}`;
  if (scene.attribution) { $('attribution').textContent = scene.attribution; $('attribution').hidden = false; }
  let current = method, dirty = true, movedAt = 0, streamStats = '', drawn = 0, lastCamera = null;
  const redraw = () => { dirty = true; };
  const moved = () => { movedAt = performance.now(); redraw(); };
  if (stream) stream.onArrival = redraw;
  if (stream?.archive.warning) notice(stream.archive.warning);
  const diag = length(sub(scene.bounds_max, scene.bounds_min));
  const controls = new Controls(canvas, urlView(), diag * 0.004, moved);
  const select = $('method');
  for (const m of methods) select.add(new Option(m.name + (m.name === scene.default_method ? ' (default)' : ''), m.name, false, m === method));
  select.onchange = () => { current = methods.find((m) => m.name === select.value); redraw(); };
  const views = $('named-view');
  for (const v of scene.views) views.add(new Option(v.name, v.name));
  views.onchange = () => { controls.set(scene.views.find((v) => v.name === views.value)); redraw(); };
  $('camera-mode').onchange = (e) => { controls.mode = e.target.value; };
  const slider = (id, min, max, step, value, apply, show) => {
    const s = $(id);
    Object.assign(s, { min, max, step, value });
    const label = () => { $(`${id}-value`).textContent = show(Number(s.value)); };
    s.oninput = () => { apply(Number(s.value)); label(); redraw(); };
    label();
  };
  const hs = scene.height_scale;
  slider('height-scale', hs * 0.1, hs * 3, hs / 100, hs, (v) => { settings.heightScale = v; }, (v) => v.toPrecision(3));
  slider('linear-steps', 4, 128, 1, settings.linearSteps, (v) => { settings.linearSteps = v; }, String);
  slider('binary-steps', 0, 16, 1, settings.binarySteps, (v) => { settings.binarySteps = v; }, String);
  const light = settings.light;
  const toggle = (id, get, set) => { const c = $(id); c.checked = get(); c.onchange = () => { set(c.checked); redraw(); }; };
  toggle('lit', () => light.lit, (v) => { light.lit = v; });
  toggle('shadows', () => light.shadows, (v) => { light.shadows = v; });
  toggle('mip', () => settings.filter === 'mip', (v) => { settings.filter = v ? 'mip' : 'nearest'; });
  slider('sun-azimuth', 0, 359, 1, light.sun[0], (v) => { light.sun[0] = v; }, (v) => `${v}°`);
  slider('sun-elevation', 1, 90, 1, light.sun[1], (v) => { light.sun[1] = v; }, (v) => `${v}°`);
  let gpuMs = null, cpuMs = null;
  const frame = async () => {
    try {
      if (controls.step()) moved();
      const w = Math.max(1, Math.floor(canvas.clientWidth * devicePixelRatio)), h = Math.max(1, Math.floor(canvas.clientHeight * devicePixelRatio));
      if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; dirty = true; }
      if (dirty) {
        dirty = false;
        const camera = cameraFor(controls);
        const uniforms = pack(scene.layout.frame, frameValues(scene, camera, w, h, current, settings));
        const start = performance.now();
        if (stream) {
          // While the camera moves a frame writes a few arrived tiles, at rest many (as
          // the viewer does); the rest are drawn from their ancestors meanwhile.
          // The first frame is drawn from the roots before anything more is fetched.
          const ahead = lastCamera ? aheadOf(lastCamera, camera) : null;
          const r = await stream.prepare(camera, w, h, performance.now() - movedAt < 250 ? 6 : 32, drawn > 0, ahead);
          lastCamera = camera;
          if (stream.arrived.length || drawn === 0) dirty = true;
          streamStats = streamLine(stream, r);
          for (const x of r.failures) notice(`tile ${keyName(x.key)} (level/x/y) failed: ${x.error}; it is drawn from its ancestor`);
        }
        // &offscreen=1 draws into the page's own target instead of the canvas: how the
        // test runs this loop in headless Chromium, whose WebGPU canvas cannot present.
        const view = OFFSCREEN ? null : context.getCurrentTexture().createView();
        const timed = await renderer.draw(current, uniforms, w, h, view, settings.light.lit);
        drawn += 1;
        const done = (timed
          ? renderer.gpuMs().then((ms) => { gpuMs = ms; showStats(); })
          : device.queue.onSubmittedWorkDone().then(() => { cpuMs = performance.now() - start; showStats(); }))
          .catch((e) => fail('WebGPU error', e.message));
        // Report mode without test=1: say that the interactive page drew a frame.
        if (REPORT && !reported) {
          done.then(() => report({
            ok: true, interactive: true, method: current.name, width: w, height: h, gpu_ms: gpuMs, stats: $('stats').textContent, stream: streamStats,
            methods: [...select.options].map((o) => o.value), attribution: $('attribution').hidden ? null : $('attribution').textContent,
          }));
        }
      }
      requestAnimationFrame(frame);
    } catch (e) {
      fail(e.title ?? 'Error', e.message);
    }
  };
  const showStats = () => {
    const t = gpuMs !== null ? `${gpuMs.toFixed(2)} ms GPU (timestamp queries)` : cpuMs !== null ? `${cpuMs.toFixed(1)} ms submit to done (no timestamp queries here)` : '';
    $('stats').textContent = `${current.name}, ${canvas.width}x${canvas.height}: ${t}`;
    $('stream-stats').textContent = streamStats;
  };
  requestAnimationFrame(frame);
}

main().catch((e) => fail(e.title ?? 'Error', e.message ?? String(e)));
