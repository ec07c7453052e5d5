//! The where-am-I overlay, bottom left: position, heading and height above the
//! ground, a compass and a scale bar.

use super::{line, Readout};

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

/// The where-am-I overlay, bottom left: position, heading and height above the
/// ground, a compass and a scale bar.
pub(super) fn where_am_i(ctx: &egui::Context, r: &Readout) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bars_have_round_lengths() {
        assert_eq!(nice_length(1.0, 100.0), Some((100.0, 100.0)));
        let (l, p) = nice_length(0.37, 100.0).unwrap();
        assert_eq!(l, 20.0);
        assert!((p - 20.0 / 0.37).abs() < 1e-3);
        assert_eq!(nice_length(0.0, 100.0), None);
    }
}
