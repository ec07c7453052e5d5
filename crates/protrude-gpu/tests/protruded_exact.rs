//! `protruded-exact` against the exact ground truth, on both backends: random
//! heightfields (thin features, tall and flat blocks, rough roofs) from random
//! cameras, eyes inside the volume, at street level, in a courtyard and below the base
//! plane included; fields of 1-texel poles and walls, where every pole the truth shows
//! must be shown; ground tiles; and the maximum pyramid checked against a CPU
//! reduction.
//!
//! The targets (issue 9): class mismatch at most 0.1 %, wall/roof accuracy at least
//! 99.5 %, hit error at most 1e-3, and no pixel at the traversal's safety cap.

mod common;

use common::random::{random_camera, random_scene, Kind, Placement, Rng};
use common::{dump, for_each_backend, TestGpu};
use glam::{Vec2, Vec3};
use protrude::{BaseQuad, Camera, ColorTexture, Frame, Heightfield, ImageSize, Lighting, Method, PixelClass, Scene};
use protrude_gpu::Tiling;
use protrude_truth::measure::with_facades;
use protrude_truth::{compare, Metrics};

/// Renders one view with `protruded-exact` in `tiling`, checks it against the truth
/// (the targets), and returns its metrics.
fn check_view(gpu: &TestGpu, label: &str, scene: &Scene, cam: &Camera, tiling: Tiling, size: ImageSize) -> Metrics {
    let truth = with_facades(scene, cam, size, Lighting::UNLIT, 1);
    let gpu_scene = gpu.renderer.upload_tiled(scene, tiling).expect("upload");
    let frame = gpu
        .renderer
        .render(&gpu_scene, cam, Method::ProtrudedExact, &Default::default(), size)
        .unwrap_or_else(|e| panic!("[{}] {label}: {e}", gpu.name));
    let m = compare(&truth, &frame).unwrap();
    let capped = frame.pixels_at_cap(gpu_scene.iteration_cap());
    // Wall/roof labels wrong, over the pixels that show a protrusion in both.
    let protrusion = |c: PixelClass| matches!(c, PixelClass::Protrusion | PixelClass::Wall);
    let both = (0..truth.class.len()).filter(|&i| protrusion(truth.class[i]) && protrusion(frame.class[i]));
    let (shown, mislabelled) =
        both.fold((0, 0), |(n, bad), i| (n + 1, bad + usize::from(truth.class[i] != frame.class[i])));
    let (mean_it, max_it) = frame.iteration_stats().unwrap_or((0.0, 0));
    let ok = m.coverage_mismatch <= 0.001
        && (mislabelled as f64 <= 0.005 * shown as f64 || mislabelled <= 1)
        && m.hit_error_mean <= 1e-3
        && capped == 0;
    eprintln!(
        "[{}] {label}: coverage {:.5} walls {mislabelled}/{shown} hit {:.2e} flip {:.4} iterations {mean_it:.1} (max \
         {max_it}) capped {capped}",
        gpu.name, m.coverage_mismatch, m.hit_error_mean, m.flip_mean
    );
    if !ok {
        let dir = dump(&format!("exact-{}-{label}", gpu.name), &truth, &frame);
        let mut worst: Vec<(f32, usize)> = (0..truth.hit.len())
            .filter(|&i| truth.class[i] != PixelClass::Background && frame.class[i] != PixelClass::Background)
            .map(|i| ((truth.hit[i][3] - frame.hit[i][3]).abs() / truth.hit[i][3].max(1e-9), i))
            .collect();
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        for &(e, i) in worst.iter().take(5) {
            eprintln!(
                "  pixel {i}: relative distance error {e:.2e}: truth {:?} {:?}, GPU {:?} {:?}",
                truth.class[i], truth.hit[i], frame.class[i], frame.hit[i]
            );
        }
        panic!(
            "[{}] {label}: over the targets: {m:?}, {mislabelled}/{shown} mislabelled, {capped} capped; images in {}",
            gpu.name,
            dir.display()
        );
    }
    m
}

