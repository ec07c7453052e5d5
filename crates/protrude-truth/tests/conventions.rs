//! The tracer follows `protrude::scene`'s cell conventions on a non-square grid over an
//! off-centre, non-square quad, checked against the core crate's own `surface_height`.

use glam::{DVec3, Vec2};
use protrude::{BaseQuad, ColorTexture, Heightfield, PixelClass, Scene};
use protrude_truth::trace_ray;

const S: f32 = 0.8;

/// 5x4 texels of 0.5 x 0.5 world units over `[-1.5, 1.0] x [-0.75, 1.25]`, fixed
/// pseudo-random heights, some of them 0.
fn scene() -> Scene {
    let base = BaseQuad::new(Vec2::new(-1.5, -0.75), Vec2::new(1.0, 1.25)).unwrap();
    let mut state: u32 = 99;
    let values = (0..20)
        .map(|_| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let v = (state >> 24) as f32 / 255.0;
            if v < 0.3 {
                0.0
            } else {
                v
            }
        })
        .collect();
    let heightfield = Heightfield::new(5, 4, values).unwrap();
    let texture = ColorTexture::from_fn(2, 2, |i, j| [(i * 200) as u8, (j * 200) as u8, 0, 255]).unwrap();
    Scene::new("conventions", base, heightfield, texture, S).unwrap()
}

#[test]
fn a_raised_texel_covers_its_documented_cell() {
    let mut hf = vec![0.0; 20];
    hf[5 + 3] = 1.0; // texel (3, 1): x in [0, 0.5], y in [0.25, 0.75]
    let base = BaseQuad::new(Vec2::new(-1.5, -0.75), Vec2::new(1.0, 1.25)).unwrap();
    let texture = ColorTexture::from_fn(1, 1, |_, _| [9, 9, 9, 255]).unwrap();
    let scene = Scene::new("one", base, Heightfield::new(5, 4, hf).unwrap(), texture, S).unwrap();
    let down = DVec3::new(0.0, 0.0, -1.0);
    let class_at = |x: f64, y: f64| trace_ray(&scene, DVec3::new(x, y, 3.0), down).map(|h| h.class);
    assert_eq!(class_at(0.25, 0.5), Some(PixelClass::Protrusion));
    assert_eq!(class_at(0.01, 0.26), Some(PixelClass::Protrusion));
    assert_eq!(class_at(0.49, 0.74), Some(PixelClass::Protrusion));
    for (x, y) in [(-0.01, 0.5), (0.51, 0.5), (0.25, 0.24), (0.25, 0.76), (0.25, -0.5)] {
        assert_eq!(class_at(x, y), Some(PixelClass::Ground), "({x}, {y})");
    }
    assert_eq!(class_at(1.01, 0.5), None);
}

#[test]
fn vertical_rays_find_the_core_surface_height() {
    let scene = scene();
    let (mut tops, mut ground) = (0, 0);
    for a in 0..53 {
        for b in 0..41 {
            // Sample points that avoid the cell boundaries (multiples of 0.5 from the corner).
            let x = -1.5 + 2.5 * (a as f64 + 0.37) / 53.0;
            let y = -0.75 + 2.0 * (b as f64 + 0.41) / 41.0;
            let want = scene.surface_height(Vec2::new(x as f32, y as f32)).unwrap() as f64;
            let h = trace_ray(&scene, DVec3::new(x, y, 5.0), DVec3::new(0.0, 0.0, -1.0)).unwrap();
            assert!((h.point.z - want).abs() < 1e-6, "({x}, {y}): {} vs {want}", h.point.z);
            assert!((h.t - (5.0 - want)).abs() < 1e-6);
            let expected = if want > 0.0 { PixelClass::Protrusion } else { PixelClass::Ground };
            assert_eq!(h.class, expected);
            if want > 0.0 {
                tops += 1;
            } else {
                ground += 1;
            }
        }
    }
    assert!(tops > 300 && ground > 100, "{tops} {ground}");
}

/// Horizontal rays along `+x` and `-x` at many heights hit the first column (found by
/// stepping through the core's `surface_height`) that is taller than the ray, on its wall.
#[test]
fn horizontal_rays_hit_the_first_taller_column() {
    let scene = scene();
    let (mut walls, mut misses) = (0, 0);
    for row in 0..4 {
        let y = 1.25 - 0.5 * row as f64 - 0.2;
        for k in 1..16 {
            let z = S as f64 * k as f64 / 16.0 + 1e-3;
            for forward in [true, false] {
                let cells: Vec<usize> = if forward { (0..5).collect() } else { (0..5).rev().collect() };
                let first = cells.into_iter().find(|&i| {
                    let x = -1.5 + 0.5 * i as f64 + 0.25;
                    scene.surface_height(Vec2::new(x as f32, y as f32)).unwrap() as f64 > z
                });
                let (origin, dir) =
                    if forward { (DVec3::new(-3.0, y, z), DVec3::X) } else { (DVec3::new(3.0, y, z), DVec3::NEG_X) };
                let hit = trace_ray(&scene, origin, dir);
                match first {
                    None => {
                        assert_eq!(hit, None);
                        misses += 1;
                    }
                    Some(i) => {
                        let wall_x = -1.5 + 0.5 * (i + !forward as usize) as f64;
                        let h = hit.unwrap();
                        assert_eq!(h.class, PixelClass::Wall);
                        assert!((h.point.x - wall_x).abs() < 1e-12, "{h:?} vs wall at {wall_x}");
                        assert!((h.t - (wall_x - origin.x).abs()).abs() < 1e-12);
                        walls += 1;
                    }
                }
            }
        }
    }
    assert!(walls > 20 && misses > 5, "{walls} {misses}");
}
