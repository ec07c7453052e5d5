//! A flat heightfield is plain texture mapping: every pixel of the exact tracer must
//! equal an analytic ray–plane (or ray–slab) intersection, computed here independently.

use glam::{DVec3, Vec2, Vec3};
use protrude::{BaseQuad, Camera, ColorTexture, Frame, Heightfield, ImageSize, PixelClass, Scene};
use protrude_truth::tracer::PixelRays;

const HEIGHT_SCALE: f32 = 0.5;

/// A non-square, off-centre quad and a texture with a fixed pseudo-random pattern, so that
/// a uv error (a flipped axis, an off-by-half-texel) shows in the colour.
fn scene(value: f32) -> Scene {
    let base = BaseQuad::new(Vec2::new(-1.5, -0.75), Vec2::new(1.0, 1.25)).unwrap();
    let heightfield = Heightfield::flat(40, 32, value).unwrap();
    let mut state: u32 = 0x1234_5678;
    let mut next = move || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 24) as u8
    };
    let texels = (0..37 * 29).map(|_| [next(), next(), next(), 255]).collect();
    let texture = ColorTexture::new(37, 29, texels).unwrap();
    Scene::new("flat", base, heightfield, texture, HEIGHT_SCALE).unwrap()
}

/// The first intersection of a ray with the closed box `quad x [0, top]` (with `top = 0`,
/// the quad itself, seen from either side), by intersecting the ray with each face's
/// plane and keeping the nearest point that lies on the face.
fn analytic(base: &BaseQuad, top: f64, o: DVec3, d: DVec3) -> Option<(f64, DVec3, PixelClass)> {
    let (x0, y0, x1, y1) = (base.min.x as f64, base.min.y as f64, base.max.x as f64, base.max.y as f64);
    let in_quad = |p: DVec3| p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1;
    let mut best: Option<(f64, DVec3, PixelClass)> = None;
    let mut offer = |t: f64, class: PixelClass| {
        if t >= 0.0 && best.is_none_or(|b| t < b.0) {
            best = Some((t, o + d * t, class));
        }
    };
    // Top face, approached from above.
    if d.z < 0.0 && o.z >= top {
        let t = (top - o.z) / d.z;
        if in_quad(o + d * t) {
            offer(t, if top > 0.0 { PixelClass::Protrusion } else { PixelClass::Ground });
        }
    }
    // The base polygon's underside, approached from below.
    if d.z > 0.0 && o.z <= 0.0 {
        let t = -o.z / d.z;
        if in_quad(o + d * t) {
            offer(t, PixelClass::Ground);
        }
    }
    // Side faces, approached from outside.
    if top > 0.0 {
        let on_side = |p: DVec3, along_x: bool| {
            (p.z >= 0.0 && p.z <= top) && if along_x { p.x >= x0 && p.x <= x1 } else { p.y >= y0 && p.y <= y1 }
        };
        for (plane, coord_o, coord_d, outward) in
            [(x0, o.x, d.x, -1.0), (x1, o.x, d.x, 1.0), (y0, o.y, d.y, -1.0), (y1, o.y, d.y, 1.0)]
        {
            if coord_d * outward < 0.0 && (coord_o - plane) * outward >= 0.0 {
                let t = (plane - coord_o) / coord_d;
                let along_x = plane == y0 || plane == y1;
                if on_side(o + d * t, along_x) {
                    offer(t, PixelClass::Wall);
                }
            }
        }
    }
    best
}

fn camera(eye: Vec3, target: Vec3) -> Camera {
    let mut c = Camera::new(eye, target, 45.0).unwrap();
    c.near = 0.01;
    c
}

