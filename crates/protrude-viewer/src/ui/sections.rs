//! The panel's sections, top to bottom: method, view, sunlight, rendering, timing and
//! about, each one function of what the panel edits and shows.

use super::{compose, has_toggles, line, toggles, Controls, Readout, UiActions};
use crate::camera::CameraMode;
use crate::scale::MIN_SCALE;
use protrude::{DebugView, MarchSettings, Method};

/// A section of the panel: its title, whether it starts open, and what it shows.
/// Adding a section is adding one function and one entry to [`SECTIONS`].
pub type Section = (&'static str, bool, fn(&mut egui::Ui, &mut Controls, &Readout, &mut UiActions));

/// The panel's sections, top to bottom.
pub const SECTIONS: &[Section] = &[
    ("method", true, method_section),
    ("view", true, view_section),
    ("sunlight", true, sunlight_section),
    ("rendering", false, rendering_section),
    ("timing", false, timing_section),
    ("about", false, about_section),
];

fn method_section(ui: &mut egui::Ui, c: &mut Controls, _r: &Readout, _actions: &mut UiActions) {
    egui::ComboBox::from_id_salt("method").selected_text(c.method.name()).show_ui(ui, |ui| {
        for &m in Method::ALL {
            if ui.selectable_value(&mut c.method, m, m.name()).clicked() {
                c.settings.aux_edges = None;
            }
        }
    });
    let (mut aux, mut facades) = toggles(c.method, c.settings.aux_edges);
    ui.add_enabled_ui(has_toggles(c.method), |ui| {
        let a = ui.checkbox(&mut aux, "auxiliary faces (§3.2.2)").changed();
        let f = ui.checkbox(&mut facades, "facades, steep walls (§4.2)").changed();
        if a || f {
            (c.method, c.settings.aux_edges) = compose(aux, facades);
        }
    });
    let mut iterations = c.settings.debug == DebugView::Iterations;
    if ui.checkbox(&mut iterations, "iteration view (I)").changed() {
        c.settings.debug = if iterations { DebugView::Iterations } else { DebugView::Shaded };
    }
    if iterations {
        ui.add(egui::Slider::new(&mut c.settings.debug_scale, 4.0..=512.0).logarithmic(true).text("red at"));
        legend(ui, c.settings.debug_scale);
    }
}

fn view_section(ui: &mut egui::Ui, c: &mut Controls, r: &Readout, actions: &mut UiActions) {
    ui.horizontal(|ui| {
        for mode in [CameraMode::Orbit, CameraMode::Fly, CameraMode::Walk] {
            if ui.radio_value(&mut c.camera_mode, mode, mode.name()).changed() {
                actions.camera_changed = true;
            }
        }
    });
    ui.horizontal(|ui| {
        actions.reset_camera |= ui.button("reset").clicked();
        actions.fit_all |= ui.button("fit all").clicked();
        actions.street_level |= ui.button("street").clicked();
    });
    ui.horizontal(|ui| {
        actions.save_viewpoint |= ui.button("store view").clicked();
        let next = egui::Button::new(format!("next view ({})", r.viewpoints));
        actions.next_viewpoint |= ui.add_enabled(r.viewpoints > 0, next).clicked();
    });
    if c.camera_mode.moves_eye()
        && ui.add(egui::Slider::new(&mut c.fly_speed, 0.005..=5.0).logarithmic(true).text("speed")).changed()
    {
        actions.camera_changed = true;
    }
    actions.screenshot |= ui.button("screenshot (F12)").clicked();
    if let Some(status) = &r.status {
        ui.label(egui::RichText::new(status).small());
    }
}

fn rendering_section(ui: &mut egui::Ui, c: &mut Controls, r: &Readout, actions: &mut UiActions) {
    let (lo, hi) = c.height_scale_range;
    let mut height_scale = r.height_scale;
    if ui.add(egui::Slider::new(&mut height_scale, lo..=hi).logarithmic(true).text("height scale")).changed() {
        actions.height_scale = Some(height_scale);
    }
    ui.add(egui::Slider::new(&mut c.settings.march.linear_steps, 1..=512).logarithmic(true).text("linear steps"));
    ui.add(egui::Slider::new(&mut c.settings.march.binary_steps, 0..=MarchSettings::MAX_BINARY).text("binary steps"));
    ui.add_enabled(
        c.method == Method::ProtrudedSteep,
        egui::Slider::new(&mut c.settings.steep.delta, 0.0..=0.5).text("delta (walls)"),
    );
    let mut mip = c.settings.filter == protrude::TextureFilter::Mip;
    if ui.checkbox(&mut mip, "mip-mapped textures").changed() {
        c.settings.filter = if mip { protrude::TextureFilter::Mip } else { protrude::TextureFilter::Nearest };
    }
    let mut scale = c.render_scale.value;
    ui.checkbox(&mut c.render_scale.auto, "automatic render scale");
    if ui.add(egui::Slider::new(&mut scale, MIN_SCALE..=1.0).text("render scale")).changed() {
        c.render_scale.auto = false;
        c.render_scale.set(scale);
    }
    ui.add_enabled(
        c.render_scale.auto,
        egui::Slider::new(&mut c.render_scale.budget_ms, 2.0..=200.0).logarithmic(true).text(if r.timestamps {
            "GPU ms"
        } else {
            "frame ms"
        }),
    );
    ui.checkbox(&mut c.continuous, "redraw continuously");
}

fn timing_section(ui: &mut egui::Ui, _c: &mut Controls, r: &Readout, _actions: &mut UiActions) {
    let gpu = match (r.gpu_ms, r.timestamps) {
        (Some(ms), _) => format!("{ms:.2} ms"),
        (None, true) => "measuring".into(),
        (None, false) => "n/a".into(),
    };
    line(ui, egui::RichText::new(format!("GPU (method) {gpu}")).monospace());
    line(ui, egui::RichText::new(format!("CPU/frame    {:.2} ms", r.cpu_ms)).monospace());
    let frame = match r.frame_ms {
        Some(ms) if ms > 0.0 => format!("{ms:.1} ms, {:.1} fps", 1000.0 / ms),
        _ => "-".into(),
    };
    line(ui, egui::RichText::new(format!("frame        {frame}")).monospace());
    if let (Some(i), Some(w)) = (r.internal, r.window) {
        line(
            ui,
            egui::RichText::new(format!("drawn {}x{} of {}x{}", i.width, i.height, w.width, w.height)).monospace(),
        );
    }
    line(ui, egui::RichText::new(&r.refinement).monospace());
}

fn about_section(ui: &mut egui::Ui, _c: &mut Controls, r: &Readout, _actions: &mut UiActions) {
    line(ui, format!("scene: {}", r.scene_name));
    if let Some(text) = &r.attribution {
        ui.label(egui::RichText::new(text).small());
    }
    ui.label(egui::RichText::new(format!("adapter: {}", r.adapter)).small());
    ui.label(egui::RichText::new(format!("surface: {}", r.surface_format)).small());
    ui.label(egui::RichText::new(&r.ground_tiles).small());
}

fn sunlight_section(ui: &mut egui::Ui, c: &mut Controls, _r: &Readout, _actions: &mut UiActions) {
    sun_controls(ui, &mut c.settings.light);
}

/// Sunlight (issue 11): lit or unlit, shadows on or off, and the sun's azimuth and
/// elevation. Shadows are cast by protruded-exact; the other methods are lit without.
fn sun_controls(ui: &mut egui::Ui, light: &mut protrude::Lighting) {
    ui.horizontal(|ui| {
        ui.checkbox(&mut light.lit, "sunlight");
        ui.add_enabled(light.lit, egui::Checkbox::new(&mut light.shadows, "shadows"));
    });
    ui.add_enabled_ui(light.lit, |ui| {
        ui.add(egui::Slider::new(&mut light.sun.azimuth, 0.0..=360.0).text("sun azimuth"));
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
