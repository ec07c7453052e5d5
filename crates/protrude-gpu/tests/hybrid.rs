//! `hybrid` against the exact ground truth on both backends (issue 21). Its frames
//! are the mesh's chunks for some tiles and the exact walk for the rest, in two
//! passes, the walk passing over the mesh's tiles and stopping where the mesh met its
//! ray: both halves are exact, so its classes (walls and roofs told apart) must match
//! the truth's as `mesh`'s do, at most 0.05 % of the pixels apart, from every kind of
//! eye. The cost model decides which tiles go which way; these tests set its costs so
//! that frames are mixed (the tiles with the most pixels per triangle to the mesh),
//! so both halves and their seams are held to the truth, and check the frames were
//! mixed, so the test cannot pass on one half alone.
//!
//! Its speed against `mesh` and `protruded-exact` is measured by `protrude bench`,
//! not here.

mod common;

use common::random::{random_camera, random_scene, Kind, Placement, Rng};
use common::{dump, for_each_backend, TestGpu};
use protrude::{Camera, DebugView, HybridCosts, ImageSize, Lighting, Method, PixelClass, RenderSettings, Scene};
use protrude_gpu::hybrid::{covered_pixels, tile_ways};
use protrude_gpu::{GpuScene, Tiling};
use protrude_truth::measure::with_facades;

/// The most pixels, as a fraction, whose class may differ from the truth's (as for
/// `mesh`: a few pixels on edges, where the rasteriser rounds).
const MAX_CLASS_MISMATCH: f64 = 0.0005;

