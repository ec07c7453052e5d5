//! Keyboard and mouse: what is held between events, and what each event asks of
//! the camera ([`CameraMove`]) or of the viewer ([`Command`]).
//!
//! Nothing here moves the camera or touches the panel by itself: the app asks this
//! module what an event means and applies the answer. Whether egui takes an event
//! first is the app's call too; it says so in the arguments (`free`).

use crate::camera::{CameraController, CameraMode, Motion};
use glam::Vec2;
use protrude::Method;
use std::time::{Duration, Instant};
use winit::event::{MouseButton, MouseScrollDelta};
use winit::keyboard::KeyCode;

/// Pixels of a pixel-precise scroll (a touchpad's) that make one wheel step.
const PIXELS_PER_WHEEL_STEP: f32 = 50.0;
/// Two clicks of the left button this close together and this near are a double-click.
const DOUBLE_CLICK: Duration = Duration::from_millis(400);
const DOUBLE_CLICK_PIXELS: f32 = 6.0;

/// The directions a held key moves in, as indices into [`HoldClock`]'s sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Axis {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    TurnLeft,
    TurnRight,
    TiltUp,
    TiltDown,
    ZoomIn,
    ZoomOut,
}
const AXES: usize = 12;

/// The movement key of `code`, if it is one: W/A/S/D, E/Space up, Q/Shift down,
/// the arrows turn and tilt, numpad +/- and Page Up/Down zoom.
fn axis(code: KeyCode) -> Option<Axis> {
    Some(match code {
        KeyCode::KeyW => Axis::Forward,
        KeyCode::KeyS => Axis::Back,
        KeyCode::KeyA => Axis::Left,
        KeyCode::KeyD => Axis::Right,
        KeyCode::KeyE | KeyCode::Space => Axis::Up,
        KeyCode::KeyQ | KeyCode::ShiftLeft | KeyCode::ShiftRight => Axis::Down,
        KeyCode::ArrowLeft => Axis::TurnLeft,
        KeyCode::ArrowRight => Axis::TurnRight,
        KeyCode::ArrowUp => Axis::TiltUp,
        KeyCode::ArrowDown => Axis::TiltDown,
        KeyCode::NumpadAdd | KeyCode::PageUp => Axis::ZoomIn,
        KeyCode::NumpadSubtract | KeyCode::PageDown => Axis::ZoomOut,
        _ => return None,
    })
}

/// How long each movement key has been held: the press time of each key down, and
/// the seconds of keys pressed and released since the last [`HoldClock::take`]. A
/// frame moves the camera by exactly the hold time since the one before, however
/// long frames take and however long the viewer idled before the press.
#[derive(Clone, Debug, Default)]
pub(crate) struct HoldClock {
    held: Vec<(KeyCode, Instant)>,
    banked: [f32; AXES],
    last_take: Option<Instant>,
    /// Every second taken so far, all directions together (for the trace).
    taken: f64,
}

impl HoldClock {
    /// The part of a hold from `pressed` to `until` not yet taken, seconds.
    fn span(&self, pressed: Instant, until: Instant) -> f32 {
        let from = self.last_take.map_or(pressed, |t| t.max(pressed));
        until.saturating_duration_since(from).as_secs_f32()
    }

    /// A movement key went down at `at` (an auto-repeat changes nothing).
    pub fn press(&mut self, code: KeyCode, at: Instant) {
        if !self.held.iter().any(|(c, _)| *c == code) {
            self.held.push((code, at));
        }
    }

    /// A movement key went up at `at`: its hold since the last take is banked.
    pub fn release(&mut self, code: KeyCode, at: Instant) {
        if let Some(i) = self.held.iter().position(|(c, _)| *c == code) {
            let (code, pressed) = self.held.remove(i);
            if let Some(a) = axis(code) {
                self.banked[a as usize] += self.span(pressed, at);
            }
        }
    }

    /// Whether a movement key is down.
    pub fn any_held(&self) -> bool {
        !self.held.is_empty()
    }

    /// Whether there is motion to take (a key down, or a hold banked).
    pub fn pending(&self) -> bool {
        self.any_held() || self.banked.iter().any(|&s| s > 0.0)
    }

