//! The interactive camera: an orbit camera and a fly camera over one state.
//!
//! Both modes share an eye, a view direction (yaw and pitch) and a distance to the
//! point looked at, so switching between them never makes the view jump: orbiting
//! turns the eye about that point, flying moves the eye and carries the point along.
//! Speeds are in multiples of the scene's size, so the same gestures work on the
//! 2-unit box and on a city kilometres across.
//!
//! Walk mode is fly mode held at eye height ([`crate::ground::EYE_HEIGHT_M`]) above
//! the ground under the eye, its steps checked against the heightfield on the CPU
//! ([`crate::ground::walk`]). Motion comes as the seconds each key was held since the
//! last frame ([`Motion`]), so it is proportional to hold time at any frame rate.
//! Wheel zoom and drag orbit are damped: they are queued and played out over the
//! next frames ([`CameraController::settle`]).

use crate::ground;
use glam::{Vec2, Vec3};
use protrude::{Camera, Scene};

/// How mouse and keys move the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraMode {
    /// Drag to turn about the target, wheel to zoom, right or middle drag to pan.
    Orbit,
    /// WASD to move, Q/E or Space/Shift down and up, drag to look around.
    Fly,
    /// Fly at eye height above the ground: walls stop, kerbs are climbed.
    Walk,
}

impl CameraMode {
    /// The next mode: orbit, fly, walk, orbit.
    pub fn toggled(self) -> Self {
        match self {
            CameraMode::Orbit => CameraMode::Fly,
            CameraMode::Fly => CameraMode::Walk,
            CameraMode::Walk => CameraMode::Orbit,
        }
    }

    /// Whether the keys move the eye (fly and walk) rather than orbit it.
    pub fn moves_eye(self) -> bool {
        self != CameraMode::Orbit
    }

    /// The mode's name, for the panel.
    pub fn name(self) -> &'static str {
        match self {
            CameraMode::Orbit => "orbit",
            CameraMode::Fly => "fly",
            CameraMode::Walk => "walk",
        }
    }
}

/// Which fly movement keys are held.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FlyKeys {
    /// W.
    pub forward: bool,
    /// S.
    pub back: bool,
    /// A.
    pub left: bool,
    /// D.
    pub right: bool,
    /// E or Space.
    pub up: bool,
    /// Q or Shift.
    pub down: bool,
    /// Ctrl: four times faster.
    pub fast: bool,
}

impl FlyKeys {
    /// Whether any movement key is held.
    pub fn any(&self) -> bool {
        self.forward || self.back || self.left || self.right || self.up || self.down
    }
}

/// Seconds each movement key was held since the last frame, net (forward less back,
/// and so on): the camera moves by speed times these.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Forward (W) less back (S), seconds.
    pub forward: f32,
    /// Right (D) less left (A), seconds.
    pub right: f32,
    /// Up (E, Space) less down (Q, Shift), seconds.
    pub up: f32,
    /// Turn left (left arrow) less right, seconds.
    pub turn: f32,
    /// Tilt up (up arrow, orbit mode) less down, seconds.
    pub tilt: f32,
    /// Zoom in (numpad +, page up) less out, seconds.
    pub zoom: f32,
    /// Ctrl was held: four times faster.
    pub fast: bool,
}

impl Motion {
    /// Whether it moves anything.
    pub fn any(&self) -> bool {
        [self.forward, self.right, self.up, self.turn, self.tilt, self.zoom].iter().any(|v| *v != 0.0)
    }
}

/// Degrees a held arrow key turns per second.
const TURN_DEG_PER_S: f32 = 60.0;
/// Wheel steps a held zoom key makes per second.
const ZOOM_STEPS_PER_S: f32 = 4.0;
/// A walker's pace, metres per second (Ctrl: four times).
const WALK_M_PER_S: f32 = 1.4;
/// Time constant of the damped zoom and orbit, seconds.
const DAMPING_S: f32 = 0.08;

/// Degrees of turn per pixel dragged.
const ORBIT_DEG_PER_PIXEL: f32 = 0.3;
/// Degrees of turn per pixel when looking around in fly mode.
const LOOK_DEG_PER_PIXEL: f32 = 0.15;
/// How far pitch may go from the horizontal, in degrees (the up vector is `+z`, so
/// looking straight down or up has no defined screen orientation).
const MAX_PITCH_DEG: f32 = 89.0;
/// Zoom factor per wheel step.
const ZOOM_PER_STEP: f32 = 0.9;

