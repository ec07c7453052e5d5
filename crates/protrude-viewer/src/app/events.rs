//! How the viewer reacts: window events (through [`crate::input`]), the commands
//! of its keys, and the actions the panel asks for after its pass.

use super::Viewer;
use crate::camera::{CameraController, CameraMode};
use crate::error::ViewerError;
use crate::gpu_ground::GpuGround;
use crate::input::{self, CameraMove, Command, Input, Key};
use crate::ui::UiActions;
use crate::window::{Flow, Surface};
use glam::Vec2;
use protrude::{DebugView, ImageSize};
use std::time::Instant;
use winit::event::{ElementState, WindowEvent};
use winit::keyboard::PhysicalKey;

impl Viewer {
    /// Answers a window event other than a redraw.
    pub(super) fn on_event(&mut self, surface: &Surface, event: &WindowEvent) -> Flow {
        let mut flow = Flow::Continue;
        let now = Instant::now();
        // Our own keys first (Tab would otherwise move egui's focus), unless egui is
        // taking keyboard input; releases always, so no key stays held.
        if let WindowEvent::KeyboardInput { event: key, .. } = event {
            let pressed = key.state == ElementState::Pressed;
            let taken = match key.physical_key {
                PhysicalKey::Code(code) if !pressed || !self.overlay.wants_keyboard() => {
                    self.input.key(code, pressed, key.repeat, now)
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
                if let Some(at) = self.input.button(*button, pressed, free, now) {
                    if let Some(p) = self.pick(surface, at) {
                        self.camera.focus(p);
                        self.camera.mode = CameraMode::Orbit;
                    }
                    surface.request_redraw();
                }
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
            WindowEvent::DroppedFile(path) => {
                let line = match self.drop_model(surface, path) {
                    Ok(at) => format!("{} stands at {:.1}, {:.1}, {:.1}", path.display(), at.x, at.y, at.z),
                    Err(e) => e.to_string(),
                };
                println!("{line}");
                self.readout.status = Some(line);
                surface.request_redraw();
            }
            WindowEvent::MouseWheel { delta, .. } if !response.consumed && !self.overlay.pointer_over() => {
                let Some(steps) = self.input.wheel_steps(*delta) else { return flow };
                match input::wheel(self.camera.mode, steps) {
                    // Zoom toward the point under the cursor, as map viewers do.
                    CameraMove::Zoom(steps) => {
                        let about = self.input.cursor().and_then(|c| self.pick(surface, c));
                        self.camera.zoom_toward(steps, about);
                        surface.request_redraw();
                    }
                    motion => self.move_camera(surface, motion),
                }
            }
            _ => {}
        }
        flow
    }

    /// Carries out a key's command.
    fn command(&mut self, surface: &Surface, command: Command) -> Flow {
        match command {
            Command::ToggleCameraMode => self.set_mode(self.camera.mode.toggled()),
            Command::ToggleWalk => {
                self.set_mode(if self.camera.mode == CameraMode::Walk { CameraMode::Fly } else { CameraMode::Walk })
            }
            Command::ToggleHelp => self.controls.show_help = !self.controls.show_help,
            Command::FitAll => self.fit_all(surface),
            Command::SaveViewpoint => self.save_viewpoint(),
            Command::NextViewpoint => self.next_viewpoint(),
            Command::ResetCamera => self.reset_camera(),
            Command::Screenshot => self.screenshot_to_status(surface),
            Command::Quit => return Flow::Exit,
            Command::TogglePanel => self.controls.show_panel = !self.controls.show_panel,
            Command::ToggleIterations => {
                let s = &mut self.controls.settings;
                s.debug = match s.debug {
                    DebugView::Shaded | DebugView::Method => DebugView::Iterations,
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

    /// Switches the camera mode; walking starts at eye height over the ground.
    fn set_mode(&mut self, mode: CameraMode) {
        self.camera.mode = mode;
        if mode == CameraMode::Walk {
            self.camera.walk_by(&self.scene, Vec2::ZERO);
        }
        self.controls.camera_mode = mode;
    }

    /// The point of the scene under the window pixel `at`, found on the CPU.
    fn pick(&mut self, surface: &Surface, at: Vec2) -> Option<glam::Vec3> {
        let (width, height) = surface.size();
        let size = ImageSize::new(width, height).ok()?;
        let (origin, dir) = self.camera.camera().ray(size, at);
        crate::ground::pick(&self.scene, origin, dir)
    }

    /// Stands the glTF model dropped onto the window (`path`) in the scene: its origin
    /// on the surface under the cursor (else under the orbit's target), scaled from the
    /// file's metres to the scene's units; the scene goes to the GPU again with it.
    /// Returns where it stands.
    fn drop_model(&mut self, surface: &Surface, path: &std::path::Path) -> Result<glam::Vec3, ViewerError> {
        let target = self.camera.target();
        let under_target = target.truncate().extend(crate::ground::height_at(&self.scene, target.truncate()));
        let at = self.input.cursor().and_then(|c| self.pick(surface, c)).unwrap_or(under_target);
        let placement = protrude::ModelPlacement {
            path: path.to_owned(),
            position: Some(at),
            scale: crate::ground::metre(&self.scene),
        };
        if self.ground_gpu.is_streamed() {
            return Err(ViewerError::InvalidOption {
                name: "model",
                reason: "a streamed tileset is drawn as built; stand models in a scene instead".into(),
            });
        }
        let model = protrude_gltf::load_placed(&placement, at)?;
        let mut scene = self.scene.clone();
        scene.add_model(model)?;
        let tiling = protrude_gpu::Tiling { tile_texels: self.tile_texels };
        self.ground_gpu = GpuGround::Whole(Box::new(self.renderer.upload_tiled(&scene, tiling)?));
        self.scene = scene;
        self.drawn = false;
        self.refiner = crate::refine::Refiner::default();
        Ok(at)
    }

    /// The whole scene in view, orbiting.
    fn fit_all(&mut self, surface: &Surface) {
        let (width, height) = surface.size();
        self.camera.fit_all(width as f32 / height.max(1) as f32);
        self.set_mode(CameraMode::Orbit);
    }

    /// Stores the current viewpoint and prints it as `render` options.
    fn save_viewpoint(&mut self) {
        let c = self.camera.camera();
        self.viewpoints.push(c);
        self.viewpoint = self.viewpoints.len() - 1;
        let v = |v: glam::Vec3| format!("{},{},{}", v.x, v.y, v.z);
        let line = format!(
            "viewpoint {}: --eye {} --target {} --fov {}",
            self.viewpoints.len(),
            v(c.eye),
            v(c.target),
            c.fov_y_deg
        );
        println!("{line}");
        self.readout.status = Some(line);
    }

    /// Goes to the next stored viewpoint (after the last, the first), in the same mode.
    fn next_viewpoint(&mut self) {
        if self.viewpoints.is_empty() {
            self.readout.status = Some("no viewpoint stored yet: V stores one".into());
            return;
        }
        self.viewpoint = (self.viewpoint + 1) % self.viewpoints.len();
        let mode = self.camera.mode;
        let speed = self.camera.fly_speed;
        self.camera = CameraController::new(&self.viewpoints[self.viewpoint], self.ground_gpu.scene().bounds());
        self.camera.mode = mode;
        self.camera.fly_speed = speed;
        self.readout.status = Some(format!("viewpoint {} of {}", self.viewpoint + 1, self.viewpoints.len()));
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
        self.camera = CameraController::new(&self.initial_camera, self.ground_gpu.scene().bounds());
        self.camera.mode = mode;
        self.camera.fly_speed = speed;
    }

    /// Applies what the panel asked for.
    pub(super) fn apply(&mut self, surface: &Surface, actions: UiActions) {
        if let Some(height_scale) = actions.height_scale {
            // A refused value is shown; the slider goes on showing the scene's.
            if let Err(e) = self.set_height_scale(height_scale) {
                self.readout.status = Some(e.to_string());
            }
        }
        if actions.camera_changed {
            self.set_mode(self.controls.camera_mode);
            self.camera.fly_speed = self.controls.fly_speed;
        }
        if actions.fit_all {
            self.fit_all(surface);
        }
        if actions.save_viewpoint {
            self.save_viewpoint();
        }
        if actions.next_viewpoint {
            self.next_viewpoint();
        }
        if actions.reset_camera {
            self.reset_camera();
        }
        if actions.street_level {
            // Down into the longest street, flying, at walking pace.
            let street = protrude::views::street_view(&self.scene);
            let speed = self.camera.fly_speed;
            self.camera = CameraController::new(&street, self.ground_gpu.scene().bounds());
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

    /// Changes the scene's height scale, the one the viewer holds (the panel shows it,
    /// screenshots record it, the CPU views and the ground read it), and tells the GPU
    /// scene and the camera's bounds. A value the scene refuses changes nothing.
    fn set_height_scale(&mut self, height_scale: f32) -> Result<(), ViewerError> {
        if self.ground_gpu.is_streamed() {
            return Err(ViewerError::InvalidOption {
                name: "height scale",
                reason: "a streamed tileset is drawn at the height scale it was built with".into(),
            });
        }
        let before = self.scene.height_scale();
        self.scene.set_height_scale(height_scale)?;
        let GpuGround::Whole(gpu_scene) = &mut self.ground_gpu else { return Ok(()) };
        if let Err(e) = gpu_scene.set_height_scale(height_scale) {
            // The same checks as the scene's: not expected, but keep the two equal.
            self.scene.set_height_scale(before)?;
            return Err(e.into());
        }
        self.camera.set_bounds(self.ground_gpu.scene().bounds());
        Ok(())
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
