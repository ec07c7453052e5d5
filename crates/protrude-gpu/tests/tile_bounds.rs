//! Past the paper, for speed only: the protruded searches start at the first ground
//! block top the ray comes down to (`RenderSettings::tile_bounds`), and tiles outside
//! the view frustum are not drawn (`RenderSettings::cull_tiles`). Neither may change a
//! single pixel: on seeded random scenes in small tiles (some empty, some tall), from
//! cameras about, inside and below the volume, every frame must be identical to the
//! one drawn without them, in colour, class and hit point; and the bounded search
//! must make fewer iterations.

mod common;

use common::for_each_backend;
use common::random::{random_camera, random_scene, Kind, Placement, Rng};
use protrude::{Frame, ImageSize, Method, RenderSettings};
use protrude_gpu::Tiling;

fn differing_pixels(a: &Frame, b: &Frame) -> usize {
    (0..a.class.len()).filter(|&i| a.class[i] != b.class[i] || a.color[i] != b.color[i] || a.hit[i] != b.hit[i]).count()
}

#[test]
fn tile_bounds_and_culling_change_no_pixel() {
    let size = ImageSize::new(80, 60).unwrap();
    let mut rng = Rng::new(0x5eed_0010);
    use Placement::*;
    let mut cases = Vec::new();
    let scenes =
        [(Kind::Blocks, 64, 48, 8), (Kind::Rough, 40, 56, 16), (Kind::Thin, 72, 40, 8), (Kind::Blocks, 150, 96, 64)];
    for (kind, w, h, tile) in scenes {
        let scene = random_scene(&mut rng, kind, w, h);
        for placement in [Orbit, Orbit, Orbit, Street, Inside, Below] {
            let cam = random_camera(&mut rng, &scene, placement);
            cases.push((format!("{kind:?}-{w}x{h}-{placement:?}"), scene.clone(), cam, tile));
        }
    }
    let published = RenderSettings { tile_bounds: false, cull_tiles: false, ..Default::default() };
    let methods = [Method::Protruded, Method::ProtrudedAux, Method::ProtrudedSteep, Method::ProtrudedExact];
    for_each_backend(|gpu| {
        for method in methods {
            let (mut bounded_iterations, mut full_iterations) = (0u64, 0u64);
            for (label, scene, cam, tile) in &cases {
                let gpu_scene = gpu.renderer.upload_tiled(scene, Tiling { tile_texels: *tile }).unwrap();
                let render = |s: &RenderSettings| gpu.renderer.render(&gpu_scene, cam, method, s, size).unwrap();
                let full = render(&published);
                let fast = render(&RenderSettings::default());
                let differ = differing_pixels(&full, &fast);
                assert_eq!(differ, 0, "[{}] {method} {label}: {differ} pixels differ", gpu.name);
                full_iterations += full.iterations.iter().map(|&n| u64::from(n)).sum::<u64>();
                bounded_iterations += fast.iterations.iter().map(|&n| u64::from(n)).sum::<u64>();
            }
            eprintln!(
                "[{}] {method}: {bounded_iterations} iterations bounded, {full_iterations} as published",
                gpu.name
            );
            if method != Method::ProtrudedExact {
                assert!(bounded_iterations < full_iterations, "[{}] {method}: the bound saved nothing", gpu.name);
            }
        }
    });
}
