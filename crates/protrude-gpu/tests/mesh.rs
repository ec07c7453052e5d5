//! `mesh`, the explicit-geometry baseline, against the exact ground truth on both
//! backends. Both are exact, by different roads (triangles and a depth buffer; a ray
//! walk in f64), so their pixel classes, walls and roofs told apart, must agree but
//! for a few pixels on edges: at most 0.05 % from every view (issue 10), on the
//! built-in scenes from every standard view, the street and a courtyard, and on random
//! heightfields in small tiles (so chunks meet) from orbits, eyes in the volume's box,
//! at street level and below the base plane. And every pixel that differs must be one
//! whose centre lies within the rasteriser's rounding of a class boundary the truth
//! sees, so a bug cannot hide under the 0.05 %: left unsplit, the T-junctions of the
//! greedy mesh show as one to five such unexplained pixels in most views of the block
//! and the city (cracks), and none once split.
//!
//! The meshes' sizes and build times are measured by `protrude bench` (its `mesh`
//! table in `bench.md`), not here.
//!
//! Left out: an eye *inside* a column. The truth shows the column at the eye; a mesh
//! seen from inside shows its back faces, culled, and so what lies beyond. That is
//! what a solid's surface is, not a flaw to test.

mod common;

use common::random::{random_camera, random_scene, Kind, Placement, Rng};
use common::{dump, for_each_backend, for_each_backend_with, TestGpu};
use protrude::views::{self, STANDARD_VIEWS};
use protrude::{builtin, BaseQuad, Camera, ColorTexture, Heightfield, ImageSize, Lighting, Method, PixelClass, Scene};
use protrude_gpu::{GpuError, GpuScene, Tiling};
use protrude_truth::compare;
use protrude_truth::measure::with_facades;

/// The most pixels, as a fraction, whose class (walls and roofs told apart) may
/// differ from the truth's.
const MAX_CLASS_MISMATCH: f64 = 0.0005;

/// What one view's check found.
struct Check {
    class_mismatch: f64,
    /// Pixels the truth shows something in and the mesh nothing: a crack would show
    /// as these.
    leaks: usize,
}

/// The class the truth sees through the point `(x, y)` of the image, in pixels from
/// its top-left corner (a pixel's centre is at `+0.5`): the ray computed as
/// `PixelRays` computes it, anywhere in the pixel.
fn truth_class_at(scene: &Scene, cam: &Camera, size: ImageSize, x: f64, y: f64) -> PixelClass {
    use glam::{DVec4, Vec4Swizzles};
    let inv = cam.view_proj(size).as_dmat4().inverse();
    let ndc = DVec4::new(x / size.width as f64 * 2.0 - 1.0, 1.0 - y / size.height as f64 * 2.0, 0.0, 1.0);
    let dir = (inv * ndc).xyz().normalize();
    protrude_truth::trace_ray(scene, cam.eye.as_dvec3(), dir).map_or(PixelClass::Background, |h| h.class)
}

/// Whether the truth shows `class` somewhere within `SNAP_REACH` sub-pixel steps of
/// pixel `i`'s centre: a rasteriser puts each vertex on a grid of 1/256 pixel
/// (lavapipe's and llvmpipe's 8 sub-pixel bits; 8 is also what GPUs commonly use),
/// so an edge drawn from exact vertices lies up to about that far from where it is,
/// and a pixel centre that near a class boundary may fall on either side of it. A
/// mismatch the truth explains so is the rasteriser's rounding; one it cannot
/// explain is a bug in the mesh or in the truth.
fn within_rounding(scene: &Scene, cam: &Camera, size: ImageSize, i: usize, class: PixelClass) -> bool {
    const SNAP_REACH: i32 = 2;
    let (x, y) = ((i % size.width as usize) as f64 + 0.5, (i / size.width as usize) as f64 + 0.5);
    (-SNAP_REACH..=SNAP_REACH).any(|dx| {
        (-SNAP_REACH..=SNAP_REACH)
            .any(|dy| truth_class_at(scene, cam, size, x + f64::from(dx) / 256.0, y + f64::from(dy) / 256.0) == class)
    })
}

