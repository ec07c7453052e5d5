//! The metrics on hand-made frames, with answers known in advance.

use protrude::{Frame, ImageSize, PixelClass};
use protrude_truth::metrics::difference_image;
use protrude_truth::{compare, coverage_mismatch, Measured, MetricsError};

/// A fixed-seed linear congruential generator.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u32 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) as u32
    }
}

/// A 48x32 frame of random classes, colours and distances (background pixels keep the
/// background's colour and infinite distance).
fn random_frame(seed: u64) -> Frame {
    let size = ImageSize::new(48, 32).unwrap();
    let mut rng = Lcg(seed);
    let mut f = Frame::background(size);
    for i in 0..size.pixels() {
        let class = PixelClass::from_u8((rng.next() % 4) as u8);
        f.class[i] = class;
        if class != PixelClass::Background {
            let v = rng.next();
            f.color[i] = [v as u8, (v >> 8) as u8, (v >> 16) as u8, 255];
            f.hit[i] = [0.0, 0.0, 0.0, 1.0 + (rng.next() % 1000) as f32 / 100.0];
        }
    }
    f
}

#[test]
fn coverage_mismatch_counts_changed_pixels() {
    let reference = random_frame(1);
    let n = reference.size.pixels();
    for k in [1usize, 7, 100, n] {
        let mut test = reference.clone();
        // Change the coverage of k pixels: ground <-> background, protrusion/wall -> ground.
        for c in test.class.iter_mut().take(k) {
            *c = match *c {
                PixelClass::Ground => PixelClass::Background,
                _ => PixelClass::Ground,
            };
        }
        let m = compare(&reference, &test).unwrap();
        assert_eq!(m.coverage_mismatch, k as f64 / n as f64, "k = {k}");
        assert_eq!(m.pixels, n);
    }
}

#[test]
fn walls_count_as_protrusion() {
    let reference = random_frame(2);
    let mut test = reference.clone();
    let mut swapped = 0;
    for c in test.class.iter_mut() {
        *c = match *c {
            PixelClass::Wall => PixelClass::Protrusion,
            PixelClass::Protrusion => PixelClass::Wall,
            other => other,
        };
        swapped += (*c == PixelClass::Wall || *c == PixelClass::Protrusion) as usize;
    }
    assert!(swapped > 100);
    assert_eq!(compare(&reference, &test).unwrap().coverage_mismatch, 0.0);
}

#[test]
fn flip_of_identical_and_opposite_images() {
    let reference = random_frame(3);
    let m = compare(&reference, &reference.clone()).unwrap();
    assert_eq!((m.flip_mean, m.coverage_mismatch, m.hit_error.value.unwrap_or(0.0)), (0.0, 0.0, 0.0));

    let size = ImageSize::new(40, 30).unwrap();
    let black = Frame::background(size);
    let mut white = Frame::background(size);
    white.color.fill([255, 255, 255, 255]);
    let m = compare(&black, &white).unwrap();
    assert!(m.flip_mean > 0.5, "black vs white: {}", m.flip_mean);
    assert!(m.flip_mean <= 1.0);
    // Alpha is not part of the comparison.
    let mut transparent = black.clone();
    transparent.color.fill([0, 0, 0, 0]);
    assert_eq!(compare(&black, &transparent).unwrap().flip_mean, 0.0);
}

#[test]
fn hit_error_is_relative_and_only_where_both_hit() {
    let size = ImageSize::new(4, 1).unwrap();
    let mut reference = Frame::background(size);
    let mut test = Frame::background(size);
    // Pixel 0: both hit, 10% too far. Pixel 1: both hit, exact. Pixel 2: only the
    // reference hits. Pixel 3: only the test hits.
    reference.class = vec![PixelClass::Ground, PixelClass::Protrusion, PixelClass::Wall, PixelClass::Background];
    test.class = vec![PixelClass::Ground, PixelClass::Wall, PixelClass::Background, PixelClass::Ground];
    reference.hit[0][3] = 2.0;
    test.hit[0][3] = 2.2;
    reference.hit[1][3] = 3.0;
    test.hit[1][3] = 3.0;
    reference.hit[2][3] = 4.0;
    test.hit[3][3] = 5.0;
    let m = compare(&reference, &test).unwrap();
    let err = m.hit_error.value.unwrap();
    assert!((err - 0.05).abs() < 1e-6, "{err}");
    assert_eq!(m.hit_error.pixels, 2, "over the pixels both hit");
    assert_eq!(m.coverage_mismatch, 0.5);

    // No pixel hit in both: no value, over no pixels (not a perfect 0).
    let m = compare(&Frame::background(size), &test).unwrap();
    assert_eq!(m.hit_error, Measured { value: None, pixels: 0 });
    assert_eq!(m.hit_error.format(4), "-");
}

