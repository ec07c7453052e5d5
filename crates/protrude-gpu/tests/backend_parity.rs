//! GL and Vulkan held to each other: every method, on every built-in scene and on a
//! generated scene split into every count of ground tiles from 1 to 40, from two
//! views, draws the same classes (within 0.01 % of the pixels) and colours (FLIP
//! within 0.005) on both, and agrees with the truth as well on one as on the other.
//!
//! Array textures are where the backends part: wgpu's GL backend infers a texture's
//! GL target from its descriptor, making one layer a plain 2D texture and a square
//! texture of 6n layers a cube map, neither bindable as a 2D array. Every tile count
//! passes through here, so every layer count of the heightmap, its pyramid, the colour
//! texture and the facade map does.

mod common;

use common::{dump, for_each_backend, TestGpu};
use glam::{Vec2, Vec3};
use protrude::facade::FacadeTexel;
use protrude::{builtin, BaseQuad, Camera, ColorTexture, Frame, Heightfield, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::Tiling;
use protrude_truth::{compare, trace_with, TraceOptions};

const SIZE: (u32, u32) = (128, 96);

/// A scene of `counts` ground tiles of 8 texels, the last column and row short, with
/// blocks of several heights, a colour texture and a facade map of the heightmap's
/// size (so all three are split into the same `counts[0] * counts[1]` layers).
fn tiled_scene(counts: [u32; 2]) -> Scene {
    let (w, h) = (8 * counts[0] - 3, 8 * counts[1] - 2);
    let heightfield = Heightfield::from_fn(w, h, |i, j| {
        let cell = (i / 3 + 7 * (j / 3)) % 5;
        if (i % 3 == 0) || (j % 3 == 0) {
            0.0
        } else {
            [0.0, 0.3, 0.55, 0.8, 1.0][cell as usize]
        }
    })
    .unwrap();
    let texture = ColorTexture::from_fn(w, h, |i, j| [(i * 9) as u8, (j * 7) as u8, ((i + j) * 5) as u8, 255]).unwrap();
    let facade = ColorTexture::from_fn(w, h, |i, j| {
        FacadeTexel::new(1 + (i / 3 + j / 3) % 8, 0.25, 3).expect("a valid facade texel").encode()
    })
    .unwrap();
    let aspect = w as f32 / h as f32;
    let base = BaseQuad::new(Vec2::new(-aspect, -1.0), Vec2::new(aspect, 1.0)).unwrap();
    let mut scene = Scene::new(format!("tiles{}x{}", counts[0], counts[1]), base, heightfield, texture, 0.5).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    scene
}

/// A factorisation of `n` as columns x rows, as square as it goes (primes are one row).
fn grid_of(n: u32) -> [u32; 2] {
    let rows = (1..=n).filter(|r| n.is_multiple_of(*r) && r * r <= n).max().unwrap_or(1);
    [n / rows, rows]
}

/// Two views of a scene: oblique from the south-west, and low from the north-east.
fn two_views(scene: &Scene) -> [Camera; 2] {
    let (lo, hi) = scene.bounds();
    let centre = ((lo + hi) * 0.5).with_z(0.0);
    let r = (hi - lo).truncate().length() * 0.5;
    let view = |az: f32, el: f32| {
        let mut c = Camera::orbit(centre + Vec3::Z * 0.2 * (hi.z - lo.z), 2.2 * r, az, el, 40.0).unwrap();
        c.fit_near_plane(lo, hi);
        c
    };
    [view(-120.0, 40.0), view(60.0, 18.0)]
}

/// One case: a scene, its tiling, its views and their truths (plain and with facades).
struct Case {
    scene: Scene,
    tiling: Tiling,
    views: Vec<(Camera, Frame, Frame)>,
}

fn case(scene: Scene, tiling: Tiling) -> Case {
    let size = ImageSize::new(SIZE.0, SIZE.1).unwrap();
    let atlas = (protrude::facade::facade_atlas(), protrude::SteepSettings::default().facade_panel);
    let views = two_views(&scene)
        .into_iter()
        .map(|cam| {
            let plain = trace_with(&scene, &cam, size, &TraceOptions::default());
            let facades =
                trace_with(&scene, &cam, size, &TraceOptions { facades: Some(atlas.clone()), ..Default::default() });
            (cam, plain, facades)
        })
        .collect();
    Case { scene, tiling, views }
}

/// Every method's frame from every view of a case, on one backend.
fn render_case(gpu: &TestGpu, case: &Case) -> Vec<Frame> {
    let size = ImageSize::new(SIZE.0, SIZE.1).unwrap();
    let gpu_scene = gpu.renderer.upload_tiled(&case.scene, case.tiling).expect("upload");
    let tiles = gpu_scene.ground_tiles().tile_count();
    assert!(tiles >= 1);
    let mut frames = Vec::new();
    for (cam, _, _) in &case.views {
        for &method in Method::ALL {
            frames.push(
                gpu.renderer
                    .render(&gpu_scene, cam, method, &RenderSettings::default(), size)
                    .unwrap_or_else(|e| panic!("[{}] {} {method}: {e}", gpu.name, case.scene.name)),
            );
        }
    }
    frames
}

/// Checks the frames of the two backends against each other and the truth.
fn check_parity(case: &Case, vulkan: &[Frame], gl: &[Frame]) {
    let mut k = 0;
    for (view, (_, plain, facades)) in case.views.iter().enumerate() {
        for &method in Method::ALL {
            let (a, b) = (&vulkan[k], &gl[k]);
            k += 1;
            let truth = if method.detects_walls() { facades } else { plain };
            let label = format!("{}-view{view}-{method}", case.scene.name);
            let classes_differ = a.class.iter().zip(&b.class).filter(|(x, y)| x != y).count();
            let between = compare(a, b).unwrap();
            let (ma, mb) = (compare(truth, a).unwrap(), compare(truth, b).unwrap());
            let pixels = a.class.len();
            let ok = classes_differ as f64 <= 1e-4 * pixels as f64
                && between.flip_mean <= 0.005
                && (ma.coverage_mismatch - mb.coverage_mismatch).abs() <= 1e-4
                && (ma.flip_mean - mb.flip_mean).abs() <= 0.005;
            if !ok {
                let dir = dump(&format!("parity-{label}"), a, b);
                for i in (0..pixels).filter(|&i| a.class[i] != b.class[i]).take(5) {
                    eprintln!(
                        "  pixel ({}, {}): Vulkan {:?} {:?}, GL {:?} {:?}, truth {:?} {:?}",
                        i % SIZE.0 as usize,
                        i / SIZE.0 as usize,
                        a.class[i],
                        a.hit[i],
                        b.class[i],
                        b.hit[i],
                        truth.class[i],
                        truth.hit[i]
                    );
                }
                panic!(
                    "[{label}] Vulkan and GL differ: {classes_differ} of {pixels} pixels of another class, FLIP \
                     {:.4} between them; against the truth Vulkan {ma:?}, GL {mb:?} (Vulkan as truth-, GL as \
                     actual- images in {})",
                    between.flip_mean,
                    dir.display()
                );
            }
        }
    }
}

/// Renders every case on every backend and, where both are there, holds them to
/// each other.
fn run_parity(cases: &[Case]) {
    let mut by_backend: Vec<(&'static str, Vec<Vec<Frame>>)> = Vec::new();
    for_each_backend(|gpu| by_backend.push((gpu.name, cases.iter().map(|c| render_case(gpu, c)).collect())));
    let frames = |name: &str| by_backend.iter().find(|(n, _)| *n == name).map(|(_, f)| f);
    match (frames("vulkan"), frames("gl")) {
        (Some(vulkan), Some(gl)) => {
            for (i, case) in cases.iter().enumerate() {
                check_parity(case, &vulkan[i], &gl[i]);
            }
            eprintln!("{} cases agree on Vulkan and GL", cases.len());
        }
        _ => eprintln!("parity not checked: it needs both Vulkan and GL (see PROTRUDE_REQUIRE_BACKENDS)"),
    }
}

#[test]
fn every_ground_tile_count_from_1_to_40_draws_alike_on_gl_and_vulkan() {
    let cases: Vec<Case> = (1..=40).map(|n| case(tiled_scene(grid_of(n)), Tiling { tile_texels: 8 })).collect();
    for (n, c) in (1..=40).zip(&cases) {
        let [cx, cy] = grid_of(n);
        assert_eq!(cx * cy, n);
        assert_eq!((c.scene.heightfield.width().div_ceil(8), c.scene.heightfield.height().div_ceil(8)), (cx, cy));
    }
    run_parity(&cases);
}

#[test]
fn the_built_in_scenes_draw_alike_on_gl_and_vulkan() {
    let cases: Vec<Case> =
        builtin::NAMES.iter().map(|name| case(builtin::by_name(name, None).unwrap(), Tiling::default())).collect();
    run_parity(&cases);
}