/// The camera the viewer moves, in orbit or fly mode.
#[derive(Clone, Debug)]
pub struct CameraController {
    /// The current mode.
    pub mode: CameraMode,
    eye: Vec3,
    /// Azimuth of the view direction, from `+x` toward `+y`, degrees.
    yaw_deg: f32,
    /// Elevation of the view direction above the horizontal, degrees (negative: down).
    pitch_deg: f32,
    /// Distance from the eye to the point orbited.
    distance: f32,
    fov_y_deg: f32,
    /// The scene's bounds, for the near plane and speeds.
    bounds: (Vec3, Vec3),
    /// Fly speed in scene sizes per second.
    pub fly_speed: f32,
    /// The last camera that validated, returned if an update ever produced a bad one.
    last_good: Camera,
    /// Wheel steps of zoom still to play out, and the point zoomed toward.
    pending_zoom: (f32, Option<Vec3>),
    /// Degrees of orbit (yaw, pitch) still to play out.
    pending_orbit: Vec2,
}

impl CameraController {
    /// A controller that starts at `camera`, in orbit mode about its target.
    pub fn new(camera: &Camera, bounds: (Vec3, Vec3)) -> Self {
        let offset = camera.target - camera.eye;
        let distance = offset.length().max(1e-6);
        let dir = offset / distance;
        let mut c = CameraController {
            mode: CameraMode::Orbit,
            eye: camera.eye,
            yaw_deg: dir.y.atan2(dir.x).to_degrees(),
            pitch_deg: dir.z.clamp(-1.0, 1.0).asin().to_degrees().clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG),
            distance,
            fov_y_deg: camera.fov_y_deg,
            bounds,
            fly_speed: 0.5,
            last_good: *camera,
            pending_zoom: (0.0, None),
            pending_orbit: Vec2::ZERO,
        };
        // Re-derive the eye from the (possibly clamped) pitch, keeping the target.
        let target = camera.target;
        c.eye = target - c.direction() * c.distance;
        c
    }

    /// The size of the scene: the diagonal of its bounds.
    pub fn scene_size(&self) -> f32 {
        (self.bounds.1 - self.bounds.0).length().max(1e-6)
    }

    /// Updates the bounds after the height scale changed.
    pub fn set_bounds(&mut self, bounds: (Vec3, Vec3)) {
        self.bounds = bounds;
    }

    /// The unit view direction.
    pub fn direction(&self) -> Vec3 {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        Vec3::new(pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), pitch.sin())
    }

    /// The eye.
    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    /// The point orbited about.
    pub fn target(&self) -> Vec3 {
        self.eye + self.direction() * self.distance
    }

    /// The camera to draw with: its near plane fitted to the scene. Falls back to the
    /// last valid camera if the state ever degenerates (it should not).
    pub fn camera(&mut self) -> Camera {
        let mut cam =
            Camera { eye: self.eye, target: self.target(), up: Vec3::Z, fov_y_deg: self.fov_y_deg, near: 0.01 };
        cam.fit_near_plane(self.bounds.0, self.bounds.1);
        if cam.validate().is_ok() {
            self.last_good = cam;
        }
        self.last_good
    }

    /// Orbit: turns the eye about the target by a drag of `delta` pixels, damped
    /// (played out by [`Self::settle`]).
    pub fn orbit_drag(&mut self, delta: Vec2) {
        self.pending_orbit += -delta * ORBIT_DEG_PER_PIXEL;
    }

    /// Queues a damped zoom of `steps` wheel steps toward `about` (a point of the
    /// scene under the cursor), or toward the target.
    pub fn zoom_toward(&mut self, steps: f32, about: Option<Vec3>) {
        if about.is_some() {
            self.pending_zoom.1 = about;
        }
        self.pending_zoom.0 += steps;
    }

    /// Plays out `dt` seconds of the queued zoom and orbit; returns whether any is
    /// left (more frames wanted).
    pub fn settle(&mut self, dt: f32) -> bool {
        let k = 1.0 - (-dt.max(0.0) / DAMPING_S).exp();
        let (steps, about) = self.pending_zoom;
        if steps != 0.0 {
            let now = if steps.abs() < 0.01 { steps } else { steps * k };
            match about {
                Some(p) => self.zoom_about(now, p),
                None => self.zoom(now),
            }
            self.pending_zoom.0 -= now;
            if self.pending_zoom.0 == 0.0 {
                self.pending_zoom.1 = None;
            }
        }
        if self.pending_orbit != Vec2::ZERO {
            let now = if self.pending_orbit.length() < 0.05 { self.pending_orbit } else { self.pending_orbit * k };
            self.rotate_about_target(now.x, now.y);
            self.pending_orbit -= now;
        }
        self.is_settling()
    }

    /// Whether a damped zoom or orbit is still playing out.
    pub fn is_settling(&self) -> bool {
        self.pending_zoom.0 != 0.0 || self.pending_orbit != Vec2::ZERO
    }

    /// Zooms by `steps` wheel steps about the point `p`: eye and target move toward
    /// it by the same factor, so `p` stays where it is on screen.
    pub fn zoom_about(&mut self, steps: f32, p: Vec3) {
        let size = self.scene_size();
        let f = ZOOM_PER_STEP.powf(steps);
        let distance = (self.distance * f).clamp(1e-3 * size, 20.0 * size);
        let f = distance / self.distance;
        self.eye = p + (self.eye - p) * f;
        self.distance = distance;
    }

    /// Turns to look at `p` and goes halfway there (a double-click's focus), in
    /// orbit mode about it.
    pub fn focus(&mut self, p: Vec3) {
        let to = p - self.eye;
        let d = to.length();
        if !(d.is_finite() && d > 1e-6) {
            return;
        }
        let dir = to / d;
        self.yaw_deg = dir.y.atan2(dir.x).to_degrees();
        self.pitch_deg = dir.z.clamp(-1.0, 1.0).asin().to_degrees().clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
        self.distance = (0.5 * d).max(1e-3 * self.scene_size());
        self.eye = p - self.direction() * self.distance;
        self.pending_zoom = (0.0, None);
        self.pending_orbit = Vec2::ZERO;
    }

    /// Orbit about the centre of the scene's bounds from the current direction, far
    /// enough that the whole scene is in view (the fit-all view).
    pub fn fit_all(&mut self, aspect: f32) {
        let (min, max) = self.bounds;
        let centre = 0.5 * (min + max);
        let radius = 0.5 * (max - min).length();
        let half_fov = 0.5 * self.fov_y_deg.to_radians();
        let half = half_fov.min((half_fov.tan() * aspect.clamp(0.1, 10.0)).atan());
        self.pitch_deg = self.pitch_deg.min(-20.0);
        self.distance = radius / half.sin().max(1e-3);
        self.eye = centre - self.direction() * self.distance;
        self.pending_zoom = (0.0, None);
        self.pending_orbit = Vec2::ZERO;
    }

    /// The yaw and pitch of the view direction, degrees.
    pub fn angles(&self) -> (f32, f32) {
        (self.yaw_deg, self.pitch_deg)
    }

    /// The vertical field of view, degrees.
    pub fn fov_y_deg(&self) -> f32 {
        self.fov_y_deg
    }

    /// Scene units per pixel at the target's distance in a viewport `height`
    /// pixels tall (for the scale bar).
    pub fn units_per_pixel(&self, height: f32) -> f32 {
        2.0 * self.distance * (self.fov_y_deg.to_radians() * 0.5).tan() / height.max(1.0)
    }

    /// Moves the camera by `motion` in the current mode: orbit (arrows turn about
    /// the target, zoom keys zoom), fly (WASD, Q/E; arrows turn the view) or walk
    /// (as fly, horizontally, at eye height over `scene`'s ground).
    pub fn apply_motion(&mut self, motion: Motion, scene: &Scene) {
        let fast = if motion.fast { 4.0 } else { 1.0 };
        match self.mode {
            CameraMode::Orbit => {
                self.rotate_about_target(motion.turn * TURN_DEG_PER_S * fast, motion.tilt * TURN_DEG_PER_S * fast);
                if motion.zoom != 0.0 {
                    self.zoom(motion.zoom * ZOOM_STEPS_PER_S * fast);
                }
                // WASD pan the target across the ground in orbit mode too.
                if motion.forward != 0.0 || motion.right != 0.0 {
                    let (flat, right) = self.flat_axes();
                    let speed = 0.5 * self.distance * fast;
                    self.eye += (flat * motion.forward + right * motion.right) * speed;
                }
            }
            CameraMode::Fly | CameraMode::Walk => {
                self.yaw_deg = wrap_degrees(self.yaw_deg + motion.turn * TURN_DEG_PER_S);
                self.pitch_deg = (self.pitch_deg + motion.tilt * TURN_DEG_PER_S).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
                let (flat, right) = self.flat_axes();
                if self.mode == CameraMode::Fly {
                    let reach = self.eye.z.abs().max(0.01 * self.scene_size());
                    let speed = self.fly_speed * reach * fast;
                    self.eye += (flat * motion.forward + right * motion.right + Vec3::Z * motion.up) * speed;
                    if motion.zoom != 0.0 {
                        self.change_fly_speed(motion.zoom * ZOOM_STEPS_PER_S);
                    }
                } else {
                    let m = ground::metre(scene);
                    let step = (flat * motion.forward + right * motion.right).truncate() * WALK_M_PER_S * m * fast;
                    self.walk_by(scene, step);
                }
            }
        }
    }

    /// The horizontal forward and right unit vectors.
    fn flat_axes(&self) -> (Vec3, Vec3) {
        let dir = self.direction();
        let flat = Vec3::new(dir.x, dir.y, 0.0).normalize_or(Vec3::X);
        (flat, flat.cross(Vec3::Z))
    }

    /// Walk: moves the eye horizontally by `step` over `scene`'s ground (walls stop
    /// it, kerbs are climbed) and sets it at eye height over the ground it ends on.
    pub fn walk_by(&mut self, scene: &Scene, step: Vec2) {
        let m = ground::metre(scene);
        let eye_height = ground::EYE_HEIGHT_M * m;
        let here = self.eye.truncate();
        // Feet where the eye is: the ground under it, unless the eye is lower than
        // that plus the eye height (just switched to walking inside a wall: stand on top).
        let feet = ground::height_at(scene, here);
        let (p, feet) = ground::walk(scene, here, feet, step);
        self.eye = p.extend(feet + eye_height);
    }

    /// The eye's height above the ground under it.
    pub fn height_above_ground(&self, scene: &Scene) -> f32 {
        self.eye.z - ground::height_at(scene, self.eye.truncate())
    }

    /// Turns the eye about the target: `yaw` degrees about `+z`, `pitch` degrees up
    /// or down (positive: the view direction rises, the eye sinks).
    pub fn rotate_about_target(&mut self, yaw_deg: f32, pitch_deg: f32) {
        let target = self.target();
        self.yaw_deg = wrap_degrees(self.yaw_deg + yaw_deg);
        self.pitch_deg = (self.pitch_deg + pitch_deg).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
        self.eye = target - self.direction() * self.distance;
    }

    /// Orbit: moves the eye toward (positive `steps`) or away from the target.
    pub fn zoom(&mut self, steps: f32) {
        let target = self.target();
        let size = self.scene_size();
        self.distance = (self.distance * ZOOM_PER_STEP.powf(steps)).clamp(1e-3 * size, 20.0 * size);
        self.eye = target - self.direction() * self.distance;
    }

    /// Orbit: slides eye and target in the view plane by a drag of `delta` pixels in
    /// a viewport `height` pixels tall, so the point under the cursor follows it at
    /// the target's depth.
    pub fn pan(&mut self, delta: Vec2, height: f32) {
        let dir = self.direction();
        let right = dir.cross(Vec3::Z).normalize_or_zero();
        let up = right.cross(dir);
        let units_per_pixel = 2.0 * self.distance * (self.fov_y_deg.to_radians() * 0.5).tan() / height.max(1.0);
        self.eye += (-delta.x * right + delta.y * up) * units_per_pixel;
    }

    /// Fly: turns the view direction by a drag of `delta` pixels, the eye fixed.
    pub fn look(&mut self, delta: Vec2) {
        self.yaw_deg = wrap_degrees(self.yaw_deg - delta.x * LOOK_DEG_PER_PIXEL);
        self.pitch_deg = (self.pitch_deg - delta.y * LOOK_DEG_PER_PIXEL).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
    }

    /// Fly: moves the eye as if `keys` were held for `dt` seconds. Forward and sideways
    /// stay horizontal, so flying over a city keeps its height. The speed is
    /// `fly_speed` times the eye's height above the base plane (as in a map viewer:
    /// fast high up, walking pace in a street), but never below a hundredth of the
    /// scene, so a walk along the ground still gets somewhere.
    pub fn fly(&mut self, keys: FlyKeys, dt: f32) {
        let dir = self.direction();
        let flat = Vec3::new(dir.x, dir.y, 0.0).normalize_or(Vec3::X);
        let right = flat.cross(Vec3::Z);
        let axis = |pos: bool, neg: bool| (pos as i32 - neg as i32) as f32;
        let step = flat * axis(keys.forward, keys.back)
            + right * axis(keys.right, keys.left)
            + Vec3::Z * axis(keys.up, keys.down);
        let reach = self.eye.z.abs().max(0.01 * self.scene_size());
        let speed = self.fly_speed * reach * if keys.fast { 4.0 } else { 1.0 };
        self.eye += step.normalize_or_zero() * speed * dt.max(0.0);
    }

    /// Fly: the wheel changes the speed.
    pub fn change_fly_speed(&mut self, steps: f32) {
        self.fly_speed = (self.fly_speed * 1.25f32.powf(steps)).clamp(0.005, 5.0);
    }
}

/// An angle brought into `(-180, 180]` degrees.
fn wrap_degrees(a: f32) -> f32 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 {
        w - 360.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
}
