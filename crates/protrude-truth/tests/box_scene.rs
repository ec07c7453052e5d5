//! The paper's box scene, traced from an oblique camera. (The truth's time is what
//! `protrude compare` prints as `truth_ms`.)

use glam::Vec3;
use protrude::{Camera, ImageSize, PixelClass};
use protrude_truth::tracer::PixelRays;
use protrude_truth::{compare, trace, trace_ray, Measured, Metrics, MetricsError};

fn oblique() -> Camera {
    Camera::orbit(Vec3::ZERO, 3.0, 30.0, 35.0, 45.0).unwrap()
}

#[test]
fn box_scene_shows_top_walls_and_ground() {
    let scene = protrude::builtin::box_scene(0.5).unwrap();
    let size = ImageSize::new(160, 120).unwrap();
    let cam = oblique();
    let frame = trace(&scene, &cam, size);
    let count = |c: PixelClass| frame.class.iter().filter(|&&k| k == c).count();
    let (ground, top, wall, background) = (
        count(PixelClass::Ground),
        count(PixelClass::Protrusion),
        count(PixelClass::Wall),
        count(PixelClass::Background),
    );
    assert!((top + wall) as f64 / size.pixels() as f64 > 0.02, "box covers too little: {top} top, {wall} wall");
    assert!(top > 0 && wall > 0 && ground > 0 && background > 0, "{ground} {top} {wall} {background}");

    // Every pixel is what the single-ray tracer says about the same ray.
    let rays = PixelRays::new(&cam, size);
    for (x, y) in [(80, 60), (0, 0), (159, 119), (70, 40), (100, 75), (33, 90)] {
        let (o, d) = rays.ray(x, y);
        let i = (y * size.width + x) as usize;
        match trace_ray(&scene, o, d) {
            Some(h) => {
                assert_eq!(frame.class[i], h.class);
                assert_eq!(frame.hit[i], [h.point.x as f32, h.point.y as f32, h.point.z as f32, h.t as f32]);
            }
            None => assert_eq!(frame.class[i], PixelClass::Background),
        }
    }

    let same = compare(&frame, &frame).unwrap();
    let hit_pixels = frame.class.iter().filter(|c| **c != PixelClass::Background).count();
    let protrusion_pixels = frame.class.iter().filter(|c| c.coverage() == PixelClass::Protrusion).count();
    assert!(hit_pixels > 0 && protrusion_pixels > 0);
    assert_eq!(
        same,
        Metrics {
            coverage_mismatch: 0.0,
            flip_mean: 0.0,
            hit_error: Measured { value: Some(0.0), pixels: hit_pixels },
            hit_error_mean: 0.0,
            walls: Measured { value: Some(1.0), pixels: protrusion_pixels },
            wall_accuracy: 1.0,
            pixels: size.pixels(),
            shadow_mismatch: None,
            shadow_pixels: 0,
        }
    );

    let small = trace(&scene, &cam, ImageSize::new(80, 60).unwrap());
    let err = compare(&frame, &small).unwrap_err();
    assert_eq!(err, MetricsError::SizeMismatch { reference: size, test: small.size });
    let message = err.to_string();
    assert!(message.contains("160x120") && message.contains("80x60"), "{message}");
}

#[test]
fn doubling_the_height_leaves_the_ground_in_place() {
    // The paper's Fig. 6b/6c property, which the reference must have exactly: a ground
    // pixel far from the box shows the same point at either height scale.
    let cam = oblique();
    let size = ImageSize::new(80, 60).unwrap();
    let low = trace(&protrude::builtin::box_scene(0.5).unwrap(), &cam, size);
    let high = trace(&protrude::builtin::box_scene(1.0).unwrap(), &cam, size);
    let mut same = 0;
    for i in 0..size.pixels() {
        if low.class[i] == PixelClass::Ground && high.class[i] == PixelClass::Ground {
            assert_eq!(low.hit[i], high.hit[i]);
            assert_eq!(low.color[i], high.color[i]);
            same += 1;
        }
    }
    let high_box = high.class.iter().filter(|c| c.coverage() == PixelClass::Protrusion).count();
    let low_box = low.class.iter().filter(|c| c.coverage() == PixelClass::Protrusion).count();
    assert!(same > 1000 && high_box > low_box, "{same} {low_box} {high_box}");
}
