//! The egui panel (method, view, sunlight, rendering, timing, about: one collapsible
//! section each, in a scroll area narrower than a quarter of the window), the
//! where-am-I overlay (position, heading, height above ground, compass, scale bar), the
//! hint line, the help overlay and the attribution.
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
    /// Whether the help overlay is open (? or F1).
    pub show_help: bool,
}

/// Where the camera is, for the where-am-I overlay.
#[derive(Clone, Debug, Default)]
pub struct Place {
    /// The eye, scene units.
    pub position: glam::Vec3,
    /// The view direction's compass heading, degrees clockwise from north (+y).
    pub heading_deg: f32,
    /// The eye's height above the ground under it, scene units.
    pub above_ground: f32,
    /// Scene units per point of the window at the target's distance.
    pub units_per_point: f32,
    /// The scene's unit: "m" for scenes in metres, else "units".
    pub unit: &'static str,
    /// The eye's latitude and longitude, written out, for georeferenced scenes.
    pub lat_lon: Option<String>,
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
    /// Time from one frame to the next (smoothed), or a frame's own time when drawn
    /// on demand, ms; `None` before the first frame.
    pub frame_ms: Option<f32>,
    /// How far the still view is refined, in words.
    pub refinement: String,
    /// Where the camera is.
    pub place: Option<Place>,
    /// A one-line hint when the method cannot draw from this viewpoint.
    pub hint: Option<String>,
    /// How many viewpoints are stored.
    pub viewpoints: usize,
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
    /// The whole scene in view.
    pub fit_all: bool,
    /// Store the current viewpoint.
    pub save_viewpoint: bool,
    /// Go to the next stored viewpoint.
    pub next_viewpoint: bool,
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

/// The panel's width, points: under a quarter of a 1024-pixel window.
pub const PANEL_WIDTH: f32 = 232.0;

/// Draws the panel, the where-am-I overlay (compass, scale bar, position), the
/// hint, the help overlay and the attribution.
pub fn show(ctx: &egui::Context, controls: &mut Controls, readout: &Readout) -> UiActions {
    show_with(ctx, controls, readout, false).0
}

/// [`show`], with every section forced open where `expand` (the panel's worst
/// case); also returns where the panel went.
fn show_with(
    ctx: &egui::Context,
    controls: &mut Controls,
    readout: &Readout,
    expand: bool,
) -> (UiActions, Option<egui::Rect>) {
    let mut actions = UiActions::default();
    let screen = ctx.content_rect();
    let mut panel = None;
    if controls.show_panel {
        panel = egui::Window::new("protrude")
            .default_pos([8.0, 8.0])
            .default_width(PANEL_WIDTH)
            .max_width(PANEL_WIDTH)
            .resizable(false)
            .show(ctx, |ui| {
                egui::ScrollArea::vertical().max_height((screen.height() - 48.0).max(80.0)).show(ui, |ui| {
                    ui.set_width(PANEL_WIDTH - 32.0);
                    for (title, open, section) in SECTIONS {
                        egui::CollapsingHeader::new(*title)
                            .default_open(*open)
                            .open(expand.then_some(true))
                            .show(ui, |ui| section(ui, controls, readout, &mut actions));
                    }
                    if ui.button("help (?)").clicked() {
                        controls.show_help = !controls.show_help;
                    }
                });
            })
            .map(|r| r.response.rect);
    }
    where_am_i(ctx, readout);
    if let Some(hint) = &readout.hint {
        egui::Area::new(egui::Id::unique("hint"))
            .anchor(egui::Align2::CENTER_TOP, [0.0, 8.0])
            .interactable(false)
            .show(ctx, |ui| {
                egui::Frame::new().fill(egui::Color32::from_black_alpha(190)).inner_margin(6.0).show(ui, |ui| {
                    ui.add(
                        egui::Label::new(egui::RichText::new(hint).color(egui::Color32::from_rgb(255, 220, 120)))
                            .wrap_mode(egui::TextWrapMode::Extend),
                    )
                });
            });
    }
    if controls.show_help {
        let mut open = true;
        egui::Window::new("help: keys and mouse")
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .collapsible(false)
            .resizable(false)
            .open(&mut open)
            .show(ctx, |ui| {
                egui::Grid::new("bindings").striped(true).show(ui, |ui| {
                    for (keys, what) in crate::input::BINDINGS {
                        ui.monospace(*keys);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
                ui.label(egui::RichText::new("? or F1 closes this").small());
            });
        controls.show_help &= open;
    }
    let actions_out = actions;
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
    (actions_out, panel)
}

/// The hint shown when `method` cannot draw what an eye below the rooftops (inside
/// the scene's volume) sees: the paper's methods and the other depth-based ones
/// start their search at the top plane, which such an eye is below (§6). Names the
/// methods that can.
pub fn method_hint(method: Method, eye_below_roofs: bool) -> Option<String> {
    let can = matches!(method, Method::ProtrudedExact | Method::Mesh | Method::Texture);
    (eye_below_roofs && !can).then(|| {
        format!("{method} cannot draw from below the rooftops (the paper's §6 limit): press - for protruded-exact")
    })
}

/// A line that never wraps.
fn line(ui: &mut egui::Ui, text: impl Into<egui::WidgetText>) {
    ui.add(egui::Label::new(text).wrap_mode(egui::TextWrapMode::Truncate));
}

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
    if ui.add(egui::Slider::new(&mut c.height_scale, lo..=hi).logarithmic(true).text("height scale")).changed() {
        actions.height_scale_changed = true;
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

/// The where-am-I overlay, bottom left: position, heading and height above the
/// ground, a compass and a scale bar.
fn where_am_i(ctx: &egui::Context, r: &Readout) {
    let Some(place) = &r.place else { return };
    egui::Area::new(egui::Id::unique("where")).anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0]).interactable(false).show(
        ctx,
        |ui| {
            egui::Frame::new().fill(egui::Color32::from_black_alpha(170)).inner_margin(6.0).show(ui, |ui| {
                ui.horizontal(|ui| {
                    compass(ui, place.heading_deg);
                    ui.vertical(|ui| {
                        let white = |t: String| egui::RichText::new(t).color(egui::Color32::WHITE).monospace();
                        let p = place.position;
                        let unit = place.unit;
                        line(ui, white(format!("x {:.1} y {:.1} z {:.1} {unit}", p.x, p.y, p.z)));
                        if let Some(lat_lon) = &place.lat_lon {
                            line(ui, white(lat_lon.clone()));
                        }
                        line(
                            ui,
                            white(format!(
                                "heading {:.0}°, {:.1} {unit} above ground",
                                place.heading_deg, place.above_ground
                            )),
                        );
                        scale_bar(ui, place.units_per_point, unit);
                    });
                });
            });
        },
    );
}

/// A compass rose: the needle points to north (+y) as seen with `heading_deg`
/// (clockwise from north) straight ahead.
fn compass(ui: &mut egui::Ui, heading_deg: f32) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(56.0, 56.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let c = rect.center();
    painter.circle_stroke(c, 18.0, egui::Stroke::new(1.5, egui::Color32::WHITE));
    // North is `heading` degrees anticlockwise of straight ahead (screen up).
    let a = (-heading_deg).to_radians();
    let dir = egui::vec2(a.sin(), -a.cos());
    painter.line_segment([c, c + dir * 15.0], egui::Stroke::new(3.0, egui::Color32::from_rgb(230, 60, 50)));
    painter.line_segment([c, c - dir * 11.0], egui::Stroke::new(2.0, egui::Color32::LIGHT_GRAY));
    painter.text(
        c + dir * 24.0,
        egui::Align2::CENTER_CENTER,
        "N",
        egui::FontId::proportional(11.0),
        egui::Color32::WHITE,
    );
}

/// A scale bar of a round length (1, 2 or 5 times a power of ten) about 100 points
/// long, at the target's distance.
fn scale_bar(ui: &mut egui::Ui, units_per_point: f32, unit: &str) {
    let Some((length, points)) = nice_length(units_per_point, 100.0) else { return };
    let (rect, _) = ui.allocate_exact_size(egui::vec2(points + 70.0, 14.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let y = rect.center().y;
    let x0 = rect.left();
    let stroke = egui::Stroke::new(2.0, egui::Color32::WHITE);
    painter.line_segment([egui::pos2(x0, y), egui::pos2(x0 + points, y)], stroke);
    for x in [x0, x0 + points] {
        painter.line_segment([egui::pos2(x, y - 4.0), egui::pos2(x, y + 4.0)], stroke);
    }
    let label = if length >= 1.0 { format!("{length:.0} {unit}") } else { format!("{length} {unit}") };
    painter.text(
        egui::pos2(x0 + points + 6.0, y),
        egui::Align2::LEFT_CENTER,
        label,
        egui::FontId::monospace(11.0),
        egui::Color32::WHITE,
    );
}

/// The round length (1, 2 or 5 times a power of ten) nearest below `target`
/// points at `units_per_point`, and its length in points.
pub fn nice_length(units_per_point: f32, target: f32) -> Option<(f32, f32)> {
    if !(units_per_point.is_finite() && units_per_point > 0.0) {
        return None;
    }
    let want = units_per_point * target;
    let p = 10f32.powf(want.log10().floor());
    let length = [5.0, 2.0, 1.0].iter().map(|m| m * p).find(|&l| l <= want).unwrap_or(p);
    Some((length, length / units_per_point))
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

    fn controls() -> Controls {
        Controls {
            method: Method::ProtrudedSteep,
            settings: RenderSettings { debug: DebugView::Iterations, ..Default::default() },
            height_scale: 150.0,
            height_scale_range: (7.5, 750.0),
            render_scale: RenderScale::new(0.5, true, 20.0),
            continuous: false,
            camera_mode: CameraMode::Fly,
            fly_speed: 0.5,
            show_panel: true,
            show_help: false,
        }
    }

    /// Runs a few UI passes in a `width` x `height` window with every section
    /// open; returns the panel's rectangle and the window's.
    fn panel_rect(width: f32, height: f32, c: &mut Controls, r: &Readout) -> (egui::Rect, egui::Rect) {
        let ctx = egui::Context::default();
        install_fonts(&ctx);
        let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(width, height));
        let mut rect = None;
        for _ in 0..4 {
            let input = egui::RawInput { screen_rect: Some(screen), ..Default::default() };
            // Every section open: the worst case of the issue (fly mode, expanded).
            let mut output = ctx.run_pass(input, |ctx| {
                rect = show_with(ctx, c, r, true).1;
            });
            output.textures_delta.clear();
        }
        (rect.expect("the panel was drawn"), screen)
    }

    #[test]
    fn the_panel_is_narrow_fits_the_window_and_does_not_wrap() {
        let mut c = controls();
        let r = Readout {
            frame_ms: Some(51.8),
            gpu_ms: Some(48.25),
            timestamps: true,
            internal: ImageSize::new(205, 154).ok(),
            window: ImageSize::new(1024, 768).ok(),
            adapter: "llvmpipe (LLVM 15.0.6, 256 bits) on Vulkan".into(),
            ..Default::default()
        };
        let (panel, screen) = panel_rect(1024.0, 768.0, &mut c, &r);
        let share = panel.area() / screen.area();
        assert!(share < 0.25, "the panel covers {:.0} % of the window: {panel:?}", 100.0 * share);
        assert!(panel.width() < 0.28 * screen.width(), "{panel:?}");
        assert!(panel.bottom() <= screen.bottom(), "the panel runs off the bottom: {panel:?}");
        // A short window: the panel scrolls instead of running off.
        let (panel, screen) = panel_rect(640.0, 360.0, &mut c, &r);
        assert!(panel.bottom() <= screen.bottom() + 1.0, "{panel:?} in {screen:?}");
    }

    #[test]
    fn the_hint_names_the_method_that_can_draw_from_the_street() {
        let hint = method_hint(Method::ProtrudedSteep, true).unwrap();
        assert!(hint.contains("protruded-steep") && hint.contains("protruded-exact"), "{hint}");
        assert_eq!(method_hint(Method::ProtrudedExact, true), None);
        assert_eq!(method_hint(Method::Mesh, true), None);
        assert_eq!(method_hint(Method::Relief, false), None, "from above every method draws");
    }

    #[test]
    fn scale_bars_have_round_lengths() {
        assert_eq!(nice_length(1.0, 100.0), Some((100.0, 100.0)));
        let (l, p) = nice_length(0.37, 100.0).unwrap();
        assert_eq!(l, 20.0);
        assert!((p - 20.0 / 0.37).abs() < 1e-3);
        assert_eq!(nice_length(0.0, 100.0), None);
    }

    #[test]
    fn every_protruded_variant_maps_to_its_toggles() {
        assert_eq!(toggles(Method::Protruded, None), (false, false));
        assert_eq!(toggles(Method::ProtrudedAux, None), (true, false));
        assert_eq!(toggles(Method::ProtrudedSteep, None), (true, true));
        assert!(!has_toggles(Method::Relief) && !has_toggles(Method::ProtrudedExtended));
    }
}
