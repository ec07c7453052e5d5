//! Keyboard and mouse: what is held between events, and what each event asks of
//! the camera ([`CameraMove`]) or of the viewer ([`Command`]).
//!
//! Nothing here moves the camera or touches the panel by itself: the app asks this
//! module what an event means and applies the answer. Whether egui takes an event
//! first is the app's call too; it says so in the arguments (`free`).

use crate::camera::{CameraController, CameraMode, FlyKeys};
use glam::Vec2;
use protrude::Method;
use winit::event::{MouseButton, MouseScrollDelta};
use winit::keyboard::KeyCode;

/// Pixels of a pixel-precise scroll (a touchpad's) that make one wheel step.
const PIXELS_PER_WHEEL_STEP: f32 = 50.0;

/// Mouse and key state between events.
#[derive(Clone, Debug, Default)]
pub(crate) struct Input {
    /// The button of a drag that started outside the panel.
    drag: Option<MouseButton>,
    cursor: Option<Vec2>,
    keys: FlyKeys,
    shift: bool,
    space: bool,
    q: bool,
    e: bool,
}

/// A one-off request made with a key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Command {
    /// Switch between orbit and fly (Tab, C).
    ToggleCameraMode,
    /// Go back to the view the viewer opened with (R).
    ResetCamera,
    /// Save a screenshot (F12, P).
    Screenshot,
    /// Close the viewer (Esc).
    Quit,
    /// Hide or show the panel (H).
    TogglePanel,
    /// Switch the iteration view on or off (I).
    ToggleIterations,
    /// Draw this method (1-9, 0, -, = in `Method::ALL` order).
    Method(Method),
}

/// How a key event was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Key {
    /// Not one of the viewer's keys (or not at this moment): egui may have it.
    NotOurs,
    /// One of the viewer's keys: its state is noted, and the press that triggers
    /// a command carries it.
    Ours(Option<Command>),
}

/// A camera motion asked for by the mouse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum CameraMove {
    /// Orbit: turn about the target by a drag of this many pixels.
    Orbit(Vec2),
    /// Orbit: move eye and target across the view by a drag of this many pixels.
    Pan(Vec2),
    /// Fly: turn the view direction by a drag of this many pixels.
    Look(Vec2),
    /// Orbit: zoom by this many wheel steps.
    Zoom(f32),
    /// Fly: change the speed by this many wheel steps.
    FlySpeed(f32),
}

impl CameraMove {
    /// Applies the motion; `viewport_height` in pixels scales a pan.
    pub fn apply(self, camera: &mut CameraController, viewport_height: f32) {
        match self {
            CameraMove::Orbit(delta) => camera.orbit_drag(delta),
            CameraMove::Pan(delta) => camera.pan(delta, viewport_height),
            CameraMove::Look(delta) => camera.look(delta),
            CameraMove::Zoom(steps) => camera.zoom(steps),
            CameraMove::FlySpeed(steps) => camera.change_fly_speed(steps),
        }
    }
}

impl Input {
    /// The fly movement keys held.
    pub fn fly_keys(&self) -> FlyKeys {
        self.keys
    }

    /// Whether a drag is under way.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Notes a key press (`pressed`, `repeat` for the keyboard's auto-repeat) or
    /// release and says whether it was one of the viewer's keys. Movement and
    /// modifier keys are always ours; Tab, C, F12, P and the method digits are ours
    /// pressed or not (a command only on the first press); R, Esc and H only on the
    /// first press.
    pub fn key(&mut self, code: KeyCode, pressed: bool, repeat: bool) -> Key {
        if let Some(held) = self.held(code) {
            *held = pressed;
            self.keys.up = self.e || self.space;
            self.keys.down = self.q || self.shift;
            return Key::Ours(None);
        }
        let first = pressed && !repeat;
        let command = match code {
            KeyCode::Tab | KeyCode::KeyC => first.then_some(Command::ToggleCameraMode),
            KeyCode::KeyR if first => Some(Command::ResetCamera),
            KeyCode::F12 | KeyCode::KeyP => first.then_some(Command::Screenshot),
            KeyCode::Escape if first => Some(Command::Quit),
            KeyCode::KeyH if first => Some(Command::TogglePanel),
            KeyCode::KeyI if first => Some(Command::ToggleIterations),
            _ => match method_digit(code).and_then(|i| Method::ALL.get(i)) {
                Some(&m) => first.then_some(Command::Method(m)),
                None => return Key::NotOurs,
            },
        };
        Key::Ours(command)
    }

