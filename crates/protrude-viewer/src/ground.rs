//! The scene's ground on the CPU: the height under a point, a walker's step that
//! climbs kerbs but not buildings and does not pass through walls, and the point a
//! ray through the cursor meets (for zooming toward it and double-click focus).
//!
//! Everything reads the scene's heightfield ([`protrude::Scene::surface_height`],
//! nearest texel), never the GPU, so it costs microseconds and needs no readback.

use glam::{Vec2, Vec3};
use protrude::Scene;

/// A walker's eye height above the ground, in metres.
pub const EYE_HEIGHT_M: f32 = 1.7;
/// The highest step a walker climbs without noticing (a kerb, a stair), metres.
pub const MAX_STEP_M: f32 = 0.5;
/// How close a walker's eye comes to a wall, metres.
const BODY_RADIUS_M: f32 = 0.3;

/// A metre in the scene's units: 1 in a scene in metres (the city, imported
/// scenes: height scales of 10 and more), else in proportion to the heights, as a
/// 150 m tall scene would be (the box's 0.5-unit tower counts as 150 m).
pub fn metre(scene: &Scene) -> f32 {
    let s = scene.height_scale();
    if s >= 10.0 {
        1.0
    } else {
        (s / 150.0).max(1e-6)
    }
}

/// The ground height under `p`, 0 outside the base quad (the base plane goes on).
pub fn height_at(scene: &Scene, p: Vec2) -> f32 {
    scene.surface_height(p).unwrap_or(0.0)
}

/// The highest ground within `radius` of `p` (the centre and eight points on the
/// circle): what a body of that radius standing at `p` would touch.
fn height_around(scene: &Scene, p: Vec2, radius: f32) -> f32 {
    (0..8)
        .map(|k| std::f32::consts::FRAC_PI_4 * k as f32)
        .fold(height_at(scene, p), |h, a| h.max(height_at(scene, p + radius * Vec2::new(a.cos(), a.sin()))))
}

/// Where a walker whose feet are at `feet` (ground height) ends after trying to
/// move by `motion` (horizontal): the move is split into steps shorter than a
/// texel; each step is taken only where the ground there is at most a step higher
/// than the feet, else tried along x and along y alone (sliding along a wall), else
/// dropped. Returns the new horizontal position and the ground height there.
pub fn walk(scene: &Scene, from: Vec2, feet: f32, motion: Vec2) -> (Vec2, f32) {
    let m = metre(scene);
    let texel = scene.base.size() / Vec2::new(scene.heightfield.width() as f32, scene.heightfield.height() as f32);
    let step_len = (0.5 * texel.min_element()).max(1e-6);
    let steps = ((motion.length() / step_len).ceil() as usize).clamp(1, 10_000);
    let step = motion / steps as f32;
    let (mut p, mut feet) = (from, feet);
    let radius = BODY_RADIUS_M * m;
    let can_stand = |q: Vec2, feet: f32| height_around(scene, q, radius) <= feet + MAX_STEP_M * m;
    for _ in 0..steps {
        let next = [p + step, p + Vec2::new(step.x, 0.0), p + Vec2::new(0.0, step.y)]
            .into_iter()
            .find(|&q| q != p && can_stand(q, feet));
        match next {
            Some(q) => {
                p = q;
                feet = height_at(scene, p);
            }
            None => break,
        }
    }
    (p, feet)
}

/// The first point where the ray from `origin` along `dir` meets the scene (the
/// heightfield's columns inside the base quad, the base plane outside), or `None`
/// where it goes up into the sky. Marches in steps of half a texel: exact enough
/// to aim at.
pub fn pick(scene: &Scene, origin: Vec3, dir: Vec3) -> Option<Vec3> {
    let dir = dir.normalize_or_zero();
    if dir == Vec3::ZERO {
        return None;
    }
    let (min, max) = scene.bounds();
    // Start where the ray enters the slab below the top, end where it meets z = 0.
    let top = max.z;
    let t0 = if origin.z > top {
        if dir.z >= 0.0 {
            return None;
        }
        (top - origin.z) / dir.z
    } else {
        0.0
    };
    let t_ground = if dir.z < 0.0 { -origin.z / dir.z } else { f32::INFINITY };
    let texel = (max - min).truncate() / Vec2::new(scene.heightfield.width() as f32, scene.heightfield.height() as f32);
    let dt = (0.5 * texel.min_element()).max(1e-6);
    let far = t_ground.min(t0 + 20.0 * (max - min).length());
    let mut t = t0.max(0.0);
    let mut n = 0;
    while t <= far && n < 200_000 {
        let p = origin + dir * t;
        if p.z <= height_at(scene, p.truncate()) {
            return Some(p);
        }
        t += dt;
        n += 1;
    }
    t_ground.is_finite().then(|| origin + dir * t_ground)
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::builtin;

    #[test]
    fn a_walker_climbs_kerbs_but_not_buildings() {
        let scene = builtin::by_name("box", None).unwrap();
        let (min, max) = scene.bounds();
        // From the south-west corner toward the box in the middle: stopped at its wall.
        let start = min.truncate() + 0.05 * (max - min).truncate();
        let centre = 0.5 * (min + max).truncate();
        let (end, feet) = walk(&scene, start, 0.0, centre - start);
        assert_eq!(feet, 0.0, "still on the ground");
        assert!(height_at(&scene, end) == 0.0 && end.distance(start) > 0.1, "walked some way: {end}");
        assert!(end.distance(centre) > 0.05, "but not into the box: {end}");
        // A low kerb is climbed.
        let kerb = protrude::Scene::new(
            "kerb",
            scene.base,
            protrude::scene::Heightfield::from_fn(64, 64, |i, _| if i >= 32 { 0.001 } else { 0.0 }).unwrap(),
            scene.texture.clone(),
            scene.height_scale(),
        );
        if let Ok(kerb) = kerb {
            let (end, feet) = walk(&kerb, Vec2::new(-0.5, 0.0), 0.0, Vec2::new(1.0, 0.0));
            assert!(end.x > 0.4 && feet > 0.0, "{end} {feet}");
        }
    }

    #[test]
    fn picking_finds_the_box_top_and_the_ground() {
        let scene = builtin::by_name("box", None).unwrap();
        let (_, max) = scene.bounds();
        let hit = pick(&scene, Vec3::new(0.0, 0.0, 5.0), -Vec3::Z).unwrap();
        assert!((hit.z - max.z).abs() < 0.02, "{hit}");
        let ground = pick(&scene, Vec3::new(0.9, 0.9, 5.0), -Vec3::Z).unwrap();
        assert!(ground.z.abs() < 1e-3, "{ground}");
        assert_eq!(pick(&scene, Vec3::new(0.0, 0.0, 5.0), Vec3::Z), None);
    }
}