#[test]
fn random_heightfields_from_random_cameras_match_the_truth() {
    // Six scenes of odd and even sizes, twelve cameras each. PROTRUDE_RANDOM_SCENES=N
    // adds N more scenes of random kinds, sizes and ground tilings (a longer sweep for
    // a developer's machine; CI runs the six).
    let size = ImageSize::new(96, 72).unwrap();
    let mut rng = Rng::new(0x5eed_0001);
    let mut cases = Vec::new();
    use Placement::*;
    let placements = [Orbit, Orbit, Orbit, Orbit, Orbit, Inside, Inside, Inside, Street, Street, Below, Below];
    let mut scenes: Vec<(Kind, u32, u32, Tiling)> = [
        (Kind::Thin, 48, 40),
        (Kind::Blocks, 64, 64),
        (Kind::Rough, 40, 56),
        (Kind::Thin, 100, 37),
        (Kind::Blocks, 33, 90),
        (Kind::Rough, 128, 128),
    ]
    .into_iter()
    .map(|(k, w, h)| (k, w, h, Tiling::default()))
    .collect();
    let extra: usize = std::env::var("PROTRUDE_RANDOM_SCENES").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
    for _ in 0..extra {
        let kind = [Kind::Thin, Kind::Blocks, Kind::Rough][rng.int(0, 2) as usize];
        let tiling = Tiling { tile_texels: [8, 16, 32, 512][rng.int(0, 3) as usize] };
        scenes.push((kind, rng.int(9, 130), rng.int(9, 130), tiling));
    }
    for (kind, w, h, tiling) in scenes {
        let scene = random_scene(&mut rng, kind, w, h);
        for placement in placements {
            let cam = random_camera(&mut rng, &scene, placement);
            let label = format!("{kind:?}-{w}x{h}-tiles{}-{placement:?}-{}", tiling.tile_texels, cases.len());
            cases.push((label, scene.clone(), cam, tiling));
        }
    }
    for_each_backend(|gpu| {
        for (label, scene, cam, tiling) in &cases {
            check_view(gpu, label, scene, cam, *tiling, size);
        }
    });
}

#[test]
fn beams_skip_only_empty_space() {
    // The beams pass (protrude_gpu::beams) moves where each pixel's walk starts, never
    // what it meets: with and without it, every pixel shows the same class at the same
    // point, from every kind of eye (the pass runs for those inside the volume's box:
    // protrude_gpu::beams::pays), in one tile and in tiles of 16 (rays whose beam
    // crosses tile borders), at a size that leaves part blocks at the edges. From
    // inside the volume, where rays cross open cells before they come near a column,
    // the pixels' walks take fewer steps.
    let size = ImageSize::new(100, 70).unwrap();
    let mut rng = Rng::new(0x5eed_00b3);
    use Placement::*;
    let placements = [Orbit, Orbit, Orbit, Inside, Open, Street, Street, Below];
    let scenes: Vec<(Scene, Tiling)> =
        [(Kind::Thin, 64, 48, 512), (Kind::Blocks, 80, 64, 16), (Kind::Rough, 48, 48, 512)]
            .into_iter()
            .map(|(kind, w, h, tile)| (random_scene(&mut rng, kind, w, h), Tiling { tile_texels: tile }))
            .collect();
    let cases: Vec<(usize, Placement, Camera)> = (0..scenes.len())
        .flat_map(|i| placements.iter().map(move |&p| (i, p)))
        .map(|(i, p)| (i, p, random_camera(&mut rng, &scenes[i].0, p)))
        .collect();
    for_each_backend(|gpu| {
        let (mut with_steps, mut without_steps) = (0u64, 0u64);
        for (n, (i, placement, cam)) in cases.iter().enumerate() {
            let (scene, tiling) = &scenes[*i];
            let uploaded = gpu.renderer.upload_tiled(scene, *tiling).expect("upload");
            let render = |beams| {
                let settings = protrude::RenderSettings { beams, ..Default::default() };
                gpu.renderer.render(&uploaded, cam, Method::ProtrudedExact, &settings, size).expect("render")
            };
            let (with, without) = (render(true), render(false));
            let label = format!("[{}] case {n} ({placement:?})", gpu.name);
            for p in 0..with.class.len() {
                assert_eq!(with.class[p], without.class[p], "{label}: pixel {p}'s class");
                let (a, b) = (with.hit[p], without.hit[p]);
                let close = (0..4).all(|k| a[k] == b[k] || (a[k] - b[k]).abs() <= 1e-5 * (1.0 + b[k].abs()));
                assert!(close, "{label}: pixel {p} shows {a:?} with the beams, {b:?} without");
            }
            if matches!(placement, Inside | Open | Street) {
                with_steps += with.iterations.iter().map(|&n| u64::from(n)).sum::<u64>();
                without_steps += without.iterations.iter().map(|&n| u64::from(n)).sum::<u64>();
            }
        }
        eprintln!("[{}] steps from inside the volume: {with_steps} with the beams, {without_steps} without", gpu.name);
        assert!(with_steps < without_steps, "[{}] the beams saved no steps from inside the volume", gpu.name);
    });
}

