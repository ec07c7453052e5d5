// Bytes inflated with the browser's DecompressionStream (gzip for PMTiles' directories
// and metadata, zlib for a tile's sections), shared by pmtiles.js and tile.js.

/** `bytes` decompressed with DecompressionStream(`format`), stopping once past `most` bytes. */
export async function decompress(bytes, format, most) {
  const reader = new Blob([bytes]).stream().pipeThrough(new DecompressionStream(format)).getReader();
  const chunks = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    total += value.length;
    if (total > most) { reader.cancel().catch(() => {}); break; }
  }
  return concat(chunks, total);
}

/** The chunks joined, `total` bytes in all. */
export function concat(chunks, total) {
  if (chunks.length === 1) return chunks[0];
  const out = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) { out.set(c, at); at += c.length; }
  return out;
}
