//! Tiled ground: the same view drawn as one tile and as many agrees with the exact
//! truth equally well, buildings standing across tile borders are drawn whole and
//! without seams from every side, and textures larger than the device allows are
//! tiled, never refused.

mod common;

use common::{dump, for_each_backend, for_each_backend_with, TestGpu};

use glam::{Vec2, Vec3};
use protrude::{builtin, BaseQuad, Camera, ColorTexture, Frame, Heightfield, ImageSize, Method, PixelClass, Scene};
use protrude_gpu::{GpuError, Tiling};
use protrude_truth::{compare, trace, Metrics};

/// A 60x60 heightmap on a 2x2 quad with buildings placed on the borders of 16-texel
/// tiles: a slab across a vertical border, a tower on a tile corner, a thin wall
/// along a horizontal border, and a stepped block across two borders. 60 is no
/// multiple of the tiles, so the last column and row of tiles are short. The colour
/// texture is twice as fine (120x120) with a texel checker, so its tiles and their
/// aprons are tested apart from the heightmap's.
fn straddling_scene() -> Scene {
    let n = 60u32;
    let mut heights = vec![0.0f32; (n * n) as usize];
    let mut fill = |x0: u32, x1: u32, y0: u32, y1: u32, h: f32| {
        for y in y0..y1 {
            for x in x0..x1 {
                heights[(y * n + x) as usize] = h;
            }
        }
    };
    fill(10, 22, 4, 12, 0.6); // across x = 16
    fill(29, 35, 29, 35, 1.0); // on the corner (32, 32)
    fill(38, 58, 47, 49, 0.45); // a thin wall along y = 48
    fill(4, 20, 40, 60, 0.3); // across x = 16 and y = 48 ...
    fill(8, 18, 44, 52, 0.75); // ... with a taller part on the same corner
    let heightfield = Heightfield::new(n, n, heights).unwrap();
    let c = 2 * n;
    let texels = (0..c * c)
        .map(|i| {
            let (x, y) = (i % c, i / c);
            let v = if (x / 3 + y / 3) % 2 == 0 { 200 } else { 60 };
            [v, (x * 2) as u8, (y * 2) as u8, 255]
        })
        .collect();
    let texture = ColorTexture::new(c, c, texels).unwrap();
    let base = BaseQuad::new(Vec2::splat(-1.0), Vec2::splat(1.0)).unwrap();
    Scene::new("straddling", base, heightfield, texture, 0.5).unwrap()
}

/// The world point of heightmap texel corner `(x, y)` of an `n`-texel scene on `base`.
fn texel_corner(scene: &Scene, x: f32, y: f32) -> Vec3 {
    let n = scene.heightfield.width() as f32;
    scene.base.world(Vec2::new(x / n, y / n)).extend(0.0)
}

fn orbit_about(scene: &Scene, target: Vec3, distance: f32, azimuth: f32, elevation: f32) -> Camera {
    let mut cam = Camera::orbit(target, distance, azimuth, elevation, 40.0).unwrap();
    let (lo, hi) = scene.bounds();
    cam.fit_near_plane(lo, hi);
    cam
}

/// How two renders of one view differ: pixels of another class, and pixels of the
/// same class whose colour differs by more than two 8-bit steps.
struct Agreement {
    class_differs: usize,
    color_differs: usize,
}

impl Agreement {
    /// Whether the frames differ only as f32 rounding makes them: a tile's quad
    /// interpolates the polygon point A from its own corners, so A moves by an ulp or
    /// so between tilings, and where the search's last interval straddles a texel edge
    /// the found point may land on its other side (0.02 m in the city: within the
    /// binary search's precision, and as close to the truth). That moves a few
    /// scattered pixels. A seam would be a line of them along a tile border: in the
    /// views here, hundreds.
    fn within_rounding(&self, size: ImageSize) -> bool {
        self.class_differs * 2000 <= size.pixels() && self.color_differs * 200 <= size.pixels()
    }
}

fn agreement(a: &Frame, b: &Frame) -> Agreement {
    let class_differs = a.class.iter().zip(&b.class).filter(|(x, y)| x != y).count();
    let color_differs = (0..a.class.len())
        .filter(|&i| a.class[i] == b.class[i] && a.class[i] != PixelClass::Background)
        .filter(|&i| (0..3).any(|c| a.color[i][c].abs_diff(b.color[i][c]) > 2))
        .count();
    Agreement { class_differs, color_differs }
}

