//! The depth-based methods of the paper's Table 2, each as its authors publish it:
//! `parallax-offset` (Welsh 2004), `steep-parallax` (McGuire & McGuire 2005), `pom`
//! (Tatarchuk 2006), `distance` (Donnelly 2005), with `relief` (Policarpo et al. 2005)
//! for reference. Each is checked where its answer can be computed exactly, on every
//! backend:
//!
//! - fed the box scene, each fails on protrusion the way Table 2 says (the ground sinks
//!   one height scale below the polygon), and each is close to the exact image of the
//!   *depth* volume it actually searches;
//! - a heightmap of all 1 (depth 0: nothing carved) is plain texture mapping;
//! - a heightmap of all 0 (depth 1 everywhere) is a flat floor one height scale down for
//!   the searching methods, and for parallax-offset the texture shifted by exactly
//!   `h_sb * V.xy`;
//! - steep-parallax, without refinement, is coarser than relief at few steps, and pom's
//!   view-dependent sample count reads more at grazing angles than head-on.
//!
//! The exact image of the depth volume ([`depth_truth`]): the depth-based volume is the
//! protruded one moved down by one height scale (the columns stand on a floor at
//! `z = -s` and the tallest reach the polygon), so the exact tracer run with the camera
//! lifted by `s` sees exactly it. Only pixels whose ray crosses the polygon inside the
//! base quad are drawn by these methods (the polygon is the only geometry), so the others
//! are set to background.

mod common;

use common::{dump, for_each_backend, orbit, TestGpu};
use glam::{DVec3, Vec3};
use protrude::{
    builtin, Camera, Frame, Heightfield, ImageSize, MarchSettings, Method, PixelClass, RenderSettings, Scene,
};
use protrude_truth::{compare, trace, PixelRays};

/// The four methods this file is about, and relief, the reference depth-based search.
const DEPTH_BASED: [Method; 5] =
    [Method::ParallaxOffset, Method::SteepParallax, Method::Pom, Method::Relief, Method::Distance];
/// The methods that follow the ray into the volume (all but parallax-offset).
const SEARCHING: [Method; 4] = [Method::SteepParallax, Method::Pom, Method::Relief, Method::Distance];

/// Half the diagonal of one voxel of the `distance` method's map for a scene on the
/// unit quad (`distance_field.rs`: voxels 2/W by 2/H by s/(D-1) world units). Its rays
/// stop short of the surface by about this much: the map's conservative margin.
fn distance_half_diagonal(scene: &Scene) -> f64 {
    use protrude_gpu::distance_field::{grid_side, DEPTH_SLICES};
    let hf = &scene.heightfield;
    let (w, h) = (grid_side(hf.width()) as f64, grid_side(hf.height()) as f64);
    let dz = scene.height_scale() as f64 / (DEPTH_SLICES - 1) as f64;
    0.5 * ((2.0 / w).powi(2) + (2.0 / h).powi(2) + dz * dz).sqrt()
}

/// The box scene with another heightfield.
fn with_heightfield(heightfield: Heightfield, scale: f32) -> Scene {
    let mut scene = builtin::box_scene(scale).unwrap();
    scene.heightfield = heightfield;
    scene
}

/// Where the pixel's ray crosses the polygon plane, if it does so inside the base quad
/// with the eye above: the pixels the base polygon covers.
fn polygon_point(scene: &Scene, origin: DVec3, dir: DVec3) -> Option<DVec3> {
    if origin.z <= 0.0 || dir.z >= 0.0 {
        return None;
    }
    let a = origin + (-origin.z / dir.z) * dir;
    let uv = scene.base.uv(a.truncate().as_vec2());
    ((0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)).then_some(a)
}

fn clear(frame: &mut Frame, i: usize) {
    frame.class[i] = PixelClass::Background;
    frame.color[i] = Frame::BACKGROUND;
    frame.hit[i] = [0.0, 0.0, 0.0, f32::INFINITY];
}

