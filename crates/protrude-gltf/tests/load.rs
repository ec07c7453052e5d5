//! Reading glTF files: what comes out of good ones, and one clear error for each way a
//! file can be bad.

use glam::{Mat4, Vec3};
use protrude::model::ModelPlacement;
use protrude_test_support::gltf::*;
use protrude_test_support::scratch;
use serde_json::json;

#[test]
fn a_glb_cube_stands_on_its_placement_with_z_up() {
    let dir = scratch("glb");
    let path = write_cube_glb(&dir, "cube.glb", |_| {});
    let placement = ModelPlacement::parse(&format!("{}@10,20,0,2", path.display())).unwrap();
    let model = protrude_gltf::load_placed(&placement, Vec3::ZERO).unwrap();
    assert_eq!(model.triangle_count(), 12);
    // glTF (x, y, z) in 0..1 goes to (x, -z, y) * 2 + (10, 20, 0).
    let (lo, hi) = model.bounds();
    assert_eq!((lo, hi), (Vec3::new(10.0, 18.0, 0.0), Vec3::new(12.0, 20.0, 2.0)));
    // Linear red is sRGB red.
    assert!(model.colors().iter().all(|c| *c == [255, 0, 0, 255]));
    // Outward faces: each normal points away from the cube's centre.
    let centre = (lo + hi) * 0.5;
    for i in 0..model.triangle_count() {
        let [a, b, c] = model.triangle(i);
        assert!(model.normal(i).dot((a + b + c) / 3.0 - centre) > 0.0, "triangle {i} faces inward");
    }
}

