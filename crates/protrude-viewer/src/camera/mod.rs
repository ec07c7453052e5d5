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
//! next frames ([`CameraController::settle`]). What held keys do in fly and walk
//! mode, and walking itself, are in `fly`.

use glam::{Vec2, Vec3};
use protrude::Camera;

mod fly;

pub use fly::{FlyKeys, Motion};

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

/// Time constant of the damped zoom and orbit, seconds.
const DAMPING_S: f32 = 0.08;

/// Degrees of turn per pixel dragged.
const ORBIT_DEG_PER_PIXEL: f32 = 0.3;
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

    /// Turns the eye about the target: `yaw` degrees about `+z`, `pitch` degrees up
    /// or down (positive: the view direction rises, the eye sinks).
    pub fn rotate_about_target(&mut self, yaw_deg: f32, pitch_deg: f32) {
        let target = self.target();
        self.yaw_deg = wrap_degrees(self.yaw_deg + yaw_deg);
        self.pitch_deg = (self.pitch_deg + pitch_deg).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
        self.eye = target - self.direction() * self.distance;
    }

    /// Moves the eye (and the target with it) `distance` along the view's horizontal
    /// direction, keeping its height and where it looks.
    pub fn fly_level(&mut self, distance: f32) {
        let d = self.direction();
        self.eye += Vec3::new(d.x, d.y, 0.0).normalize_or_zero() * distance;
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
mod tests;
