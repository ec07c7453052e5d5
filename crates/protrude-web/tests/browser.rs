//! The page in a real browser: headless Chromium (WebGPU on SwiftShader here) renders
//! the box, the block and the city from several views with the shaders `protrude web`
//! exported, and each frame is held against the native renderer's (Vulkan, lavapipe
//! here): at least 99 % of pixels within 8/255 in every channel. The uniform block the
//! page packed for the URL's camera is held against `FrameUniforms::new`'s bytes. The
//! page's error panel is checked for a shader that does not compile, a failed fetch,
//! a bad URL, a browser without WebGPU and a GPU whose limits are too small.
//!
//! Chromium is `$PROTRUDE_CHROMIUM`, else `chromium` or `chromium-browser` on the
//! PATH. Without one the tests skip with a message, unless `PROTRUDE_REQUIRE_BROWSER=1`
//! (scripts/test.sh, and so CI, sets it): then they fail.

use protrude::{
    builtin, views, Camera, Frame, ImageSize, Lighting, Method, PixelClass, RenderSettings, Scene, TextureFilter,
};
use protrude_gpu::uniforms::FrameUniforms;
use protrude_gpu::{Backend, GpuScene, Renderer, Tiling};
use protrude_web::export::camera_query;
use protrude_web::layout::{decode, Layout};
use protrude_web::{export_into, web_context, Server};
use serde_json::Value;
use std::path::Path;

mod common;
use common::{chromium, matching, out_dir, page_report, tempdir, LOCK};

/// The image size of every comparison.
const SIZE: (u32, u32) = (96, 72);
/// A channel within this of the native value counts as matching.
const CHANNEL_TOLERANCE: u8 = 8;
/// The share of pixels that must match (the default method).
const MIN_MATCHING: f64 = 0.99;
/// The share of pixels that must match for the other methods (see
/// `every_method_runs_in_the_browser`).
const OTHER_MIN_MATCHING: f64 = 0.92;
/// The share for the paper's `protruded-aux` lit (issue 24's target).
const AUX_MIN_MATCHING: f64 = 0.95;

/// One scene exported, served and uploaded natively.
struct Site {
    scene: Scene,
    gpu_scene: GpuScene,
    layout: Value,
    server: Server,
    _dir: tempdir::Dir,
}

fn site(renderer: &Renderer, scene: Scene) -> Site {
    let dir = tempdir::Dir::new(&scene.name);
    export_into(&scene, dir.path(), Tiling::default()).expect("export");
    let json: Value = serde_json::from_slice(&std::fs::read(dir.path().join("scene.json")).unwrap()).unwrap();
    let server = Server::start(dir.path(), 0).expect("server");
    let gpu_scene = renderer.upload(&scene).expect("upload");
    Site { scene, gpu_scene, layout: json["layout"]["frame"].clone(), server, _dir: dir }
}

/// The native frame's colours, background black (as the page shows it) unless `lit`
/// (then the sky, on both sides).
fn native_rgba(frame: &Frame, lit: bool) -> Vec<u8> {
    frame
        .color
        .iter()
        .zip(&frame.class)
        .flat_map(
            |(c, k)| {
                if *k == PixelClass::Background && !lit {
                    Frame::BACKGROUND
                } else {
                    [c[0], c[1], c[2], 255]
                }
            },
        )
        .collect()
}

fn save(path: &Path, w: u32, h: u32, rgba: Vec<u8>) {
    image::RgbaImage::from_raw(w, h, rgba).unwrap().save(path).unwrap();
}

