//! Relief mapping fed protrusions is measurably wrong in the way the paper's Fig. 3
//! says, and protruded displacement mapping is not (Fig. 6b, 6c).

mod common;

use common::{for_each_backend, orbit, TestGpu};
use protrude::{builtin, Camera, Frame, ImageSize, Method, PixelClass};
use protrude_truth::{compare, trace};

/// The mean world distance between the points two frames show, over the pixels that
/// show ground in both: how far the ground moved between them.
fn ground_shift(a: &Frame, b: &Frame) -> (f64, usize) {
    let mut sum = 0.0;
    let mut n = 0;
    for i in 0..a.size.pixels() {
        if a.class[i] == PixelClass::Ground && b.class[i] == PixelClass::Ground {
            let (p, q) = (glam::Vec3::from_slice(&a.hit[i]), glam::Vec3::from_slice(&b.hit[i]));
            sum += p.distance(q) as f64;
            n += 1;
        }
    }
    (if n == 0 { 0.0 } else { sum / n as f64 }, n)
}

fn render_at(gpu: &TestGpu, scale: f32, cam: &Camera, method: Method, size: ImageSize) -> Frame {
    gpu.render(&builtin::box_scene(scale).unwrap(), cam, method, size)
}

#[test]
fn doubling_the_height_moves_relief_ground_but_not_protruded_ground() {
    let size = ImageSize::new(200, 150).unwrap();
    let cams = [orbit(3.4, -60.0, 55.0), orbit(3.4, 30.0, 30.0)];
    for_each_backend(|gpu| {
        for cam in &cams {
            let (s1, s2) = (0.25, 0.5);
            let relief = [render_at(gpu, s1, cam, Method::Relief, size), render_at(gpu, s2, cam, Method::Relief, size)];
            let prot =
                [render_at(gpu, s1, cam, Method::Protruded, size), render_at(gpu, s2, cam, Method::Protruded, size)];
            let (relief_shift, rn) = ground_shift(&relief[0], &relief[1]);
            let (prot_shift, pn) = ground_shift(&prot[0], &prot[1]);
            eprintln!(
                "[{}] ground shift when the height doubles: relief {relief_shift:.4} ({rn} px), \
                 protruded {prot_shift:.6} ({pn} px)",
                gpu.name
            );
            assert!(rn > 1000 && pn > 1000, "enough ground pixels to judge");
            // Protruded: the ground is the polygon at any height scale; the same pixel
            // shows the same ground point (up to f32 interpolation).
            assert!(prot_shift < 1e-4, "[{}] protruded ground moved by {prot_shift}", gpu.name);
            // Relief: the ground sinks by the height scale, so it moves at least by the
            // added depth (0.25) along the view ray.
            assert!(relief_shift > 0.25, "[{}] relief ground moved only {relief_shift}", gpu.name);
            // And relief's ground lies below the polygon by the height scale.
            let sunk = relief[1]
                .class
                .iter()
                .zip(&relief[1].hit)
                .filter(|(c, _)| **c == PixelClass::Ground)
                .all(|(_, h)| (h[2] + s2).abs() < 1e-3);
            assert!(sunk, "[{}] relief ground is not at z = -height scale", gpu.name);
        }
    });
}

#[test]
fn relief_is_far_from_the_ground_truth_where_protruded_is_close() {
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let cam = orbit(3.4, -60.0, 55.0);
    let truth = trace(&scene, &cam, size);
    for_each_backend(|gpu| {
        let relief = compare(&truth, &gpu.render(&scene, &cam, Method::Relief, size)).unwrap();
        let prot = compare(&truth, &gpu.render(&scene, &cam, Method::Protruded, size)).unwrap();
        eprintln!("[{}] relief {relief:?}\n[{}] protruded {prot:?}", gpu.name, gpu.name);
        assert!(relief.coverage_mismatch > 0.05, "[{}] relief unexpectedly close: {relief:?}", gpu.name);
        assert!(relief.coverage_mismatch > 20.0 * prot.coverage_mismatch, "[{}]", gpu.name);
        assert!(relief.flip_mean > 5.0 * prot.flip_mean, "[{}]", gpu.name);
    });
}
