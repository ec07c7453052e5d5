//! Simple models built in code, for figures and demos that need something standing in
//! a street without a model file: cars (a body and a cabin) and trees (a trunk and a
//! crown), and [`street_cars`], a row of cars along a scene's street view.

use super::Model;
use crate::scene::Scene;
use crate::views;
use glam::{Vec2, Vec3};

/// The triangles of a box centred on `centre` (on its base) with half extents `half`
/// along the unit directions `along` and `along.perp()`, `height` tall, outward
/// counter-clockwise.
fn block(positions: &mut Vec<Vec3>, base: Vec3, along: Vec2, half: Vec2, height: f32) {
    let across = along.perp();
    let corner = |i: u32| {
        let sx = if i & 1 == 0 { -half.x } else { half.x };
        let sy = if i & 2 == 0 { -half.y } else { half.y };
        let xy = base.truncate() + along * sx + across * sy;
        xy.extend(base.z + if i & 4 == 0 { 0.0 } else { height })
    };
    for [a, b, c, d] in [[0, 2, 1, 3], [4, 5, 6, 7], [0, 1, 4, 5], [2, 6, 3, 7], [0, 4, 2, 6], [1, 3, 5, 7]] {
        positions.extend([a, b, c, c, b, d].map(corner));
    }
}

/// A car standing at `at` (the middle of its footprint, on the ground), facing the unit
/// direction `heading`, `metres` world units to the metre: a 4.4 x 1.8 m body 1.1 m
/// tall, with a darker cabin on top.
pub fn car(at: Vec3, heading: Vec2, color: [u8; 4], metres: f32) -> Model {
    let mut positions = Vec::new();
    block(&mut positions, at + Vec3::Z * 0.25 * metres, heading, Vec2::new(2.2, 0.9) * metres, 0.6 * metres);
    let body = positions.len() / 3;
    block(
        &mut positions,
        at + Vec3::Z * 0.85 * metres - (heading * 0.3 * metres).extend(0.0),
        heading,
        Vec2::new(1.2, 0.8) * metres,
        0.55 * metres,
    );
    let cabin = positions.len() / 3 - body;
    let dark = [color[0] / 3, color[1] / 3, color[2] / 3, 255];
    let colors = [vec![color; body], vec![dark; cabin]].concat();
    Model::new("car (built in)", positions, colors).expect("a car has triangles")
}

/// A tree standing at `at`, `height` tall: a brown trunk and a green crown.
pub fn tree(at: Vec3, height: f32) -> Model {
    let mut positions = Vec::new();
    block(&mut positions, at, Vec2::X, Vec2::splat(0.04 * height), 0.45 * height);
    let trunk = positions.len() / 3;
    block(&mut positions, at + Vec3::Z * 0.35 * height, Vec2::X, Vec2::splat(0.25 * height), 0.65 * height);
    let crown = positions.len() / 3 - trunk;
    let colors = [vec![[110, 80, 50, 255]; trunk], vec![[60, 130, 55, 255]; crown]].concat();
    Model::new("tree (built in)", positions, colors).expect("a tree has triangles")
}

/// The most cars the command line's `--street-cars` asks [`street_cars`] for.
pub const MAX_STREET_CARS: usize = 1000;

/// Cars along the street of [`views::street_view`], ahead of its eye, alternating
/// between the two sides of the centre line, each placed only where its whole
/// footprint is open ground: up to `count` of them. `metres` is world units to the
/// metre (1 in the city and imported scenes).
pub fn street_cars(scene: &Scene, count: usize, metres: f32) -> Vec<Model> {
    const COLORS: [[u8; 4]; 5] =
        [[200, 40, 40, 255], [40, 90, 200, 255], [230, 230, 230, 255], [40, 40, 40, 255], [230, 190, 40, 255]];
    let street = views::street_view(scene);
    let along = (street.target - street.eye).truncate().normalize_or_zero();
    if along == Vec2::ZERO {
        return Vec::new();
    }
    let on_ground = |p: Vec2| scene.surface_height(p) == Some(0.0);
    let mut cars = Vec::new();
    for k in 0..4 * count {
        if cars.len() == count {
            break;
        }
        let side = if k % 2 == 0 { 1.4 } else { -1.4 };
        let at = street.eye.truncate() + along * (10.0 + 7.0 * k as f32) * metres + along.perp() * side * metres;
        let footprint = [(-2.4, -1.1), (2.4, -1.1), (-2.4, 1.1), (2.4, 1.1), (0.0, 0.0)]
            .map(|(a, b)| at + along * a * metres + along.perp() * b * metres);
        if footprint.iter().all(|&p| on_ground(p)) {
            let heading = if k % 2 == 0 { along } else { -along };
            cars.push(car(at.extend(0.0), heading, COLORS[cars.len() % COLORS.len()], metres));
        }
    }
    cars
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_car_and_a_tree_stand_on_the_ground_at_their_size() {
        let c = car(Vec3::new(5.0, 5.0, 0.0), Vec2::Y, [255, 0, 0, 255], 1.0);
        let (lo, hi) = c.bounds();
        assert!((lo.z - 0.25).abs() < 1e-5 && (hi.z - 1.4).abs() < 1e-5, "{lo} {hi}");
        assert!(((hi - lo).y - 4.4).abs() < 1e-4 && ((hi - lo).x - 1.8).abs() < 1e-4, "facing +y: {lo} {hi}");
        let t = tree(Vec3::ZERO, 6.0);
        assert_eq!((t.bounds().0.z, t.bounds().1.z), (0.0, 6.0));
    }

    #[test]
    fn street_cars_stand_on_open_ground_in_the_city() {
        let scene = crate::builtin::default_city().unwrap();
        let cars = street_cars(&scene, 5, 1.0);
        assert_eq!(cars.len(), 5);
        for c in &cars {
            let (lo, hi) = c.bounds();
            for p in [lo.truncate(), hi.truncate(), Vec2::new(lo.x, hi.y), Vec2::new(hi.x, lo.y)] {
                assert_eq!(scene.surface_height(p), Some(0.0), "a car corner at {p} is not on open ground");
            }
        }
    }
}
