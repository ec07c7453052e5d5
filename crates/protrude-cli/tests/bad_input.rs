//! Bad input gets a clear error that names the input and the problem, and a
//! non-zero exit; nothing panics. Each case runs the real `protrude` binary.

use protrude_test_support::scratch;
use std::path::Path;
use std::process::Command;

/// Runs `protrude` and returns (success, stderr).
fn protrude(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_protrude")).args(args).output().expect("run protrude");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.success(), stderr)
}

/// Asserts that `protrude args` fails cleanly with a message containing every needle.
fn fails_with(args: &[&str], needles: &[&str]) {
    let (ok, stderr) = protrude(args);
    assert!(!ok, "protrude {args:?} succeeded; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "protrude {args:?} panicked: {stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "protrude {args:?}: expected '{needle}' in the error, got: {stderr}");
    }
}

fn write_png_gray8(path: &Path, w: u32, h: u32) {
    image::GrayImage::from_fn(w, h, |x, _| image::Luma([(x * 255 / w.max(1)) as u8])).save(path).unwrap();
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn missing_heightmap_names_the_file() {
    let dir = scratch("missing");
    let path = dir.join("nowhere.png");
    fails_with(&["render", "--scene", s(&path)], &["nowhere.png"]);
}

#[test]
fn truncated_heightmap_names_the_file_and_says_it_is_unreadable() {
    let dir = scratch("truncated");
    let path = dir.join("cut.png");
    write_png_gray8(&path, 64, 64);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    fails_with(&["render", "--scene", s(&path)], &["cut.png", "not a readable heightmap image"]);
}

#[test]
fn non_image_heightmap_names_the_file() {
    let dir = scratch("text");
    let path = dir.join("notes.png");
    std::fs::write(&path, "this is not an image at all\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["notes.png", "not a readable heightmap image"]);
    let path = dir.join("notes.dat");
    std::fs::write(&path, "this is not an image at all\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["notes.dat", "not in a known image format"]);
}

#[test]
fn sixteen_bit_colour_heightmap_is_refused_with_its_channel_count() {
    let dir = scratch("rgb16");
    let path = dir.join("rgb16.png");
    let img: image::ImageBuffer<image::Rgb<u16>, Vec<u16>> =
        image::ImageBuffer::from_fn(16, 16, |x, y| image::Rgb([x as u16 * 1000, y as u16 * 1000, 0]));
    img.save(&path).unwrap();
    fails_with(&["render", "--scene", s(&path)], &["rgb16.png", "greyscale", "3 channels of 16 bits"]);
}

#[test]
fn bad_scene_files_name_the_file_and_the_problem() {
    let dir = scratch("toml");
    let path = dir.join("scene.toml");
    std::fs::write(&path, "heightmap = \"h.png\"\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["scene.toml", "height_scale"]);
    std::fs::write(&path, "heightmap = \"gone.png\"\nheight_scale = 0.5\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["gone.png"]);
    write_png_gray8(&dir.join("h.png"), 8, 8);
    std::fs::write(&path, "heightmap = \"h.png\"\nheight_scale = -2\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["scene.toml", "height scale", "-2"]);
    std::fs::write(&path, "heightmap = \"h.png\"\nheight_scale = 1\nbase_min = [1, 1]\n").unwrap();
    fails_with(&["render", "--scene", s(&path)], &["scene.toml", "base quad"]);
}

#[test]
fn zero_and_absurd_sizes_are_refused() {
    fails_with(&["render", "--size", "0x480"], &["image size", "0x480"]);
    fails_with(&["render", "--size", "100000x100000"], &["image size", "100000x100000"]);
    fails_with(&["render", "--size", "big"], &["image size", "big", "WIDTHxHEIGHT"]);
}

#[test]
fn nan_negative_zero_and_absurd_height_scales_are_refused() {
    for bad in ["NaN", "-1", "0", "1e9", "inf"] {
        fails_with(&["render", "--height-scale", bad], &["height scale"]);
    }
}

#[test]
fn degenerate_cameras_are_refused() {
    fails_with(&["render", "--eye", "1,1,1", "--target", "1,1,1"], &["camera", "eye", "on the target"]);
    fails_with(&["render", "--eye", "0,0,3", "--target", "0,0,0"], &["camera", "up vector"]);
    fails_with(&["render", "--fov", "0"], &["camera", "field of view"]);
    fails_with(&["render", "--fov", "200"], &["camera", "field of view"]);
    fails_with(&["render", "--eye", "1,2"], &["--eye", "three numbers"]);
    fails_with(&["render", "--eye", "1,x,2"], &["--eye", "'x' is not a number"]);
}

#[test]
fn unknown_names_list_what_is_accepted() {
    fails_with(&["render", "--method", "magic"], &["method", "magic", "protruded"]);
    fails_with(&["compare", "--methods", "texture,magic"], &["magic"]);
    fails_with(&["render", "--scene", "castle"], &["castle", "box"]);
    fails_with(&["render", "--backend", "glide"], &["glide", "vulkan"]);
    fails_with(&["render", "--linear-steps", "0"], &["linear steps"]);
    fails_with(&["render", "--binary-steps", "99"], &["binary steps"]);
    fails_with(&["render", "--view", "rooftop"], &["rooftop", "street", "courtyard"]);
    fails_with(&["render", "--debug", "heat"], &["debug view", "heat", "iterations"]);
    fails_with(&["render", "--debug", "iterations", "--debug-scale", "0"], &["debug scale"]);
    fails_with(&["view", "--view", "rooftop"], &["rooftop"]);
}

#[test]
fn an_unwritable_output_names_the_path() {
    let dir = scratch("out");
    let blocker = dir.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let out = blocker.join("image.png");
    fails_with(&["render", "--size", "32x24", "--out", s(&out)], &["file"]);
}

#[test]
fn bad_models_name_the_file_or_the_option() {
    let dir = scratch("models");
    let missing = dir.join("car.glb");
    fails_with(
        &["render", "--scene", "box", "--mesh", s(&missing), "--out", s(&dir.join("a.png"))],
        &["car.glb", "cannot read"],
    );
    let corrupt = dir.join("corrupt.glb");
    std::fs::write(&corrupt, b"glTF\x02\x00\x00\x00garbage").unwrap();
    fails_with(&["compare", "--scene", "box", "--mesh", s(&corrupt)], &["corrupt.glb", "not a valid glTF"]);
    let text = dir.join("lines.gltf");
    // A document whose one primitive is lines: nothing to draw.
    std::fs::write(
        &text,
        r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
           "meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":1}]}],
           "buffers":[{"byteLength":24,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAA"}],
           "bufferViews":[{"buffer":0,"byteLength":24}],
           "accessors":[{"bufferView":0,"componentType":5126,"count":2,"type":"VEC3","min":[0,0,0],"max":[1,0,0]}]}"#,
    )
    .unwrap();
    fails_with(
        &["render", "--scene", "box", "--mesh", s(&text), "--out", s(&dir.join("b.png"))],
        &["lines.gltf", "Lines is not supported"],
    );
    let position = format!("{}@1,two,3", s(&missing));
    fails_with(
        &["render", "--scene", "box", "--model", &position, "--out", s(&dir.join("c.png"))],
        &["--model", "X,Y,Z"],
    );
    assert!(!dir.join("a.png").exists() && !dir.join("b.png").exists());
}

#[test]
fn a_sun_at_or_below_the_horizon_is_refused_on_every_command() {
    for command in ["render", "compare", "figures", "bench", "view"] {
        for sun in ["225,0", "225,-10"] {
            fails_with(&[command, "--sun", sun], &["--sun", sun, "above the horizon"]);
        }
    }
}

#[test]
fn a_non_numeric_or_incomplete_sun_is_refused() {
    for sun in ["south,30", "225,high", "225", "225,nan"] {
        fails_with(&["render", "--sun", sun], &["--sun", sun]);
    }
    fails_with(&["compare", "--light", "dim"], &["--light", "dim", "lit or unlit"]);
}

#[test]
fn truth_samples_out_of_range_names_the_option() {
    for n in ["0", "17"] {
        fails_with(&["compare", "--backend", "cpu", "--truth-samples", n], &["--truth-samples", n, "1 to 16"]);
    }
}

#[test]
fn unknown_filter_names_the_option() {
    fails_with(&["compare", "--backend", "cpu", "--filter", "linear"], &["--filter", "linear", "nearest or mip"]);
}

#[test]
fn bad_hybrid_cost_files_name_the_file_and_the_problem() {
    let dir = scratch("hybrid-costs");
    let render = |path: &Path, needles: &[&str]| {
        fails_with(&["render", "--method", "hybrid", "--size", "32x24", "--hybrid-costs", s(path)], needles)
    };
    render(&dir.join("none.toml"), &["none.toml", "cannot read"]);
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    render(&write("junk.toml", "per_triangle = \"many\"\n"), &["junk.toml", "not a readable hybrid cost file"]);
    let negative = "per_triangle = 1.0\nper_mesh_pixel = 1.0\nper_walk_step = -3.0\n";
    render(&write("negative.toml", negative), &["negative.toml", "per walk step"]);
    let unknown = "per_triangle = 1.0\nper_mesh_fragment = 1.0\nper_walk_step = 1.0\nspeed = 3.0\n";
    render(&write("unknown.toml", unknown), &["unknown.toml", "speed"]);
    let saving = "per_triangle = 1.0\nper_mesh_pixel = 1.0\nper_walk_step = 1.0\nmixed_saving = 1.5\n";
    render(&write("saving.toml", saving), &["saving.toml", "mixed-frame saving"]);
}