    /// The seconds each direction was held since the last take, up to `now`.
    fn take(&mut self, now: Instant) -> [f32; AXES] {
        let mut out = std::mem::take(&mut self.banked);
        for &(code, pressed) in &self.held {
            if let Some(a) = axis(code) {
                out[a as usize] += self.span(pressed, now);
            }
        }
        self.last_take = Some(now);
        self.taken += out.iter().map(|&s| f64::from(s)).sum::<f64>();
        out
    }
}

/// On X11, winit 0.30 reports a wheel notch sent as a press and release of button 4
/// to 7 (XTest's, as `xdotool click 4` sends, remote desktops', and servers without
/// smooth scrolling) as two identical line steps: one for the press, one for the
/// release. (A wheel with smooth scrolling comes as valuator motion instead, one
/// line step a notch, its emulated button events dropped.) The X server's raw
/// button events, which come before each of the window's, tell the two apart:
/// this is where a wheel button is between them, so the release's line step is
/// dropped however long after the press it comes. (A window of 15 ms once told
/// them apart by time, and counted a notch twice when a loaded machine delayed
/// the release.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum WheelButton {
    /// No wheel button is between its press and its release's line step: a line
    /// step is a notch (of a smooth-scrolling wheel, or on another platform).
    #[default]
    Idle,
    /// A wheel button went down: the line step to come is its notch.
    Pressed,
    /// The press's line step was counted; the release's is still to come.
    Counted,
    /// The button went up after its press's line step: the next line step is the
    /// release's, and is dropped.
    Released,
}

/// Mouse and key state between events.
#[derive(Clone, Debug, Default)]
pub(crate) struct Input {
    /// The button of a drag that started outside the panel.
    drag: Option<MouseButton>,
    cursor: Option<Vec2>,
    clock: HoldClock,
    fast: bool,
    /// Where the last X11 wheel button is between its press and its release.
    wheel_button: WheelButton,
    /// The last left click: when and where.
    last_click: Option<(Instant, Vec2)>,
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
    /// Open or close the overlay of every binding (?, F1).
    ToggleHelp,
    /// The whole scene in view (F).
    FitAll,
    /// Walk mode on or off (G).
    ToggleWalk,
    /// Store the current viewpoint (V).
    SaveViewpoint,
    /// Go to the next stored viewpoint (B).
    NextViewpoint,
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
            CameraMove::Zoom(steps) => camera.zoom_toward(steps, None),
            CameraMove::FlySpeed(steps) => camera.change_fly_speed(steps),
        }
    }
}

impl Input {
    /// Whether a movement key is down or a hold is still to be taken.
    pub fn moving(&self) -> bool {
        self.clock.pending()
    }

    /// The motion the movement keys made since the last call, up to `now`.
    pub fn take_motion(&mut self, now: Instant) -> Motion {
        let s = self.clock.take(now);
        let net = |a: Axis, b: Axis| s[a as usize] - s[b as usize];
        Motion {
            forward: net(Axis::Forward, Axis::Back),
            right: net(Axis::Right, Axis::Left),
            up: net(Axis::Up, Axis::Down),
            turn: net(Axis::TurnLeft, Axis::TurnRight),
            tilt: net(Axis::TiltUp, Axis::TiltDown),
            zoom: net(Axis::ZoomIn, Axis::ZoomOut),
            fast: self.fast,
        }
    }

    /// The seconds movement keys have been held since the viewer opened, as its
    /// frames took them (all directions together): what the camera has moved by.
    pub fn held_seconds(&self) -> f64 {
        self.clock.taken
    }

    /// Where the cursor is, if in the window.
    pub fn cursor(&self) -> Option<Vec2> {
        self.cursor
    }

    /// Whether a drag is under way.
    pub fn dragging(&self) -> bool {
        self.drag.is_some()
    }