/// The exact image of the depth-based volume (see the file's documentation).
fn depth_truth(scene: &Scene, cam: &Camera, size: ImageSize) -> Frame {
    let s = scene.height_scale();
    let lift = Vec3::new(0.0, 0.0, s);
    let lifted = Camera { eye: cam.eye + lift, target: cam.target + lift, ..*cam };
    let mut frame = trace(scene, &lifted, size);
    let rays = PixelRays::new(cam, size);
    for y in 0..size.height {
        for x in 0..size.width {
            let i = (y * size.width + x) as usize;
            let (origin, dir) = rays.ray(x, y);
            if polygon_point(scene, origin, dir).is_none() {
                clear(&mut frame, i);
            } else if frame.class[i] != PixelClass::Background {
                frame.hit[i][2] -= s;
            }
        }
    }
    frame
}

/// What Welsh's parallax mapping with offset limiting shows, computed on the CPU:
/// `T' = T + h_sb V.xy` with `h_sb = (h - 1) s` (the bias -s, see parallax_offset.wgsl),
/// the hit at `T'` and depth `h_sb`, a hole where `T'` leaves the texture.
fn parallax_offset_expected(scene: &Scene, cam: &Camera, size: ImageSize) -> Frame {
    let rays = PixelRays::new(cam, size);
    let mut frame = Frame::background(size);
    let s = scene.height_scale() as f64;
    for y in 0..size.height {
        for x in 0..size.width {
            let i = (y * size.width + x) as usize;
            let (origin, dir) = rays.ray(x, y);
            let Some(a) = polygon_point(scene, origin, dir) else { continue };
            let v = (origin - a).normalize();
            let h = scene.heightfield.at_uv(scene.base.uv(a.truncate().as_vec2())) as f64;
            let h_sb = (h - 1.0) * s;
            let p = DVec3::new(a.x + h_sb * v.x, a.y + h_sb * v.y, h_sb);
            let uv = scene.base.uv(p.truncate().as_vec2());
            if !((0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)) {
                continue;
            }
            let c = scene.texture.sample_bilinear(uv);
            let to_u8 = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
            frame.color[i] = [to_u8(c.x), to_u8(c.y), to_u8(c.z), 255];
            frame.class[i] =
                if scene.heightfield.at_uv(uv) > 0.0 { PixelClass::Protrusion } else { PixelClass::Ground };
            frame.hit[i] = [p.x as f32, p.y as f32, p.z as f32, p.distance(origin) as f32];
        }
    }
    frame
}

/// A per-pixel difference over the pixels that show something in both frames.
#[derive(Debug, Clone, Copy)]
struct Deviation {
    mean: f64,
    max: f64,
    pixels: usize,
}

fn deviation(reference: &Frame, test: &Frame, diff: impl Fn(&[f32; 4], &[f32; 4]) -> f64) -> Deviation {
    let (mut sum, mut max, mut pixels) = (0.0, 0.0f64, 0);
    for i in 0..reference.size.pixels() {
        if reference.class[i] == PixelClass::Background || test.class[i] == PixelClass::Background {
            continue;
        }
        let d = diff(&reference.hit[i], &test.hit[i]);
        sum += d;
        max = max.max(d);
        pixels += 1;
    }
    Deviation { mean: if pixels == 0 { 0.0 } else { sum / pixels as f64 }, max, pixels }
}

/// World distance between the points two pixels show.
fn point_distance(a: &[f32; 4], b: &[f32; 4]) -> f64 {
    Vec3::from_slice(a).distance(Vec3::from_slice(b)) as f64
}

/// Difference in z between the points two pixels show.
fn z_distance(a: &[f32; 4], b: &[f32; 4]) -> f64 {
    (a[2] - b[2]).abs() as f64
}

fn settings(linear: u32, binary: u32) -> RenderSettings {
    RenderSettings { march: MarchSettings::new(linear, binary).unwrap(), ..Default::default() }
}

fn render(gpu: &TestGpu, scene: &Scene, cam: &Camera, method: Method, s: &RenderSettings, size: ImageSize) -> Frame {
    gpu.render_with(scene, cam, method, s, size)
}