#[test]
fn difference_image_is_the_coloured_flip_map() {
    let size = ImageSize::new(40, 30).unwrap();
    let black = Frame::background(size);
    let mut half = black.clone();
    for (i, c) in half.color.iter_mut().enumerate() {
        if i % 40 >= 20 {
            *c = [255, 255, 255, 255];
        }
    }
    let same = difference_image(&black, &black).unwrap();
    let diff = difference_image(&black, &half).unwrap();
    assert_eq!((same.len(), diff.len()), (size.pixels(), size.pixels()));
    // No error: one colour everywhere (magma's darkest); alpha opaque.
    assert!(same.iter().all(|&c| c == same[0] && c[3] == 255));
    // The right half differs strongly: brighter than no error.
    let brightness = |c: [u8; 4]| c[0] as u32 + c[1] as u32 + c[2] as u32;
    assert!(brightness(diff[15 * 40 + 35]) > brightness(same[0]) + 100, "{:?} vs {:?}", diff[15 * 40 + 35], same[0]);
}

#[test]
fn mismatched_or_malformed_frames_are_errors() {
    let a = Frame::background(ImageSize::new(8, 4).unwrap());
    let b = Frame::background(ImageSize::new(4, 8).unwrap());
    let err = compare(&a, &b).unwrap_err();
    assert_eq!(err, MetricsError::SizeMismatch { reference: a.size, test: b.size });
    assert!(err.to_string().contains("8x4") && err.to_string().contains("4x8"));
    assert!(difference_image(&a, &b).is_err());

    let mut broken = a.clone();
    broken.hit.pop();
    let err = compare(&a, &broken).unwrap_err();
    assert!(matches!(err, MetricsError::MalformedFrame { which: "test", buffer: "hit", len: 31, .. }), "{err}");
}

#[test]
fn wall_accuracy_counts_agreeing_wall_labels_over_shared_protrusion() {
    let size = protrude::ImageSize::new(4, 1).unwrap();
    let mut reference = protrude::Frame::background(size);
    reference.class = vec![PixelClass::Wall, PixelClass::Wall, PixelClass::Protrusion, PixelClass::Ground];
    let mut test = reference.clone();
    assert_eq!(compare(&reference, &test).unwrap().walls, Measured { value: Some(1.0), pixels: 3 });
    // One wall called a top, and the ground pixel (not shared protrusion) ignored.
    test.class = vec![PixelClass::Protrusion, PixelClass::Wall, PixelClass::Protrusion, PixelClass::Wall];
    let walls = compare(&reference, &test).unwrap().walls;
    assert!((walls.value.unwrap() - 2.0 / 3.0).abs() < 1e-12 && walls.pixels == 3);
    // A method that draws no protrusion has no wall accuracy at all (not 1.0).
    let mut flat = reference.clone();
    flat.class.fill(PixelClass::Ground);
    assert_eq!(compare(&reference, &flat).unwrap().walls, Measured { value: None, pixels: 0 });
}

#[test]
fn coverage_mismatch_alone_counts_walls_as_protrusions_as_compare_does() {
    let size = ImageSize::new(4, 1).unwrap();
    let (mut a, mut b) = (Frame::background(size), Frame::background(size));
    a.class = vec![PixelClass::Wall, PixelClass::Ground, PixelClass::Background, PixelClass::Protrusion];
    b.class = vec![PixelClass::Protrusion, PixelClass::Ground, PixelClass::Ground, PixelClass::Protrusion];
    assert_eq!(coverage_mismatch(&a, &b).unwrap(), 0.25);
    assert_eq!(coverage_mismatch(&a, &b).unwrap(), compare(&a, &b).unwrap().coverage_mismatch);
    let other = Frame::background(ImageSize::new(2, 2).unwrap());
    assert!(matches!(coverage_mismatch(&a, &other), Err(MetricsError::SizeMismatch { .. })));
}