/// Renders one view of `scene` (uploaded as `gpu_scene`) with `mesh` and holds it to
/// the truth: at most [`MAX_CLASS_MISMATCH`] of the pixels of another class, every
/// one of them within the rasteriser's rounding of a class boundary the truth sees,
/// and the points shown where the truth's are.
fn check_view(gpu: &TestGpu, label: &str, scene: &Scene, gpu_scene: &GpuScene, cam: &Camera, size: ImageSize) -> Check {
    let truth = with_facades(scene, cam, size, Lighting::UNLIT, 1);
    let frame = gpu
        .renderer
        .render(gpu_scene, cam, Method::Mesh, &Default::default(), size)
        .unwrap_or_else(|e| panic!("[{}] {label}: {e}", gpu.name));
    let m = compare(&truth, &frame).unwrap();
    let pixels = truth.class.len();
    let differ: Vec<usize> = (0..pixels).filter(|&i| truth.class[i] != frame.class[i]).collect();
    let leaks = differ.iter().filter(|&&i| frame.class[i] == PixelClass::Background).count();
    let unexplained: Vec<usize> =
        differ.iter().copied().filter(|&i| !within_rounding(scene, cam, size, i, frame.class[i])).collect();
    let class_mismatch = differ.len() as f64 / pixels as f64;
    eprintln!(
        "[{}] {label}: class {:.5} ({} px, {} beyond rounding, {leaks} background) coverage {:.5} hit {:.2e} flip \
         {:.4}",
        gpu.name,
        class_mismatch,
        differ.len(),
        unexplained.len(),
        m.coverage_mismatch,
        m.hit_error_mean,
        m.flip_mean,
    );
    if class_mismatch > MAX_CLASS_MISMATCH || !unexplained.is_empty() || m.hit_error_mean > 1e-3 {
        let dir = dump(&format!("mesh-{}-{label}", gpu.name), &truth, &frame);
        for &i in unexplained.iter().chain(&differ).take(8) {
            let (x, y) = (i % size.width as usize, i / size.width as usize);
            eprintln!(
                "  pixel ({x}, {y}): truth {:?} {:?}, mesh {:?} {:?}",
                truth.class[i], truth.hit[i], frame.class[i], frame.hit[i]
            );
        }
        panic!(
            "[{}] {label}: over the targets: {m:?}, class mismatch {class_mismatch}, {} pixels beyond rounding; \
             images in {}",
            gpu.name,
            unexplained.len(),
            dir.display()
        );
    }
    Check { class_mismatch, leaks }
}

#[test]
fn the_built_in_scenes_match_the_truth_from_every_view() {
    // 160x120: at 0.05 % a view may differ in 9 pixels. The city at 320x240: at
    // 160x120 a pixel spans 6 texels of it and its centre lies within the rasteriser's
    // rounding of a class boundary in 0.2-0.5 % of the pixels; about a tenth of those
    // fall on the other side, 0.057 % in the worst view (0.029 % at 320x240), every
    // one within rounding.
    for_each_backend(|gpu| {
        for name in builtin::NAMES {
            let scene = builtin::by_name(name, None).unwrap();
            let size = if *name == "city" { ImageSize::new(320, 240) } else { ImageSize::new(160, 120) }.unwrap();
            let (mut worst, mut leaks) = (0.0f64, 0);
            let gpu_scene = gpu.renderer.upload(&scene).unwrap();
            for (view, cam) in &views::measured(&scene).unwrap() {
                let c = check_view(gpu, &format!("{name}-{view}"), &scene, &gpu_scene, cam, size);
                worst = worst.max(c.class_mismatch);
                leaks += c.leaks;
            }
            let stats = gpu_scene.mesh_stats().expect("built when first drawn");
            eprintln!(
                "[{}] {name}: worst class mismatch {worst:.5}, {leaks} background pixels in all; mesh {} faces, {} \
                 triangles in {} chunks, {} + {} bytes, built in {:.1} ms",
                gpu.name,
                stats.quads,
                stats.triangles,
                stats.chunks,
                stats.vertex_bytes,
                stats.index_bytes,
                stats.build_ms
            );
        }
    });
}

#[test]
fn random_heightfields_in_small_tiles_match_the_truth() {
    // 128x96: at 0.05 % a view may differ in 6 pixels. Tiles of 16 texels, so rays
    // cross many chunks and buildings stand across their borders.
    let size = ImageSize::new(128, 96).unwrap();
    let mut rng = Rng::new(0x5eed_0010);
    use Placement::*;
    let placements = [Orbit, Orbit, Orbit, Orbit, Open, Open, Street, Street, Below, Below];
    let mut cases = Vec::new();
    for (kind, w, h) in [(Kind::Thin, 48, 40), (Kind::Blocks, 64, 64), (Kind::Rough, 40, 56), (Kind::Blocks, 33, 90)] {
        let scene = random_scene(&mut rng, kind, w, h);
        let cams: Vec<Camera> = placements.iter().map(|&p| random_camera(&mut rng, &scene, p)).collect();
        cases.push((format!("{kind:?}-{w}x{h}"), scene, cams));
    }
    for_each_backend(|gpu| {
        let (mut worst, mut leaks) = (0.0f64, 0);
        for (name, scene, cams) in &cases {
            let gpu_scene = gpu.renderer.upload_tiled(scene, Tiling { tile_texels: 16 }).unwrap();
            for (k, (cam, placement)) in cams.iter().zip(placements).enumerate() {
                let c = check_view(gpu, &format!("{name}-{placement:?}-{k}"), scene, &gpu_scene, cam, size);
                worst = worst.max(c.class_mismatch);
                leaks += c.leaks;
            }
        }
        eprintln!("[{}] random scenes: worst class mismatch {worst:.5}, {leaks} background pixels in all", gpu.name);
    });
}

