//! GPU `protruded` against the exact ground truth on the box scene, from several
//! cameras including grazing ones, on every backend.

mod common;

use common::{dump, for_each_backend, orbit};
use protrude::{builtin, Camera, ImageSize, Method};
use protrude_truth::{compare, trace};

/// The views, as (name, height scale, camera). Every view keeps the whole box over
/// the base polygon, i.e. no displacement overflow (paper §3.2): what overflows the
/// border is `protruded-aux`'s job, not this method's. At grazing elevations that
/// means a lower box.
fn views() -> Vec<(&'static str, f32, Camera)> {
    vec![
        ("top-down", 0.5, {
            let mut c =
                Camera { eye: glam::Vec3::new(0.0, 0.0, 4.0), target: glam::Vec3::ZERO, ..orbit(3.0, 0.0, 45.0) };
            c.up = glam::Vec3::Y;
            c.validate().unwrap();
            c.fit_near_plane(glam::Vec3::new(-1.0, -1.0, 0.0), glam::Vec3::new(1.0, 1.0, 0.5));
            c
        }),
        ("oblique", 0.5, orbit(3.2, -60.0, 50.0)),
        ("diagonal", 0.4, orbit(3.0, 45.0, 45.0)),
        ("close", 0.5, orbit(1.8, -120.0, 55.0)),
        ("grazing-20", 0.2, orbit(3.0, -80.0, 20.0)),
        ("grazing-10", 0.1, orbit(3.0, 160.0, 10.0)),
    ]
}

/// Tolerances. Coverage: with 32 linear steps and 8 bisections the search finds the
/// box's edges to within a pixel, so mismatches are confined to a one-pixel band
/// along silhouettes (measured on lavapipe and llvmpipe: at most 0.0014 of the image
/// at 240x180, at the 20-degree grazing view). Colour: FLIP mean at most 0.005 measured.
const MAX_COVERAGE_MISMATCH: f64 = 0.003;
const MAX_FLIP_MEAN: f64 = 0.01;

#[test]
fn protruded_matches_the_ground_truth_from_every_view() {
    let size = ImageSize::new(240, 180).unwrap();
    let cases: Vec<_> = views()
        .into_iter()
        .map(|(name, s, cam)| {
            let scene = builtin::box_scene(s).unwrap();
            let truth = trace(&scene, &cam, size);
            (name, scene, cam, truth)
        })
        .collect();
    for_each_backend(|gpu| {
        for (name, scene, cam, truth) in &cases {
            let frame = gpu.render(scene, cam, Method::Protruded, size);
            let m = compare(truth, &frame).unwrap();
            eprintln!(
                "[{}] {name}: coverage_mismatch {:.5} flip_mean {:.4} hit_error {:.5}",
                gpu.name, m.coverage_mismatch, m.flip_mean, m.hit_error_mean
            );
            if m.coverage_mismatch > MAX_COVERAGE_MISMATCH || m.flip_mean > MAX_FLIP_MEAN {
                let dir = dump(&format!("protruded-{}-{name}", gpu.name), truth, &frame);
                panic!("[{}] {name}: {m:?} over tolerance; images in {}", gpu.name, dir.display());
            }
            // The hit points are where the truth says, not only the classes.
            assert!(m.hit_error_mean < 0.01, "[{}] {name}: hit error {}", gpu.name, m.hit_error_mean);
        }
    });
}

#[test]
fn every_height_method_is_texture_mapping_on_a_flat_heightmap() {
    // With nothing raised, every method that reads the heightmap as height above the
    // polygon must show the polygon exactly where plain texture mapping does. (For the
    // depth-based ones a heightmap of 0 is a floor one height scale down, not the
    // polygon: table2_methods.rs checks them against that. protruded-extended reads
    // its textures resampled over the enlarged polygon, coarser by design: the
    // resolution loss overflow_and_steep.rs measures.)
    let size = ImageSize::new(160, 120).unwrap();
    let mut scene = builtin::box_scene(0.5).unwrap();
    scene.heightfield = protrude::Heightfield::flat(64, 64, 0.0).unwrap();
    let cam = orbit(3.0, -50.0, 35.0);
    let truth = trace(&scene, &cam, size);
    for_each_backend(|gpu| {
        for method in Method::ALL.iter().copied().filter(|&m| !m.is_depth_based() && m != Method::ProtrudedExtended) {
            let frame = gpu.render(&scene, &cam, method, size);
            let m = compare(&truth, &frame).unwrap();
            assert!(m.coverage_mismatch < 0.002, "[{}] {method}: {m:?}", gpu.name);
            assert!(m.flip_mean < 0.01, "[{}] {method}: {m:?}", gpu.name);
            assert!(m.hit_error_mean < 1e-3, "[{}] {method}: {m:?}", gpu.name);
        }
    });
}
