//! Textured and quantised glTF files, as exporters and optimisers write them: base-colour
//! textures (in the file, in a data URI, beside it; with KHR_texture_transform) colour
//! each triangle by their mean over it, KHR_mesh_quantization's integer positions read
//! as their values, and a real exporter's file (JglTF's BoxVertexColors, CC0).

use glam::{Mat4, Vec3};
use protrude_test_support::gltf::*;
use protrude_test_support::scratch;
use serde_json::{json, Value};
use std::path::Path;

const RED: [u8; 4] = [255, 0, 0, 255];
const BLUE: [u8; 4] = [0, 0, 255, 255];

#[test]
fn a_texture_in_the_file_colours_each_triangle_by_its_part_of_the_image() {
    let dir = scratch("texture-glb");
    let model = protrude_gltf::load(&write_quad_glb(&dir, |_| {}), Mat4::IDENTITY).unwrap();
    assert_eq!(model.colors(), &[RED, BLUE]);
    // The factor still multiplies the texture: half green over red gives red.
    let path = write_quad_glb(&dir, |doc| {
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!([0.5, 1.0, 1.0, 1.0]);
    });
    let model = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap();
    assert_eq!(model.colors()[0], [188, 0, 0, 255]);
}

#[test]
fn texture_transform_offsets_the_coordinates() {
    let dir = scratch("texture-transform");
    // Shifting u by a half (clamped at the edge) moves the first triangle into the blue half.
    let path = write_quad_glb(&dir, |doc| {
        doc["extensionsUsed"] = json!(["KHR_texture_transform"]);
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] =
            json!({ "KHR_texture_transform": { "offset": [0.5, 0.0] } });
    });
    let model = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap();
    assert_eq!(model.colors(), &[BLUE, BLUE]);
}

#[test]
fn textures_in_data_uris_and_beside_the_file_read_the_same() {
    let dir = scratch("texture-uris");
    let png = halves_png();
    let bin = quad_bin(&[]);
    let buffer =
        json!({ "byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin)) });
    let data_uri = json!({ "uri": format!("data:image/png;base64,{}", base64(&png)) });
    std::fs::write(dir.join("data.gltf"), serde_json::to_vec(&quad_json(buffer.clone(), 0, data_uri)).unwrap())
        .unwrap();
    // A file name with a space, percent-encoded in the URI.
    std::fs::write(dir.join("the halves.png"), &png).unwrap();
    let beside = json!({ "uri": "the%20halves.png" });
    std::fs::write(dir.join("beside.gltf"), serde_json::to_vec(&quad_json(buffer, 0, beside)).unwrap()).unwrap();
    for name in ["data.gltf", "beside.gltf"] {
        let model = protrude_gltf::load(&dir.join(name), Mat4::IDENTITY).unwrap();
        assert_eq!(model.colors(), &[RED, BLUE], "{name}");
    }
}

#[test]
fn quantised_positions_read_as_their_values() {
    let dir = scratch("quantised");
    // The cube's corners as u16 (0 or 1000, one scaled by the node) and as normalised i8 (0 or 127).
    for (component_type, one, normalized, scale) in [(5123, 1000i32, false, 0.001f32), (5120, 127, true, 1.0)] {
        let size = if component_type == 5123 { 2 } else { 1 };
        let mut bin = Vec::new();
        for i in 0..8u32 {
            for axis in 0..3 {
                let v = ((i >> axis) & 1) as i32 * one;
                bin.extend_from_slice(&v.to_le_bytes()[..size]);
            }
            // Each element padded to 4 bytes, as the quantisation extension requires.
            bin.resize(bin.len() + (4 - (3 * size) % 4) % 4, 0);
        }
        let stride = bin.len() / 8;
        let cube = cube_bin();
        let positions_len = bin.len();
        bin.extend_from_slice(&cube[96..]);
        let mut doc = cube_json(None, bin.len(), [0.0; 3]);
        doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
        doc["nodes"][0]["scale"] = json!([scale, scale, scale]);
        doc["bufferViews"][0] =
            json!({ "buffer": 0, "byteOffset": 0, "byteLength": positions_len, "byteStride": stride });
        doc["bufferViews"][1]["byteOffset"] = json!(positions_len);
        doc["accessors"][0] = json!({ "bufferView": 0, "componentType": component_type, "count": 8, "type": "VEC3",
            "normalized": normalized, "min": [0, 0, 0], "max": [one, one, one] });
        let path = dir.join(format!("cube-{component_type}.glb"));
        std::fs::write(&path, glb(&doc, &bin)).unwrap();
        let model = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap();
        let (lo, hi) = model.bounds();
        assert!(
            lo.abs().max_element() < 1e-6 && (hi - Vec3::ONE).abs().max_element() < 1e-6,
            "{component_type}: {lo} {hi}"
        );
        assert_eq!(model.triangle_count(), 12);
    }
}

#[test]
fn a_real_exporters_file_reads() {
    // JglTF's BoxVertexColors from the Khronos glTF sample assets (CC0; data/README.md).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/BoxVertexColors.gltf");
    let model = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap();
    assert_eq!(model.triangle_count(), 12);
    assert_eq!(model.bounds(), (Vec3::ZERO, Vec3::ONE));
    // Its vertex colours are the corners' positions: a triangle touching (0,0,0), (1,0,0),
    // (0,1,0) and the like takes their mean; no two faces come out alike in every channel.
    let distinct: std::collections::HashSet<[u8; 4]> = model.colors().iter().copied().collect();
    assert!(distinct.len() >= 6, "{distinct:?}");
}

#[test]
fn bad_textures_and_uris_are_one_error_naming_the_file() {
    let dir = scratch("texture-bad");
    let png = halves_png();
    let bin = quad_bin(&[]);
    let inline =
        json!({ "byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", base64(&bin)) });
    let cases: Vec<(&str, Value, Value, &str)> = vec![
        ("missing.gltf", inline.clone(), json!({ "uri": "nowhere.png" }), "image 0: names"),
        (
            "corrupt.gltf",
            inline.clone(),
            json!({ "uri": format!("data:image/png;base64,{}", base64(&png[..40])) }),
            "image 0",
        ),
        ("remote.gltf", inline.clone(), json!({ "uri": "https://example.com/a.png" }), "does not follow"),
        ("undecodable.gltf", inline.clone(), json!({ "uri": "%FF.png" }), "percent-decode"),
        (
            "bad-buffer.gltf",
            json!({ "byteLength": bin.len(), "uri": "%C3%28.bin" }),
            json!({ "uri": "a.png" }),
            "buffer 0 names",
        ),
    ];
    for (name, buffer, image, expect) in cases {
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec(&quad_json(buffer, 0, image)).unwrap()).unwrap();
        let err = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap_err().to_string();
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
    }
    // A texture whose coordinates the primitive lacks.
    let path = write_quad_glb(&dir, |doc| {
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = json!(1);
    });
    let err = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap_err().to_string();
    assert!(err.contains("quad.glb") && err.contains("TEXCOORD_1"), "{err}");
}