/// Checks every pixel of the traced frame against [`analytic`]. Returns the class counts.
fn check(scene: &Scene, cam: &Camera, label: &str) -> [usize; 4] {
    let size = ImageSize::new(96, 72).unwrap();
    let top = scene.heightfield.max_value() as f64 * scene.height_scale() as f64;
    let frame: Frame = protrude_truth::trace(scene, cam, size);
    let rays = PixelRays::new(cam, size);
    let mut counts = [0usize; 4];
    for y in 0..size.height {
        for x in 0..size.width {
            let i = (y * size.width + x) as usize;
            let (o, d) = rays.ray(x, y);
            let expected = analytic(&scene.base, top, o, d);
            let class = frame.class[i];
            counts[class as usize] += 1;
            let Some((t, p, want)) = expected else {
                assert_eq!(class, PixelClass::Background, "{label}: pixel ({x}, {y}) should be background");
                assert_eq!(frame.color[i], Frame::BACKGROUND, "{label}: pixel ({x}, {y}) background colour");
                assert_eq!(frame.hit[i][3], f32::INFINITY, "{label}: pixel ({x}, {y}) background distance");
                continue;
            };
            assert_eq!(class, want, "{label}: pixel ({x}, {y}) class");
            let dist = frame.hit[i][3] as f64;
            assert!((dist - t).abs() <= 1e-4 * t, "{label}: pixel ({x}, {y}) distance {dist}, analytic {t}");
            for k in 0..3 {
                let err = (frame.hit[i][k] as f64 - p[k]).abs();
                assert!(err <= 1e-5 * (1.0 + t), "{label}: pixel ({x}, {y}) point {:?} vs {p}", frame.hit[i]);
            }
            let uv = scene.base.uv(Vec2::new(p.x as f32, p.y as f32));
            let c = scene.texture.sample_bilinear(uv) * 255.0;
            let want_color = [c.x.round(), c.y.round(), c.z.round()];
            for k in 0..3 {
                let got = frame.color[i][k] as f32;
                assert!(
                    (got - want_color[k]).abs() <= 1.0,
                    "{label}: pixel ({x}, {y}) colour {:?}, texture at the analytic uv {want_color:?}",
                    frame.color[i]
                );
            }
            assert_eq!(frame.color[i][3], 255);
        }
    }
    assert!(frame.gpu_ms.is_none());
    counts
}

fn cameras(plane_z: f32) -> Vec<(&'static str, Camera)> {
    let oblique = Camera::orbit(Vec3::new(0.1, -0.05, plane_z), 3.2, 37.0, 40.0, 45.0).unwrap();
    let grazing = Camera::orbit(Vec3::new(-0.2, 0.3, plane_z), 1.6, -70.0, 4.0, 50.0).unwrap();
    let steep = camera(Vec3::new(0.3, -0.2, 2.5), Vec3::new(-0.1, 0.05, 0.0));
    vec![("oblique", oblique), ("grazing", grazing), ("steep", steep)]
}

/// An eye below the base plane and beyond the quad's `+x` edge, looking up across it.
fn below_outside() -> Camera {
    camera(Vec3::new(2.2, 0.3, -0.4), Vec3::new(0.3, 0.1, 0.15))
}

#[test]
fn flat_ground_is_texture_mapping() {
    let scene = scene(0.0);
    let mut views = cameras(0.0);
    views.push(("below", camera(Vec3::new(0.4, 0.5, -1.8), Vec3::new(-0.2, 0.1, 0.0))));
    views.push(("below outside", below_outside()));
    for (label, cam) in views {
        let counts = check(&scene, &cam, label);
        assert!(counts[PixelClass::Ground as usize] > 500, "{label}: too few ground pixels: {counts:?}");
        assert_eq!(counts[PixelClass::Protrusion as usize] + counts[PixelClass::Wall as usize], 0, "{label}");
    }
}

#[test]
fn flat_slab_is_texture_mapping_at_its_top() {
    let c = 0.6;
    let scene = scene(c);
    let top = c * HEIGHT_SCALE;
    let mut views = cameras(top);
    views.push(("below", camera(Vec3::new(0.4, 0.5, -1.8), Vec3::new(-0.2, 0.1, 0.0))));
    views.push(("below outside", below_outside()));
    let mut walls = 0;
    for (label, cam) in views {
        let counts = check(&scene, &cam, label);
        if label == "below" {
            assert!(counts[PixelClass::Ground as usize] > 500, "{label}: too few underside pixels: {counts:?}");
        } else if label == "below outside" {
            // From below and beside the slab, rays that pass the quad's edge meet the
            // slab's outer side from below.
            assert!(counts[PixelClass::Ground as usize] > 200, "{label}: too few underside pixels: {counts:?}");
            assert!(counts[PixelClass::Wall as usize] > 200, "{label}: too few side pixels: {counts:?}");
        } else {
            assert!(counts[PixelClass::Protrusion as usize] > 500, "{label}: too few top pixels: {counts:?}");
        }
        walls += counts[PixelClass::Wall as usize];
    }
    // The oblique and grazing views see the slab's outer sides.
    assert!(walls > 500, "the slab's sides were hardly seen: {walls}");
}

#[test]
fn pixel_rays_match_the_core_camera_ray() {
    let size = ImageSize::new(96, 72).unwrap();
    for (_, cam) in cameras(0.0) {
        let rays = PixelRays::new(&cam, size);
        for (x, y) in [(0, 0), (95, 0), (0, 71), (95, 71), (47, 35), (13, 60)] {
            let (o, d) = rays.ray(x, y);
            let (o32, d32) = cam.ray(size, Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            assert!(o.distance(o32.as_dvec3()) < 1e-9);
            assert!(d.distance(d32.as_dvec3()) < 1e-4, "pixel ({x}, {y}): {d} vs {d32}");
            assert!((d.length() - 1.0).abs() < 1e-12);
        }
    }
}