#[test]
fn on_the_box_every_method_sinks_the_ground_as_table_2_says() {
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let s = scene.height_scale() as f64;
    let cam = orbit(3.4, -60.0, 55.0);
    let truth = trace(&scene, &cam, size);
    let depth = depth_truth(&scene, &cam, size);
    let margin = distance_half_diagonal(&scene);
    for_each_backend(|gpu| {
        for method in DEPTH_BASED {
            let frame = render(gpu, &scene, &cam, method, &RenderSettings::default(), size);
            let against_truth = compare(&truth, &frame).unwrap();
            let against_depth = compare(&depth, &frame).unwrap();
            let hits = deviation(&depth, &frame, point_distance);
            // Ground pixels: where do they lie?
            let ground: Vec<f64> = (0..size.pixels())
                .filter(|&i| frame.class[i] == PixelClass::Ground)
                .map(|i| frame.hit[i][2] as f64)
                .collect();
            let sunk = ground.iter().filter(|z| (**z + s).abs() < 2.0 * margin).count() as f64 / ground.len() as f64;
            eprintln!(
                "[{}] {method}: vs protruded truth: coverage {:.4} flip {:.4} | vs depth truth: coverage {:.4} \
                 flip {:.4} hit {:.4} mean / {:.4} max | ground at z = -s: {:.3} of {} px | fetches {:.2}",
                gpu.name,
                against_truth.coverage_mismatch,
                against_truth.flip_mean,
                against_depth.coverage_mismatch,
                against_depth.flip_mean,
                hits.mean,
                hits.max,
                sunk,
                ground.len(),
                frame.mean_fetches().unwrap(),
            );
            // Table 2, protrusion: every depth-based method is far from the protruded
            // truth (relief measures 0.15 here, every other method about the same).
            if against_truth.coverage_mismatch <= 0.05 {
                let dir = dump(&format!("table2-{}-{method}", gpu.name), &truth, &frame);
                panic!("[{}] {method} is close to the protruded truth; images in {}", gpu.name, dir.display());
            }
            // The ground sinks one height scale below the polygon (within twice the
            // distance map's margin, 0.02): exactly for steep-parallax and relief (the
            // floor is their last linear sample), and for parallax-offset (h_sb = -s on
            // every ground texel). Pom and distance also class some points above the
            // floor as ground: pom's linear intersection at the box's vertical walls
            // lands between the last ground sample and the first box sample, in mid air
            // over a ground texel (measured: 94.4% of its ground pixels on the floor);
            // distance stops short of the walls by design, in front of them, over ground
            // texels, and grazing rays along a wall run out of iterations before they
            // reach it (90.1%). Both backends measure the same; about 5 points of margin.
            let min_sunk = match method {
                Method::Pom => 0.9,
                Method::Distance => 0.85,
                _ => 0.99,
            };
            assert!(sunk > min_sunk, "[{}] {method}: only {sunk:.3} of the ground is at z = -s", gpu.name);
        }
    });
}