/// Holds the page's uniform bytes against Rust's: integers exactly, floats to a few
/// f32 roundings (JavaScript computes the camera in f64, glam in f32).
fn check_uniforms(layout: &Value, page: &[u8], rust: &[u8], what: &str) {
    assert_eq!(page.len(), rust.len(), "{what}: uniform block size");
    let block: protrude_web::layout::UniformBlock = serde_json::from_value(layout.clone()).unwrap();
    let mut worst = (0.0f64, String::new());
    for f in &block.fields {
        let (p, r) = (decode(f, page), decode(f, rust));
        let magnitude = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (a, b)) in p.iter().zip(&r).enumerate() {
            let relative = (a - b).abs() / magnitude.max(1e-3);
            if relative > worst.0 {
                worst = (relative, format!("{}[{i}]", f.name));
            }
            let ok = if f.scalar == "f32" { relative <= 1e-6 } else { a == b };
            assert!(ok, "{what}: uniform {}[{i}] is {a} on the page, {b} in Rust", f.name);
        }
    }
    eprintln!("  {what}: uniforms match Rust's, largest difference {:.1e} of the field's size ({})", worst.0, worst.1);
}

/// Unlit and unfiltered: `RenderSettings::default`'s light and texture filter.
const PLAIN: (Lighting, TextureFilter) = (Lighting::UNLIT, TextureFilter::Nearest);

/// Renders `camera` with `method` in the browser and natively under a light and a
/// texture filter (the page's `&light=..&sun=..&shadows=..&filter=..`), and compares both.
#[allow(clippy::too_many_arguments)]
fn compare(
    chromium: &Path,
    renderer: &Renderer,
    site: &Site,
    view: &str,
    camera: &Camera,
    method: Method,
    (light, filter): (Lighting, TextureFilter),
    min_matching: f64,
) -> f64 {
    let size = ImageSize::new(SIZE.0, SIZE.1).unwrap();
    let lit = if light.lit { " lit" } else { "" };
    let what = format!("{} {view} {method}{lit} {filter}", site.scene.name);
    let light_query = format!(
        "&light={}&sun={},{}&shadows={}&filter={filter}",
        if light.lit { "lit" } else { "unlit" },
        light.sun.azimuth,
        light.sun.elevation,
        u8::from(light.shadows)
    );
    let query = format!("method={method}&{}&size={}x{}&test=1{light_query}", camera_query(camera), SIZE.0, SIZE.1);
    let report = page_report(chromium, &site.server, &query, true);
    assert_eq!(report["ok"], true, "{what}: the page failed: {}", report["error"]);
    let bytes =
        |k: &str| -> Vec<u8> { report[k].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect() };
    let (pixels, uniforms) = (bytes("pixels"), bytes("uniforms"));
    let settings = RenderSettings { light, filter, ..RenderSettings::default() };
    let rust = FrameUniforms::new(&site.gpu_scene, camera, size, method, &settings);
    check_uniforms(&site.layout, &uniforms, bytemuck::bytes_of(&rust), &what);
    // protruded-exact's beams pass runs in the page exactly where it runs natively.
    let beams = method == Method::ProtrudedExact && protrude_gpu::beams::pays(&rust);
    assert_eq!(report["beams"], beams, "{what}: the page's beams pass (true: it ran)");
    let frame = renderer.render(&site.gpu_scene, camera, method, &settings, size).expect("native render");
    let native = native_rgba(&frame, light.lit);
    let share = matching(&pixels, &native, CHANNEL_TOLERANCE);
    let pass = if beams { ", beams pass" } else { "" };
    eprintln!(
        "  {what}: {:.2} % of pixels within {CHANNEL_TOLERANCE}/255 ({}{pass})",
        share * 100.0,
        report["adapter"]
    );
    if share < min_matching {
        let dir = out_dir();
        let stem = what.replace(' ', "-");
        let diff: Vec<u8> = pixels
            .chunks(4)
            .zip(native.chunks(4))
            .flat_map(|(p, q)| {
                let d = p.iter().zip(q).take(3).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
                [d.saturating_mul(8), 0, 0, 255]
            })
            .collect();
        save(&dir.join(format!("{stem}-browser.png")), SIZE.0, SIZE.1, pixels.clone());
        save(&dir.join(format!("{stem}-native.png")), SIZE.0, SIZE.1, native.clone());
        save(&dir.join(format!("{stem}-difference.png")), SIZE.0, SIZE.1, diff);
        let worst = |t: u8| {
            pixels
                .chunks(4)
                .zip(native.chunks(4))
                .filter(|(p, q)| p.iter().zip(q.iter()).any(|(a, b)| a.abs_diff(*b) > t))
                .count()
        };
        panic!(
            "{what}: only {:.2} % of pixels match; pixels off by more than 8, 32, 128: {}, {}, {} (images in {})",
            share * 100.0,
            worst(8),
            worst(32),
            worst(128),
            dir.display()
        );
    }
    share
}

