//! `protruded-exact` against the paper's search, timed by GPU timestamp queries
//! (criterion's `iter_custom` is handed the summed render-pass time):
//!
//! - `exact-<scene>`: the generated city and Helsinki at 1000x1000 from the
//!   benchmarks' view, `protruded-aux` at 32+8 and 50+8 steps (the paper's finer
//!   setting) and `protruded-exact`;
//! - `scaling`: the same content at 256², 1024², 4096² and 8192² heightmap texels
//!   (`protrude::builtin::upsampled`: the city sampled down to 256² and blown back up
//!   texel by texel, so every size holds the very same columns), `protruded-aux` at
//!   50+8 and `protruded-exact`, in the default 512-texel ground tiles and in one tile
//!   per texture.
//!
//! Fetches and iterations per pixel, and the bytes the pyramid adds, go to stderr.
//!
//! `cargo bench -p protrude-gpu --bench exact` (`WGPU_BACKEND=gl` for GL; a name
//! filter such as `-- scaling` runs one group).

#![allow(missing_docs)] // criterion_group! generates undocumented items.

mod common;

use common::{camera_for, helsinki, time_frames};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use protrude::{builtin, Camera, ImageSize, MarchSettings, Method, RenderSettings};
use protrude_gpu::{FrameTargets, GpuScene, Renderer, Tiling};
use std::time::Duration;

/// The methods compared, with their settings.
fn contenders(linear: &[u32]) -> Vec<(String, Method, RenderSettings)> {
    let mut out: Vec<(String, Method, RenderSettings)> = linear
        .iter()
        .map(|&n| {
            let settings =
                RenderSettings { march: MarchSettings { linear_steps: n, binary_steps: 8 }, ..Default::default() };
            (format!("protruded-aux-{n}+8"), Method::ProtrudedAux, settings)
        })
        .collect();
    out.push(("protruded-exact".into(), Method::ProtrudedExact, RenderSettings::default()));
    out
}

/// Times every contender on one uploaded scene, and reports its fetches and
/// iterations per pixel on stderr.
#[allow(clippy::too_many_arguments)]
fn bench_contenders(
    c: &mut Criterion,
    renderer: &Renderer,
    group_name: &str,
    label: &str,
    gpu_scene: &GpuScene,
    camera: &Camera,
    contenders: &[(String, Method, RenderSettings)],
    size: ImageSize,
) {
    let ctx = renderer.context();
    let targets = FrameTargets::new(ctx, size);
    let clock = if ctx.timestamps { "gpu" } else { "wall" };
    let mut group = c.benchmark_group(format!("{group_name}-{}x{}-{clock}", size.width, size.height));
    group.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for (name, method, settings) in contenders {
        let frame = renderer.render(gpu_scene, camera, *method, settings, size).expect("render");
        let (it, it_max) = frame.iteration_stats().unwrap_or((0.0, 0));
        eprintln!(
            "{group_name} {label} {name}: {:.1} fetches, {it:.1} iterations (max {it_max}) per covered pixel, {} \
             pixels at the cap",
            frame.mean_fetches().unwrap_or(0.0),
            frame.pixels_at_cap(gpu_scene.iteration_cap()),
        );
        group.bench_function(BenchmarkId::new(label, name), |b| {
            b.iter_custom(|iters| time_frames(renderer, &targets, gpu_scene, camera, *method, settings, iters))
        });
    }
    group.finish();
}

fn exact(c: &mut Criterion) {
    let renderer = common::renderer();
    let big = ImageSize::new(1000, 1000).unwrap();

    let city = builtin::default_city().expect("the city");
    let mut scenes = vec![city.clone()];
    scenes.extend(helsinki());
    for scene in &scenes {
        let gpu_scene = renderer.upload(scene).expect("upload");
        eprintln!(
            "{}: heightmap with its pyramid {:.1} MiB on the GPU, heights alone {:.1} MiB",
            scene.name,
            gpu_scene.heightmap_bytes() as f64 / (1 << 20) as f64,
            gpu_scene.height_level0_bytes() as f64 / (1 << 20) as f64
        );
        let camera = camera_for(scene);
        let group = format!("exact-{}", scene.name);
        bench_contenders(c, &renderer, &group, "bench-view", &gpu_scene, &camera, &contenders(&[32, 50]), big);
    }

    let camera = camera_for(&city);
    for side in [256, 1024, 4096, 8192] {
        let scene = builtin::upsampled(&city, side).expect("a multiple of 256");
        for (tiling_name, tiling) in [("tiles512", Tiling::default()), ("one-tile", Tiling::WHOLE)] {
            let gpu_scene = match renderer.upload_tiled(&scene, tiling) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("scaling {side}² {tiling_name}: skipped ({e})");
                    continue;
                }
            };
            let [cx, cy] = gpu_scene.ground_tiles().counts();
            let label = format!("{side}-{tiling_name}-{cx}x{cy}");
            bench_contenders(c, &renderer, "scaling", &label, &gpu_scene, &camera, &contenders(&[50]), big);
        }
    }
}

criterion_group!(benches, exact);
criterion_main!(benches);