#[test]
fn each_method_is_close_to_the_exact_image_of_its_own_depth_volume() {
    // What each method would show if it were exact: the depth volume's exact image.
    // Tolerances: coverage (fraction of the image) and mean hit error (world units,
    // over pixels both frames draw), with the default 32 linear and 8 binary steps.
    // Measured on lavapipe and llvmpipe alike (oblique / low view):
    //   steep-parallax  coverage 0.0001 / 0.0006  hit 0.0009 / 0.0045
    //   pom             coverage 0.0166 / 0.0321  hit 0.0078 / 0.0107
    //   relief          coverage 0.0001 / 0.0006  hit 0.0002 / 0.0014
    //   distance        coverage 0.0237 / 0.0540  hit 0.0051 / 0.0071
    // and allowed about twice the worse of the two. Pom and distance miss the box's
    // walls in the class image (see the test above: their points in front of a wall
    // lie over ground texels), which is most of their coverage mismatch.
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let views = [("oblique", orbit(3.4, -60.0, 55.0)), ("low", orbit(3.2, 30.0, 30.0))];
    for_each_backend(|gpu| {
        for (name, cam) in &views {
            let depth = depth_truth(&scene, cam, size);
            for (method, max_coverage, max_hit) in [
                (Method::SteepParallax, 0.002, 0.01),
                (Method::Pom, 0.065, 0.02),
                (Method::Relief, 0.002, 0.003),
                (Method::Distance, 0.1, 0.015),
            ] {
                let frame = render(gpu, &scene, cam, method, &RenderSettings::default(), size);
                let m = compare(&depth, &frame).unwrap();
                let hits = deviation(&depth, &frame, point_distance);
                eprintln!(
                    "[{}] {name} {method}: coverage {:.4} flip {:.4} hit {:.5} mean {:.4} max",
                    gpu.name, m.coverage_mismatch, m.flip_mean, hits.mean, hits.max
                );
                if std::env::var_os("PROTRUDE_DUMP").is_some() {
                    dump(&format!("table2-depth-{}-{name}-{method}", gpu.name), &depth, &frame);
                }
                if m.coverage_mismatch > max_coverage || hits.mean > max_hit {
                    let dir = dump(&format!("table2-depth-{}-{name}-{method}", gpu.name), &depth, &frame);
                    panic!("[{}] {name} {method}: {m:?} hit {hits:?}; images in {}", gpu.name, dir.display());
                }
            }
        }
    });
}

/// Pom's sample count for a pixel whose polygon point is `a`: trunc(mix(32, 8, V.z)),
/// with the default 32 linear steps (see pom.wgsl).
fn pom_samples(origin: DVec3, a: DVec3) -> u32 {
    let vz = (origin - a).normalize().z;
    (32.0 + (8.0 - 32.0) * vz).floor() as u32
}

/// Whether pom's first sample for this pixel (depth 1/n, not A itself) lies outside the
/// texture, or within `slack` (uv) of leaving it.
fn pom_first_sample_leaves(scene: &Scene, origin: DVec3, a: DVec3, slack: f64) -> bool {
    let depth = scene.height_scale() as f64 / pom_samples(origin, a) as f64;
    let p = a + (a - origin) * (depth / origin.z);
    let uv = scene.base.uv(p.truncate().as_vec2()).as_dvec2();
    !(uv.min_element() > slack && uv.max_element() < 1.0 - slack)
}

#[test]
fn a_heightmap_of_ones_is_plain_texture_mapping() {
    // Depth 0 everywhere: nothing is carved, and every method must show the polygon
    // exactly where texture mapping does: the same classes in every pixel, the same
    // points (to f32 rounding) and the same colours (to one 8-bit step). One
    // published exception: pom never reads A itself (its first sample is one step
    // deep), so where that first sample already lies past the texture's edge, where
    // there is no volume (the heightmap reads 0 outside, as for every method), its ray
    // falls to the floor outside the texture and leaves a hole: a band along the far
    // border, one sample step wide.
    let size = ImageSize::new(160, 120).unwrap();
    let scene = with_heightfield(Heightfield::flat(64, 64, 1.0).unwrap(), 0.5);
    let cams = [orbit(3.0, -50.0, 35.0), orbit(3.0, 120.0, 12.0)];
    for_each_backend(|gpu| {
        for cam in &cams {
            let texture = gpu.render(&scene, cam, Method::Texture, size);
            let rays = PixelRays::new(cam, size);
            for method in DEPTH_BASED {
                let frame = gpu.render(&scene, cam, method, size);
                let (mut differ, mut excused) = (0, 0);
                for y in 0..size.height {
                    for x in 0..size.width {
                        let i = (y * size.width + x) as usize;
                        if frame.class[i] == texture.class[i] {
                            continue;
                        }
                        differ += 1;
                        let (origin, dir) = rays.ray(x, y);
                        let border = polygon_point(&scene, origin, dir)
                            .is_some_and(|a| pom_first_sample_leaves(&scene, origin, a, 1e-3));
                        // Texture mapping's own point rounded out of the texture, right at
                        // the polygon's border (it then reads height 0 there, and so would
                        // the method, and leave a hole).
                        let uv = scene.base.uv(Vec3::from_slice(&texture.hit[i]).truncate());
                        let rounded_out = texture.class[i] != PixelClass::Background
                            && !(uv.min_element() >= 0.0 && uv.max_element() <= 1.0);
                        if (method == Method::Pom && border && frame.class[i] == PixelClass::Background) || rounded_out
                        {
                            excused += 1;
                        }
                    }
                }
                let m = compare(&texture, &frame).unwrap();
                let hits = deviation(&texture, &frame, point_distance);
                eprintln!(
                    "[{}] all ones, {method}: {differ} pixels differ in class ({excused} excused: pom's \
                     border band, rounding at the border), flip {:.5}, hit {:.2e} max over {} px",
                    gpu.name, m.flip_mean, hits.max, hits.pixels
                );
                assert_eq!(differ, excused, "[{}] {method}: {m:?}", gpu.name);
                // The methods compute A back from texture space: f32 rounding only, and
                // the same colours wherever both show the polygon.
                assert!(hits.max < 1e-5, "[{}] {method}: {hits:?}", gpu.name);
                let worst = (0..size.pixels())
                    .filter(|&i| frame.class[i] != PixelClass::Background && texture.class[i] != PixelClass::Background)
                    .flat_map(|i| (0..3).map(move |c| (i, c)))
                    .map(|(i, c)| frame.color[i][c].abs_diff(texture.color[i][c]))
                    .max()
                    .unwrap_or(0);
                // One 8-bit step: the f32 rounding of uv can move the filter's fixed-point
                // weight across a step.
                assert!(worst <= 1, "[{}] {method}: colours differ by {worst}", gpu.name);
            }
        }
    });
}