#[test]
fn ground_tiles_change_nothing_the_truth_can_see() {
    // 64x48 in tiles of 16 (4x3 boxes) and of 8 (8x6): rays cross many boxes, and
    // blocks stand across their borders.
    let size = ImageSize::new(96, 72).unwrap();
    let mut rng = Rng::new(0x5eed_0002);
    let scene = random_scene(&mut rng, Kind::Blocks, 64, 48);
    let cams: Vec<Camera> = [Placement::Orbit, Placement::Orbit, Placement::Street, Placement::Inside]
        .iter()
        .map(|&p| random_camera(&mut rng, &scene, p))
        .collect();
    for_each_backend(|gpu| {
        for tile in [16, 8] {
            let uploaded = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: tile }).unwrap();
            assert_eq!(uploaded.ground_tiles().counts(), [64 / tile, 48 / tile]);
            for (i, cam) in cams.iter().enumerate() {
                check_view(gpu, &format!("tiles{tile}-{i}"), &scene, cam, Tiling { tile_texels: tile }, size);
            }
        }
    });
}

#[test]
fn flat_blocks_met_at_coarse_levels_match_the_truth() {
    // Random blocks at 24x20, each texel made 8x8 (192x160 in tiles of 64, short last
    // ones): the walk meets roofs, walls and ground as flat cells of levels 1 to 3 and
    // intersects them there, without descending; the truth walks texel by texel.
    let size = ImageSize::new(96, 72).unwrap();
    let mut rng = Rng::new(0x5eed_0004);
    let small = random_scene(&mut rng, Kind::Blocks, 24, 20);
    let k = 8;
    let hf = &small.heightfield;
    let heightfield = Heightfield::from_fn(24 * k, 20 * k, |x, y| hf.at(x / k, y / k)).unwrap();
    let scene = Scene::new("upsampled", small.base, heightfield, small.texture.clone(), small.height_scale()).unwrap();
    use Placement::*;
    let cams: Vec<Camera> = [Orbit, Orbit, Orbit, Orbit, Inside, Street, Street, Below]
        .iter()
        .map(|&p| random_camera(&mut rng, &scene, p))
        .collect();
    for_each_backend(|gpu| {
        for (i, cam) in cams.iter().enumerate() {
            check_view(gpu, &format!("upsampled-{i}"), &scene, cam, Tiling { tile_texels: 64 }, size);
        }
    });
}

/// A field of 1-texel poles and 1-texel-thick walls: the texels that are raised.
fn pole_field() -> (Scene, Vec<(u32, u32)>) {
    let n = 64u32;
    let mut heights = vec![0.0f32; (n * n) as usize];
    let mut raised = Vec::new();
    for j in (3..n - 3).step_by(6) {
        for i in (3..n - 3).step_by(6) {
            heights[(j * n + i) as usize] = 0.3 + 0.6 * (((i * 7 + j * 13) % 10) as f32 / 10.0);
            raised.push((i, j));
        }
    }
    // Two 1-texel-thick walls, one along each axis.
    for k in 5..40 {
        heights[(40 * n + k) as usize] = 0.5;
        heights[(k * n + 50) as usize] = 0.7;
    }
    let heightfield = Heightfield::new(n, n, heights).unwrap();
    let texture = ColorTexture::from_fn(n, n, |i, j| [(i * 4) as u8, (j * 4) as u8, 128, 255]).unwrap();
    (Scene::new("poles", BaseQuad::UNIT, heightfield, texture, 0.6).unwrap(), raised)
}

