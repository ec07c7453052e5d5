//! What the benchmarks share: the device, the camera, Helsinki, and timing frames by
//! GPU timestamps.

#![allow(dead_code)]

use protrude::views::OrbitView;
use protrude::{Camera, Method, RenderSettings, Scene};
use protrude_gpu::{AdapterPreference, Backend, FrameTargets, GpuContext, GpuScene, Renderer};
use std::time::{Duration, Instant};

/// The benchmarks' view: oblique from the south-south-east, a little closer than
/// Table 2's oblique view (the camera these benchmarks have always used), with a
/// 45-degree field of view.
const BENCH_VIEW: OrbitView = OrbitView { name: "bench", distance: 1.5427, azimuth: -61.39, elevation: 35.69 };

/// The benchmarks' camera for a scene.
pub fn camera_for(scene: &Scene) -> Camera {
    let mut cam = BENCH_VIEW.camera(scene).expect("the bench view is valid");
    cam.fov_y_deg = 45.0;
    cam
}

/// The renderer on the best adapter there is (`WGPU_BACKEND` picks the API), named on
/// stderr.
pub fn renderer() -> Renderer {
    let ctx = GpuContext::new(Backend::Auto, AdapterPreference::HighPerformance).expect("a GPU adapter");
    eprintln!("adapter: {}", ctx.adapter_label);
    Renderer::new(ctx).expect("renderer")
}

/// Helsinki, imported from the shipped OpenStreetMap extract, if it is there.
pub fn helsinki() -> Option<Scene> {
    protrude_osm::shipped::helsinki_scene().ok()
}

/// The summed GPU time (else wall time, where the adapter has no timestamps) of
/// `iters` frames.
pub fn time_frames(
    renderer: &Renderer,
    targets: &FrameTargets,
    gpu_scene: &GpuScene,
    camera: &Camera,
    method: Method,
    settings: &RenderSettings,
    iters: u64,
) -> Duration {
    let ctx = renderer.context();
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        let start = Instant::now();
        renderer.draw(targets, gpu_scene, camera, method, settings).expect("draw");
        let gpu = targets.gpu_ms(ctx).expect("timestamps");
        ctx.wait_idle().expect("wait");
        total += match gpu {
            Some(ms) => Duration::from_secs_f64(ms * 1e-3),
            None => start.elapsed(),
        };
    }
    total
}