#[test]
fn a_heightmap_of_zeros_is_a_floor_one_height_scale_down() {
    // Depth 1 everywhere. The searching methods must show the floor z = -s wherever the
    // ray that entered through the polygon reaches it inside the texture, and a hole
    // elsewhere: the exact depth-volume image. Parallax-offset must show the texture
    // shifted by exactly h_sb V.xy = -s V.xy (computed per pixel on the CPU).
    let size = ImageSize::new(160, 120).unwrap();
    let scene = with_heightfield(Heightfield::flat(64, 64, 0.0).unwrap(), 0.5);
    let s = scene.height_scale() as f64;
    let margin = distance_half_diagonal(&scene);
    let cams = [("oblique", orbit(3.0, -50.0, 35.0)), ("grazing", orbit(3.0, 160.0, 15.0))];
    for_each_backend(|gpu| {
        for (name, cam) in &cams {
            let floor = depth_truth(&scene, cam, size);
            let holes = floor.class.iter().filter(|c| **c == PixelClass::Background).count();
            assert!(holes > 0 && holes < size.pixels(), "the view shows both floor and holes");
            for method in SEARCHING {
                let frame = gpu.render(&scene, cam, method, size);
                let m = compare(&floor, &frame).unwrap();
                let along_ray = deviation(&floor, &frame, point_distance);
                let dz = deviation(&floor, &frame, z_distance);
                eprintln!(
                    "[{}] floor {name} {method}: coverage {:.5} flip {:.4} hit {:.2e} mean {:.2e} max, \
                     z {:.2e} mean {:.2e} max",
                    gpu.name, m.coverage_mismatch, m.flip_mean, along_ray.mean, along_ray.max, dz.mean, dz.max
                );
                // Coverage: the holes are where they must be, to within the pixels that
                // the rasteriser and the f64 ray disagree on at the polygon's border.
                assert!(m.coverage_mismatch < 0.002, "[{}] {name} {method}: {m:?}", gpu.name);
                if method == Method::Distance {
                    // Sphere tracing stops short: by the map's conservative margin (half a
                    // voxel diagonal, 0.0098 here) at the most, plus one 8-bit quantum
                    // (s / 255 = 0.002), and by whatever the iterations leave. Where a
                    // slice's centre-to-centre distance exceeds the margin, as here, the
                    // interpolated distance reaches 0 only on the floor itself and the ray
                    // ends closer: measured 0.002 mean. Allow twice the half diagonal in z.
                    assert!(dz.max < 2.0 * margin, "[{}] {name} {method}: z off by {dz:?}", gpu.name);
                } else {
                    // The floor is found exactly (the last linear sample, pom's fallback,
                    // relief's binary search pinned to it): f32 rounding only.
                    assert!(along_ray.max < 1e-4, "[{}] {name} {method}: {along_ray:?}", gpu.name);
                    assert!(m.flip_mean < 0.01, "[{}] {name} {method}: {m:?}", gpu.name);
                }
                // Every hit is on (or, for distance, just above) the floor.
                let off_floor = (0..size.pixels())
                    .filter(|&i| frame.class[i] != PixelClass::Background)
                    .filter(|&i| (frame.hit[i][2] as f64 + s).abs() > 2.0 * margin)
                    .count();
                assert_eq!(off_floor, 0, "[{}] {name} {method}", gpu.name);
            }

            let expected = parallax_offset_expected(&scene, cam, size);
            let frame = gpu.render(&scene, cam, Method::ParallaxOffset, size);
            let m = compare(&expected, &frame).unwrap();
            let hits = deviation(&expected, &frame, point_distance);
            eprintln!(
                "[{}] floor {name} parallax-offset vs T + h_sb V.xy: coverage {:.5} flip {:.4} hit {:.2e} max",
                gpu.name, m.coverage_mismatch, m.flip_mean, hits.max
            );
            assert!(m.coverage_mismatch < 0.002, "[{}] {name}: {m:?}", gpu.name);
            assert!(m.flip_mean < 0.01, "[{}] {name}: {m:?}", gpu.name);
            assert!(hits.max < 1e-4, "[{}] {name}: {hits:?}", gpu.name);
            // And it is not the floor: offset limiting shifts less than the ray would
            // (|V.xy| instead of |V.xy| / V.z), so the searching methods' floor is elsewhere.
            let shift = deviation(&floor, &frame, point_distance);
            assert!(shift.mean > 0.1 * s, "[{}] {name}: parallax-offset shows the exact floor? {shift:?}", gpu.name);
        }
    });
}