fn native_renderer() -> Renderer {
    let ctx = web_context(Backend::Vulkan).expect("a Vulkan adapter (lavapipe)");
    eprintln!("native: {}", ctx.adapter_label);
    Renderer::new(ctx).expect("renderer")
}

fn fitted(scene: &Scene, mut c: Camera) -> Camera {
    let (min, max) = scene.bounds();
    c.fit_near_plane(min, max);
    c
}

#[test]
fn the_browser_draws_what_the_native_renderer_draws() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        let site = site(&renderer, scene);
        let mut cameras = vec![("default", views::default_view(&site.scene))];
        for v in ["oblique", "grazing"] {
            let view = views::STANDARD_VIEWS.iter().find(|s| s.name == v).unwrap();
            cameras.push((v, fitted(&site.scene, view.camera(&site.scene).unwrap())));
        }
        for (view, camera) in &cameras {
            compare(&chromium, &renderer, &site, view, camera, Method::DEFAULT, PLAIN, MIN_MATCHING);
        }
        if *name == "city" {
            if let Ok(path) = std::env::var("PROTRUDE_WEB_SCREENSHOT") {
                screenshot(&chromium, &site, Path::new(&path));
            }
        }
    }
}

/// Sunlight, shadows and filtering from the same WGSL: `protruded-exact` lit, with its
/// shadow walk, the sky and mip-mapped colour and facades (the page builds the mip
/// levels as the renderer does), on every built-in scene from the default, an oblique,
/// a grazing and a street view, held to the same 99 % as unlit frames; and the paper's
/// `protruded-aux`, lit, to 95 %.
#[test]
fn the_browser_lights_and_shadows_as_the_native_renderer_does() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let look = (Lighting::lit(protrude::light::Sun::new(200.0, 40.0).unwrap()), TextureFilter::Mip);
    for name in builtin::NAMES {
        let site = site(&renderer, builtin::by_name(name, None).unwrap());
        let mut cameras = vec![("default", views::default_view(&site.scene))];
        for v in ["oblique", "grazing", "street"] {
            cameras.push((v, fitted(&site.scene, views::by_name(&site.scene, v).unwrap())));
        }
        for (view, camera) in &cameras {
            compare(&chromium, &renderer, &site, view, camera, Method::DEFAULT, look, MIN_MATCHING);
        }
        compare(&chromium, &renderer, &site, "default", &cameras[0].1, Method::ProtrudedAux, look, AUX_MIN_MATCHING);
    }
}

/// A scene with models (the city's street cars): drawn by depth with the method, lit
/// and shadowed by the buildings as natively, from the default and the street view.
#[test]
fn models_are_drawn_by_depth_lit_and_shadowed_as_natively() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let mut scene = builtin::by_name("city", None).unwrap();
    for car in protrude::model::props::street_cars(&scene, 60, 1.0) {
        scene.add_model(car).unwrap();
    }
    assert!(!scene.models().is_empty());
    let site = site(&renderer, scene);
    let look = (Lighting::lit(protrude::light::Sun::new(200.0, 40.0).unwrap()), TextureFilter::Mip);
    for view in ["default", "street"] {
        let camera = fitted(&site.scene, views::by_name(&site.scene, view).unwrap());
        compare(&chromium, &renderer, &site, view, &camera, Method::DEFAULT, look, MIN_MATCHING);
    }
    let street = fitted(&site.scene, views::street_view(&site.scene));
    compare(&chromium, &renderer, &site, "street", &street, Method::DEFAULT, PLAIN, MIN_MATCHING);
}