    /// Notes a key press (`pressed`, `repeat` for the keyboard's auto-repeat) or
    /// release at `at` and says whether it was one of the viewer's keys. Movement
    /// and modifier keys are always ours; Tab, C, F12, P and the method digits are
    /// ours pressed or not (a command only on the first press); R, Esc, H and the
    /// other command keys only on the first press.
    pub fn key(&mut self, code: KeyCode, pressed: bool, repeat: bool, at: Instant) -> Key {
        if axis(code).is_some() {
            if pressed {
                self.clock.press(code, at);
            } else {
                self.clock.release(code, at);
            }
            return Key::Ours(None);
        }
        if matches!(code, KeyCode::ControlLeft | KeyCode::ControlRight) {
            self.fast = pressed;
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
            KeyCode::Slash | KeyCode::F1 if first => Some(Command::ToggleHelp),
            KeyCode::KeyF if first => Some(Command::FitAll),
            KeyCode::KeyG if first => Some(Command::ToggleWalk),
            KeyCode::KeyV if first => Some(Command::SaveViewpoint),
            KeyCode::KeyB if first => Some(Command::NextViewpoint),
            _ => match method_digit(code).and_then(|i| Method::ALL.get(i)) {
                Some(&m) => first.then_some(Command::Method(m)),
                None => return Key::NotOurs,
            },
        };
        Key::Ours(command)
    }

    /// Notes a mouse button at `at`: a press starts a drag where it is `free` (the
    /// panel did not take it), the release of the dragging button ends it. Returns
    /// the cursor position of a free left double-click.
    pub fn button(&mut self, button: MouseButton, pressed: bool, free: bool, at: Instant) -> Option<Vec2> {
        if pressed {
            if free {
                self.drag = Some(button);
            }
            if free && button == MouseButton::Left {
                let here = self.cursor?;
                let double = self.last_click.is_some_and(|(t, p)| {
                    at.saturating_duration_since(t) < DOUBLE_CLICK && p.distance(here) < DOUBLE_CLICK_PIXELS
                });
                self.last_click = if double { None } else { Some((at, here)) };
                return double.then_some(here);
            }
        } else if self.drag == Some(button) {
            self.drag = None;
        }
        None
    }

    /// Notes an X11 wheel button (4 to 7) going down (`pressed`) or up, as the raw
    /// device events tell (see [`WheelButton`]). A release whose press made no line
    /// step here (the wheel turned over another window) leaves nothing to drop.
    pub fn wheel_button(&mut self, pressed: bool) {
        self.wheel_button = match (pressed, self.wheel_button) {
            (true, _) => WheelButton::Pressed,
            (false, WheelButton::Counted) => WheelButton::Released,
            (false, _) => WheelButton::Idle,
        };
    }