#[test]
fn a_gltf_with_an_external_buffer_and_node_transforms_reads_the_same() {
    let dir = scratch("external");
    let bin = cube_bin();
    std::fs::write(dir.join("cube.bin"), &bin).unwrap();
    let mut doc = cube_json(Some("cube.bin"), bin.len(), [1.0, 2.0, 3.0]);
    // A parent node scaling its child by 3, the scene naming only the parent.
    doc["nodes"] =
        json!([{ "children": [1], "scale": [3.0, 3.0, 3.0] }, { "mesh": 0, "translation": [1.0, 2.0, 3.0] }]);
    std::fs::write(dir.join("cube.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
    let model = protrude_gltf::load(&dir.join("cube.gltf"), Mat4::IDENTITY).unwrap();
    assert_eq!(model.triangle_count(), 12);
    assert_eq!(model.bounds(), (Vec3::new(3.0, 6.0, 9.0), Vec3::new(6.0, 9.0, 12.0)));
}

#[test]
fn an_embedded_data_uri_buffer_reads_the_same() {
    let dir = scratch("embedded");
    let bin = cube_bin();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let doc = cube_json(Some(&uri), bin.len(), [0.0; 3]);
    std::fs::write(dir.join("cube.gltf"), serde_json::to_vec(&doc).unwrap()).unwrap();
    let model = protrude_gltf::load(&dir.join("cube.gltf"), Mat4::IDENTITY).unwrap();
    assert_eq!((model.triangle_count(), model.bounds()), (12, (Vec3::ZERO, Vec3::ONE)));
}

#[test]
fn strips_and_fans_become_triangles_and_vertex_colours_tint_them() {
    let dir = scratch("strip");
    let path = write_cube_glb(&dir, "strip.glb", |doc| {
        // The first 4 indices of the cube (0, 2, 1, 1) as a strip: 2 triangles, one
        // degenerate (dropped); COLOR_0 from the positions (white at (1,1,1)).
        doc["meshes"][0]["primitives"][0]["mode"] = json!(5);
        doc["accessors"][1]["count"] = json!(4);
        doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = json!(0);
    });
    let model = protrude_gltf::load(&path, Mat4::IDENTITY).unwrap();
    assert_eq!(model.triangle_count(), 1);
    // Red factor times the mean of corners 0, 2, 1 as colours ((0,0,0), (0,1,0), (1,0,0)): red 1/3.
    assert_eq!(model.colors()[0], [156, 0, 0, 255]);
}

#[test]
fn bad_files_are_one_error_naming_the_file() {
    let dir = scratch("bad");
    let missing = dir.join("missing.glb");
    let garbage = dir.join("garbage.glb");
    std::fs::write(&garbage, b"this is not a model").unwrap();
    let truncated = dir.join("truncated.glb");
    let whole = std::fs::read(write_cube_glb(&dir, "whole.glb", |_| {})).unwrap();
    std::fs::write(&truncated, &whole[..whole.len() - 40]).unwrap();
    let points = write_cube_glb(&dir, "points.glb", |d| d["meshes"][0]["primitives"][0]["mode"] = json!(0));
    let lines = write_cube_glb(&dir, "lines.glb", |d| d["meshes"][0]["primitives"][0]["mode"] = json!(1));
    let no_mesh = write_cube_glb(&dir, "empty.glb", |d| d["nodes"] = json!([{}]));
    let past_vertices = write_cube_glb(&dir, "index.glb", |d| {
        d["accessors"][0]["count"] = json!(4);
        d["bufferViews"][0]["byteLength"] = json!(48);
    });
    let past_buffer = write_cube_glb(&dir, "view.glb", |d| d["bufferViews"][1]["byteLength"] = json!(720));
    let past_view = write_cube_glb(&dir, "accessor.glb", |d| d["accessors"][0]["count"] = json!(80));
    let wrong_type = write_cube_glb(&dir, "type.glb", |d| d["accessors"][0]["type"] = json!("VEC2"));
    let draco = write_cube_glb(&dir, "draco.glb", |d| {
        d["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        d["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    });
    let cycle = write_cube_glb(&dir, "cycle.glb", |d| d["nodes"] = json!([{ "mesh": 0, "children": [0] }]));
    // Found by the mutation corpus: no elements at all, and a GLB header whose length
    // is shorter than the header (the gltf crate subtracted both unchecked).
    let no_elements = write_cube_glb(&dir, "count0.glb", |d| d["accessors"][0]["count"] = json!(0));
    let short_header = dir.join("short.glb");
    let mut bytes = whole.clone();
    bytes[8..12].copy_from_slice(&3u32.to_le_bytes());
    std::fs::write(&short_header, bytes).unwrap();
    let cases = [
        (&no_elements, "a count of 0"),
        (&short_header, "less than the header"),
        (&missing, "cannot read"),
        (&garbage, "not a valid glTF"),
        (&truncated, "not a valid glTF"),
        (&points, "Points is not supported"),
        (&lines, "Lines is not supported"),
        (&no_mesh, "holds no triangles"),
        (&past_vertices, "out of range"),
        (&past_buffer, "of a buffer of"),
        (&past_view, "of a buffer view"),
        (&wrong_type, "expected one of"),
        (&draco, "KHR_draco_mesh_compression"),
        (&cycle, ""),
    ];
    for (path, expected) in cases {
        let e = protrude_gltf::load(path, Mat4::IDENTITY).expect_err(&path.display().to_string());
        let text = format!("{e:#}");
        assert!(text.contains(&*path.display().to_string()) && text.contains(expected), "{}: {text}", path.display());
    }
}

#[test]
fn seeded_mutations_of_a_glb_never_panic() {
    let dir = scratch("mutations");
    let whole = std::fs::read(write_cube_glb(&dir, "whole.glb", |_| {})).unwrap();
    let path = dir.join("mutant.glb");
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut failures = 0;
    for round in 0..2000 {
        let mut bytes = whole.clone();
        match round % 4 {
            0 => {
                for _ in 0..1 + next() % 8 {
                    let i = (next() as usize) % bytes.len();
                    bytes[i] ^= 1 << (next() % 8);
                }
            }
            1 => bytes.truncate((next() as usize) % bytes.len()),
            2 => {
                let i = (next() as usize) % bytes.len();
                let junk: Vec<u8> = (0..1 + next() % 16).map(|_| next() as u8).collect();
                bytes.splice(i..i, junk);
            }
            _ => {
                // An absurd number written over four bytes (a length, a count, an offset).
                let i = (next() as usize) % (bytes.len() - 4);
                let v = [u32::MAX, 0x7fff_ffff, 1 << 30, 0][(next() % 4) as usize];
                bytes[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(&path, &bytes).unwrap();
        match std::panic::catch_unwind(|| protrude_gltf::load(&path, Mat4::IDENTITY)) {
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                failures += 1;
                assert!(e.to_string().contains("mutant.glb"), "round {round}: {e}");
            }
            Err(_) => panic!("round {round} panicked"),
        }
    }
    assert!(failures > 500, "only {failures} of 2000 mutants were rejected");
}
