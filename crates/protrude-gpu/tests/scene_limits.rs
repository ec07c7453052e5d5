//! Validation that holds downstream: every scene the limits of `protrude::scene` accept
//! (base quads from a millimetre to 2000 km a side, off the origin, of any aspect, height
//! scales from 10⁻⁶ to 10³ times the larger side) derives every quantity the renderers
//! use without a panic, and finite in f32: the bounds, every named view's camera, its
//! near plane, matrix and pixel rays, the extended polygon and auxiliary faces (§3.2),
//! the texel sizes, the tile plans and the frame uniforms of every method.
//!
//! A property test (proptest, seeded, so every run draws the same scenes), on the
//! first backend with an adapter.

mod common;

use glam::Vec2;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use protrude::random::Rng;
use protrude::scene::{MAX_COORDINATE, MAX_OFFSET_RATIO, MAX_RELATIVE_HEIGHT_SCALE, MIN_RELATIVE_HEIGHT_SCALE};
use protrude::views::{self, LOW_OBLIQUE};
use protrude::{BaseQuad, Camera, ColorTexture, Heightfield, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::uniforms::FrameUniforms;
use protrude_gpu::Renderer;

/// What a random scene is drawn from: sizes as powers of ten, offsets and the height
/// scale as fractions of what the limits allow.
#[derive(Clone, Debug)]
struct Recipe {
    /// Heightmap width and height in texels.
    texels: (u32, u32),
    seed: u64,
    log_side: [f64; 2],
    offset: [f64; 2],
    log_height: f64,
    ground: f32,
}

fn recipes() -> impl Strategy<Value = Recipe> {
    (
        1u32..40,
        1u32..40,
        any::<u64>(),
        (-3.0f64..6.3, -3.0f64..6.3),
        (-1.0f64..=1.0, -1.0f64..=1.0),
        0.0f64..=1.0,
        0.0f32..=1.0,
    )
        .prop_map(|(width, height, seed, (sx, sy), (ox, oy), log_height, ground)| Recipe {
            texels: (width, height),
            seed,
            log_side: [sx, sy],
            offset: [ox, oy],
            log_height,
            ground,
        })
}

/// The scene of a recipe; its limits are inside the library's, so it must be valid.
fn build(r: &Recipe) -> Scene {
    // One axis's extent: a side of 10^log_side, its centre a fraction of the way to the
    // farthest the limits allow (a little inside them).
    let span = |log_side: f64, offset: f64| {
        let side = 10f64.powf(log_side).min(1.98 * MAX_COORDINATE as f64);
        let reach = (MAX_OFFSET_RATIO as f64 * side - side / 2.0).min(MAX_COORDINATE as f64 - side / 2.0) * 0.98;
        let centre = offset * reach.max(0.0);
        ((centre - side / 2.0) as f32, (centre + side / 2.0) as f32)
    };
    let (x0, x1) = span(r.log_side[0], r.offset[0]);
    let (y0, y1) = span(r.log_side[1], r.offset[1]);
    let corners = [[x0, y0], [x1, y1]];
    let base = BaseQuad::new(Vec2::from(corners[0]), Vec2::from(corners[1]))
        .unwrap_or_else(|e| panic!("{r:?}: a quad inside the limits is refused: {e}"));
    // Blocks on ground, so the street and courtyard searches have something to find.
    let mut rng = Rng::new(r.seed);
    let (width, height) = r.texels;
    let values: Vec<f32> = (0..width * height).map(|_| if rng.chance(r.ground) { 0.0 } else { rng.unit() }).collect();
    let heightfield = Heightfield::new(width, height, values).unwrap();
    let texture = ColorTexture::from_fn(width, height, |i, j| [i as u8, j as u8, 90, 255]).unwrap();
    let (lo, hi) = (MIN_RELATIVE_HEIGHT_SCALE.ln() as f64, MAX_RELATIVE_HEIGHT_SCALE.ln() as f64);
    let relative = (lo + (hi - lo) * r.log_height).exp() as f32 * (1.0 - 1e-3 * (2.0 * r.log_height as f32 - 1.0));
    let height_scale = relative * base.size().max_element();
    Scene::new("random", base, heightfield, texture, height_scale)
        .unwrap_or_else(|e| panic!("{r:?}: a height scale inside the limits is refused: {e}"))
}

fn finite(what: &str, values: &[f32]) -> Result<(), TestCaseError> {
    prop_assert!(values.iter().all(|v| v.is_finite()), "{what} is not finite: {values:?}");
    Ok(())
}

/// Derives everything from one scene on one renderer.
fn derive_all(renderer: &Renderer, r: &Recipe) -> Result<(), TestCaseError> {
    let scene = build(r);
    let (min, max) = scene.bounds();
    finite("the bounds", &[min.to_array(), max.to_array()].concat())?;
    let texel = scene.base.size() / Vec2::new(r.texels.0 as f32, r.texels.1 as f32);
    finite("the texel size", &texel.to_array())?;
    prop_assert!(texel.min_element() > 0.0);

    // Every name `--view` accepts, and the fallback of the street-level views.
    let mut cameras: Vec<(&str, Camera)> = Vec::new();
    for &name in views::NAMES {
        let camera = views::by_name(&scene, name).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
        cameras.push((name, camera));
    }
    let low = LOW_OBLIQUE.camera(&scene).map_err(|e| TestCaseError::fail(format!("{}: {e}", LOW_OBLIQUE.name)))?;
    cameras.push((LOW_OBLIQUE.name, low));
    let gpu_scene = renderer.upload(&scene).map_err(|e| TestCaseError::fail(format!("upload: {e}")))?;
    let size = ImageSize::new(64, 48).unwrap();
    for (name, camera) in cameras {
        camera.validate().map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
        finite(name, &[camera.eye.to_array(), camera.target.to_array(), [camera.near; 3]].concat())?;
        finite(&format!("{name}'s matrix"), &camera.view_proj(size).to_cols_array())?;
        for pixel in [Vec2::ZERO, Vec2::new(64.0, 48.0), Vec2::new(32.0, 24.0)] {
            let (eye, dir) = camera.ray(size, pixel);
            finite(&format!("{name}'s ray"), &[eye.to_array(), dir.to_array()].concat())?;
        }
        let extended = protrude::overflow::extended_quad(scene.base, max.z, &camera);
        finite(&format!("{name}'s extended quad"), &[extended.min.to_array(), extended.max.to_array()].concat())?;
        for &method in Method::ALL {
            let u = FrameUniforms::new(&gpu_scene, &camera, size, method, &RenderSettings::default());
            let floats: Vec<f32> = [
                &u.view_proj.concat()[..],
                &u.ray_x,
                &u.ray_y,
                &u.ray_0,
                &u.eye,
                &u.base_min,
                &u.base_max,
                &u.draw_min,
                &u.draw_max,
                &[u.height_scale, u.delta, u.min_wall_step, u.debug_scale],
            ]
            .concat();
            finite(&format!("{name}'s {method} uniforms"), &floats)?;
        }
    }
    let tiles = gpu_scene.ground_tiles();
    prop_assert!(tiles.tile_count() >= 1);
    for layer in 0..tiles.tile_count() {
        let b = gpu_scene.tile_volume(layer);
        finite("a tile's volume", &[b.min.to_array(), b.max.to_array()].concat())?;
    }
    Ok(())
}

#[test]
fn every_scene_within_the_limits_derives_finite_views_uniforms_and_tiles() {
    let mut done = false;
    common::for_each_backend(|gpu| {
        if done {
            return;
        }
        done = true;
        let config = Config { cases: 96, failure_persistence: None, ..Config::default() };
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
        let mut runner = TestRunner::new_with_rng(config, rng);
        let result = runner.run(&recipes(), |r| derive_all(&gpu.renderer, &r));
        if let Err(e) = result {
            panic!("[{}] {e}", gpu.name);
        }
    });
}
