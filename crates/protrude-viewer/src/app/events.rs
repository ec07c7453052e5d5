//! How the viewer reacts: window events (through [`crate::input`]), the commands
//! of its keys, and the actions the panel asks for after its pass.

use super::View;
use crate::camera::{CameraController, CameraMode};
use crate::input::{self, CameraMove, Command, Input, Key};
use crate::ui::UiActions;
use crate::window::{Flow, Surface};
use glam::Vec2;
use protrude::DebugView;
use winit::event::{ElementState, WindowEvent};
use winit::keyboard::PhysicalKey;

impl View {
    /// Answers a window event other than a redraw.
    pub(super) fn on_event(&mut self, surface: &Surface, event: &WindowEvent) -> Flow {
        let mut flow = Flow::Continue;
        // Our own keys first (Tab would otherwise move egui's focus), unless egui is
        // taking keyboard input; releases always, so no key stays held.
        if let WindowEvent::KeyboardInput { event: key, .. } = event {
            let pressed = key.state == ElementState::Pressed;
            let taken = match key.physical_key {
                PhysicalKey::Code(code) if !pressed || !self.overlay.wants_keyboard() => {
                    self.input.key(code, pressed, key.repeat)
                }
                _ => Key::NotOurs,
            };
            if let Key::Ours(command) = taken {
                if let Some(command) = command {
                    flow = self.command(surface, command);
                }
                if pressed {
                    surface.request_redraw();
                    return flow;
                }
            }
        }
        let response = self.overlay.on_window_event(surface.window(), event);
        if response.repaint {
            surface.request_redraw();
        }
        match event {
            WindowEvent::Focused(false) => self.input = Input::default(),
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = *state == ElementState::Pressed;
                let free = !response.consumed && !self.overlay.wants_pointer();
                self.input.button(*button, pressed, free);
            }
            WindowEvent::CursorMoved { position, .. } => {
                let position = Vec2::new(position.x as f32, position.y as f32);
                if let Some((button, delta)) = self.input.cursor_moved(position) {
                    match input::drag(self.camera.mode, button, delta) {
                        Some(motion) => self.move_camera(surface, motion),
                        None => surface.request_redraw(),
                    }
                }
            }
            WindowEvent::CursorLeft { .. } => self.input.cursor_left(),
            WindowEvent::MouseWheel { delta, .. } if !response.consumed && !self.overlay.pointer_over() => {
                self.move_camera(surface, input::wheel(self.camera.mode, *delta));
            }
            _ => {}
        }
        flow
    }

    /// Carries out a key's command.
    fn command(&mut self, surface: &Surface, command: Command) -> Flow {
        match command {
            Command::ToggleCameraMode => {
                self.camera.mode = self.camera.mode.toggled();
                self.controls.camera_mode = self.camera.mode;
            }
            Command::ResetCamera => self.reset_camera(),
            Command::Screenshot => self.screenshot_to_status(surface),
            Command::Quit => return Flow::Exit,
            Command::TogglePanel => self.controls.show_panel = !self.controls.show_panel,
            Command::ToggleIterations => {
                let s = &mut self.controls.settings;
                s.debug = match s.debug {
                    DebugView::Shaded => DebugView::Iterations,
                    DebugView::Iterations => DebugView::Shaded,
                };
            }
            Command::Method(m) => {
                self.controls.method = m;
                self.controls.settings.aux_edges = None;
            }
        }
        Flow::Continue
    }

    /// Moves the camera as the mouse asked.
    fn move_camera(&mut self, surface: &Surface, motion: CameraMove) {
        let (_, height) = surface.size();
        motion.apply(&mut self.camera, height as f32);
        if let CameraMove::FlySpeed(_) = motion {
            self.controls.fly_speed = self.camera.fly_speed;
        }
        surface.request_redraw();
    }

    /// Goes back to the view the viewer opened with, in the same mode and at the
    /// same fly speed.
    fn reset_camera(&mut self) {
        let mode = self.camera.mode;
        let speed = self.camera.fly_speed;
        self.camera = CameraController::new(&self.initial_camera, self.gpu_scene.bounds());
        self.camera.mode = mode;
        self.camera.fly_speed = speed;
    }

    /// Applies what the panel asked for.
    pub(super) fn apply(&mut self, surface: &Surface, actions: UiActions) {
        if actions.height_scale_changed {
            match self.gpu_scene.set_height_scale(self.controls.height_scale) {
                Ok(()) => {
                    // The CPU scene follows, for the views computed from it.
                    let _ = self.scene.set_height_scale(self.controls.height_scale);
                    self.camera.set_bounds(self.gpu_scene.bounds());
                }
                Err(e) => {
                    self.readout.status = Some(e.to_string());
                    self.controls.height_scale = self.gpu_scene.height_scale();
                }
            }
        }
        if actions.camera_changed {
            self.camera.mode = self.controls.camera_mode;
            self.camera.fly_speed = self.controls.fly_speed;
        }
        if actions.reset_camera {
            self.reset_camera();
        }
        if actions.street_level {
            // Down into the longest street, flying, at walking pace.
            let street = protrude::views::street_view(&self.scene);
            let speed = self.camera.fly_speed;
            self.camera = CameraController::new(&street, self.gpu_scene.bounds());
            self.camera.mode = CameraMode::Fly;
            self.camera.fly_speed = speed;
        }
        if actions.screenshot {
            self.screenshot_to_status(surface);
        }
        // Slider values are in range by construction; keep the settings valid anyway.
        if let Err(e) = self.controls.settings.validate() {
            self.readout.status = Some(e.to_string());
            self.controls.settings = Default::default();
        }
        self.controls.camera_mode = self.camera.mode;
        if actions != UiActions::default() {
            surface.request_redraw();
        }
    }

    /// Takes a screenshot into the screenshot folder, reporting the outcome in the panel.
    fn screenshot_to_status(&mut self, surface: &Surface) {
        self.readout.status = Some(match self.screenshot(surface, None) {
            Ok(path) => format!("saved {}", path.display()),
            Err(e) => format!("screenshot failed: {e}"),
        });
        surface.request_redraw();
    }
}