/// Renders `views` with every tiling and checks each against the one-tile render and
/// the truth: the many-tile frames must score as the one-tile frame does.
fn check_tilings(
    gpu: &TestGpu,
    name: &str,
    scene: &Scene,
    views: &[(&str, Camera, Frame)],
    methods: &[Method],
    tilings: &[Tiling],
    size: ImageSize,
) {
    for (view, cam, truth) in views {
        for &method in methods {
            let one = gpu.render_tiled(scene, cam, method, Tiling::WHOLE, size);
            let m_one = compare(truth, &one).unwrap();
            for &tiling in tilings {
                let many = gpu.render_tiled(scene, cam, method, tiling, size);
                let m_many = compare(truth, &many).unwrap();
                let agree = agreement(&one, &many);
                let label = format!("{}-{name}-{view}-{method}-tiles{}", gpu.name, tiling.tile_texels);
                eprintln!(
                    "[{label}] coverage {:.5} vs one tile {:.5}, flip {:.5} vs {:.5}; {} px of another class, \
                     {} of another colour",
                    m_many.coverage_mismatch,
                    m_one.coverage_mismatch,
                    m_many.flip_mean,
                    m_one.flip_mean,
                    agree.class_differs,
                    agree.color_differs
                );
                let same_score = equally_good(&m_one, &m_many);
                if !agree.within_rounding(size) || !same_score {
                    let dir = dump(&label, &one, &many);
                    for i in (0..one.class.len())
                        .filter(|&i| {
                            one.class[i] != many.class[i]
                                || (0..3).any(|c| one.color[i][c].abs_diff(many.color[i][c]) > 1)
                        })
                        .take(6)
                    {
                        eprintln!(
                            "  pixel ({}, {}): {:?} {:?} {:?} vs {:?} {:?} {:?}",
                            i % size.width as usize,
                            i / size.width as usize,
                            one.class[i],
                            one.color[i],
                            one.hit[i],
                            many.class[i],
                            many.color[i],
                            many.hit[i]
                        );
                    }
                    panic!(
                        "[{label}] tiled render differs from one tile: {} px of another class, {} of another colour, \
                         truth metrics {m_many:?} vs {m_one:?} (images in {})",
                        agree.class_differs,
                        agree.color_differs,
                        dir.display()
                    );
                }
            }
        }
    }
}

/// Whether two frames agree with the truth equally well: within a few pixels along
/// the base polygon's outline, which different tilings rasterise as different
/// triangles (a seam would cost hundreds).
fn equally_good(one: &Metrics, many: &Metrics) -> bool {
    (one.coverage_mismatch - many.coverage_mismatch).abs() < 3e-4
        && (one.flip_mean - many.flip_mean).abs() < 1e-3
        && (one.hit_error_mean - many.hit_error_mean).abs() < 1e-4
}

#[test]
fn buildings_across_tile_borders_are_drawn_whole_from_every_side() {
    let scene = straddling_scene();
    let size = ImageSize::new(160, 120).unwrap();
    let centre = texel_corner(&scene, 32.0, 32.0);
    let mut views: Vec<(String, Camera)> = (0..8)
        .map(|k| {
            let azimuth = -180.0 + 45.0 * k as f32;
            (format!("az{azimuth}"), orbit_about(&scene, centre, 3.2, azimuth, 32.0))
        })
        .collect();
    views.push(("grazing".into(), orbit_about(&scene, centre, 3.4, 20.0, 11.0)));
    views.push(("top-down".into(), orbit_about(&scene, centre, 3.0, 0.0, 89.0)));
    // Close to the tower on the corner where four tiles meet, and to the stepped
    // block's corner, low enough to look along the tile borders.
    views.push(("corner-close".into(), orbit_about(&scene, centre.with_z(0.3), 0.9, -30.0, 24.0)));
    let stepped = texel_corner(&scene, 16.0, 48.0);
    views.push(("stepped-close".into(), orbit_about(&scene, stepped.with_z(0.2), 0.8, 140.0, 28.0)));
    let views: Vec<(&str, Camera, Frame)> =
        views.iter().map(|(n, c)| (n.as_str(), *c, trace(&scene, c, size))).collect();
    // Tiles of 16 put borders through every building, the last column and row short
    // (12 texels). Asked for 13, the heightmap's tiles are 8 (a power of two, for the
    // maximum pyramid; the last ones 4 texels), while the colour tiles are 16 of 120
    // (rounded to a multiple of their 16-texel apron, so their mip levels line up:
    // src/mips.rs), the last ones 8, on every other line of the heightmap's.
    let tilings = [Tiling { tile_texels: 16 }, Tiling { tile_texels: 13 }];
    for_each_backend(|gpu| {
        let uploaded = gpu.renderer.upload_tiled(&scene, tilings[1]).unwrap();
        assert_eq!(uploaded.ground_tiles().counts(), [8, 8], "one base polygon (or box) per 8-texel tile");
        assert_eq!(uploaded.color_tiles().counts(), [8, 8]);
        check_tilings(gpu, "straddling", &scene, &views, Method::ALL, &tilings, size);
    });
}

