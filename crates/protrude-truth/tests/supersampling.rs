//! `TraceOptions::samples`: N x N rays per pixel averaged for the colour. One ray is
//! the centre ray's colour; more are a box filter over the pixel; the geometry a pixel
//! reports (class, hit, shadow) is always its centre ray's.

use glam::{Vec2, Vec3};
use protrude::{BaseQuad, Camera, ColorTexture, Heightfield, ImageSize, Lighting, PixelClass, Scene};
use protrude_truth::tracer::PixelRays;
use protrude_truth::{trace, trace_ray, trace_with, TraceOptions};

/// A flat quad with a one-texel checkerboard of black and white: seen from far, a pixel
/// covers many texels and its box-filtered colour is mid-grey.
fn checker_scene(texels: u32) -> Scene {
    let base = BaseQuad::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0)).unwrap();
    let heightfield = Heightfield::flat(8, 8, 0.0).unwrap();
    let colors = (0..texels * texels)
        .map(|i| if (i % texels + i / texels).is_multiple_of(2) { [0, 0, 0, 255] } else { [255, 255, 255, 255] })
        .collect();
    let texture = ColorTexture::new(texels, texels, colors).unwrap();
    Scene::new("checker", base, heightfield, texture, 0.5).unwrap()
}

/// A box of columns on a textured ground, for the geometry checks.
fn box_scene() -> Scene {
    let base = BaseQuad::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0)).unwrap();
    let values = (0..32 * 32)
        .map(|i| if (10..22).contains(&(i % 32)) && (8..20).contains(&(i / 32)) { 0.6 } else { 0.0 })
        .collect();
    let heightfield = Heightfield::new(32, 32, values).unwrap();
    let colors =
        (0..64 * 64u32).map(|i| [(i * 7 % 251) as u8, (i * 13 % 241) as u8, (i % 64 * 4) as u8, 255]).collect();
    let texture = ColorTexture::new(64, 64, colors).unwrap();
    Scene::new("box", base, heightfield, texture, 0.5).unwrap()
}

fn oblique() -> Camera {
    let mut cam = Camera::orbit(Vec3::new(0.0, 0.0, 0.1), 3.0, -60.0, 35.0, 45.0).unwrap();
    cam.near = 0.01;
    cam
}

#[test]
fn one_sample_is_the_centre_rays_bilinear_colour() {
    let scene = box_scene();
    let (cam, size) = (oblique(), ImageSize::new(48, 36).unwrap());
    let frame = trace_with(&scene, &cam, size, &TraceOptions { samples: 1, ..Default::default() });
    assert_eq!(frame.color, trace(&scene, &cam, size).color, "samples 1 and the default (0) agree");
    let rays = PixelRays::new(&cam, size);
    for y in 0..size.height {
        for x in 0..size.width {
            let (o, d) = rays.ray(x, y);
            let expected = match trace_ray(&scene, o, d) {
                Some(h) => {
                    let c = scene.texture.sample_bilinear(h.uv.as_vec2());
                    let b = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
                    [b(c.x), b(c.y), b(c.z), 255]
                }
                None => protrude::Frame::BACKGROUND,
            };
            assert_eq!(frame.color[(y * size.width + x) as usize], expected, "pixel ({x}, {y})");
        }
    }
}

#[test]
fn the_geometry_is_the_centre_rays_whatever_the_samples() {
    let scene = box_scene();
    let (cam, size) = (oblique(), ImageSize::new(40, 30).unwrap());
    for light in [Lighting::default(), Lighting { lit: true, sun: protrude::Sun::AFTERNOON, shadows: true }] {
        let one = trace_with(&scene, &cam, size, &TraceOptions { light, samples: 1, ..Default::default() });
        let many = trace_with(&scene, &cam, size, &TraceOptions { light, samples: 3, ..Default::default() });
        assert_eq!(one.class, many.class);
        assert_eq!(one.hit, many.hit);
        assert_eq!(one.shadow, many.shadow);
        assert_ne!(one.color, many.color, "the colour does change (edges, texture)");
    }
}

#[test]
fn many_samples_box_filter_a_fine_texture() {
    // 512 one-texel checks over the quad, seen from straight above at 32 x 32 pixels:
    // about 12 texels a pixel. One ray a pixel aliases (black, white, greys); the mean
    // of 16 x 16 rays over the pixel is close to the box filter of the texture there,
    // mid-grey.
    let scene = checker_scene(512);
    let mut cam = Camera::new(Vec3::new(0.0, 0.001, 3.0), Vec3::ZERO, 30.0).unwrap();
    cam.near = 0.01;
    let size = ImageSize::new(32, 32).unwrap();
    let one = trace(&scene, &cam, size);
    let many = trace_with(&scene, &cam, size, &TraceOptions { samples: 16, ..Default::default() });
    let (mut spread_one, mut worst_many, mut n) = (0.0, 0.0f64, 0);
    for i in 0..size.pixels() {
        if many.class[i] != PixelClass::Ground {
            continue;
        }
        n += 1;
        spread_one += (one.color[i][0] as f64 - 127.5).abs();
        worst_many = worst_many.max((many.color[i][0] as f64 - 127.5).abs());
    }
    assert!(n > 500, "the quad fills most of the image ({n} pixels)");
    assert!(spread_one / n as f64 > 25.0, "one ray a pixel aliases: mean distance from grey {}", spread_one / n as f64);
    assert!(worst_many < 20.0, "16 x 16 rays a pixel average to grey: worst pixel {worst_many} from 127.5");
}

#[test]
fn sub_rays_split_the_pixel_into_equal_strata() {
    let cam = oblique();
    let size = ImageSize::new(20, 10).unwrap();
    let rays = PixelRays::new(&cam, size);
    // The middle stratum of an odd split is the centre; one stratum is the centre.
    assert_eq!(rays.sub_ray(3, 4, 1, 1, 3), rays.ray(3, 4));
    assert_eq!(rays.sub_ray(3, 4, 0, 0, 1), rays.ray(3, 4));
    // The last stratum of pixel x and the first of pixel x + 1 are a stratum apart,
    // as are two strata within a pixel.
    let d = |a: (glam::DVec3, glam::DVec3), b: (glam::DVec3, glam::DVec3)| (a.1 - b.1).length();
    let within = d(rays.sub_ray(9, 4, 0, 0, 4), rays.sub_ray(9, 4, 1, 0, 4));
    let across = d(rays.sub_ray(9, 4, 3, 0, 4), rays.sub_ray(10, 4, 0, 0, 4));
    assert!((within - across).abs() < 1e-2 * within, "{within} vs {across}");
}