/// Every other method, once, on the block seen close up. Their colours come from
/// varyings the browser's rasteriser interpolates (the default method derives each
/// pixel's ray from the uniforms alone), and SwiftShader interpolates them a little
/// differently from llvmpipe (whose Vulkan and GL agree on every pixel of these
/// frames): on textures minified several times, a sub-texel shift picks a
/// neighbouring texel. Measured here: 93.6 % (distance) to 99.5 %; held to 92 %.
#[test]
fn every_method_runs_in_the_browser() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let site = site(&renderer, builtin::by_name("block", None).unwrap());
    let close = views::close_view(&site.scene);
    for m in protrude_web::export::page_methods().into_iter().filter(|m| *m != Method::DEFAULT) {
        compare(&chromium, &renderer, &site, "close", &close, m, PLAIN, OTHER_MIN_MATCHING);
    }
}

/// Writes the page's 2D canvas of the city's default view at 480x360 (what the README
/// shows), as the browser drew it.
fn screenshot(chromium: &Path, site: &Site, path: &Path) {
    let camera = views::default_view(&site.scene);
    // Lit, with shadows and the sky, mip-mapped (the page's defaults, as the viewer's).
    let query = format!("{}&size=480x360&test=1&light=lit&filter=mip", camera_query(&camera));
    let report = page_report(chromium, &site.server, &query, true);
    assert_eq!(report["ok"], true, "screenshot: {}", report["error"]);
    let pixels: Vec<u8> = report["pixels"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect();
    save(path, 480, 360, pixels);
    eprintln!("  wrote {}", path.display());
}

#[test]
fn the_page_shows_an_error_panel_instead_of_a_blank_canvas() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let scene = builtin::by_name("box", None).unwrap();
    let site = site(&renderer, scene);
    let dir = site._dir.path();
    let error = |query: &str, webgpu: bool| -> String {
        let report = page_report(&chromium, &site.server, &format!("{query}&test=1"), webgpu);
        assert_eq!(report["ok"], false, "{query}: expected an error, got a frame");
        report["error"].as_str().unwrap().to_owned()
    };
    let e = error("method=nope", true);
    assert!(e.starts_with("Bad URL") && e.contains("protruded-exact"), "{e}");
    let e = error("method=texture&eye=1,2", true);
    assert!(e.starts_with("Bad URL") && e.contains("eye"), "{e}");
    let e = error("", false);
    assert!(e.contains("WebGPU"), "{e}");
    // A GPU whose limits are too small for the scene's textures: said before any upload.
    let e = error("limits=maxTextureDimension2D:16,maxTextureArrayLayers:64", true);
    assert!(e.starts_with("GPU too small") && e.contains("maxTextureDimension2D: the scene needs"), "{e}");
    assert!(!e.contains("maxTextureArrayLayers"), "only the limit too small is named: {e}");
    // A shader Tint refuses: the panel shows the compiler's message and the line.
    let texture = dir.join("shaders/texture.wgsl");
    let good = std::fs::read_to_string(&texture).unwrap();
    std::fs::write(&texture, format!("{good}\nfn broken() -> f32 {{ return undeclared_thing; }}\n")).unwrap();
    let e = error("method=texture", true);
    assert!(e.starts_with("Shader compile error") && e.contains("undeclared_thing"), "{e}");
    std::fs::write(&texture, good).unwrap();
    // A file the page needs is missing.
    std::fs::remove_file(dir.join("textures/heightmap-0.png")).unwrap();
    let e = error("", true);
    assert!(e.starts_with("Failed to fetch") && e.contains("heightmap-0.png") && e.contains("404"), "{e}");
}