    /// The state of a movement or modifier key.
    fn held(&mut self, code: KeyCode) -> Option<&mut bool> {
        Some(match code {
            KeyCode::KeyW => &mut self.keys.forward,
            KeyCode::KeyS => &mut self.keys.back,
            KeyCode::KeyA => &mut self.keys.left,
            KeyCode::KeyD => &mut self.keys.right,
            KeyCode::KeyE => &mut self.e,
            KeyCode::KeyQ => &mut self.q,
            KeyCode::Space => &mut self.space,
            KeyCode::ShiftLeft | KeyCode::ShiftRight => &mut self.shift,
            KeyCode::ControlLeft | KeyCode::ControlRight => &mut self.keys.fast,
            _ => return None,
        })
    }

    /// Notes a mouse button: a press starts a drag where it is `free` (the panel
    /// did not take it), the release of the dragging button ends it.
    pub fn button(&mut self, button: MouseButton, pressed: bool, free: bool) {
        if pressed {
            if free {
                self.drag = Some(button);
            }
        } else if self.drag == Some(button) {
            self.drag = None;
        }
    }

    /// Notes where the cursor went; during a drag, returns its button and how far
    /// the cursor moved since the last position known.
    pub fn cursor_moved(&mut self, position: Vec2) -> Option<(MouseButton, Vec2)> {
        let moved = match (self.drag, self.cursor) {
            (Some(button), Some(last)) => Some((button, position - last)),
            _ => None,
        };
        self.cursor = Some(position);
        moved
    }

    /// Notes that the cursor left the window.
    pub fn cursor_left(&mut self) {
        self.cursor = None;
    }
}

/// The digit keys 1-9, 0, the minus key and the equals key as indices 0-11.
fn method_digit(code: KeyCode) -> Option<usize> {
    [
        KeyCode::Digit1,
        KeyCode::Digit2,
        KeyCode::Digit3,
        KeyCode::Digit4,
        KeyCode::Digit5,
        KeyCode::Digit6,
        KeyCode::Digit7,
        KeyCode::Digit8,
        KeyCode::Digit9,
        KeyCode::Digit0,
        KeyCode::Minus,
        KeyCode::Equal,
    ]
    .iter()
    .position(|&d| d == code)
}

/// What a drag with `button` by `delta` pixels does in `mode`: orbit with the left
/// button, pan with the right or middle one; look around in fly mode.
pub(crate) fn drag(mode: CameraMode, button: MouseButton, delta: Vec2) -> Option<CameraMove> {
    match (mode, button) {
        (CameraMode::Orbit, MouseButton::Left) => Some(CameraMove::Orbit(delta)),
        (CameraMode::Orbit, MouseButton::Right | MouseButton::Middle) => Some(CameraMove::Pan(delta)),
        (CameraMode::Fly, _) => Some(CameraMove::Look(delta)),
        _ => None,
    }
}

