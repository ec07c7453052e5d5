//! The paper's §3.2 and §4 on the GPU: auxiliary faces restore the silhouette that
//! `protruded` loses at the border, the extended surface loses resolution, and steep
//! detection finds walls with the right delta and misfires with a tiny one.

mod common;

use common::{for_each_backend, orbit};

use protrude::{builtin, Camera, Frame, ImageSize, Method, RenderSettings, Scene, SteepSettings};
use protrude_truth::{compare, overflow_recall, trace, trace_with, TraceOptions};

fn silhouette(scene: &Scene, cam: &Camera, truth: &Frame, frame: &Frame) -> f64 {
    overflow_recall(scene, cam, truth, frame).unwrap().expect("the view overflows the border")
}

#[test]
fn auxiliary_faces_restore_the_silhouette_protruded_loses() {
    let size = ImageSize::new(200, 150).unwrap();
    // The box at twice its height, seen low across a corner, and the block's tower
    // from the south: both overflow the polygon's far border.
    let cases = [
        ("box-2x", builtin::box_scene(1.0).unwrap(), orbit(3.0, -58.0, 24.0)),
        ("block", builtin::block_scene(0.6).unwrap(), orbit(3.0, -80.0, 22.0)),
    ];
    let truths: Vec<Frame> = cases.iter().map(|(_, s, c)| trace(s, c, size)).collect();
    for_each_backend(|gpu| {
        for ((name, scene, cam), truth) in cases.iter().zip(&truths) {
            let plain = gpu.render(scene, cam, Method::Protruded, size);
            let aux = gpu.render(scene, cam, Method::ProtrudedAux, size);
            let (mp, ma) = (compare(truth, &plain).unwrap(), compare(truth, &aux).unwrap());
            let (sp, sa) = (silhouette(scene, cam, truth, &plain), silhouette(scene, cam, truth, &aux));
            eprintln!(
                "[{}] {name}: protruded coverage {:.4} silhouette {sp:.3}; aux coverage {:.4} silhouette {sa:.3}",
                gpu.name, mp.coverage_mismatch, ma.coverage_mismatch
            );
            assert!(sp < 0.05, "[{}] {name}: protruded should lose the overflow, kept {sp}", gpu.name);
            assert!(mp.coverage_mismatch > 0.01, "[{}] {name}: protruded is measurably wrong", gpu.name);
            // Measured 0.0008 (box) and 0.0066 (block, whose thin features the linear
            // search sometimes steps over) at this size.
            assert!(ma.coverage_mismatch < 0.012, "[{}] {name}: aux {ma:?}", gpu.name);
            assert!(ma.coverage_mismatch < mp.coverage_mismatch / 4.0, "[{}] {name}", gpu.name);
            assert!(sa > 0.85, "[{}] {name}: aux silhouette recall {sa}", gpu.name);
        }
    });
}

#[test]
fn every_view_quadrant_gets_its_silhouette() {
    // Views from each quadrant and one straight along an axis, low enough that the
    // box at twice its height overflows: whichever borders the view looks toward,
    // the faces chosen for it restore the silhouette.
    let size = ImageSize::new(160, 120).unwrap();
    let scene = builtin::box_scene(1.0).unwrap();
    let cams: Vec<(f32, Camera)> =
        [45.0, 135.0, 225.0, 315.0, 90.0].iter().map(|&az| (az, orbit(3.0, az, 22.0))).collect();
    let truths: Vec<Frame> = cams.iter().map(|(_, c)| trace(&scene, c, size)).collect();
    for_each_backend(|gpu| {
        for ((az, cam), truth) in cams.iter().zip(&truths) {
            let frame = gpu.render(&scene, cam, Method::ProtrudedAux, size);
            let m = compare(truth, &frame).unwrap();
            let s = silhouette(&scene, cam, truth, &frame);
            eprintln!("[{}] azimuth {az}: coverage {:.4} silhouette {s:.3}", gpu.name, m.coverage_mismatch);
            // What remains is the linear search's limit, not the faces': rays that only
            // clip the box's vertical edges at a grazing angle pass between two samples
            // (measured at most 0.014 of the image at 160x120, 32 steps).
            if m.coverage_mismatch >= 0.02 || s <= 0.88 {
                common::dump(&format!("quadrant-{}-{az}", gpu.name), truth, &frame);
                panic!("[{}] azimuth {az}: {m:?}, silhouette {s}", gpu.name);
            }
        }
    });
}

