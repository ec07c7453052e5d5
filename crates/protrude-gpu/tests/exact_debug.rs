mod common;
use common::for_each_backend;
use protrude::{scenes, Camera, ImageSize, Method, PixelClass};
use protrude_truth::{trace_with, TraceOptions};

#[test]
fn debug_exact_city() {
    let scene = scenes::builtin("city", None).unwrap();
    let (min, max) = scene.bounds();
    let centre = (min + max) * 0.5;
    let extent = (max - min).truncate().length();
    let target = glam::Vec3::new(centre.x, centre.y, 0.25 * (max.z - min.z));
    let eye = target + extent * glam::Vec3::new(0.42, -0.7, 0.95);
    let mut cam = Camera::new(eye, target, 40.0).unwrap();
    cam.fit_clip_planes(min, max);
    let size = ImageSize::new(500, 500).unwrap();
    let opts = TraceOptions { facades: Some((protrude::scenes::facade::facade_atlas(), protrude::SteepSettings::default().facade_tile)) };
    let truth = trace_with(&scene, &cam, size, &opts);
    for_each_backend(|gpu| {
        let f = gpu.render(&scene, &cam, Method::ProtrudedExact, size);
        let mut stats = std::collections::HashMap::<PixelClass, (usize, f64, usize)>::new();
        for i in 0..size.pixels() {
            if f.class[i] == truth.class[i] {
                let d: i32 = (0..3).map(|c| (f.color[i][c] as i32 - truth.color[i][c] as i32).abs()).max().unwrap();
                let e = stats.entry(f.class[i]).or_default();
                e.0 += 1; e.1 += d as f64; if d > 24 { e.2 += 1; }
            }
        }
        for (c, (n, s, big)) in stats { eprintln!("[{}] {c:?}: {n} px, mean max-channel diff {:.2}, {big} over 24", gpu.name, s / n as f64); }
        let _ = truth.color_image().save("/tmp/city-truth.png");
        let _ = f.color_image().save(format!("/tmp/city-exact-{}.png", gpu.name));
    });
}