#[test]
fn the_city_in_tiles_matches_the_city_in_one_piece() {
    let scene = builtin::default_city().unwrap();
    let size = ImageSize::new(240, 180).unwrap();
    let (lo, hi) = scene.bounds();
    let centre = (lo + hi).with_z(0.0) * 0.5;
    // The default tiles (512) meet at the centre: look at that corner from above, from
    // low down across it, and from close by.
    let views = [
        ("oblique", orbit_about(&scene, centre, 900.0, -60.0, 40.0)),
        ("low", orbit_about(&scene, centre, 700.0, 30.0, 14.0)),
        ("close", orbit_about(&scene, centre.with_z(20.0), 160.0, -120.0, 30.0)),
    ];
    let views: Vec<(&str, Camera, Frame)> = views.iter().map(|(n, c)| (*n, *c, trace(&scene, c, size))).collect();
    let tilings = [Tiling::default(), Tiling { tile_texels: 100 }];
    for_each_backend(|gpu| {
        let uploaded = gpu.renderer.upload(&scene).unwrap();
        assert_eq!(uploaded.ground_tiles().counts(), [2, 2], "the city is drawn as tiles by default");
        check_tilings(gpu, "city", &scene, &views, &[Method::ProtrudedSteep, Method::Relief], &tilings, size);
    });
}

#[test]
fn textures_larger_than_the_device_allows_are_tiled_not_refused() {
    // A device that allows 256-texel textures (the city's are 1024) draws the city, in
    // tiles, exactly as a full-sized device draws it in one piece.
    let scene = builtin::default_city().unwrap();
    let size = ImageSize::new(200, 150).unwrap();
    let (lo, hi) = scene.bounds();
    let cam = orbit_about(&scene, (lo + hi).with_z(0.0) * 0.5, 800.0, -35.0, 35.0);
    let methods = [Method::ProtrudedSteep, Method::ProtrudedExact];
    let mut full = Vec::new();
    for_each_backend(|gpu| {
        full.push(methods.map(|m| gpu.render_tiled(&scene, &cam, m, Tiling::WHOLE, size)));
    });
    let mut backend = 0;
    for_each_backend_with(
        |limits| limits.max_texture_dimension_2d = 256,
        |gpu| {
            let uploaded = gpu.renderer.upload_tiled(&scene, Tiling::WHOLE).expect("tiled, never refused");
            // A heightmap layer holds its tile's pyramid beside the heights (1.5 tiles
            // wide): 128-texel tiles in 192-texel layers.
            assert_eq!(uploaded.ground_tiles().counts(), [8, 8]);
            assert_eq!(uploaded.plan().heightmap().layer_size, [192, 128]);
            // The colour layers carry a 16-texel apron: 224-texel tiles in 256-texel layers.
            assert_eq!(uploaded.color_tiles().layer_size(), [256, 256]);
            for (k, &method) in methods.iter().enumerate() {
                let small = gpu.render_tiled(&scene, &cam, method, Tiling::WHOLE, size);
                let agree = agreement(&full[backend][k], &small);
                eprintln!(
                    "[{}] {method} on a 256-texel device: {} px of another class, {} of another colour",
                    gpu.name, agree.class_differs, agree.color_differs
                );
                assert!(agree.within_rounding(size), "[{}] {method}", gpu.name);
            }
            backend += 1;
        },
    );
}

#[test]
fn a_scene_too_large_even_in_tiles_is_a_clear_error() {
    // 256-texel textures and only 8 layers: the 1024x1024 city would need 16.
    let scene = builtin::default_city().unwrap();
    for_each_backend_with(
        |limits| {
            limits.max_texture_dimension_2d = 256;
            limits.max_texture_array_layers = 8;
        },
        |gpu| match gpu.renderer.upload(&scene) {
            Err(e @ GpuError::TextureTooLarge { .. }) => {
                let message = e.to_string();
                assert!(
                    message.contains("heightmap is 1024x1024") && message.contains("8 texture layers"),
                    "{message}"
                );
            }
            Err(e) => panic!("[{}] wrong error: {e}", gpu.name),
            Ok(_) => panic!("[{}] a scene that cannot fit was uploaded", gpu.name),
        },
    );
}
