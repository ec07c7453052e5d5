//! Seeded random scenes and cameras for the GPU tests: heightfields of thin
//! features, tall and flat blocks and rough roofs, and cameras about the scene, inside
//! its volume, at street level and below the base plane. Every case is repeatable.

use glam::{Vec2, Vec3};
use protrude::{BaseQuad, Camera, ColorTexture, Heightfield, Scene};

/// The project's seeded generator, with texel indices: every case is repeatable.
pub struct Rng(protrude::random::Rng);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(protrude::random::Rng::new(seed))
    }
    pub fn unit(&mut self) -> f32 {
        self.0.unit()
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        self.0.range(lo, hi)
    }
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        self.0.int(lo as i32, hi as i32) as u32
    }
}

/// What a random heightfield is made of.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// 1-texel poles and 1-texel-thick walls, of random heights.
    Thin,
    /// Rectangular blocks, tall and flat, some on top of others.
    Blocks,
    /// Blocks whose roofs are rough: steps below and above the wall threshold.
    Rough,
}

pub fn random_scene(rng: &mut Rng, kind: Kind, w: u32, h: u32) -> Scene {
    let mut heights = vec![0.0f32; (w * h) as usize];
    let fill = |heights: &mut Vec<f32>, x0: u32, y0: u32, x1: u32, y1: u32, v: f32| {
        for y in y0..y1.min(h) {
            for x in x0..x1.min(w) {
                heights[(y * w + x) as usize] = v;
            }
        }
    };
    match kind {
        Kind::Thin => {
            for _ in 0..(w * h / 40) {
                let (x, y) = (rng.int(0, w - 1), rng.int(0, h - 1));
                fill(&mut heights, x, y, x + 1, y + 1, rng.range(0.1, 1.0));
            }
            for _ in 0..6 {
                let (x, y, len) = (rng.int(0, w - 1), rng.int(0, h - 1), rng.int(4, w / 2));
                let v = rng.range(0.2, 0.9);
                if rng.unit() < 0.5 {
                    fill(&mut heights, x, y, x + len, y + 1, v);
                } else {
                    fill(&mut heights, x, y, x + 1, y + len, v);
                }
            }
        }
        Kind::Blocks | Kind::Rough => {
            for _ in 0..12 {
                let (x, y) = (rng.int(0, w - 2), rng.int(0, h - 2));
                let (bw, bh) = (rng.int(2, w / 4), rng.int(2, h / 4));
                fill(&mut heights, x, y, x + bw, y + bh, rng.range(0.05, 1.0));
            }
            if let Kind::Rough = kind {
                for v in heights.iter_mut().filter(|v| **v > 0.0) {
                    // Roughness: mostly below MIN_WALL_STEP (0.02), sometimes above.
                    let bump = if rng.unit() < 0.8 { rng.range(0.0, 0.015) } else { rng.range(0.0, 0.06) };
                    *v = (*v + bump).min(1.0);
                }
            }
        }
    }
    let heightfield = Heightfield::new(w, h, heights).unwrap();
    let texture = ColorTexture::from_fn(w * 2, h * 2, |x, y| {
        let v = if (x / 3 + y / 3) % 2 == 0 { 210 } else { 70 };
        [v, (x * 255 / (2 * w)) as u8, (y * 255 / (2 * h)) as u8, 255]
    })
    .unwrap();
    let aspect = w as f32 / h as f32;
    let base = BaseQuad::new(Vec2::new(-aspect, -1.0), Vec2::new(aspect, 1.0)).unwrap();
    Scene::new(format!("{kind:?}"), base, heightfield, texture, rng.range(0.2, 0.8)).unwrap()
}

/// Where a random camera is put.
#[derive(Clone, Copy, Debug)]
pub enum Placement {
    /// On a sphere about the scene, from below the base plane to nearly overhead.
    Orbit,
    /// Anywhere inside the volume's box (possibly inside a column).
    Inside,
    /// Inside the volume's box, above the surface (never inside a column): where an
    /// eye of explicit geometry can be.
    Open,
    /// A little above a ground texel, looking roughly horizontally.
    Street,
    /// Below the base plane, looking up.
    Below,
}

pub fn random_camera(rng: &mut Rng, scene: &Scene, placement: Placement) -> Camera {
    let (lo, hi) = scene.bounds();
    let size = (hi - lo).truncate();
    let top = hi.z.max(1e-3);
    let inside_xy = |rng: &mut Rng| Vec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
    let (eye, target) = match placement {
        Placement::Orbit => {
            let target = inside_xy(rng).extend(rng.range(0.0, top));
            let (az, el) = (rng.range(-180.0, 180.0), rng.range(-25.0, 85.0));
            let d = rng.range(0.8, 2.0) * size.length();
            let (a, e) = (az.to_radians(), el.to_radians());
            (target + d * Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()), target)
        }
        Placement::Inside => {
            let eye = inside_xy(rng).extend(rng.range(0.01, 0.99) * top);
            (eye, eye + Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-0.8, 0.3)))
        }
        Placement::Open => {
            // Drawn until the eye is above the column under it.
            let eye = (0..1000)
                .map(|_| inside_xy(rng).extend(rng.range(0.01, 0.99) * top))
                .find(|e| scene.surface_height(e.truncate()).is_some_and(|s| e.z > s + 1e-3 * top))
                .expect("a point of the box above the surface");
            (eye, eye + Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-0.8, 0.3)))
        }
        Placement::Street => {
            // A ground texel, if the scene has one.
            let hf = &scene.heightfield;
            let mut eye = inside_xy(rng);
            for _ in 0..200 {
                let p = inside_xy(rng);
                if scene.surface_height(p) == Some(0.0) {
                    eye = p;
                    break;
                }
            }
            let eye = eye.extend(top * rng.range(0.02, 0.12));
            let _ = hf;
            let a = rng.range(-180.0f32, 180.0).to_radians();
            (eye, eye + Vec3::new(a.cos(), a.sin(), rng.range(-0.1, 0.5)))
        }
        Placement::Below => {
            let target = inside_xy(rng).extend(0.0);
            (target + Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), -rng.range(0.3, 1.5)), target)
        }
    };
    let mut cam = Camera::new(eye, target, rng.range(35.0, 70.0)).unwrap();
    cam.fit_near_plane(lo, hi);
    cam
}
