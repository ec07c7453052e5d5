//! GPU faults during a render are errors, never a hang or an abort: a device that is
//! lost (forced with `Device::destroy`) and an allocation the device refuses (render
//! targets over its texture limit, outside any error scope, where wgpu's default
//! handler would panic). Both backends.

mod common;

use common::{for_each_backend, for_each_backend_with};
use protrude::{builtin, views, ImageSize, Method, RenderSettings};
use protrude_gpu::GpuError;
use std::time::{Duration, Instant};

#[test]
fn a_lost_device_is_an_error_and_stays_one() {
    let scene = builtin::by_name("box", None).unwrap();
    let camera = views::default_view(&scene);
    let size = ImageSize::new(32, 24).unwrap();
    for_each_backend(|gpu| {
        let r = &gpu.renderer;
        let gpu_scene = r.upload(&scene).unwrap();
        r.render(&gpu_scene, &camera, Method::ProtrudedExact, &RenderSettings::default(), size).unwrap();
        assert!(r.context().fault().is_none(), "[{}] no fault before", gpu.name);
        r.context().device.destroy();
        let start = Instant::now();
        let Err(e) = r.render(&gpu_scene, &camera, Method::ProtrudedExact, &RenderSettings::default(), size) else {
            panic!("[{}] a render on a destroyed device fails", gpu.name)
        };
        assert!(start.elapsed() < Duration::from_secs(10), "[{}] it does not hang", gpu.name);
        assert!(matches!(e, GpuError::DeviceLost(_)), "[{}] {e}", gpu.name);
        assert!(e.to_string().contains("device was lost"), "[{}] {e}", gpu.name);
        // Everything after says the same, uploads and waits included.
        assert!(matches!(r.context().wait_idle(), Err(GpuError::DeviceLost(_))), "[{}]", gpu.name);
        assert!(matches!(r.context().check(), Err(GpuError::DeviceLost(_))), "[{}]", gpu.name);
    });
}

#[test]
fn render_targets_the_device_cannot_allocate_are_an_error() {
    let scene = builtin::by_name("box", None).unwrap();
    let camera = views::default_view(&scene);
    // A device whose textures may be at most 256 texels a side, asked for 320x240 targets.
    for_each_backend_with(
        |limits| limits.max_texture_dimension_2d = 256,
        |gpu| {
            let r = &gpu.renderer;
            let gpu_scene = r.upload(&scene).unwrap();
            let fits = ImageSize::new(128, 96).unwrap();
            r.render(&gpu_scene, &camera, Method::Relief, &RenderSettings::default(), fits).unwrap();
            let Err(e) = r.render(
                &gpu_scene,
                &camera,
                Method::Relief,
                &RenderSettings::default(),
                ImageSize::new(320, 240).unwrap(),
            ) else {
                panic!("[{}] targets over the limit fail", gpu.name)
            };
            assert!(matches!(e, GpuError::Wgpu { .. }), "[{}] {e}", gpu.name);
            assert!(e.to_string().contains("GPU error"), "[{}] {e}", gpu.name);
        },
    );
}
