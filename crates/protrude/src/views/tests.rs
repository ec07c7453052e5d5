use super::*;
use crate::builtin;
use crate::scene::{BaseQuad, ColorTexture, Heightfield};
use std::sync::OnceLock;

/// The default city, built once for these tests.
fn city() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| builtin::default_city().unwrap())
}

/// A scene of `w x h` texels, one world unit each, centred on the origin; `height(i, j)`
/// in 0..=1, height scale 10.
fn synthetic(w: u32, h: u32, height: impl Fn(u32, u32) -> f32) -> Scene {
    let hf = Heightfield::from_fn(w, h, height).unwrap();
    let texture = ColorTexture::from_fn(w, h, |_, _| [128, 128, 128, 255]).unwrap();
    let half = Vec2::new(w as f32, h as f32) * 0.5;
    Scene::new("synthetic", BaseQuad::new(-half, half).unwrap(), hf, texture, 10.0).unwrap()
}

/// The heightmap texel under a world point.
fn texel_at(scene: &Scene, p: Vec3) -> (u32, u32) {
    let uv = scene.base.uv(p.truncate());
    let hf = &scene.heightfield;
    let i = ((uv.x * hf.width() as f32).floor() as u32).min(hf.width() - 1);
    let j = ((uv.y * hf.height() as f32).floor() as u32).min(hf.height() - 1);
    (i, j)
}

/// The heights met walking from the eye toward the target (horizontally), one sample
/// per `step` world units, up to `distance`.
fn heights_ahead(scene: &Scene, cam: &Camera, step: f32, distance: f32) -> Vec<f32> {
    let dir = (cam.target - cam.eye).truncate().normalize();
    (0..(distance / step) as u32)
        .map(|n| scene.surface_height(cam.eye.truncate() + dir * step * n as f32).unwrap_or(0.0))
        .collect()
}

#[test]
fn the_default_view_looks_at_the_centre_from_the_south_south_east() {
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        let cam = default_view(&scene);
        cam.validate().unwrap();
        let (min, max) = scene.bounds();
        let extent = (max - min).truncate().length();
        assert_eq!(cam.target, Vec3::new(0.0, 0.0, 0.25 * max.z), "{name}");
        assert!((cam.eye - cam.target - extent * Vec3::new(0.42, -0.7, 0.95)).length() < 1e-3 * extent, "{name}");
        assert_eq!(cam.fov_y_deg, ORBIT_FOV_DEG);
        // Clip planes fitted: the whole volume lies between them.
        assert!(cam.near > 0.0 && cam.near < 1e-3 * cam.eye.distance(min).max(cam.eye.distance(max)));
    }
}

#[test]
fn the_close_view_looks_at_the_north_east_quarter_from_half_as_far() {
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        let (whole, close) = (default_view(&scene), close_view(&scene));
        close.validate().unwrap();
        let (min, max) = scene.bounds();
        let quarter = (0.75 * max + 0.25 * min).truncate();
        assert!((close.target.truncate() - quarter).length() < 1e-4 * (max - min).length(), "{name}");
        let (d_whole, d_close) = (whole.eye.distance(whole.target), close.eye.distance(close.target));
        assert!((d_close / d_whole - 0.5).abs() < 1e-4, "{name}: {d_close} vs {d_whole}");
        assert_eq!(close.fov_y_deg, whole.fov_y_deg);
    }
}

#[test]
fn the_corner_view_sees_a_quarter_of_the_scene_at_the_default_views_scale() {
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        let (whole, corner) = (default_view(&scene), corner_view(&scene));
        corner.validate().unwrap();
        assert!((corner.eye - corner.target).abs_diff_eq(whole.eye - whole.target, 1e-3), "{name}");
        let (min, max) = scene.bounds();
        let (centre, corner_xy) = ((0.5 * (min + max)).truncate(), max.truncate());
        let slide = corner.target.truncate() - whole.target.truncate();
        assert!(slide.normalize().abs_diff_eq((corner_xy - centre).normalize(), 1e-3), "{name}: toward the NE corner");
        let aspect = 4.0 / 3.0;
        let (seen_whole, seen_corner) =
            (ground_fraction_in_view(&scene, &whole, aspect), ground_fraction_in_view(&scene, &corner, aspect));
        assert!(seen_whole > 0.95, "{name}: the default view sees {seen_whole}");
        assert!((seen_corner - 0.25).abs() < 0.01, "{name}: the corner view sees {seen_corner}");
    }
}