/// The raised texels `frame` shows some part of (a point above the ground within the
/// texel's cell, walls on its border included).
fn poles_shown(scene: &Scene, frame: &Frame, poles: &[(u32, u32)]) -> Vec<bool> {
    let n = scene.heightfield.width() as f32;
    let mut shown = vec![false; poles.len()];
    for (i, hit) in frame.hit.iter().enumerate() {
        if frame.class[i] == PixelClass::Background || hit[2] <= 1e-5 {
            continue;
        }
        let uv = scene.base.uv(Vec2::new(hit[0], hit[1])) * n;
        for (k, &(pi, pj)) in poles.iter().enumerate() {
            let e = 1e-3;
            if uv.x >= pi as f32 - e
                && uv.x <= pi as f32 + 1.0 + e
                && uv.y >= pj as f32 - e
                && uv.y <= pj as f32 + 1.0 + e
            {
                shown[k] = true;
            }
        }
    }
    shown
}

#[test]
fn every_thin_pole_the_truth_shows_is_shown() {
    let (scene, poles) = pole_field();
    let size = ImageSize::new(200, 150).unwrap();
    let views: Vec<Camera> = [(20.0f32, -60.0f32), (30.0, 25.0), (40.0, 150.0)]
        .iter()
        .map(|&(el, az)| {
            let mut c = Camera::orbit(Vec3::new(0.0, 0.0, 0.1), 3.0, az, el, 40.0).unwrap();
            let (lo, hi) = scene.bounds();
            c.fit_near_plane(lo, hi);
            c
        })
        .collect();
    for_each_backend(|gpu| {
        for (k, cam) in views.iter().enumerate() {
            let truth = with_facades(&scene, cam, size, Lighting::UNLIT, 1);
            let want = poles_shown(&scene, &truth, &poles);
            let exact = gpu.render(&scene, cam, Method::ProtrudedExact, size);
            let got = poles_shown(&scene, &exact, &poles);
            let aux = gpu.render(&scene, cam, Method::ProtrudedAux, size);
            let aux_got = poles_shown(&scene, &aux, &poles);
            let missed = want.iter().zip(&got).filter(|(w, g)| **w && !**g).count();
            let aux_missed = want.iter().zip(&aux_got).filter(|(w, g)| **w && !**g).count();
            let m_aux = compare(&truth, &aux).unwrap();
            eprintln!(
                "[{}] poles view {k}: truth shows {} poles; exact misses {missed}, protruded-aux (32+8) misses \
                 {aux_missed} with coverage {:.4}",
                gpu.name,
                want.iter().filter(|w| **w).count(),
                m_aux.coverage_mismatch
            );
            assert_eq!(missed, 0, "[{}] view {k}", gpu.name);
            check_view(gpu, &format!("poles-{k}"), &scene, cam, Tiling::default(), size);
        }
    });
}