#[test]
fn the_mesh_is_built_once_and_outlives_a_new_height_scale() {
    let size = ImageSize::new(96, 72).unwrap();
    let mut scene = builtin::by_name("block", None).unwrap();
    let cam = STANDARD_VIEWS[1].camera(&scene).unwrap();
    for_each_backend(|gpu| {
        let mut gpu_scene = gpu.renderer.upload(&scene).unwrap();
        assert!(gpu_scene.mesh_stats().is_none(), "built lazily");
        let render = |gs: &GpuScene| gpu.renderer.render(gs, &cam, Method::Mesh, &Default::default(), size);
        render(&gpu_scene).unwrap();
        let built = gpu_scene.mesh_stats().expect("built by the first draw");
        assert!(built.triangles >= 2 * built.quads && built.vertex_bytes >= 64 * built.quads);
        let chunks = gpu_scene.mesh_chunk_triangles().unwrap();
        assert_eq!((chunks.len() as u32, chunks.iter().sum::<u64>()), (built.chunks, built.triangles));
        render(&gpu_scene).unwrap();
        assert_eq!(gpu_scene.mesh_stats(), Some(built), "not rebuilt");
        // Heights in heightmap units: a new height scale needs no new mesh.
        let s = 1.5 * scene.height_scale();
        gpu_scene.set_height_scale(s).unwrap();
        scene.set_height_scale(s).unwrap();
        let frame = render(&gpu_scene).unwrap();
        assert_eq!(gpu_scene.mesh_stats(), Some(built));
        let truth = with_facades(&scene, &cam, size, Lighting::UNLIT, 1);
        let differ = (0..truth.class.len()).filter(|&i| truth.class[i] != frame.class[i]).count();
        assert!(differ as f64 <= MAX_CLASS_MISMATCH * truth.class.len() as f64, "[{}] {differ} pixels", gpu.name);
        scene.set_height_scale(s / 1.5).unwrap();
    });
}

#[test]
fn a_mesh_larger_than_the_device_allows_is_a_clear_error() {
    // Noise in one 128-texel tile: its chunk needs megabytes, and this device's buffers
    // hold 1 MiB. In tiles of 32 it fits.
    let heightfield = Heightfield::from_fn(128, 128, |i, j| protrude::random::texel_hash(i, j, 7)).unwrap();
    let texture = ColorTexture::from_fn(4, 4, |_, _| [128, 128, 128, 255]).unwrap();
    let scene = Scene::new("noise", BaseQuad::UNIT, heightfield, texture, 0.3).unwrap();
    let cam = STANDARD_VIEWS[0].camera(&scene).unwrap();
    let size = ImageSize::new(96, 72).unwrap();
    for_each_backend_with(
        |limits| limits.max_buffer_size = 1 << 20,
        |gpu| {
            let gpu_scene = gpu.renderer.upload_tiled(&scene, Tiling::WHOLE).unwrap();
            match gpu.renderer.render(&gpu_scene, &cam, Method::Mesh, &Default::default(), size) {
                Err(e @ GpuError::Invalid(_)) => {
                    let message = e.to_string();
                    assert!(
                        message.contains("column mesh of ground tile 0") && message.contains("1048576 bytes"),
                        "{message}"
                    );
                }
                Err(e) => panic!("[{}] another error: {e}", gpu.name),
                Ok(_) => panic!("[{}] a mesh over the device's buffers was drawn", gpu.name),
            }
            assert!(gpu_scene.mesh_stats().is_none());
            let tiled = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 32 }).unwrap();
            gpu.renderer.render(&tiled, &cam, Method::Mesh, &Default::default(), size).unwrap();
            assert_eq!(tiled.mesh_stats().unwrap().chunks, 16);
        },
    );
}
