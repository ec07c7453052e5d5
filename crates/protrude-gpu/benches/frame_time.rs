//! Frame time of every method, measured by GPU timestamp queries (criterion's
//! `iter_custom` is handed the summed render-pass time), on the scenes of the paper:
//! the box at 640x480 (Fig. 6) and a city at 1000x1000 (Fig. 16's size; the
//! generated `city` where it exists, else `block`; and Helsinki from the shipped
//! OpenStreetMap extract). Where the adapter has no timestamps, wall time of
//! draw + wait is measured instead, and the group name says so.
//!
//! A last group times the city with its ground in one tile and in ever smaller tiles,
//! with each tiling's upload time and texture memory on stderr.
//!
//! `cargo bench -p protrude-gpu --bench frame_time` (`WGPU_BACKEND=gl` for GL).

#![allow(missing_docs)] // criterion_group! generates undocumented items.

mod common;

use common::{camera_for, helsinki, time_frames};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use protrude::{builtin, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::{FrameTargets, Renderer, Tiling};
use std::time::{Duration, Instant};

fn bench_scene(c: &mut Criterion, renderer: &Renderer, label: &str, scene: &Scene, size: ImageSize) {
    let ctx = renderer.context();
    let gpu_scene = renderer.upload(scene).expect("upload");
    let camera = camera_for(scene);
    let targets = FrameTargets::new(ctx, size);
    let clock = if ctx.timestamps { "gpu" } else { "wall" };
    let mut group = c.benchmark_group(format!("{label}-{}x{}-{clock}", size.width, size.height));
    group.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for &method in Method::ALL {
        group.bench_function(BenchmarkId::from_parameter(method.name()), |b| {
            b.iter_custom(|iters| {
                time_frames(renderer, &targets, &gpu_scene, &camera, method, &RenderSettings::default(), iters)
            })
        });
    }
    group.finish();
}

/// The cost of tiled ground: the city's frame (protruded-steep) with its ground in
/// one tile and in tiles of 512 down to 64 texels, and what each tiling holds on the
/// GPU (layers are padded to whole tiles, and colour layers carry an apron).
fn bench_tiling(c: &mut Criterion, renderer: &Renderer, scene: &Scene, size: ImageSize) {
    let ctx = renderer.context();
    let camera = camera_for(scene);
    let targets = FrameTargets::new(ctx, size);
    let clock = if ctx.timestamps { "gpu" } else { "wall" };
    let mut group = c.benchmark_group(format!("{}-tiles-{}x{}-{clock}", scene.name, size.width, size.height));
    group.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for tiling in [
        Tiling::WHOLE,
        Tiling { tile_texels: 512 },
        Tiling { tile_texels: 256 },
        Tiling { tile_texels: 128 },
        Tiling { tile_texels: 64 },
    ] {
        let start = Instant::now();
        let gpu_scene = renderer.upload_tiled(scene, tiling).expect("upload");
        ctx.wait_idle().expect("wait");
        let upload_ms = start.elapsed().as_secs_f64() * 1e3;
        let ground = gpu_scene.ground_tiles();
        let [across, down] = ground.counts();
        let mib = gpu_scene.tiled_texture_bytes() as f64 / (1 << 20) as f64;
        eprintln!(
            "{}: {across}x{down} tiles of {}: upload {upload_ms:.0} ms, {mib:.1} MiB of tiled textures",
            scene.name, ground.tile[0]
        );
        let name = if tiling == Tiling::WHOLE { "one".to_string() } else { tiling.tile_texels.to_string() };
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter_custom(|iters| {
                time_frames(
                    renderer,
                    &targets,
                    &gpu_scene,
                    &camera,
                    Method::ProtrudedSteep,
                    &RenderSettings::default(),
                    iters,
                )
            })
        });
    }
    group.finish();
}

fn frame_time(c: &mut Criterion) {
    let renderer = common::renderer();
    let box_scene = builtin::box_scene(0.5).unwrap();
    bench_scene(c, &renderer, "box", &box_scene, ImageSize::new(640, 480).unwrap());
    let city = builtin::by_name("city", None).or_else(|_| builtin::by_name("block", None)).unwrap();
    let big = ImageSize::new(1000, 1000).unwrap();
    bench_scene(c, &renderer, &city.name.clone(), &city, big);
    bench_tiling(c, &renderer, &city, big);
    if let Some(helsinki) = helsinki() {
        bench_scene(c, &renderer, "helsinki", &helsinki, big);
    }
}

criterion_group!(benches, frame_time);
criterion_main!(benches);