/// What the wheel does in `mode`: zoom in orbit mode, change the speed in fly mode.
pub(crate) fn wheel(mode: CameraMode, delta: MouseScrollDelta) -> CameraMove {
    let steps = match delta {
        MouseScrollDelta::LineDelta(_, y) => y,
        MouseScrollDelta::PixelDelta(p) => p.y as f32 / PIXELS_PER_WHEEL_STEP,
    };
    match mode {
        CameraMode::Orbit => CameraMove::Zoom(steps),
        CameraMode::Fly => CameraMove::FlySpeed(steps),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn movement_keys_are_held_until_released() {
        let mut input = Input::default();
        assert_eq!(input.key(KeyCode::KeyW, true, false), Key::Ours(None));
        assert_eq!(input.key(KeyCode::Space, true, false), Key::Ours(None));
        assert!(input.fly_keys().forward && input.fly_keys().up && !input.fly_keys().down);
        input.key(KeyCode::Space, false, false);
        input.key(KeyCode::KeyE, true, false);
        assert!(input.fly_keys().up, "E also lifts");
        input.key(KeyCode::KeyE, false, false);
        input.key(KeyCode::KeyW, false, false);
        assert!(!input.fly_keys().any());
    }

    #[test]
    fn commands_come_on_the_first_press_only() {
        let mut input = Input::default();
        assert_eq!(input.key(KeyCode::Tab, true, false), Key::Ours(Some(Command::ToggleCameraMode)));
        assert_eq!(input.key(KeyCode::Tab, true, true), Key::Ours(None));
        assert_eq!(input.key(KeyCode::Tab, false, false), Key::Ours(None));
        assert_eq!(input.key(KeyCode::F12, true, false), Key::Ours(Some(Command::Screenshot)));
        assert_eq!(input.key(KeyCode::Escape, true, false), Key::Ours(Some(Command::Quit)));
        // R, Esc and H are the panel's once they are no longer a first press.
        assert_eq!(input.key(KeyCode::Escape, false, false), Key::NotOurs);
        assert_eq!(input.key(KeyCode::KeyR, true, true), Key::NotOurs);
        assert_eq!(input.key(KeyCode::KeyX, true, false), Key::NotOurs);
    }

    #[test]
    fn digits_pick_methods_in_order() {
        let mut input = Input::default();
        assert_eq!(input.key(KeyCode::Digit1, true, false), Key::Ours(Some(Command::Method(Method::ALL[0]))));
        assert_eq!(input.key(KeyCode::Digit0, true, false), Key::Ours(Some(Command::Method(Method::ALL[9]))));
        assert_eq!(input.key(KeyCode::Minus, true, false), Key::Ours(Some(Command::Method(Method::ProtrudedExact))));
        assert_eq!(input.key(KeyCode::Equal, true, false), Key::Ours(Some(Command::Method(Method::Mesh))));
        assert_eq!(input.key(KeyCode::Digit1, false, false), Key::Ours(None));
    }

    #[test]
    fn a_drag_reports_its_motion_until_its_button_is_released() {
        let mut input = Input::default();
        assert_eq!(input.cursor_moved(Vec2::new(10.0, 10.0)), None);
        input.button(MouseButton::Left, true, false);
        assert!(!input.dragging(), "a press the panel took starts no drag");
        input.button(MouseButton::Left, true, true);
        assert_eq!(input.cursor_moved(Vec2::new(13.0, 6.0)), Some((MouseButton::Left, Vec2::new(3.0, -4.0))));
        input.button(MouseButton::Right, false, true);
        assert!(input.dragging(), "another button's release does not end it");
        input.button(MouseButton::Left, false, true);
        assert_eq!(input.cursor_moved(Vec2::new(20.0, 6.0)), None);
    }

    #[test]
    fn gestures_map_by_mode() {
        let d = Vec2::new(1.0, 2.0);
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Left, d), Some(CameraMove::Orbit(d)));
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Middle, d), Some(CameraMove::Pan(d)));
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Back, d), None);
        assert_eq!(drag(CameraMode::Fly, MouseButton::Right, d), Some(CameraMove::Look(d)));
        assert_eq!(wheel(CameraMode::Orbit, MouseScrollDelta::LineDelta(0.0, 2.0)), CameraMove::Zoom(2.0));
        let pixels = MouseScrollDelta::PixelDelta(winit::dpi::PhysicalPosition::new(0.0, 100.0));
        assert_eq!(wheel(CameraMode::Fly, pixels), CameraMove::FlySpeed(2.0));
    }
}