#[test]
fn steep_parallax_without_refinement_is_coarser_than_relief() {
    // Eight linear steps: steep-parallax stops up to one step (1/8 of the depth) past
    // the surface; relief refines the same interval with 8 bisections (1/2048).
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let few = settings(8, 8);
    let cams = [("oblique", orbit(3.4, -60.0, 55.0)), ("low", orbit(3.2, 30.0, 30.0))];
    for_each_backend(|gpu| {
        for (name, cam) in &cams {
            let depth = depth_truth(&scene, cam, size);
            let steep = render(gpu, &scene, cam, Method::SteepParallax, &few, size);
            let relief = render(gpu, &scene, cam, Method::Relief, &few, size);
            let pom = render(gpu, &scene, cam, Method::Pom, &few, size);
            let (sd, rd, pd) = (
                deviation(&depth, &steep, point_distance),
                deviation(&depth, &relief, point_distance),
                deviation(&depth, &pom, point_distance),
            );
            let (sm, rm) = (compare(&depth, &steep).unwrap(), compare(&depth, &relief).unwrap());
            eprintln!(
                "[{}] {name}, 8 linear steps: hit error vs the depth truth: steep-parallax {:.5} mean {:.4} max \
                 (coverage {:.4}), pom {:.5} mean, relief {:.5} mean {:.4} max (coverage {:.4})",
                gpu.name, sd.mean, sd.max, sm.coverage_mismatch, pd.mean, rd.mean, rd.max, rm.coverage_mismatch
            );
            // Measured 0.0033 vs 0.00055 (oblique) and 0.0165 vs 0.0041 (low): 4-6x.
            assert!(sd.mean > 2.0 * rd.mean, "[{}] {name}: steep {sd:?} vs relief {rd:?}", gpu.name);
        }
    });
}