/// City blocks with streets between them and a courtyard in one block: the eye one
/// to two storeys above a street, looking along it, and standing in the courtyard.
fn street_scene() -> Scene {
    let n = 72u32;
    let street = 6u32;
    let block = 18u32;
    let heightfield = Heightfield::from_fn(n, n, |i, j| {
        let (bi, bj) = (i % (block + street), j % (block + street));
        if bi < street || bj < street {
            return 0.0;
        }
        let (ci, cj) = (i / (block + street), j / (block + street));
        // The middle block has a courtyard.
        if (ci, cj) == (1, 1)
            && (street + 5..street + block - 5).contains(&bi)
            && (street + 5..street + block - 5).contains(&bj)
        {
            return 0.0;
        }
        let base = 0.3 + 0.15 * ((ci * 3 + cj * 5) % 4) as f32;
        // Separate buildings within a block, of different heights.
        base + if (bi + bj) % 9 < 4 { 0.12 } else { 0.0 }
    })
    .unwrap();
    let texture = ColorTexture::from_fn(n * 2, n * 2, |x, y| [(x * 3) as u8, (y * 3) as u8, 90, 255]).unwrap();
    let base = BaseQuad::new(Vec2::splat(0.0), Vec2::splat(72.0)).unwrap();
    // Metres: 1 m texels, the tallest building 40 m.
    Scene::new("streets", base, heightfield, texture, 40.0).unwrap()
}

#[test]
fn street_level_and_courtyard_eyes_see_whole_buildings() {
    let scene = street_scene();
    let size = ImageSize::new(120, 90).unwrap();
    let (lo, hi) = scene.bounds();
    let view = |eye: Vec3, target: Vec3| {
        let mut c = Camera::new(eye, target, 60.0).unwrap();
        c.fit_near_plane(lo, hi);
        c
    };
    // Texel (x, y) is at world (x + 0.5, 72 - y - 0.5); the streets are x, y in 0..6,
    // 24..30, 48..54.
    let views = [
        ("along-street-3m", view(Vec3::new(27.0, 2.0, 3.0), Vec3::new(27.0, 70.0, 6.0))),
        ("along-street-6m", view(Vec3::new(2.0, 45.0, 6.0), Vec3::new(70.0, 45.0, 8.0))),
        ("up-a-facade", view(Vec3::new(27.0, 36.0, 1.5), Vec3::new(34.0, 36.0, 30.0))),
        ("courtyard", view(Vec3::new(36.0, 36.0, 2.0), Vec3::new(40.0, 38.0, 14.0))),
        ("crossing", view(Vec3::new(27.0, 45.0, 4.5), Vec3::new(50.0, 30.0, 3.0))),
    ];
    for_each_backend(|gpu| {
        for (name, cam) in &views {
            let m = check_view(gpu, name, &scene, cam, Tiling::default(), size);
            // The paper's search from the same eye, for the record (its §6 limit).
            let truth = with_facades(&scene, cam, size, Lighting::UNLIT, 1);
            let steep = compare(&truth, &gpu.render(&scene, cam, Method::ProtrudedSteep, size)).unwrap();
            eprintln!(
                "[{}] {name}: protruded-steep coverage {:.4} wall acc {:.3}; exact {:.5}",
                gpu.name, steep.coverage_mismatch, steep.wall_accuracy, m.coverage_mismatch
            );
        }
    });
}

#[test]
fn the_pyramid_on_the_gpu_is_the_maximum_of_the_texels_under_each_cell() {
    // 70x50 in tiles of 16: short last tiles, whose padding must count as 0.
    let mut rng = Rng::new(0x5eed_0003);
    let scene = random_scene(&mut rng, Kind::Rough, 70, 50);
    let hf = &scene.heightfield;
    for_each_backend(|gpu| {
        let gpu_scene = gpu.renderer.upload_tiled(&scene, Tiling { tile_texels: 16 }).unwrap();
        let grid = *gpu_scene.ground_tiles();
        assert_eq!(grid.counts(), [5, 4]);
        for layer in 0..grid.tile_count() {
            let ([x0, y0], _) = grid.texel_range(layer);
            for level in 0..5u32 {
                let stored = gpu_scene.read_height_level(gpu.renderer.context(), layer, level).unwrap();
                let (span, n) = (1u32 << level, 16u32 >> level);
                assert_eq!(stored.len() as u32, n * n);
                for j in 0..n {
                    for i in 0..n {
                        let (mut expect, mut low) = (0.0f32, f32::MAX);
                        for y in y0 + j * span..y0 + (j + 1) * span {
                            for x in x0 + i * span..x0 + (i + 1) * span {
                                let h = if x < hf.width() && y < hf.height() { hf.at(x, y) } else { 0.0 };
                                (expect, low) = (expect.max(h), low.min(h));
                            }
                        }
                        let (inside, got) =
                            (x0 + i * span < hf.width() && y0 + j * span < hf.height(), stored[(j * n + i) as usize]);
                        if level == 0 && !inside {
                            continue; // level 0's padding is never read
                        }
                        let want = (expect, expect == low);
                        assert_eq!(got, want, "[{}] layer {layer} level {level} cell ({i}, {j})", gpu.name);
                    }
                }
            }
        }
        assert_eq!(gpu_scene.height_level0_bytes() * 3, gpu_scene.heightmap_bytes() * 2, "the pyramid adds half");
    });
}

