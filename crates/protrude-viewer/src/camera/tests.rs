//! The camera controller's tests: orbit, zoom, focus and fit, fly, walk.

use super::*;
use crate::ground;
use protrude::builtin;

fn setup() -> (CameraController, Camera) {
    let scene = builtin::by_name("box", None).unwrap();
    let cam = Camera::orbit(Vec3::new(0.1, -0.2, 0.0), 4.0, 30.0, 45.0, 40.0).unwrap();
    (CameraController::new(&cam, scene.bounds()), cam)
}

#[test]
fn it_starts_where_the_camera_is() {
    let (mut c, cam) = setup();
    let got = c.camera();
    assert!(got.eye.distance(cam.eye) < 1e-4, "{} vs {}", got.eye, cam.eye);
    assert!(got.target.distance(cam.target) < 1e-4);
    assert!(got.validate().is_ok());
}

#[test]
fn orbiting_keeps_the_target_and_distance() {
    let (mut c, cam) = setup();
    for _ in 0..50 {
        c.orbit_drag(Vec2::new(37.0, 11.0));
        c.settle(1.0 / 30.0);
    }
    while c.settle(1.0 / 30.0) {}
    let got = c.camera();
    assert!(got.target.distance(cam.target) < 1e-3);
    assert!((got.eye.distance(got.target) - 4.0).abs() < 1e-3);
    assert!(got.validate().is_ok(), "pitch is clamped short of the pole");
}

#[test]
fn a_full_turn_comes_back() {
    let (mut c, cam) = setup();
    for _ in 0..360 {
        c.rotate_about_target(1.0, 0.0);
    }
    assert!(c.camera().eye.distance(cam.eye) < 1e-3);
}

#[test]
fn zoom_moves_toward_the_target_within_limits() {
    let (mut c, cam) = setup();
    c.zoom(1.0);
    assert!((c.camera().eye.distance(cam.target) - 3.6).abs() < 1e-3);
    c.zoom(1000.0);
    assert!(c.camera().validate().is_ok());
    assert!(c.camera().eye.distance(c.target()) > 0.0);
}

#[test]
fn flying_forward_keeps_height_and_moves_by_speed() {
    let (mut c, _) = setup();
    c.mode = CameraMode::Fly;
    let before = c.eye();
    c.fly(FlyKeys { forward: true, ..Default::default() }, 0.1);
    let moved = c.eye() - before;
    assert!(moved.z.abs() < 1e-6);
    let reach = before.z.abs().max(0.01 * c.scene_size());
    assert!((moved.length() - 0.1 * c.fly_speed * reach).abs() < 1e-4);
    c.fly(FlyKeys { up: true, ..Default::default() }, 0.1);
    assert!(c.eye().z > before.z);
}

#[test]
fn flying_slows_down_near_the_ground() {
    // Over the city: a street-level eye moves at walking pace, a high one fast.
    let scene = builtin::by_name("city", None).unwrap();
    let street = protrude::views::street_view(&scene);
    let mut low = CameraController::new(&street, scene.bounds());
    let high_cam = protrude::views::default_view(&scene);
    let mut high = CameraController::new(&high_cam, scene.bounds());
    let pace = |c: &mut CameraController| {
        let before = c.eye();
        c.fly(FlyKeys { forward: true, ..Default::default() }, 0.1);
        (c.eye() - before).length() / 0.1
    };
    let (slow, fast) = (pace(&mut low), pace(&mut high));
    assert!(slow < 15.0, "{slow} m/s at street level");
    assert!(fast > 20.0 * slow, "{fast} m/s high up, {slow} m/s in the street");
}

#[test]
fn panning_moves_eye_and_target_together() {
    let (mut c, _) = setup();
    let offset = c.target() - c.eye();
    c.pan(Vec2::new(40.0, -25.0), 480.0);
    assert!((c.target() - c.eye() - offset).length() < 1e-5);
}

#[test]
fn zooming_about_a_point_keeps_it_under_the_cursor() {
    let (mut c, _) = setup();
    let p = Vec3::new(0.5, 0.3, 0.0);
    let before = (p - c.eye()).normalize();
    c.zoom_about(3.0, p);
    let after = (p - c.eye()).normalize();
    assert!(before.dot(after) > 1.0 - 1e-6, "the point stays on the same ray from the eye");
    assert!((c.target() - c.eye()).length() < 4.0, "and the view came closer");
}

#[test]
fn a_damped_zoom_plays_out_over_frames_to_the_same_end() {
    let (mut damped, _) = setup();
    let (mut direct, _) = setup();
    damped.zoom_toward(2.0, None);
    assert!(damped.is_settling());
    let first = damped.eye();
    damped.settle(1.0 / 60.0);
    assert!(damped.eye() != first && damped.is_settling(), "part of it in the first frame");
    for _ in 0..200 {
        damped.settle(1.0 / 60.0);
    }
    assert!(!damped.is_settling());
    direct.zoom(2.0);
    assert!(damped.eye().distance(direct.eye()) < 1e-4);
}

#[test]
fn focus_looks_at_the_point_and_fit_all_sees_the_whole_scene() {
    let (mut c, _) = setup();
    let p = Vec3::new(-0.6, 0.4, 0.1);
    c.focus(p);
    assert!(c.target().distance(p) < 1e-4, "{}", c.target());
    c.fit_all(4.0 / 3.0);
    let cam = c.camera();
    let size = protrude::ImageSize::new(400, 300).unwrap();
    let (min, max) = c.bounds;
    for corner in [min, max, Vec3::new(min.x, max.y, 0.0), Vec3::new(max.x, min.y, max.z)] {
        let clip = cam.view_proj(size) * corner.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(clip.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "{corner} is out of view: {ndc}");
    }
}

#[test]
fn walking_keeps_eye_height_over_the_ground() {
    let scene = builtin::by_name("box", None).unwrap();
    let cam = Camera::new(Vec3::new(-0.9, 0.0, 1.0), Vec3::new(0.0, 0.0, 1.0), 60.0).unwrap();
    let mut c = CameraController::new(&cam, scene.bounds());
    c.mode = CameraMode::Walk;
    c.walk_by(&scene, Vec2::ZERO);
    let eye_height = ground::EYE_HEIGHT_M * ground::metre(&scene);
    assert!((c.height_above_ground(&scene) - eye_height).abs() < 1e-6);
    c.apply_motion(Motion { forward: 100.0, ..Default::default() }, &scene);
    assert!(c.eye().x < -0.375, "stopped at the box's wall: {}", c.eye());
    assert!((c.height_above_ground(&scene) - eye_height).abs() < 1e-6);
}

#[test]
fn angles_wrap() {
    assert_eq!(wrap_degrees(190.0), -170.0);
    assert_eq!(wrap_degrees(-190.0), 170.0);
    assert_eq!(wrap_degrees(180.0), 180.0);
}