#[test]
fn standard_views_are_valid_everywhere_and_bad_views_are_errors() {
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        for view in STANDARD_VIEWS.iter().chain([&LOW_OBLIQUE]) {
            let cam = view.camera(&scene).unwrap_or_else(|e| panic!("{name} {}: {e}", view.name));
            let (min, max) = scene.bounds();
            let radius = (max - min).truncate().length() * 0.5;
            assert!((cam.eye.distance(cam.target) - view.distance * radius).abs() < 1e-3 * radius);
            let elevation = ((cam.eye.z - cam.target.z) / cam.eye.distance(cam.target)).asin().to_degrees();
            assert!((elevation - view.elevation).abs() < 0.01, "{elevation}");
        }
    }
    let scene = builtin::box_scene(0.5).unwrap();
    let straight_down = OrbitView { name: "down", distance: 2.0, azimuth: 0.0, elevation: 90.0 };
    assert!(straight_down.camera(&scene).is_err());
    assert!(OrbitView { distance: 0.0, ..STANDARD_VIEWS[0] }.camera(&scene).is_err());
}

#[test]
fn the_street_view_stands_in_the_middle_of_a_street_and_looks_down_it() {
    // Blocks with a street of rows 30..36 between them: its middle is grid row 33.
    let scene = synthetic(64, 64, |_, j| if (30..36).contains(&j) { 0.0 } else { 0.5 });
    let cam = street_view(&scene);
    cam.validate().unwrap();
    assert!((cam.eye.z - 0.3).abs() < 1e-6, "3 % of the height scale 10: {}", cam.eye.z);
    assert!((cam.eye.y - (32.0 - 33.0)).abs() < 1e-5, "the street's middle: {}", cam.eye);
    let dir = (cam.target - cam.eye).normalize();
    assert!(dir.x.abs() > 0.9999 && dir.z == 0.0, "along the street, level: {dir}");
    assert!(heights_ahead(&scene, &cam, 0.5, 30.0).iter().all(|&h| h == 0.0));
    assert_eq!(cam.fov_y_deg, STREET_FOV_DEG);
    // The same street running north-south.
    let scene = synthetic(64, 64, |i, _| if (10..14).contains(&i) { 0.0 } else { 0.5 });
    let cam = street_view(&scene);
    assert!((cam.eye.x - (12.0 - 32.0)).abs() < 1e-5, "{}", cam.eye);
    let dir = (cam.target - cam.eye).normalize();
    assert!(dir.y.abs() > 0.9999, "{dir}");
}

#[test]
fn the_street_view_prefers_the_street_nearer_the_centre() {
    // Two equal streets across a grid of blocks, one near the border.
    let scene = synthetic(96, 96, |_, j| if (8..12).contains(&j) || (50..54).contains(&j) { 0.0 } else { 0.4 });
    let cam = street_view(&scene);
    let (_, j) = texel_at(&scene, cam.eye);
    assert!((50..54).contains(&j), "row {j}");
}

#[test]
fn the_street_view_of_the_city_is_in_a_street() {
    let scene = city();
    let cam = street_view(scene);
    cam.validate().unwrap();
    assert!((cam.eye.z - 4.5).abs() < 1e-4, "a storey and a half: {}", cam.eye.z);
    let (i, j) = texel_at(scene, cam.eye);
    assert_eq!(scene.heightfield.at(i, j), 0.0);
    let dir = (cam.target - cam.eye).normalize();
    assert!(dir.z == 0.0 && (dir.x.abs() > 0.9999 || dir.y.abs() > 0.9999), "{dir}");
    // Clear for a long way ahead, with buildings on both sides not far off.
    let clear = heights_ahead(scene, &cam, 1.0, 400.0);
    assert!(clear.iter().take(100).all(|&h| h == 0.0), "the first 100 m ahead are street");
    let side = Vec3::new(-dir.y, dir.x, 0.0);
    for s in [1.0, -1.0] {
        let near =
            (1..40).any(|d| scene.surface_height((cam.eye + side * s * d as f32).truncate()).unwrap_or(0.0) > 3.0);
        assert!(near, "a building within 40 m on the {s} side");
    }
    // In the middle of the street: the open ground reaches as far on either side, to
    // within a texel (1 m) and the half-metre step.
    let open_to = |s: f32| {
        (1..200)
            .map(|d| d as f32 * 0.5)
            .find(|&d| scene.surface_height((cam.eye + side * s * d).truncate()) != Some(0.0))
    };
    let (left, right) = (open_to(1.0).unwrap(), open_to(-1.0).unwrap());
    assert!((left - right).abs() <= 1.5, "off the street's middle: {left} m open on one side, {right} m on the other");
    // Near the centre of the city.
    assert!(cam.eye.truncate().abs().min_element() < 200.0, "{}", cam.eye);
}

