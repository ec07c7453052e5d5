//! Models (triangle meshes standing in the scene) composited with the per-pixel
//! methods by depth, against the exact tracer, which intersects their triangles too:
//! class mismatch with models present at most 0.1 % for `protruded-exact` (issue 11),
//! and `mesh` as well, on both backends, in tiles, from the air and from the street.
//! Occlusion runs both ways in every scene checked: some model pixels hide a building
//! the scene alone would show there, and some model triangles are hidden behind one.

mod common;

use common::{dump, for_each_backend};
use glam::Vec3;
use protrude::views::{default_view, street_view, STANDARD_VIEWS};
use protrude::{builtin, Camera, ImageSize, Method, Model, PixelClass, RenderSettings, Scene};
use protrude_gpu::Tiling;
use protrude_truth::{compare, trace, ModelSet, PixelRays};

/// The most pixels, as a fraction, whose class may differ from the truth's.
const MAX_CLASS_MISMATCH: f64 = 0.001;

/// An axis-aligned box from `lo` to `hi`, 12 triangles of one colour.
fn cuboid(lo: Vec3, hi: Vec3, color: [u8; 4]) -> Model {
    let corner = |i: u32| {
        Vec3::new([lo.x, hi.x][(i & 1) as usize], [lo.y, hi.y][(i >> 1 & 1) as usize], [lo.z, hi.z][(i >> 2) as usize])
    };
    let faces = [[0, 2, 1, 3], [4, 5, 6, 7], [0, 1, 4, 5], [2, 6, 3, 7], [0, 4, 2, 6], [1, 3, 5, 7]];
    let mut positions = Vec::new();
    for [a, b, c, d] in faces {
        positions.extend([a, b, c, c, b, d].map(corner));
    }
    Model::new("cuboid", positions, vec![color; 12]).unwrap()
}

/// The city with a tower taller than any building at its centre and a row of small
/// boxes standing along its longest street, ahead of the street view's eye.
fn city_with_models() -> Scene {
    let mut scene = builtin::by_name("city", None).unwrap();
    let (min, max) = scene.bounds();
    let centre = (min + max) * 0.5;
    let side = 0.06 * (max - min).x;
    let tower = cuboid(
        Vec3::new(centre.x - side * 0.5, centre.y - side * 0.5, 0.0),
        Vec3::new(centre.x + side * 0.5, centre.y + side * 0.5, 1.4 * max.z),
        [40, 120, 220, 255],
    );
    scene.add_model(tower).unwrap();
    let street = street_view(&scene);
    let along = (street.target - street.eye).truncate().normalize();
    let across = along.perp();
    for k in 1..=6 {
        let p = street.eye.truncate() + along * (12.0 * k as f32) + across * (if k % 2 == 0 { 2.5 } else { -2.5 });
        let half = Vec3::new(1.0, 1.0, 0.0);
        let m = cuboid(p.extend(0.0) - half, p.extend(0.0) + half + Vec3::new(0.0, 0.0, 1.6), [230, 200, 40, 255]);
        scene.add_model(m).unwrap();
    }
    scene
}

/// Pixels where the models show in front of what the scene alone shows there, and
/// pixels where a model triangle lies on the ray but behind the scene's surface.
fn occlusion_both_ways(scene: &Scene, cam: &Camera, size: ImageSize) -> (usize, usize) {
    let rays = PixelRays::new(cam, size);
    let models = ModelSet::new(scene.models());
    let (mut in_front, mut behind) = (0, 0);
    for y in 0..size.height {
        for x in 0..size.width {
            let (o, d) = rays.ray(x, y);
            let Some(m) = models.intersect(o, d, f64::INFINITY) else { continue };
            match protrude_truth::trace_ray(scene, o, d) {
                Some(h) if h.class != PixelClass::Ground && h.t > m.t => in_front += 1,
                Some(h) if h.t < m.t => behind += 1,
                _ => {}
            }
        }
    }
    (in_front, behind)
}

#[test]
fn models_composite_with_protruded_exact_and_mesh_by_depth_as_the_truth_does() {
    let scene = city_with_models();
    let size = ImageSize::new(160, 120).unwrap();
    let mut cameras: Vec<(&str, Camera)> = vec![("default", default_view(&scene)), ("street", street_view(&scene))];
    for v in STANDARD_VIEWS.iter().take(3) {
        cameras.push((v.name, v.camera(&scene).unwrap()));
    }
    let (mut front_total, mut behind_total) = (0, 0);
    let truths: Vec<_> = cameras.iter().map(|(_, cam)| trace(&scene, cam, size)).collect();
    for ((name, cam), truth) in cameras.iter().zip(&truths) {
        let (front, behind) = occlusion_both_ways(&scene, cam, size);
        front_total += front;
        behind_total += behind;
        let mesh_pixels = truth.class.iter().filter(|&&c| c == PixelClass::Mesh).count();
        assert!(mesh_pixels > 0, "{name}: no model in view");
    }
    assert!(
        front_total > 20 && behind_total > 20,
        "occlusion both ways: {front_total} in front, {behind_total} behind"
    );
    for_each_backend(|gpu| {
        // Small tiles, so the models cross ground tiles.
        let gpu_scene = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 64 }).unwrap();
        for method in [Method::ProtrudedExact, Method::Mesh] {
            for ((name, cam), truth) in cameras.iter().zip(&truths) {
                let frame = gpu.renderer.render(&gpu_scene, cam, method, &RenderSettings::default(), size).unwrap();
                let m = compare(truth, &frame).unwrap();
                let differ = truth.class.iter().zip(&frame.class).filter(|(a, b)| a != b).count();
                let class_mismatch = differ as f64 / truth.class.len() as f64;
                let model_px = |f: &protrude::Frame| f.class.iter().filter(|&&c| c == PixelClass::Mesh).count();
                if class_mismatch > MAX_CLASS_MISMATCH || m.coverage_mismatch > MAX_CLASS_MISMATCH {
                    let path = dump(&format!("models-{}-{method}-{name}", gpu.name), truth, &frame);
                    panic!(
                        "{}: {method} {name}: class mismatch {:.4} % (model pixels {} vs truth {}), see {}",
                        gpu.name,
                        100.0 * class_mismatch,
                        model_px(&frame),
                        model_px(truth),
                        path.display()
                    );
                }
                // The models' own colour where both show one.
                let same = (0..truth.class.len())
                    .filter(|&i| truth.class[i] == PixelClass::Mesh && frame.class[i] == PixelClass::Mesh)
                    .all(|i| truth.color[i] == frame.color[i]);
                assert!(same, "{}: {method} {name}: model colours differ", gpu.name);
            }
        }
    });
}

