//! The two charts of a bench, as SVG (the SVG backend needs no fonts: the viewer
//! lays out the text): frame time per contender and image size, one panel per scene;
//! and frame time against heightmap size.

use super::report::{distinct, ScalingRow, ScalingSetup, Summary};
use anyhow::Result;
use plotters::prelude::*;

/// Pixels per bar of the per-method chart.
const BAR: u32 = 9;
/// Pixels between two contenders' groups of bars.
const GROUP_GAP: u32 = 8;
/// Width of both charts, pixels.
const WIDTH: u32 = 900;
/// One contender's share of the per-method chart's contender axis.
const UNIT: i32 = 1000;

/// Frame time per contender and image size, one panel per scene: a horizontal bar per
/// size, the contenders top to bottom in the order they ran; each bar is the median
/// over the views (`summary`, from [`super::report::summarise`]). `clock` names the
/// clock in the labels ("GPU" or "wall-clock").
pub fn methods_chart(summary: &[Summary], clock: &str) -> Result<String> {
    let scenes = distinct(summary, |s| s.scene.clone());
    let contenders = distinct(summary, |s| s.contender.clone());
    let sizes = distinct(summary, |s| s.size);
    let group = sizes.len() as u32 * BAR + GROUP_GAP;
    let panel = 90 + contenders.len() as u32 * group;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, panel * scenes.len().max(1) as u32)).into_drawing_area();
        root.fill(&WHITE)?;
        for (area, scene) in root.split_evenly((scenes.len().max(1), 1)).iter().zip(&scenes) {
            let of_scene: Vec<&Summary> = summary.iter().filter(|s| &s.scene == scene).collect();
            let max_ms = of_scene.iter().map(|s| s.ms).filter(|v| v.is_finite()).fold(0.0, f64::max).max(1e-3);
            // Room on the right for the legend. The contender axis in thousandths of a group: plotters formats integer
            // axes with key points of our choosing, and bars need fractions of a group.
            let n = contenders.len() as i32;
            let top = (n - 1) * UNIT;
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{scene}: {clock} ms per frame, median over the views"), ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(150)
                .build_cartesian_2d(
                    0.0..max_ms * 1.3,
                    (-UNIT / 2..top + UNIT / 2).with_key_points((0..n).map(|i| i * UNIT).collect()),
                )?;
            let names = contenders.clone();
            chart
                .configure_mesh()
                .disable_y_mesh()
                .y_label_formatter(&|v| {
                    let i = (top - v) / UNIT;
                    usize::try_from(i).ok().and_then(|i| names.get(i).cloned()).unwrap_or_default()
                })
                .x_desc(format!("{clock} ms"))
                .label_style(("sans-serif", 12))
                .draw()?;
            let height = UNIT * 4 / 5 / sizes.len() as i32;
            for (k, size) in sizes.iter().enumerate() {
                let color = Palette99::pick(k).to_rgba();
                let bars = contenders.iter().enumerate().filter_map(|(i, c)| {
                    let s = of_scene.iter().find(|s| &s.contender == c && s.size == *size)?;
                    let y0 = top - i as i32 * UNIT + UNIT * 2 / 5 - k as i32 * height;
                    Some(Rectangle::new([(0.0, y0 - height), (s.ms, y0)], color.filled()))
                });
                chart
                    .draw_series(bars)?
                    .label(format!("{}x{}", size[0], size[1]))
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled()));
            }
            legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        root.present()?;
    }
    Ok(svg)
}

/// Draws the series' labels of `chart` at `position`: the one legend style of both
/// charts.
fn legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, CT>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}

/// Frame time against heightmap size (a logarithmic axis of the side in texels), one
/// line per contender.
pub fn scaling_chart(rows: &[ScalingRow], setup: &ScalingSetup, clock: &str) -> Result<String> {
    let sides = distinct(rows, |r| r.side);
    let contenders = distinct(rows, |r| r.contender.clone());
    let lo = sides.iter().copied().min().unwrap_or(256) as f64 / 1.4;
    let hi = sides.iter().copied().max().unwrap_or(256) as f64 * 1.4;
    let max_ms = rows.iter().map(|r| r.gpu_ms.median).filter(|v| v.is_finite()).fold(0.0, f64::max).max(1e-3);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{clock} ms per frame against heightmap size ({} upsampled, {}x{}, view {})",
                    setup.scene, setup.size[0], setup.size[1], setup.view
                ),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (lo..hi).log_scale().with_key_points(sides.iter().map(|&s| s as f64).collect()),
                0.0..max_ms * 1.15,
            )?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| format!("{}²", v.round() as u32))
            .x_desc("heightmap texels")
            .y_desc(format!("{clock} ms"))
            .label_style(("sans-serif", 12))
            .draw()?;
        for (k, contender) in contenders.iter().enumerate() {
            let color = Palette99::pick(k).to_rgba();
            let points: Vec<(f64, f64)> =
                rows.iter().filter(|r| &r.contender == contender).map(|r| (r.side as f64, r.gpu_ms.median)).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?
                .label(contender.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
            chart.draw_series(points.into_iter().map(|p| Circle::new(p, 4, color.filled())))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present()?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude_truth::Timing;

    #[test]
    fn both_charts_name_what_they_show() {
        let summary = vec![
            Summary {
                contender: "texture".into(),
                scene: "box".into(),
                size: [64, 48],
                ms: 0.5,
                ratio_to_aux_50_8: None,
                ratio_to_mesh: None,
            },
            Summary {
                contender: "protruded-exact".into(),
                scene: "box".into(),
                size: [64, 48],
                ms: 2.0,
                ratio_to_aux_50_8: None,
                ratio_to_mesh: None,
            },
        ];
        let svg = methods_chart(&summary, "GPU").unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("protruded-exact") && svg.contains("64x48"), "{svg}");
        let rows: Vec<ScalingRow> = [256, 1024]
            .into_iter()
            .map(|side| ScalingRow {
                contender: "protruded-exact".into(),
                method: "protruded-exact",
                side,
                ground_tiles: [1, 1],
                heightmap_bytes: 0,
                gpu_ms: Timing { median: 1.0, min: 1.0, max: 1.0 },
                fetches_per_pixel: None,
                iterations_per_pixel: None,
            })
            .collect();
        let setup = ScalingSetup { scene: "city".into(), size: [64, 48], view: "oblique".into() };
        let svg = scaling_chart(&rows, &setup, "wall-clock").unwrap();
        assert!(svg.contains("1024²") && svg.contains("protruded-exact"), "{svg}");
    }
}
