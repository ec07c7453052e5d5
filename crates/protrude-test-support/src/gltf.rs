//! glTF files built in the tests: a coloured unit cube as `.glb` and as `.gltf` with an
//! external buffer, a textured quad, and the means to break them (each document is
//! JSON the test may edit before it is written).

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The cube's 8 corners (0..1 on every axis) and 12 outward-facing triangles.
pub fn cube_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for i in 0..8u32 {
        for axis in 0..3 {
            bin.extend_from_slice(&(((i >> axis) & 1) as f32).to_le_bytes());
        }
    }
    let faces: [[u16; 3]; 12] = [
        [0, 2, 1],
        [1, 2, 3], // z = 0 (glTF -z: back)
        [4, 5, 6],
        [5, 7, 6], // z = 1
        [0, 1, 4],
        [1, 5, 4], // y = 0
        [2, 6, 3],
        [3, 6, 7], // y = 1
        [0, 4, 2],
        [2, 4, 6], // x = 0
        [1, 3, 5],
        [3, 7, 5], // x = 1
    ];
    for f in faces {
        for i in f {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    bin
}

/// The cube's document: one red node translated by `translation`, its buffer `uri`
/// (`None`: the GLB's binary chunk).
pub fn cube_json(uri: Option<&str>, bin_len: usize, translation: [f32; 3]) -> Value {
    let mut buffer = json!({ "byteLength": bin_len });
    if let Some(uri) = uri {
        buffer["uri"] = json!(uri);
    }
    json!({
        "asset": { "version": "2.0", "generator": "protrude tests" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "translation": translation }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "material": 0 }] }],
        "materials": [{ "pbrMetallicRoughness": { "baseColorFactor": [1.0, 0.0, 0.0, 1.0] } }],
        "buffers": [buffer],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 96 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 72 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0] },
            { "bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR" }
        ]
    })
}

/// A GLB container of a document and its binary chunk.
pub fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

/// Writes the cube as `name` (`.glb`) in `dir`, its document changed by `edit`.
pub fn write_cube_glb(dir: &Path, name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let bin = cube_bin();
    let mut doc = cube_json(None, bin.len(), [0.0; 3]);
    edit(&mut doc);
    let path = dir.join(name);
    std::fs::write(&path, glb(&doc, &bin)).unwrap();
    path
}

/// Standard base64 of `bytes` (for `data:` URIs).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// An 8x8 PNG, its left half red and its right half blue.
pub fn halves_png() -> Vec<u8> {
    let image = image::RgbaImage::from_fn(8, 8, |x, _| {
        if x < 4 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 0, 255, 255])
        }
    });
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    png
}

/// Two triangles side by side in the glTF x-z plane: the first's texture coordinates lie
/// in the texture's left half, the second's in its right half. Buffer: 6 positions, then
/// 6 coordinates, then `extra` (an image, where the document puts one there).
pub fn quad_bin(extra: &[u8]) -> Vec<u8> {
    let mut bin = Vec::new();
    let positions =
        [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [2.0, 0.0, 1.0]];
    let uv = [[0.05f32, 0.1], [0.4, 0.1], [0.05, 0.9], [0.6, 0.1], [0.95, 0.1], [0.6, 0.9]];
    for p in positions {
        p.iter().for_each(|c| bin.extend_from_slice(&c.to_le_bytes()));
    }
    for t in uv {
        t.iter().for_each(|c| bin.extend_from_slice(&c.to_le_bytes()));
    }
    bin.extend_from_slice(extra);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    bin
}

/// The quad's document, its one image `image` (a JSON image object).
pub fn quad_json(buffer: Value, image_len: usize, image: Value) -> Value {
    json!({
        "asset": { "version": "2.0", "generator": "protrude tests" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "material": 0 }] }],
        "materials": [{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }],
        "textures": [{ "source": 0, "sampler": 0 }],
        "samplers": [{ "wrapS": 33071, "wrapT": 33071 }],
        "images": [image],
        "buffers": [buffer],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 72 },
            { "buffer": 0, "byteOffset": 72, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 120, "byteLength": image_len.max(1) }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [3.0, 0.0, 1.0] },
            { "bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC2" }
        ]
    })
}

/// The quad as GLB bytes with its PNG in a buffer view, its document changed by `edit`.
pub fn quad_glb(edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let png = halves_png();
    let bin = quad_bin(&png);
    let mut doc =
        quad_json(json!({ "byteLength": bin.len() }), png.len(), json!({ "bufferView": 2, "mimeType": "image/png" }));
    edit(&mut doc);
    glb(&doc, &bin)
}

/// [`quad_glb`] written as `quad.glb` in `dir`.
pub fn write_quad_glb(dir: &Path, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let path = dir.join("quad.glb");
    std::fs::write(&path, quad_glb(edit)).unwrap();
    path
}
