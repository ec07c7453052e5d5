//! The scripted run (`--frames N --camera-path orbit --screenshot FILE`): a fixed
//! number of frames, a camera that moves by itself, and a screenshot when the
//! window closes. Tests and demos drive the viewer this way.

use crate::camera::CameraController;
use crate::CameraPath;
use std::path::PathBuf;

/// Degrees an orbit turns per frame where no frame count makes it one full turn.
const ORBIT_DEG_PER_FRAME: f32 = 3.0;

/// How far a flight goes each frame, as a fraction of the scene's diagonal.
const FLIGHT_STEP: f32 = 1.0 / 500.0;

/// What the run was told to do by itself.
#[derive(Clone, Debug, Default)]
pub(crate) struct Script {
    path: Option<CameraPath>,
    frames: Option<u64>,
    screenshot: Option<PathBuf>,
}

impl Script {
    /// Follows `path`, stops after `frames` frames, saves `screenshot` at the end;
    /// each where given.
    pub fn new(path: Option<CameraPath>, frames: Option<u64>, screenshot: Option<PathBuf>) -> Self {
        Script { path, frames, screenshot }
    }

    /// Whether the script keeps frames coming without input.
    pub fn drives_frames(&self) -> bool {
        self.frames.is_some() || self.path.is_some()
    }

    /// Whether the script moves the camera (a path), so its frames are not still.
    pub fn moves(&self) -> bool {
        self.path.is_some()
    }

    /// Moves the camera one frame's step along the path.
    pub fn step(&self, camera: &mut CameraController) {
        match self.path {
            Some(CameraPath::Orbit) => camera.rotate_about_target(orbit_step_deg(self.frames), 0.0),
            Some(CameraPath::Flight) => camera.fly_level(FLIGHT_STEP * camera.scene_size()),
            None => {}
        }
    }

    /// Whether the frame drawn after `drawn` frames is the last.
    pub fn is_last_frame(&self, drawn: u64) -> bool {
        self.frames.is_some_and(|n| drawn + 1 >= n)
    }

    /// Whether `drawn` frames are all the script asked for.
    pub fn is_done(&self, drawn: u64) -> bool {
        self.frames.is_some_and(|n| drawn >= n)
    }

    /// The screenshot to save at the end, once.
    pub fn take_screenshot(&mut self) -> Option<PathBuf> {
        self.screenshot.take()
    }
}

/// An orbit's turn per frame: one full turn over `frames`, or a steady turn.
fn orbit_step_deg(frames: Option<u64>) -> f32 {
    frames.map(|n| 360.0 / n as f32).unwrap_or(ORBIT_DEG_PER_FRAME)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_orbit_turns_once_over_the_frames() {
        let step = orbit_step_deg(Some(24));
        assert!((step * 24.0 - 360.0).abs() < 1e-3);
        assert_eq!(orbit_step_deg(None), ORBIT_DEG_PER_FRAME);
    }

    #[test]
    fn the_run_ends_after_its_frames() {
        let script = Script::new(None, Some(3), None);
        assert!(script.drives_frames());
        assert!(!script.is_last_frame(1) && script.is_last_frame(2));
        assert!(!script.is_done(2) && script.is_done(3));
        let free = Script::default();
        assert!(!free.drives_frames() && !free.is_last_frame(100) && !free.is_done(100));
        let orbit = Script::new(Some(CameraPath::Orbit), None, Some("end.png".into()));
        assert!(orbit.drives_frames() && !orbit.is_done(1_000_000));
        let mut orbit = orbit;
        assert_eq!(orbit.take_screenshot(), Some(PathBuf::from("end.png")));
        assert_eq!(orbit.take_screenshot(), None);
    }
}
