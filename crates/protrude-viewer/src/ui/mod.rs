//! The egui panel (method, view, sunlight, rendering, timing, about: one collapsible
//! section each, in a scroll area narrower than a quarter of the window), the
//! where-am-I overlay (position, heading, height above ground, compass, scale bar), the
//! hint line, the help overlay and the attribution.
//!
//! The panel edits a [`Controls`] value and reports one-off requests in
//! [`UiActions`]; the viewer applies them after the UI pass, so the UI code never
//! touches the GPU. The sections are in `sections` (one function each), the
//! where-am-I overlay in `place`.

use crate::camera::CameraMode;
use crate::scale::RenderScale;
use protrude::{ImageSize, Method, RenderSettings};
use std::sync::Arc;

mod place;
mod sections;

pub use place::{nice_length, Place};
pub use sections::{Section, SECTIONS};

/// What the panel edits.
#[derive(Clone, Debug)]
pub struct Controls {
    /// The method drawn.
    pub method: Method,
    /// The method's settings.
    pub settings: RenderSettings,
    /// The range the height-scale slider spans (the value is the scene's:
    /// [`Readout::height_scale`]).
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
    /// The scene's height scale, world units (the viewer holds it in the scene; the
    /// slider asks for a new one through [`UiActions::height_scale`]).
    pub height_scale: f32,
    /// How the ground is tiled, in words.
    pub ground_tiles: String,
    /// Attribution that must accompany images of the scene.
    pub attribution: Option<String>,
    /// The last screenshot written, or the last error.
    pub status: Option<String>,
}

/// One-off requests from the panel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UiActions {
    /// Save a screenshot.
    pub screenshot: bool,
    /// Go back to the view the viewer opened with.
    pub reset_camera: bool,
    /// The height scale the slider was moved to.
    pub height_scale: Option<f32>,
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
    place::where_am_i(ctx, readout);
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

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::DebugView;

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
            height_scale: 150.0,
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
    fn every_protruded_variant_maps_to_its_toggles() {
        assert_eq!(toggles(Method::Protruded, None), (false, false));
        assert_eq!(toggles(Method::ProtrudedAux, None), (true, false));
        assert_eq!(toggles(Method::ProtrudedSteep, None), (true, true));
        assert!(!has_toggles(Method::Relief) && !has_toggles(Method::ProtrudedExtended));
    }
}