#[test]
fn a_scene_without_models_renders_as_before_and_a_model_far_off_changes_nothing_in_view() {
    let mut scene = builtin::by_name("block", None).unwrap();
    let cam = default_view(&scene);
    let size = ImageSize::new(96, 72).unwrap();
    for_each_backend(|gpu| {
        let before = gpu.render(&scene, &cam, Method::ProtrudedExact, size);
        let mut with = scene.clone();
        // Behind the camera.
        let behind = cam.eye + (cam.eye - cam.target).normalize() * 10.0;
        with.add_model(cuboid(behind, behind + Vec3::ONE, [255; 4])).unwrap();
        let after = gpu.render(&with, &cam, Method::ProtrudedExact, size);
        assert_eq!(before.color, after.color, "{}", gpu.name);
        assert_eq!(before.class, after.class, "{}", gpu.name);
    });
    // The truth agrees: nothing of it in view.
    let behind = cam.eye + (cam.eye - cam.target).normalize() * 10.0;
    scene.add_model(cuboid(behind, behind + Vec3::ONE, [255; 4])).unwrap();
    let t = trace(&scene, &cam, size);
    assert!(t.class.iter().all(|&c| c != PixelClass::Mesh));
}

#[test]
fn lit_models_are_shaded_and_shadowed_by_the_buildings_as_the_truth_does() {
    use protrude::{Lighting, Sun};
    use protrude_truth::{trace_with, TraceOptions};
    let scene = city_with_models();
    let size = ImageSize::new(160, 120).unwrap();
    let cameras = [("default", default_view(&scene)), ("street", street_view(&scene))];
    // A low sun along the street's buildings and a high one.
    let suns = [Sun::new(235.0, 15.0).unwrap(), Sun::new(130.0, 60.0).unwrap()];
    let mut truths = Vec::new();
    let mut shadowed_model_pixels = 0;
    for (name, cam) in &cameras {
        for sun in suns {
            let light = Lighting::lit(sun);
            let truth = trace_with(&scene, cam, size, &TraceOptions { facades: None, light, samples: 1 });
            let model = |i: usize| truth.class[i] == PixelClass::Mesh;
            shadowed_model_pixels += (0..size.pixels()).filter(|&i| model(i) && truth.shadow[i]).count();
            truths.push((format!("{name}-sun{}", sun.elevation), *cam, light, truth));
        }
    }
    // Some model faces lie in the buildings' shadows (not only on the side away from
    // the sun), so the shadow walk from a model's point is exercised.
    assert!(shadowed_model_pixels > 50, "{shadowed_model_pixels} model pixels in shadow");
    for_each_backend(|gpu| {
        let gpu_scene = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 64 }).unwrap();
        for (label, cam, light, truth) in &truths {
            let settings = RenderSettings { light: *light, ..Default::default() };
            let frame = gpu.renderer.render(&gpu_scene, cam, Method::ProtrudedExact, &settings, size).unwrap();
            let m = compare(truth, &frame).unwrap();
            let shadow = m.shadow_mismatch.expect("both lit");
            let differ = truth.class.iter().zip(&frame.class).filter(|(a, b)| a != b).count();
            let class_mismatch = differ as f64 / truth.class.len() as f64;
            // On the models alone: their lit/shadow state as the truth's.
            let both = (0..size.pixels())
                .filter(|&i| truth.class[i] == PixelClass::Mesh && frame.class[i] == PixelClass::Mesh)
                .collect::<Vec<_>>();
            let model_shadow_differ = both.iter().filter(|&&i| truth.shadow[i] != frame.shadow[i]).count();
            eprintln!(
                "[{}] {label}: class {class_mismatch:.5}, shadow {shadow:.5}, model pixels {} ({model_shadow_differ} differ in shadow)",
                gpu.name,
                both.len()
            );
            if class_mismatch > MAX_CLASS_MISMATCH
                || shadow > 0.005
                || model_shadow_differ as f64 > 0.005 * both.len().max(1) as f64
            {
                let path = dump(&format!("models-lit-{}-{label}", gpu.name), truth, &frame);
                panic!("[{}] {label}: class {class_mismatch}, shadow {shadow}, see {}", gpu.name, path.display());
            }
            // Shaded as the truth shades them, to rounding.
            let off = both
                .iter()
                .filter(|&&i| (0..3).any(|c| (truth.color[i][c] as i32 - frame.color[i][c] as i32).abs() > 2))
                .count();
            assert!(
                off as f64 <= 0.005 * both.len().max(1) as f64,
                "[{}] {label}: {off} model pixels shaded differently",
                gpu.name
            );
        }
    });
}