/// Costs under which the tiles in view split about evenly: mesh where a tile's
/// pixels times the walk's steps per triangle are above the median (no cost per mesh
/// pixel, so only that ratio decides). `None` if fewer than two tiles in view have
/// triangles.
fn splitting_costs(gpu: &TestGpu, gpu_scene: &GpuScene, cam: &Camera, size: ImageSize) -> Option<HybridCosts> {
    let shape = gpu_scene.mesh_shape().or_else(|| {
        gpu_scene.build_mesh(gpu.renderer.context()).ok()?;
        gpu_scene.mesh_shape()
    })?;
    let visible = tile_ways(gpu_scene, cam, size, &shape, &HybridCosts::default()).visible;
    let view_proj = cam.view_proj(size);
    let layers = (0..shape.chunks().len() as u32).filter(|&i| visible[i as usize] && shape.triangles(i) > 0);
    let mut ratios: Vec<f64> = layers
        .map(|i| {
            let pixels = covered_pixels(&gpu_scene.tile_volume(i), view_proj, size);
            pixels * shape.walk_steps(i) / shape.triangles(i) as f64
        })
        .collect();
    if ratios.len() < 2 {
        return None;
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    // mesh iff triangles * a < pixels * steps * 1, i.e. pixels * steps / triangles > a.
    // Mixed whatever the frame-level saving: these tests hold mixed frames to the truth.
    Some(HybridCosts { per_triangle: median * 0.999, per_walk_step: 1.0, mixed_saving: -1e9, ..only_triangles() })
}

/// Costs of the mesh's triangles alone (every other cost 0), 1 ns each.
fn only_triangles() -> HybridCosts {
    HybridCosts {
        per_triangle: 1.0,
        per_facing_triangle: 0.0,
        per_drawn_triangle: 0.0,
        per_mesh_fragment: 0.0,
        per_walk_step: 1.0,
        per_walk_pixel: 0.0,
        mesh_frame: 0.0,
        walk_frame: 0.0,
        mixed_saving: 0.0,
    }
}

/// Renders `scene` (uploaded as `gpu_scene`) from `cam` with `hybrid` at `costs` and
/// returns its class mismatch against the truth.
fn class_mismatch(
    gpu: &TestGpu,
    label: &str,
    scene: &Scene,
    gpu_scene: &GpuScene,
    cam: &Camera,
    size: ImageSize,
    costs: HybridCosts,
) -> f64 {
    let truth = with_facades(scene, cam, size, Lighting::UNLIT, 1);
    let settings = RenderSettings { hybrid: costs, ..Default::default() };
    let frame = gpu
        .renderer
        .render(gpu_scene, cam, Method::Hybrid, &settings, size)
        .unwrap_or_else(|e| panic!("[{}] {label}: {e}", gpu.name));
    let differ = (0..truth.class.len()).filter(|&i| truth.class[i] != frame.class[i]).count();
    let mismatch = differ as f64 / truth.class.len() as f64;
    if mismatch > MAX_CLASS_MISMATCH {
        let dir = dump(&format!("hybrid-{}-{label}", gpu.name), &truth, &frame);
        panic!("[{}] {label}: {differ} pixels of another class ({mismatch:.5}); images in {}", gpu.name, dir.display());
    }
    assert_eq!(frame.pixels_at_cap(gpu_scene.iteration_cap()), 0, "[{}] {label}: capped pixels", gpu.name);
    mismatch
}

#[test]
fn mixed_frames_of_random_heightfields_match_the_truth() {
    // 128x96: at 0.05 % a view may differ in 6 pixels. Tiles of 16 texels, so rays
    // cross many tiles of both kinds and buildings stand across their borders.
    let size = ImageSize::new(128, 96).unwrap();
    let mut rng = Rng::new(0x5eed_0021);
    use Placement::*;
    let placements = [Orbit, Orbit, Orbit, Open, Open, Street, Street, Below];
    let mut cases = Vec::new();
    for (kind, w, h) in [(Kind::Blocks, 64, 64), (Kind::Thin, 48, 40), (Kind::Rough, 40, 56), (Kind::Blocks, 33, 90)] {
        let scene = random_scene(&mut rng, kind, w, h);
        let cams: Vec<Camera> = placements.iter().map(|&p| random_camera(&mut rng, &scene, p)).collect();
        cases.push((format!("{kind:?}-{w}x{h}"), scene, cams));
    }
    for_each_backend(|gpu| {
        let (mut mixed, mut views, mut worst) = (0, 0, 0.0f64);
        for (name, scene, cams) in &cases {
            let gpu_scene = gpu.renderer.upload_tiled(scene, Tiling { tile_texels: 16 }).unwrap();
            for (k, (cam, placement)) in cams.iter().zip(placements).enumerate() {
                let label = format!("{name}-{placement:?}-{k}");
                let Some(costs) = splitting_costs(gpu, &gpu_scene, cam, size) else { continue };
                let shape = gpu_scene.mesh_shape().unwrap();
                views += 1;
                mixed += usize::from(tile_ways(&gpu_scene, cam, size, &shape, &costs).is_mixed());
                worst = worst.max(class_mismatch(gpu, &label, scene, &gpu_scene, cam, size, costs));
            }
        }
        eprintln!("[{}] hybrid: {mixed} of {views} views mixed, worst class mismatch {worst:.5}", gpu.name);
        assert!(views >= 16 && 2 * mixed >= views, "[{}] only {mixed} of {views} views were mixed", gpu.name);
    });
}

#[test]
fn all_one_way_is_that_method_and_the_method_view_shows_the_split() {
    let size = ImageSize::new(128, 96).unwrap();
    let mut rng = Rng::new(0x5eed_0022);
    let scene = random_scene(&mut rng, Kind::Blocks, 64, 64);
    let cam = random_camera(&mut rng, &scene, Placement::Orbit);
    let only_mesh = HybridCosts { per_triangle: 0.0, per_walk_step: 1.0, mixed_saving: 0.0, ..only_triangles() };
    let only_walk = HybridCosts {
        per_triangle: 1.0,
        per_mesh_fragment: 1.0,
        per_walk_step: 0.0,
        mixed_saving: 0.0,
        ..only_triangles()
    };
    for_each_backend(|gpu| {
        let gpu_scene = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 16 }).unwrap();
        let render = |method: Method, costs: HybridCosts, debug: DebugView| {
            let settings = RenderSettings { hybrid: costs, debug, ..Default::default() };
            gpu.renderer.render(&gpu_scene, &cam, method, &settings, size).unwrap()
        };
        // Every tile one way: that method's frame exactly.
        let shaded = DebugView::Shaded;
        assert_eq!(render(Method::Hybrid, only_mesh, shaded).color, render(Method::Mesh, only_mesh, shaded).color);
        let (walked, exact) =
            (render(Method::Hybrid, only_walk, shaded), render(Method::ProtrudedExact, only_walk, shaded));
        assert_eq!((walked.color, walked.class), (exact.color, exact.class), "[{}] all walked", gpu.name);
        // The method view: orange where the mesh drew, blue where the walk did.
        let tints = |frame: &protrude::Frame| {
            let shown = (0..frame.class.len()).filter(|&i| frame.class[i] != PixelClass::Background);
            shown.fold((0, 0), |(mesh, walk), i| {
                let [r, _, b, _] = frame.color[i];
                (mesh + usize::from(r > b), walk + usize::from(b > r))
            })
        };
        let costs = splitting_costs(gpu, &gpu_scene, &cam, size).expect("tiles in view");
        let (mesh, walk) = tints(&render(Method::Hybrid, costs, DebugView::Method));
        assert!(mesh > 0 && walk > 0, "[{}] a mixed frame shows {mesh} mesh and {walk} walk pixels", gpu.name);
        assert_eq!(tints(&render(Method::Hybrid, only_walk, DebugView::Method)).0, 0, "[{}] all walked", gpu.name);
        assert_eq!(tints(&render(Method::Hybrid, only_mesh, DebugView::Method)).1, 0, "[{}] all mesh", gpu.name);
    });
}