#[test]
fn the_courtyard_view_stands_inside_a_ring_and_looks_up_at_a_wall() {
    // A square ring of buildings, [16, 48)^2 without [24, 40)^2.
    let ring = |i: u32, j: u32| {
        (16..48).contains(&i) && (16..48).contains(&j) && !((24..40).contains(&i) && (24..40).contains(&j))
    };
    let scene = synthetic(64, 64, |i, j| if ring(i, j) { 0.6 } else { 0.0 });
    let cam = courtyard_view(&scene);
    cam.validate().unwrap();
    let (i, j) = texel_at(&scene, cam.eye);
    assert!((30..34).contains(&i) && (30..34).contains(&j), "the courtyard's middle: texel {i}, {j}");
    assert!((cam.eye.z - 0.3).abs() < 1e-6, "{}", cam.eye.z);
    let d = cam.target - cam.eye;
    let pitch = (d.z / d.truncate().length()).atan().to_degrees();
    assert!((pitch - COURTYARD_PITCH_DEG).abs() < 1e-3, "{pitch}");
    let h = d.truncate().normalize();
    assert!(h.x.abs() > 0.9999 || h.y.abs() > 0.9999, "facing a wall square on: {h}");
    // The target is over the wall it looks at.
    let wall = scene.surface_height(cam.target.truncate() + h * 0.25).unwrap();
    assert_eq!(wall, 6.0);
}

#[test]
fn the_courtyard_view_of_the_city_is_enclosed() {
    let scene = city();
    let cam = courtyard_view(scene);
    cam.validate().unwrap();
    let (i, j) = texel_at(scene, cam.eye);
    assert_eq!(scene.heightfield.at(i, j), 0.0);
    // Every compass ray meets a building within 32 m.
    for a in 0..8 {
        let dir = Vec2::from_angle(a as f32 * std::f32::consts::FRAC_PI_4);
        let met = (1..=46).any(|d| scene.surface_height(cam.eye.truncate() + dir * d as f32).unwrap_or(0.0) > 3.0);
        assert!(met, "ray {a} from {} meets no building", cam.eye);
    }
    assert_eq!(courtyard_view(scene), cam);
}

#[test]
fn without_streets_or_courtyards_the_views_fall_back_to_low_oblique() {
    let flat = synthetic(32, 32, |_, _| 0.0);
    let solid = synthetic(32, 32, |_, _| 0.5);
    let tiny = synthetic(1, 1, |_, _| 0.0);
    let one_box = builtin::box_scene(0.5).unwrap();
    for scene in [&flat, &solid, &tiny, &one_box] {
        let fallback = LOW_OBLIQUE.camera(scene).unwrap();
        assert_eq!(street_view(scene), fallback);
        assert_eq!(courtyard_view(scene), fallback);
    }
    // A single free texel surrounded by buildings is a courtyard, if a tiny one.
    let pit = synthetic(9, 9, |i, j| if (i, j) == (4, 4) { 0.0 } else { 1.0 });
    let cam = courtyard_view(&pit);
    cam.validate().unwrap();
    assert_eq!(texel_at(&pit, cam.eye), (4, 4));
}

#[test]
fn every_view_of_every_builtin_scene_is_valid() {
    for name in builtin::NAMES {
        let scene = builtin::by_name(name, None).unwrap();
        for cam in [default_view(&scene), street_view(&scene), courtyard_view(&scene)] {
            cam.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

#[test]
fn an_enclosed_courtyard_wins_over_a_larger_square_open_to_the_streets() {
    // Buildings everywhere but a 14 x 14 square open to the west edge by a lane, and a
    // closed 6 x 6 courtyard.
    let ground = |i: u32, j: u32| {
        let square = (4..18).contains(&i) && (4..18).contains(&j);
        let lane = i < 4 && (10..12).contains(&j);
        let yard = (40..46).contains(&i) && (40..46).contains(&j);
        square || lane || yard
    };
    let scene = synthetic(64, 64, |i, j| if ground(i, j) { 0.0 } else { 0.5 });
    let (i, j) = texel_at(&scene, courtyard_view(&scene).eye);
    assert!((40..46).contains(&i) && (40..46).contains(&j), "texel {i}, {j}");
    // Without the courtyard, the square (all its rays meet buildings) is the place.
    let scene = synthetic(64, 64, |i, j| if ground(i, j) && i < 30 { 0.0 } else { 0.5 });
    let (i, j) = texel_at(&scene, courtyard_view(&scene).eye);
    assert!((4..18).contains(&i) && (4..18).contains(&j), "texel {i}, {j}");
}

#[test]
fn a_street_ends_where_it_opens_onto_a_square() {
    // The street of rows 30..36 runs from the west edge into an empty square at x >= 40.
    let scene = synthetic(64, 64, |i, j| if i >= 40 || (30..36).contains(&j) { 0.0 } else { 0.5 });
    let cam = street_view(&scene);
    let (i, j) = texel_at(&scene, cam.eye);
    assert!(i < 40 && (30..36).contains(&j), "texel {i}, {j}");
    // The street is 40 texels long, the eye at its texel nearest the centre (x = 31.5):
    // it looks west along the street, not east into the square (which a street running
    // on through the square to the east edge would have it do).
    assert!(cam.target.x < cam.eye.x && cam.target.x >= -32.0, "{} -> {}", cam.eye, cam.target);
}
