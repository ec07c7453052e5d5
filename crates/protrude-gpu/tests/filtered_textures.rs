//! Filtered texture and facade lookups (issue 11), on both backends: on a far oblique
//! view, where roofs, ground and facades cover many texels a pixel, `protruded-exact`
//! with mip-mapped lookups is much closer (FLIP) to a supersampled truth than with the
//! unfiltered one; on a near view, where texels are larger than pixels, filtering
//! changes next to nothing.

mod common;

use common::{dump, for_each_backend, output_dir};
use glam::{Vec2, Vec3};
use protrude::{
    BaseQuad, Camera, ColorTexture, Heightfield, ImageSize, Lighting, Method, PixelClass, RenderSettings, Scene,
    TextureFilter,
};
use protrude_truth::compare;
use protrude_truth::measure::with_facades;

/// Blocks of several heights on a 96 x 96 grid, with a fine, high-contrast colour
/// texture (4 texels a heightmap texel: streets, roofs and noise), so a far view
/// aliases badly unfiltered.
fn scene() -> Scene {
    let n = 96u32;
    let values = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            let (bx, by) = (x / 12, y / 12);
            let inside = x % 12 >= 2 && x % 12 < 10 && y % 12 >= 2 && y % 12 < 10;
            if inside {
                0.2 + 0.1 * ((bx * 7 + by * 3) % 7) as f32
            } else {
                0.0
            }
        })
        .collect();
    let heightfield = Heightfield::new(n, n, values).unwrap();
    let t = 4 * n;
    let mut state: u32 = 0x9e37_79b9;
    let texels = (0..t * t)
        .map(|i| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let (x, y) = (i % t, i / t);
            let check: u32 = if (x / 2 + y / 2) % 2 == 0 { 200 } else { 40 };
            let noise = (state >> 24) / 5;
            [(check + noise) as u8, (check / 2 + noise) as u8, (255 - check) as u8, 255]
        })
        .collect();
    let texture = ColorTexture::new(t, t, texels).unwrap();
    let base = BaseQuad::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0)).unwrap();
    Scene::new("filter", base, heightfield, texture, 0.4).unwrap()
}

fn camera(scene: &Scene, eye: Vec3, target: Vec3) -> Camera {
    let mut cam = Camera::new(eye, target, 40.0).unwrap();
    let (lo, hi) = scene.bounds();
    cam.fit_near_plane(lo, hi);
    cam
}

fn settings(filter: TextureFilter) -> RenderSettings {
    RenderSettings { filter, ..Default::default() }
}

#[test]
fn mip_lookups_beat_nearest_ones_on_a_far_oblique_view() {
    let scene = scene();
    let size = ImageSize::new(160, 120).unwrap();
    let cam = camera(&scene, Vec3::new(0.9, -2.7, 0.9), Vec3::new(0.0, 0.25, 0.0));
    let reference = with_facades(&scene, &cam, size, Lighting::UNLIT, 4);
    for_each_backend(|gpu| {
        let nearest = gpu.render_with(&scene, &cam, Method::ProtrudedExact, &settings(TextureFilter::Nearest), size);
        let mip = gpu.render_with(&scene, &cam, Method::ProtrudedExact, &settings(TextureFilter::Mip), size);
        let (n, m) = (compare(&reference, &nearest).unwrap(), compare(&reference, &mip).unwrap());
        eprintln!(
            "[{}] far oblique: FLIP nearest {:.4}, mip {:.4} ({:.0} % lower); coverage {:.5} / {:.5}",
            gpu.name,
            n.flip_mean,
            m.flip_mean,
            100.0 * (1.0 - m.flip_mean / n.flip_mean),
            n.coverage_mismatch,
            m.coverage_mismatch
        );
        let _ = mip.color_image().save(output_dir().join(format!("filter-far-{}-mip.png", gpu.name)));
        let _ = nearest.color_image().save(output_dir().join(format!("filter-far-{}-nearest.png", gpu.name)));
        let _ = reference.color_image().save(output_dir().join("filter-far-truth.png"));
        assert_eq!(n.coverage_mismatch, m.coverage_mismatch, "[{}] filtering changes no class", gpu.name);
        if m.flip_mean >= 0.7 * n.flip_mean {
            dump(&format!("filter-far-{}", gpu.name), &reference, &mip);
            panic!("[{}] FLIP with mip {:.4} is not below 0.7 x nearest's {:.4}", gpu.name, m.flip_mean, n.flip_mean);
        }
    });
}

#[test]
fn near_views_are_unchanged_by_filtering() {
    // From close over the blocks, a texel of the colour texture is wider than a pixel:
    // the footprint is under a texel and the mip lookup reads level 0 once, as the
    // nearest one does. (The facades' panels are far finer than the colour texture,
    // so walls are minified even here: they are left out.)
    let scene = scene();
    let size = ImageSize::new(120, 90).unwrap();
    let cam = camera(&scene, Vec3::new(0.1, -0.08, 0.42), Vec3::new(0.1, 0.02, 0.0));
    for_each_backend(|gpu| {
        let nearest = gpu.render_with(&scene, &cam, Method::ProtrudedExact, &settings(TextureFilter::Nearest), size);
        let mip = gpu.render_with(&scene, &cam, Method::ProtrudedExact, &settings(TextureFilter::Mip), size);
        assert_eq!(nearest.class, mip.class, "[{}] filtering changes no class", gpu.name);
        let tops: Vec<usize> = (0..size.pixels())
            .filter(|&i| matches!(nearest.class[i], PixelClass::Ground | PixelClass::Protrusion))
            .collect();
        let differing = tops
            .iter()
            .filter(|&&i| nearest.color[i].iter().zip(&mip.color[i]).any(|(x, y)| x.abs_diff(*y) > 2))
            .count();
        eprintln!("[{}] near: {differing} of {} ground and roof pixels differ by more than 2", gpu.name, tops.len());
        assert!(tops.len() > size.pixels() / 2, "[{}] the view shows mostly tops", gpu.name);
        if differing > tops.len() / 100 {
            dump(&format!("filter-near-{}", gpu.name), &nearest, &mip);
            panic!("[{}] filtering changed a near view: {differing} pixels", gpu.name);
        }
    });
}

#[test]
fn mip_levels_do_not_seam_at_tile_borders() {
    // The same far view from one tile and from tiles of 100 texels (colour tiles of 96,
    // a multiple of the apron): every mip level reads what one big texture holds, so
    // the images agree to rounding.
    let scene = scene();
    let size = ImageSize::new(160, 120).unwrap();
    let cam = camera(&scene, Vec3::new(0.9, -2.7, 0.9), Vec3::new(0.0, 0.25, 0.0));
    let mip = settings(TextureFilter::Mip);
    for_each_backend(|gpu| {
        let render = |tile_texels: u32| {
            let uploaded = gpu.renderer.upload_tiled(&scene, protrude_gpu::Tiling { tile_texels }).expect("upload");
            gpu.renderer.render(&uploaded, &cam, Method::ProtrudedExact, &mip, size).expect("render")
        };
        let (whole, tiled) = (render(u32::MAX), render(100));
        let differing = (0..size.pixels())
            .filter(|&i| whole.color[i].iter().zip(&tiled.color[i]).any(|(x, y)| x.abs_diff(*y) > 1))
            .count();
        eprintln!("[{}] tiles of 100 vs one: {differing} pixels differ by more than 1", gpu.name);
        if differing > size.pixels() / 200 {
            dump(&format!("filter-tiles-{}", gpu.name), &whole, &tiled);
            panic!("[{}] mip-mapped tiles seam: {differing} pixels", gpu.name);
        }
    });
}
