// A small PNG decoder (non-interlaced, 8 or 16 bits, grey or RGBA), so the page gets
// the exporter's bytes exactly: the browser's own decoders may convert colour spaces
// and premultiply alpha, which would change the heightmap's f32 bits (its pyramid's
// flat flags among them). Inflate is the browser's DecompressionStream ("deflate" is zlib).

const CHANNELS = { 0: 1, 2: 3, 4: 2, 6: 4 };

/** Decodes a PNG: { width, height, depth, channels, data } with data in PNG byte order. */
export async function decodePng(bytes, name) {
  const sig = [137, 80, 78, 71, 13, 10, 26, 10];
  if (!sig.every((b, i) => bytes[i] === b)) throw new Error(`${name} is not a PNG`);
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let at = 8, width = 0, height = 0, depth = 0, colour = 0, interlace = 0;
  const idat = [];
  while (at + 8 <= bytes.length) {
    const len = dv.getUint32(at);
    const type = String.fromCharCode(...bytes.subarray(at + 4, at + 8));
    const body = bytes.subarray(at + 8, at + 8 + len);
    if (type === 'IHDR') {
      width = dv.getUint32(at + 8); height = dv.getUint32(at + 12);
      depth = body[8]; colour = body[9]; interlace = body[12];
    } else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    at += 12 + len;
  }
  const channels = CHANNELS[colour];
  if (!channels || (depth !== 8 && depth !== 16) || interlace) {
    throw new Error(`${name}: PNG colour type ${colour}, depth ${depth}, interlace ${interlace} is not one the exporter writes`);
  }
  const stream = new Blob(idat).stream().pipeThrough(new DecompressionStream('deflate'));
  const raw = new Uint8Array(await new Response(stream).arrayBuffer());
  const bpp = channels * depth / 8, stride = width * bpp;
  if (raw.length < height * (stride + 1)) throw new Error(`${name}: truncated image data`);
  const data = new Uint8Array(height * stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = data.subarray(y * stride, (y + 1) * stride);
    const up = y > 0 ? data.subarray((y - 1) * stride, y * stride) : new Uint8Array(stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? row[i - bpp] : 0, b = up[i], c = i >= bpp ? up[i - bpp] : 0;
      let p;
      switch (filter) {
        case 0: p = 0; break;
        case 1: p = a; break;
        case 2: p = b; break;
        case 3: p = (a + b) >> 1; break;
        case 4: {
          const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
          p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
          break;
        }
        default: throw new Error(`${name}: bad PNG filter ${filter}`);
      }
      row[i] = (src[i] + p) & 255;
    }
  }
  return { width, height, depth, channels, data };
}