#[test]
fn each_facade_style_written_is_the_style_drawn() {
    // One building per facade style, side by side, each with its style and storey
    // height in the facade map as the importer writes it: the walls the GPU draws are
    // the truth's (which paints each style from the atlas), building by building.
    use protrude::facade::{FacadeTexel, FACADE_STYLES};
    let n = 8 * FACADE_STYLES + 4;
    let style_at = |i: u32| (i >= 2 && i < n - 2 && (i - 2) % 8 < 6).then(|| (i - 2) / 8 + 1);
    let heightfield =
        Heightfield::from_fn(n, 12, |i, j| if (3..9).contains(&j) && style_at(i).is_some() { 0.8 } else { 0.0 })
            .unwrap();
    let texture = ColorTexture::from_fn(n, 12, |_, _| [90, 90, 90, 255]).unwrap();
    let facade = ColorTexture::from_fn(n, 12, |i, _| match style_at(i) {
        Some(style) => FacadeTexel::new(style, 1.5, 4).unwrap().encode(),
        None => protrude::facade::NO_FACADE,
    })
    .unwrap();
    let base = BaseQuad::new(Vec2::new(0.0, 0.0), Vec2::new(n as f32, 12.0)).unwrap();
    let mut scene = Scene::new("styles", base, heightfield, texture, 7.5).unwrap();
    scene.set_facade_map(Some(facade)).unwrap();
    let (lo, hi) = scene.bounds();
    let mut cam =
        Camera::new(Vec3::new(n as f32 / 2.0, -30.0, 9.0), Vec3::new(n as f32 / 2.0, 6.0, 3.0), 45.0).unwrap();
    cam.fit_near_plane(lo, hi);
    let size = ImageSize::new(240, 90).unwrap();
    let truth = with_facades(&scene, &cam, size, Lighting::UNLIT, 1);
    for_each_backend(|gpu| {
        let frame = gpu.render(&scene, &cam, Method::ProtrudedExact, size);
        // Per style: the mean colour of the wall pixels of its building.
        let mean = |f: &Frame, style: u32| {
            let (mut sum, mut k) = ([0.0f64; 3], 0usize);
            for i in 0..f.class.len() {
                let x = f.hit[i][0];
                if f.class[i] == PixelClass::Wall && style_at(x.clamp(0.0, n as f32 - 1.0) as u32) == Some(style) {
                    (0..3).for_each(|c| sum[c] += f.color[i][c] as f64);
                    k += 1;
                }
            }
            (sum.map(|v| v / k.max(1) as f64), k)
        };
        let mut seen: Vec<[f64; 3]> = Vec::new();
        for style in 1..=FACADE_STYLES {
            let ((got, ng), (want, nw)) = (mean(&frame, style), mean(&truth, style));
            assert!(ng > 50 && nw > 50, "[{}] style {style}: {ng} / {nw} wall pixels", gpu.name);
            let d = (0..3).map(|c| (got[c] - want[c]).abs()).fold(0.0, f64::max);
            assert!(d < 6.0, "[{}] style {style} drawn {got:?}, written {want:?}", gpu.name);
            assert!(
                seen.iter().all(|s| (0..3).any(|c| (s[c] - got[c]).abs() > 8.0)),
                "[{}] style {style} repeats another",
                gpu.name
            );
            seen.push(got);
        }
    });
}
