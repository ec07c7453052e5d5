//! The egui panel: method, settings, sunlight, camera mode, timings, adapter, attribution.
//!
//! The panel edits a [`Controls`] value and reports one-off requests in
//! [`UiActions`]; the viewer applies them after the UI pass, so the UI code never
//! touches the GPU.

use crate::camera::CameraMode;
use crate::scale::{RenderScale, MIN_SCALE};
use protrude::{DebugView, ImageSize, MarchSettings, Method, RenderSettings};
use std::sync::Arc;

/// What the panel edits.
#[derive(Clone, Debug)]
pub struct Controls {
    /// The method drawn.
    pub method: Method,
    /// The method's settings.
    pub settings: RenderSettings,
    /// The scene's height scale, world units.
    pub height_scale: f32,
    /// The range the height-scale slider spans.
    pub height_scale_range: (f32, f32),
    /// The render scale and its automatic control.
    pub render_scale: RenderScale,
    /// Redraw continuously, not only on input (for watching frame times).
    pub continuous: bool,
    /// The camera mode.
    pub camera_mode: CameraMode,
    /// Fly speed in eye heights per second (see `CameraController::fly`).
    pub fly_speed: f32,
    /// Whether the panel is shown (H hides it; the attribution stays).
    pub show_panel: bool,
}

/// What the panel shows but does not edit.
#[derive(Clone, Debug, Default)]
pub struct Readout {
    /// The method pass's GPU time of a recent frame (timestamp queries), ms.
    pub gpu_ms: Option<f64>,
    /// Whether the adapter has timestamp queries at all.
    pub timestamps: bool,
    /// CPU time spent preparing a frame (smoothed), ms; the waits for a swapchain
    /// image and inside the submit (where lavapipe finishes earlier GPU work) are
    /// left out.
    pub cpu_ms: f32,
    /// Time from one frame to the next (smoothed), ms.
    pub frame_ms: f32,
    /// The size the scene is drawn at.
    pub internal: Option<ImageSize>,
    /// The window's size.
    pub window: Option<ImageSize>,
    /// The adapter's name, driver and backend.
    pub adapter: String,
    /// The surface's format.
    pub surface_format: String,
    /// The scene's name.
    pub scene_name: String,
    /// How the ground is tiled, in words.
    pub ground_tiles: String,
    /// Attribution that must accompany images of the scene.
    pub attribution: Option<String>,
    /// The last screenshot written, or the last error.
    pub status: Option<String>,
}

/// One-off requests from the panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UiActions {
    /// Save a screenshot.
    pub screenshot: bool,
    /// Go back to the view the viewer opened with.
    pub reset_camera: bool,
    /// The height scale slider moved.
    pub height_scale_changed: bool,
    /// The camera mode or fly speed changed.
    pub camera_changed: bool,
    /// Go down into the scene's longest street, in fly mode.
    pub street_level: bool,
}

/// Whether the auxiliary-face and facade toggles apply to a method: the paper's
/// protruded methods that differ only by them.
pub fn has_toggles(method: Method) -> bool {
    matches!(method, Method::Protruded | Method::ProtrudedAux | Method::ProtrudedSteep)
}

/// The toggles' state for a method: (auxiliary faces, facades).
pub fn toggles(method: Method, aux_edges: Option<u32>) -> (bool, bool) {
    (method.uses_aux_faces() && aux_edges != Some(0), method.detects_walls())
}

/// The method and forced auxiliary-face mask that a toggle state stands for:
/// `protruded`, `protruded-aux` or `protruded-steep`, the last without auxiliary
/// faces through `aux_edges = Some(0)`.
pub fn compose(aux: bool, facades: bool) -> (Method, Option<u32>) {
    match (aux, facades) {
        (false, false) => (Method::Protruded, None),
        (true, false) => (Method::ProtrudedAux, None),
        (true, true) => (Method::ProtrudedSteep, None),
        (false, true) => (Method::ProtrudedSteep, Some(0)),
    }
}

/// Installs the UI fonts. (egui's own `default_fonts` feature is off because the
/// font crate it wants is not in the registry; `epaint_default_fonts` 0.37 has the
/// same two fonts.)
pub fn install_fonts(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::empty();
    for (name, data) in
        [("Ubuntu-Light", epaint_default_fonts::UBUNTU_LIGHT), ("Hack", epaint_default_fonts::HACK_REGULAR)]
    {
        fonts.font_data.insert(name.to_owned(), Arc::new(egui::FontData::from_static(data)));
    }
    fonts.families.insert(egui::FontFamily::Proportional, vec!["Ubuntu-Light".into(), "Hack".into()]);
    fonts.families.insert(egui::FontFamily::Monospace, vec!["Hack".into(), "Ubuntu-Light".into()]);
    ctx.set_fonts(fonts);
}