    /// The wheel steps of a wheel event, `None` for the line step of an X11 wheel
    /// button's release (see [`WheelButton`]).
    pub fn wheel_steps(&mut self, delta: MouseScrollDelta) -> Option<f32> {
        match delta {
            MouseScrollDelta::LineDelta(_, y) => {
                match self.wheel_button {
                    WheelButton::Released => {
                        self.wheel_button = WheelButton::Idle;
                        return None;
                    }
                    WheelButton::Pressed => self.wheel_button = WheelButton::Counted,
                    WheelButton::Idle | WheelButton::Counted => {}
                }
                Some(y)
            }
            MouseScrollDelta::PixelDelta(p) => Some(p.y as f32 / PIXELS_PER_WHEEL_STEP),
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
/// button, pan with the right or middle one; look around in fly and walk mode.
pub(crate) fn drag(mode: CameraMode, button: MouseButton, delta: Vec2) -> Option<CameraMove> {
    match (mode, button) {
        (CameraMode::Orbit, MouseButton::Left) => Some(CameraMove::Orbit(delta)),
        (CameraMode::Orbit, MouseButton::Right | MouseButton::Middle) => Some(CameraMove::Pan(delta)),
        (CameraMode::Fly | CameraMode::Walk, _) => Some(CameraMove::Look(delta)),
        _ => None,
    }
}

/// What `steps` wheel steps do in `mode`: zoom in orbit mode (toward the cursor,
/// which the app adds), change the speed in fly and walk mode.
pub(crate) fn wheel(mode: CameraMode, steps: f32) -> CameraMove {
    match mode {
        CameraMode::Orbit => CameraMove::Zoom(steps),
        CameraMode::Fly | CameraMode::Walk => CameraMove::FlySpeed(steps),
    }
}

/// Every key and mouse binding, for the help overlay (`?`): (keys, what they do).
pub const BINDINGS: &[(&str, &str)] = &[
    ("left-drag", "orbit: turn about the target; fly/walk: look around"),
    ("right/middle-drag", "orbit: pan"),
    ("wheel", "orbit: zoom toward the cursor; fly/walk: speed"),
    ("double-click", "focus the point under the cursor"),
    ("W A S D", "move (orbit: pan the target)"),
    ("E / Space, Q / Shift", "fly: up, down"),
    ("Ctrl (held)", "four times faster"),
    ("arrow keys", "turn and tilt"),
    ("numpad + / -, PgUp / PgDn", "zoom (fly: speed)"),
    ("Tab or C", "next mode: orbit, fly, walk"),
    ("G", "walk on or off (1.7 m above the ground)"),
    ("R", "reset the view"),
    ("F", "fit the whole scene"),
    ("V", "store this viewpoint"),
    ("B", "go to the next stored viewpoint"),
    ("F12 or P", "screenshot (camera and method in its PNG)"),
    ("1-9, 0, -, =", "pick a method (- exact, = mesh)"),
    ("I", "iteration view"),
    ("H", "hide / show the panel"),
    ("? or F1", "this help"),
    ("Esc", "quit"),
];

#[cfg(test)]
mod tests {
    use super::*;

    fn at(ms: u64) -> Instant {
        thread_local!(static T0: Instant = Instant::now());
        T0.with(|t| *t + Duration::from_millis(ms))
    }

    #[test]
    fn motion_is_the_hold_time_whatever_the_frames() {
        let mut input = Input::default();
        // Idle for a long time, then W held 2 s with frames every 0.4 s, then a tap.
        input.take_motion(at(0));
        assert_eq!(input.key(KeyCode::KeyW, true, false, at(10_000)), Key::Ours(None));
        let mut forward = 0.0;
        for k in 1..=5 {
            forward += input.take_motion(at(10_000 + 400 * k)).forward;
        }
        assert!((forward - 2.0).abs() < 1e-3, "{forward}");
        // Released between two frames: the part after the last frame still counts.
        input.key(KeyCode::KeyW, false, false, at(12_300));
        assert!(input.moving(), "a banked hold is still to be taken");
        assert!((input.take_motion(at(12_500)).forward - 0.3).abs() < 1e-3);
        assert!(!input.moving());
        // A 50 ms tap between two frames moves 50 ms, not a frame's worth.
        input.key(KeyCode::KeyS, true, false, at(13_000));
        input.key(KeyCode::KeyS, true, true, at(13_020));
        input.key(KeyCode::KeyS, false, false, at(13_050));
        assert!((input.take_motion(at(14_000)).forward + 0.05).abs() < 1e-3);
        // E and Space both lift; Shift lowers.
        input.key(KeyCode::Space, true, false, at(15_000));
        input.key(KeyCode::ShiftLeft, true, false, at(15_000));
        let m = input.take_motion(at(15_500));
        assert_eq!(m.up, 0.0, "up and down cancel");
        input.key(KeyCode::ShiftLeft, false, false, at(15_500));
        assert!((input.take_motion(at(16_000)).up - 0.5).abs() < 1e-3);
    }

    #[test]
    fn a_wheel_notch_is_one_step() {
        let mut input = Input::default();
        let up = MouseScrollDelta::LineDelta(0.0, 1.0);
        let down = MouseScrollDelta::LineDelta(0.0, -1.0);
        // X11 button 4: raw press, line step, raw release, line step again. The
        // release's step is dropped however late it comes (no clock is read).
        input.wheel_button(true);
        assert_eq!(input.wheel_steps(up), Some(1.0));
        input.wheel_button(false);
        assert_eq!(input.wheel_steps(up), None, "the release of the same notch");
        // The next notch counts, and so does one the other way.
        input.wheel_button(true);
        assert_eq!(input.wheel_steps(up), Some(1.0));
        input.wheel_button(false);
        assert_eq!(input.wheel_steps(up), None);
        input.wheel_button(true);
        assert_eq!(input.wheel_steps(down), Some(-1.0));
        input.wheel_button(false);
        assert_eq!(input.wheel_steps(down), None);
        // A smooth-scrolling wheel (no raw button events): every line step is a
        // notch, however close together.
        assert_eq!(input.wheel_steps(up), Some(1.0));
        assert_eq!(input.wheel_steps(up), Some(1.0));
        // A notch turned over another window (raw events only) leaves nothing to
        // drop here.
        input.wheel_button(true);
        input.wheel_button(false);
        assert_eq!(input.wheel_steps(up), Some(1.0));
    }

    #[test]
    fn double_clicks_are_close_in_time_and_place() {
        let mut input = Input::default();
        input.cursor_moved(Vec2::new(100.0, 100.0));
        assert_eq!(input.button(MouseButton::Left, true, true, at(0)), None);
        input.button(MouseButton::Left, false, true, at(50));
        assert_eq!(input.button(MouseButton::Left, true, true, at(200)), Some(Vec2::new(100.0, 100.0)));
        input.button(MouseButton::Left, false, true, at(250));
        assert_eq!(input.button(MouseButton::Left, true, true, at(2000)), None, "too late");
    }

    #[test]
    fn commands_come_on_the_first_press_only() {
        let mut input = Input::default();
        assert_eq!(input.key(KeyCode::Tab, true, false, at(0)), Key::Ours(Some(Command::ToggleCameraMode)));
        assert_eq!(input.key(KeyCode::Tab, true, true, at(0)), Key::Ours(None));
        assert_eq!(input.key(KeyCode::Tab, false, false, at(0)), Key::Ours(None));
        assert_eq!(input.key(KeyCode::F12, true, false, at(0)), Key::Ours(Some(Command::Screenshot)));
        assert_eq!(input.key(KeyCode::Escape, true, false, at(0)), Key::Ours(Some(Command::Quit)));
        // R, Esc and H are the panel's once they are no longer a first press.
        assert_eq!(input.key(KeyCode::Escape, false, false, at(0)), Key::NotOurs);
        assert_eq!(input.key(KeyCode::KeyR, true, true, at(0)), Key::NotOurs);
        assert_eq!(input.key(KeyCode::KeyX, true, false, at(0)), Key::NotOurs);
    }

    #[test]
    fn digits_pick_methods_in_order() {
        let mut input = Input::default();
        assert_eq!(input.key(KeyCode::Digit1, true, false, at(0)), Key::Ours(Some(Command::Method(Method::ALL[0]))));
        assert_eq!(input.key(KeyCode::Digit0, true, false, at(0)), Key::Ours(Some(Command::Method(Method::ALL[9]))));
        assert_eq!(
            input.key(KeyCode::Minus, true, false, at(0)),
            Key::Ours(Some(Command::Method(Method::ProtrudedExact)))
        );
        assert_eq!(input.key(KeyCode::Equal, true, false, at(0)), Key::Ours(Some(Command::Method(Method::Mesh))));
        assert_eq!(input.key(KeyCode::Digit1, false, false, at(0)), Key::Ours(None));
    }

    #[test]
    fn a_drag_reports_its_motion_until_its_button_is_released() {
        let mut input = Input::default();
        assert_eq!(input.cursor_moved(Vec2::new(10.0, 10.0)), None);
        input.button(MouseButton::Left, true, false, at(0));
        assert!(!input.dragging(), "a press the panel took starts no drag");
        input.button(MouseButton::Left, true, true, at(1000));
        assert_eq!(input.cursor_moved(Vec2::new(13.0, 6.0)), Some((MouseButton::Left, Vec2::new(3.0, -4.0))));
        input.button(MouseButton::Right, false, true, at(1000));
        assert!(input.dragging(), "another button's release does not end it");
        input.button(MouseButton::Left, false, true, at(1000));
        assert_eq!(input.cursor_moved(Vec2::new(20.0, 6.0)), None);
    }

    #[test]
    fn gestures_map_by_mode() {
        let d = Vec2::new(1.0, 2.0);
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Left, d), Some(CameraMove::Orbit(d)));
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Middle, d), Some(CameraMove::Pan(d)));
        assert_eq!(drag(CameraMode::Orbit, MouseButton::Back, d), None);
        assert_eq!(drag(CameraMode::Fly, MouseButton::Right, d), Some(CameraMove::Look(d)));
        assert_eq!(wheel(CameraMode::Orbit, 2.0), CameraMove::Zoom(2.0));
        assert_eq!(wheel(CameraMode::Walk, 2.0), CameraMove::FlySpeed(2.0));
        let pixels = MouseScrollDelta::PixelDelta(winit::dpi::PhysicalPosition::new(0.0, 100.0));
        assert_eq!(Input::default().wheel_steps(pixels), Some(2.0));
    }
}