#[test]
fn the_interactive_page_draws_and_times_its_frames() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let mut scene = builtin::by_name("box", None).unwrap();
    scene.attribution = Some("Box data © nobody, CC0".into());
    let site = site(&renderer, scene);
    // No test=1: the interactive page, controls up, drawing frame after frame and
    // timing them; in report mode it says so after its first frame. offscreen=1 draws
    // into its own texture, as headless Chromium's WebGPU canvas cannot present.
    let report = page_report(&chromium, &site.server, "method=protruded-steep&offscreen=1", true);
    assert_eq!(report["ok"], true, "the interactive page failed: {}", report["error"]);
    assert_eq!(report["interactive"], true);
    assert_eq!(report["method"], "protruded-steep");
    assert_eq!(report["attribution"], "Box data © nobody, CC0", "the attribution is shown");
    let offered: Vec<&str> = report["methods"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
    let all: Vec<&str> = protrude_web::export::page_methods().iter().map(|m| m.name()).collect();
    assert_eq!(offered, all, "the selector offers every method");
    let stats = report["stats"].as_str().unwrap_or("");
    assert!(stats.contains(" ms "), "no frame time shown: {stats}");
    eprintln!("  interactive page: {stats}");
}

/// A field added at the end of `FrameUniforms` (as lighting will be) reaches the page
/// with no change to its code: here added to `scene.json` alone, with its value.
#[test]
fn fields_added_to_the_uniform_block_are_packed_from_the_layout() {
    let _lock = LOCK.lock().unwrap_or_else(|p| p.into_inner());
    let Some(chromium) = chromium() else { return };
    let renderer = native_renderer();
    let site = site(&renderer, builtin::by_name("box", None).unwrap());
    let path = site._dir.path().join("scene.json");
    let mut json: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let frame = &mut json["layout"]["frame"];
    let end = frame["size"].as_u64().unwrap();
    frame["fields"].as_array_mut().unwrap().push(serde_json::json!({
        "name": "sun_direction", "offset": end, "scalar": "f32", "count": 4, "column_stride": 4, "rows": 4
    }));
    frame["defaults"]["sun_direction"] = serde_json::json!([0.25, -0.5, 0.75, 1.0]);
    frame["size"] = serde_json::json!(end + 16);
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let report = page_report(&chromium, &site.server, "size=32x24&test=1", true);
    assert_eq!(report["ok"], true, "{}", report["error"]);
    let bytes: Vec<u8> = report["uniforms"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u8).collect();
    assert_eq!(bytes.len() as u64, end + 16);
    let sun: Vec<f32> = bytes[end as usize..].chunks(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    assert_eq!(sun, [0.25, -0.5, 0.75, 1.0]);
}

#[test]
fn the_exported_layout_matches_the_renderer() {
    // No browser needed: the JSON's block is FrameUniforms, field for field.
    let renderer = native_renderer();
    let scene = builtin::by_name("block", None).unwrap();
    let gpu_scene = renderer.upload(&scene).unwrap();
    let camera = views::default_view(&scene);
    let size = ImageSize::new(64, 48).unwrap();
    let rust = FrameUniforms::new(&gpu_scene, &camera, size, Method::ProtrudedAux, &RenderSettings::default());
    let layout = Layout::new(bytemuck::bytes_of(&rust), bytemuck::bytes_of(&gpu_scene.scene_tiles())).unwrap();
    assert_eq!(layout.frame.size as usize, std::mem::size_of::<FrameUniforms>());
    let eye = layout.frame.field("eye").unwrap();
    assert_eq!(
        decode(eye, bytemuck::bytes_of(&rust))[..3],
        [camera.eye.x as f64, camera.eye.y as f64, camera.eye.z as f64]
    );
    assert_eq!(layout.frame.defaults["aux_edges"], [f64::from(rust.aux_edges)]);
    // Fields tile the block without overlapping.
    let mut end = 0;
    for f in &layout.frame.fields {
        assert!(f.offset >= end, "{} overlaps the field before it", f.name);
        end = protrude_web::layout::scalar_offset(f, f.count - 1) + 4;
    }
    assert!(end <= layout.frame.size);
}