#[test]
fn pom_reads_more_samples_at_grazing_angles_than_head_on() {
    // On a heightmap of zeros pom's search never finds the surface, so it reads every
    // one of its n samples, plus the class read and the colour: n + 2 fetches, with
    // n = trunc(mix(n_max, n_min, V.z)), n_max = 32, n_min = 8. Checked per pixel
    // against that formula (V computed on the CPU from the pixel's polygon point).
    let size = ImageSize::new(160, 120).unwrap();
    let scene = with_heightfield(Heightfield::flat(64, 64, 0.0).unwrap(), 0.5);
    let head_on = {
        let mut c = Camera { eye: Vec3::new(0.0, 0.0, 3.0), target: Vec3::ZERO, up: Vec3::Y, ..orbit(3.0, 0.0, 45.0) };
        c.validate().unwrap();
        c.fit_near_plane(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0));
        c
    };
    let grazing = orbit(3.0, -70.0, 12.0);
    for_each_backend(|gpu| {
        let mut means = Vec::new();
        for (name, cam) in [("head-on", &head_on), ("grazing", &grazing)] {
            let frame = gpu.render(&scene, cam, Method::Pom, size);
            let rays = PixelRays::new(cam, size);
            let (mut agree, mut drawn) = (0, 0);
            for y in 0..size.height {
                for x in 0..size.width {
                    let i = (y * size.width + x) as usize;
                    if frame.class[i] == PixelClass::Background {
                        continue;
                    }
                    let (origin, dir) = rays.ray(x, y);
                    let Some(a) = polygon_point(&scene, origin, dir) else { continue };
                    let vz = (origin - a).normalize().z;
                    let n = (32.0 + (8.0 - 32.0) * vz).floor() as u32;
                    drawn += 1;
                    // A V.z right at an integer boundary may round either way in f32.
                    if frame.fetches[i].abs_diff(n + 2) <= u32::from((32.0 - 24.0 * vz).fract() < 1e-3) {
                        agree += 1;
                    }
                }
            }
            let mean = frame.mean_fetches().unwrap();
            eprintln!(
                "[{}] pom {name}: mean fetches {mean:.2}, {agree} of {drawn} pixels read n + 2 exactly",
                gpu.name
            );
            assert!(drawn > 1000, "[{}] {name}: the view shows the floor", gpu.name);
            assert!(agree as f64 > 0.999 * drawn as f64, "[{}] {name}: {agree} of {drawn}", gpu.name);
            means.push(mean);
        }
        // Head-on V.z is about 0.95..1 (n = 8..9), at 12 degrees about 0.2..0.4 (n about
        // 22..27). Measured means: 10.16 and 25.55 reads.
        assert!(means[0] < 12.0 && means[1] > means[0] + 10.0, "[{}] pom fetches {means:?}", gpu.name);
        // For comparison, relief's count does not depend on the view (its linear search
        // stops at the floor, the last sample, then bisects): 33 + 8 + 2 reads.
        let relief = gpu.render(&scene, &grazing, Method::Relief, size).mean_fetches().unwrap();
        eprintln!("[{}] relief grazing: mean fetches {relief:.2}", gpu.name);
    });
}

#[test]
fn distance_field_sphere_tracing_stays_out_of_the_box() {
    // The distance map is conservative at its voxel centres, and between them a step
    // can enter the volume by at most half a voxel diagonal h, in practice under 0.42 h
    // (distance_field.rs). So no ray passes into the box's column by more than that:
    // every hit inside the column's footprint deeper in than h/2 is on its top (z = 0),
    // none below it. Measured: no hit at all deeper in than h/8.
    let size = ImageSize::new(200, 150).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let cam = orbit(3.2, 30.0, 30.0);
    let margin = distance_half_diagonal(&scene);
    for_each_backend(|gpu| {
        let frame = gpu.render(&scene, &cam, Method::Distance, size);
        // The column spans texels [lo, hi) on both axes; inside means deeper in than
        // the allowed overshoot (in texels: 256 over 2 world units), and below the top.
        let (lo, hi) = builtin::BOX_SQUARE_TEXELS;
        let tol = (margin / 2.0 * 256.0 / 2.0) as f32;
        let within = |t: f32| t > lo as f32 + tol && t < hi as f32 - tol;
        let (mut inside, mut shown) = (0, 0);
        for i in 0..size.pixels() {
            if frame.class[i] == PixelClass::Background {
                continue;
            }
            shown += 1;
            let p = Vec3::from_slice(&frame.hit[i]);
            let texel = scene.base.uv(p.truncate()) * 256.0;
            if within(texel.x) && within(texel.y) && p.z < -1e-4 {
                inside += 1;
            }
        }
        eprintln!("[{}] distance: {inside} of {shown} hits inside the box's column", gpu.name);
        assert_eq!(inside, 0, "[{}]", gpu.name);
    });
}