/// The controls' help text, also in the crate documentation.
pub const HELP: &str = "\
Orbit: left-drag turns about the target, wheel zooms, right/middle-drag pans.
Fly: W/A/S/D move, E or Space up, Q or Shift down, Ctrl faster,
     drag to look around, wheel changes speed.
Tab or C: switch orbit / fly.   R: reset the view.
F12 or P: save a screenshot.    H: hide / show this panel.
1-9, 0, -, =: pick a method.    Esc: quit.
I: the iteration view (each pixel's search steps as a heat map).";

/// Draws the panel and the attribution overlay.
pub fn show(ctx: &egui::Context, controls: &mut Controls, readout: &Readout) -> UiActions {
    let mut actions = UiActions::default();
    if controls.show_panel {
        egui::Window::new("protrude")
            .default_pos([8.0, 8.0])
            .default_width(280.0)
            .resizable(false)
            .show(ctx, |ui| panel(ui, controls, readout, &mut actions));
    }
    if let Some(text) = &readout.attribution {
        egui::Area::new(egui::Id::unique("attribution"))
            .anchor(egui::Align2::RIGHT_BOTTOM, [-6.0, -6.0])
            .interactable(false)
            .show(ctx, |ui| {
                egui::Frame::new()
                    .fill(egui::Color32::from_black_alpha(170))
                    .inner_margin(4.0)
                    .show(ui, |ui| ui.label(egui::RichText::new(text).color(egui::Color32::WHITE).small()));
            });
    }
    actions
}

fn panel(ui: &mut egui::Ui, c: &mut Controls, r: &Readout, actions: &mut UiActions) {
    ui.label(format!("scene: {}", r.scene_name));
    if let Some(text) = &r.attribution {
        ui.label(egui::RichText::new(text).small());
    }
    ui.separator();

    egui::ComboBox::from_label("method").selected_text(c.method.name()).show_ui(ui, |ui| {
        for &m in Method::ALL {
            if ui.selectable_value(&mut c.method, m, m.name()).clicked() {
                c.settings.aux_edges = None;
            }
        }
    });
    let (mut aux, mut facades) = toggles(c.method, c.settings.aux_edges);
    ui.add_enabled_ui(has_toggles(c.method), |ui| {
        let a = ui.checkbox(&mut aux, "auxiliary faces (§3.2.2)").changed();
        let f = ui.checkbox(&mut facades, "facades on steep walls (§4.2)").changed();
        if a || f {
            (c.method, c.settings.aux_edges) = compose(aux, facades);
        }
    });

    let (lo, hi) = c.height_scale_range;
    if ui.add(egui::Slider::new(&mut c.height_scale, lo..=hi).logarithmic(true).text("height scale")).changed() {
        actions.height_scale_changed = true;
    }
    ui.add(egui::Slider::new(&mut c.settings.march.linear_steps, 1..=512).logarithmic(true).text("linear steps"));
    ui.add(egui::Slider::new(&mut c.settings.march.binary_steps, 0..=MarchSettings::MAX_BINARY).text("binary steps"));
    ui.add_enabled(
        c.method == Method::ProtrudedSteep,
        egui::Slider::new(&mut c.settings.steep.delta, 0.0..=0.5).text("delta (walls)"),
    );
    let mut iterations = c.settings.debug == DebugView::Iterations;
    if ui.checkbox(&mut iterations, "iteration view (I)").changed() {
        c.settings.debug = if iterations { DebugView::Iterations } else { DebugView::Shaded };
    }
    if iterations {
        ui.add(egui::Slider::new(&mut c.settings.debug_scale, 4.0..=512.0).logarithmic(true).text("red at"));
        legend(ui, c.settings.debug_scale);
    }
    ui.separator();
    sun_controls(ui, &mut c.settings.light);
    ui.separator();

    let mut scale = c.render_scale.value;
    ui.horizontal(|ui| {
        ui.checkbox(&mut c.render_scale.auto, "auto");
        if ui.add(egui::Slider::new(&mut scale, MIN_SCALE..=1.0).text("render scale")).changed() {
            c.render_scale.auto = false;
            c.render_scale.set(scale);
        }
    });
    ui.add_enabled(
        c.render_scale.auto,
        egui::Slider::new(&mut c.render_scale.budget_ms, 2.0..=200.0).logarithmic(true).text(if r.timestamps {
            "GPU budget ms"
        } else {
            "frame budget ms"
        }),
    );
    ui.checkbox(&mut c.continuous, "redraw continuously");
    ui.separator();

    ui.horizontal(|ui| {
        ui.label("camera:");
        for mode in [CameraMode::Orbit, CameraMode::Fly] {
            if ui.radio_value(&mut c.camera_mode, mode, mode.name()).changed() {
                actions.camera_changed = true;
            }
        }
        if ui.button("reset").clicked() {
            actions.reset_camera = true;
        }
        if ui.button("street level").clicked() {
            actions.street_level = true;
        }
    });
    if c.camera_mode == CameraMode::Fly
        && ui
            .add(egui::Slider::new(&mut c.fly_speed, 0.005..=5.0).logarithmic(true).text("fly speed (eye heights/s)"))
            .changed()
    {
        actions.camera_changed = true;
    }
    ui.separator();

    let gpu = match (r.gpu_ms, r.timestamps) {
        (Some(ms), _) => format!("{ms:.2} ms"),
        (None, true) => "measuring".into(),
        (None, false) => "n/a (no timestamp queries)".into(),
    };
    ui.monospace(format!("GPU (method pass): {gpu}"));
    ui.monospace(format!("CPU per frame:     {:.2} ms", r.cpu_ms));
    let fps = if r.frame_ms > 0.0 { 1000.0 / r.frame_ms } else { 0.0 };
    ui.monospace(format!("frame interval:    {:.1} ms ({fps:.1} fps)", r.frame_ms));
    if let (Some(i), Some(w)) = (r.internal, r.window) {
        ui.monospace(format!("drawn at {}x{} of {}x{}", i.width, i.height, w.width, w.height));
    }
    ui.label(egui::RichText::new(format!("adapter: {}", r.adapter)).small());
    ui.label(egui::RichText::new(format!("surface: {}", r.surface_format)).small());
    ui.label(egui::RichText::new(&r.ground_tiles).small());
    ui.separator();

    if ui.button("screenshot (F12)").clicked() {
        actions.screenshot = true;
    }
    if let Some(status) = &r.status {
        ui.label(egui::RichText::new(status).small());
    }
    ui.collapsing("controls", |ui| ui.monospace(HELP));
}

/// Sunlight (issue 11): lit or unlit, shadows on or off, and the sun's azimuth and
/// elevation. Shadows are cast by protruded-exact; the other methods are lit without.
fn sun_controls(ui: &mut egui::Ui, light: &mut protrude::Lighting) {
    ui.horizontal(|ui| {
        ui.checkbox(&mut light.lit, "sunlight");
        ui.add_enabled(light.lit, egui::Checkbox::new(&mut light.shadows, "shadows (protruded-exact)"));
    });
    ui.add_enabled_ui(light.lit, |ui| {
        ui.add(egui::Slider::new(&mut light.sun.azimuth, 0.0..=360.0).text("sun azimuth (from north)"));
        ui.add(egui::Slider::new(&mut light.sun.elevation, 1.0..=90.0).text("sun elevation"));
    });
}

/// The iteration view's colour scale: the heat map from 0 to 1.25 times `scale`
/// search steps, with ticks (the same ramp as the shader's and the CLI's legend).
fn legend(ui: &mut egui::Ui, scale: f32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width(), 12.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let steps = 48;
    for k in 0..steps {
        let x0 = rect.left() + rect.width() * k as f32 / steps as f32;
        let x1 = rect.left() + rect.width() * (k + 1) as f32 / steps as f32;
        let c = protrude::debug_view::heat(1.25 * (k as f32 + 0.5) / steps as f32).map(|v| (v * 255.0) as u8);
        let r = egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1, rect.bottom()));
        painter.rect_filled(r, 0.0, egui::Color32::from_rgb(c[0], c[1], c[2]));
    }
    ui.horizontal(|ui| {
        for k in 0..=4 {
            ui.label(egui::RichText::new(format!("{:.0}", scale * k as f32 / 4.0)).small());
            if k < 4 {
                ui.add_space((rect.width() / 5.0 - 22.0).max(2.0));
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toggles_and_methods_round_trip() {
        for aux in [false, true] {
            for facades in [false, true] {
                let (m, edges) = compose(aux, facades);
                assert!(has_toggles(m));
                assert_eq!(toggles(m, edges), (aux, facades), "{m}");
            }
        }
    }

    #[test]
    fn every_protruded_variant_maps_to_its_toggles() {
        assert_eq!(toggles(Method::Protruded, None), (false, false));
        assert_eq!(toggles(Method::ProtrudedAux, None), (true, false));
        assert_eq!(toggles(Method::ProtrudedSteep, None), (true, true));
        assert!(!has_toggles(Method::Relief) && !has_toggles(Method::ProtrudedExtended));
    }
}
