//! Fly and walk: what held keys do to the camera ([`Motion`], [`FlyKeys`]), the
//! look-around drag, the wheel's speed steps, and walking over the ground at eye
//! height. (Orbiting, zooming and the shared state are in the parent module.)

use super::{wrap_degrees, CameraController, CameraMode, MAX_PITCH_DEG};
use crate::ground;
use glam::{Vec2, Vec3};
use protrude::Scene;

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
/// Degrees of turn per pixel when looking around in fly mode.
const LOOK_DEG_PER_PIXEL: f32 = 0.15;

impl CameraController {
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