#[test]
fn repeating_textures_fill_every_depth_method_s_holes_at_the_border() {
    // The paper's Fig. 3d: relief mapping as usually deployed, its textures repeating
    // beyond the quad. Seen low over the far border, every depth-based method's search
    // leaves the texture and so leaves holes; with the textures repeating (the
    // distance map built periodic), none does.
    let size = ImageSize::new(160, 120).unwrap();
    let scene = builtin::box_scene(0.5).unwrap();
    let cam = orbit(2.6, -90.0, 24.0);
    let rays = PixelRays::new(&cam, size);
    let holes = |frame: &Frame| {
        (0..size.pixels())
            .filter(|&i| {
                let (x, y) = ((i % size.width as usize) as u32, (i / size.width as usize) as u32);
                let (origin, dir) = rays.ray(x, y);
                // Drawn by the polygon (strictly inside it), yet showing nothing.
                polygon_point(&scene, origin, dir).is_some_and(|a| a.x.abs() < 0.995 && a.y.abs() < 0.995)
                    && frame.class[i] == PixelClass::Background
            })
            .count()
    };
    let repeat = RenderSettings { repeat_textures: true, ..RenderSettings::default() };
    for_each_backend(|gpu| {
        for method in DEPTH_BASED {
            let plain = gpu.render(&scene, &cam, method, size);
            let repeated = gpu.render_with(&scene, &cam, method, &repeat, size);
            let (before, after) = (holes(&plain), holes(&repeated));
            eprintln!("[{}] {method}: {before} holes, {after} with the textures repeating", gpu.name);
            assert!(before > 0, "[{}] {method}: this view should leave holes without repeating", gpu.name);
            assert_eq!(after, 0, "[{}] {method} leaves holes with the textures repeating", gpu.name);
        }
    });
}

#[test]
fn the_distance_field_follows_the_height_scale_and_the_repeat_setting() {
    // A GPU scene carries what its distance field was built from: changing the height
    // scale on it, or asking for repeating textures, draws what a fresh upload of the
    // scene in that state draws, never a stale field.
    let size = ImageSize::new(120, 90).unwrap();
    let cam = orbit(3.0, -60.0, 35.0);
    let repeat = RenderSettings { repeat_textures: true, ..RenderSettings::default() };
    for_each_backend(|gpu| {
        let r = &gpu.renderer;
        let mut reused = r.upload(&builtin::box_scene(0.5).unwrap()).unwrap();
        let _ = r.render(&reused, &cam, Method::Distance, &RenderSettings::default(), size).unwrap();
        reused.set_height_scale(0.8).unwrap();
        let fresh = r.upload(&builtin::box_scene(0.8).unwrap()).unwrap();
        for settings in [RenderSettings::default(), repeat] {
            let a = r.render(&reused, &cam, Method::Distance, &settings, size).unwrap();
            let b = r.render(&fresh, &cam, Method::Distance, &settings, size).unwrap();
            assert_eq!(a.class, b.class, "[{}] repeat {}", gpu.name, settings.repeat_textures);
            assert_eq!(a.color, b.color, "[{}] repeat {}", gpu.name, settings.repeat_textures);
        }
        assert!(reused.set_height_scale(f32::NAN).is_err(), "bad height scales are refused");
    });
}