#[test]
fn the_extended_surface_catches_overflow_but_blurs_at_grazing_angles() {
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(1.0).unwrap();
    let cam = orbit(3.0, -58.0, 16.0);
    let truth = trace(&scene, &cam, size);
    for_each_backend(|gpu| {
        let extended = gpu.render(&scene, &cam, Method::ProtrudedExtended, size);
        let ext = compare(&truth, &extended).unwrap();
        let aux = compare(&truth, &gpu.render(&scene, &cam, Method::ProtrudedAux, size)).unwrap();
        let covered = silhouette(&scene, &cam, &truth, &extended);
        let plain = silhouette(&scene, &cam, &truth, &gpu.render(&scene, &cam, Method::Protruded, size));
        eprintln!(
            "[{}] extended {ext:?}, silhouette {covered:.3} (protruded alone {plain:.3})\n[{}] aux {aux:?}",
            gpu.name, gpu.name
        );
        // The enlarged polygon catches most of the rays that overflow the border (not
        // all at this grazing angle: the extension is capped, see overflow.rs) ...
        assert!(covered > 0.5 && plain < 0.05, "[{}] the extension covers {covered} of the overflow", gpu.name);
        // The resolution loss shows in colour: the texture over the enlarged polygon is
        // coarser by the enlargement (about 3x here).
        assert!(ext.flip_mean > 3.0 * aux.flip_mean, "[{}]", gpu.name);
    });
}

#[test]
fn steep_detection_finds_walls_with_the_right_delta_and_misfires_with_a_tiny_one() {
    let size = ImageSize::new(240, 180).unwrap();
    let scene = builtin::block_scene(0.6).unwrap();
    let cams = [orbit(2.3, -70.0, 40.0), orbit(2.7, 20.0, 30.0)];
    let steep =
        |delta| RenderSettings { steep: SteepSettings { delta, ..SteepSettings::default() }, ..Default::default() };
    let atlas = protrude::facade::facade_atlas();
    let options = TraceOptions { facades: Some((atlas, SteepSettings::default().facade_panel)), ..Default::default() };
    let truths: Vec<Frame> = cams.iter().map(|c| trace_with(&scene, c, size, &options)).collect();
    for_each_backend(|gpu| {
        for (cam, truth) in cams.iter().zip(&truths) {
            let right = gpu.render_with(&scene, cam, Method::ProtrudedSteep, &steep(0.05), size);
            let tiny = gpu.render_with(&scene, cam, Method::ProtrudedSteep, &steep(0.0005), size);
            let (r, t) = (compare(truth, &right).unwrap(), compare(truth, &tiny).unwrap());
            eprintln!(
                "[{}] wall accuracy: delta 0.05 {:.4} (flip {:.4}), delta 0.0005 {:.4} (flip {:.4})",
                gpu.name, r.wall_accuracy, r.flip_mean, t.wall_accuracy, t.flip_mean
            );
            // Measured 0.964 and 0.949; the misses are the wall's foot (b - a < delta there)
            // and a one-step band at roof edges (a read over the ground in front).
            assert!(r.wall_accuracy > 0.93, "[{}] {r:?}", gpu.name);
            // Measured 0.82 and 0.86: roof roughness above delta reads as walls (Fig. 14).
            assert!(t.wall_accuracy < 0.9, "[{}] {t:?}", gpu.name);
            assert!(t.flip_mean > r.flip_mean, "[{}]", gpu.name);
        }
    });
}
