//! The figures report, `report.md`: the figures with their measurements, and the
//! measured Table 2.

use crate::measure::{opt, MethodReport};
use std::fmt::Write;

/// One rendered figure panel and how it measured.
pub struct FigureEntry {
    /// File stem.
    pub id: String,
    /// Caption.
    pub caption: &'static str,
    /// The measurements against the truth of the same view.
    pub metrics: MethodReport,
}

/// One row of the measured Table 2: a method on a scene from a view.
pub struct TableEntry {
    /// Scene name.
    pub scene: &'static str,
    /// View name.
    pub view: &'static str,
    /// The measurements.
    pub metrics: MethodReport,
}

/// One row of the precision table: a method at a setting, on a scene, from a view.
pub struct PrecisionEntry {
    /// Scene name.
    pub scene: &'static str,
    /// View name.
    pub view: &'static str,
    /// The method and its setting, as the table shows it.
    pub label: &'static str,
    /// The measurements.
    pub metrics: MethodReport,
}

/// Everything the report says.
pub struct Report {
    /// The adapter used.
    pub adapter: String,
    /// Image size.
    pub size: [u32; 2],
    /// Linear and binary steps, delta.
    pub settings: String,
    /// Figure panels, in order.
    pub figures: Vec<FigureEntry>,
    /// Table 2 rows.
    pub table: Vec<TableEntry>,
    /// The precision table's rows.
    pub precision: Vec<PrecisionEntry>,
    /// Attributions of the data shown (OpenStreetMap's for Helsinki).
    pub attributions: Vec<String>,
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

fn mean_opt(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.collect::<Option<Vec<_>>>()?;
    (!v.is_empty()).then(|| mean(v.into_iter()))
}

impl Report {
    /// The markdown text.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# protrude: the paper's figures and Table 2, measured\n");
        let _ = writeln!(
            md,
            "Yoo & Han, *Displacement Mapping for the Precise Representation of Protrusion* (2006), \
             reproduced by `protrude figures`.\n\n- adapter: {}\n- image size: {}x{}\n- settings: {}\n",
            self.adapter, self.size[0], self.size[1], self.settings
        );
        let _ = writeln!(
            md,
            "Every image is the method (left) beside the exact ground truth of the same view (right). \
             `coverage` is the fraction of pixels whose class (background, ground, protrusion) differs \
             from the truth, `flip` the mean LDR-FLIP colour error, `hit error` the mean relative error \
             of the distance to the point shown, `silhouette` the fraction of the truth's protrusion \
             pixels beyond the polygon's border (overflow, §3.2) that the method shows (mean over the \
             views that overflow), `wall acc.` the fraction of protrusion pixels whose wall/roof label \
             is right (methods that detect walls), `wall flip` the FLIP error over the truth's wall \
             pixels against the truth with facades (how well steep faces are drawn), `fetches` the \
             mean texture reads per covered pixel, counted by the shaders themselves (every read goes \
             through one counting helper). GPU times are from timestamp queries, medians of repeated \
             renders, on the adapter above.\n"
        );
        for a in &self.attributions {
            let _ = writeln!(md, "Data shown in some figures: {a}.\n");
        }
        let _ = writeln!(md, "## Figures\n");
        for f in &self.figures {
            let (m, caption, id) = (&f.metrics, f.caption, &f.id);
            let (method, coverage, flip) = (m.method, m.coverage_mismatch, m.flip_mean);
            let (walls, fetches) = (opt(m.wall_accuracy, 3), opt(m.fetches_per_pixel, 1));
            let shadow = m
                .shadow_mismatch
                .map(|s| format!(", shadow mismatch {s:.4} over {} pixels", m.shadow_pixels))
                .unwrap_or_default();
            let _ = writeln!(
                md,
                "### {caption}\n\n![{caption}]({id}.png)\n\n`{method}`: coverage {coverage:.4}, flip {flip:.4}, wall \
                 acc. {walls}, fetches {fetches}{shadow}\n"
            );
        }
        let _ = writeln!(md, "## Table 2, measured\n");
        let _ = writeln!(
            md,
            "Means over the views {} (per-view numbers below).\n",
            self.views().iter().map(|v| format!("`{v}`")).collect::<Vec<_>>().join(", ")
        );
        for scene in self.scenes() {
            let _ = writeln!(md, "### Scene `{scene}`\n");
            let _ = writeln!(
                md,
                "| method | coverage | worst coverage | flip | hit error | silhouette | wall acc. | wall flip | GPU ms | fetches/px |\n\
                 |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            );
            for method in self.methods() {
                let rows: Vec<&MethodReport> = self
                    .table
                    .iter()
                    .filter(|e| e.scene == scene && e.metrics.method == method)
                    .map(|e| &e.metrics)
                    .collect();
                if rows.is_empty() {
                    continue;
                }
                let worst = rows.iter().map(|m| m.coverage_mismatch).fold(0.0, f64::max);
                let _ = writeln!(
                    md,
                    "| `{method}` | {:.4} | {:.4} | {:.4} | {} | {} | {} | {:.4} | {} | {} |",
                    mean(rows.iter().map(|m| m.coverage_mismatch)),
                    worst,
                    mean(rows.iter().map(|m| m.flip_mean)),
                    opt(mean_opt(rows.iter().map(|m| m.hit_error_mean)), 4),
                    opt(mean_opt(rows.iter().filter_map(|m| m.silhouette.map(Some))), 3),
                    opt(mean_opt(rows.iter().map(|m| m.wall_accuracy)), 3),
                    mean(rows.iter().map(|m| m.wall_flip)),
                    opt(mean_opt(rows.iter().map(|m| m.gpu_ms)), 2),
                    opt(mean_opt(rows.iter().map(|m| m.fetches_per_pixel)), 1),
                );
            }
            let _ = writeln!(md);
        }
        let _ = writeln!(
            md,
            "The paper's Table 2, for comparison (its symbols): Welsh 2004 (offset limit): protrusion X, \
             steep X, silhouette X. McGuire 2005 (steep parallax): protrusion ▲ distorted, steep ● \
             potential, silhouette X. Donnelly 2005 (distance functions): ▲ distorted, ▲ not bad, X. \
             Tatarchuk 2005 (POM): ▲ distorted, ▲ not bad, X. Policarpo 2005 (relief): ▲ distorted, X \
             ineffective, X. Protruded displacement mapping: ● available, ● good, ● available.\n"
        );
        self.precision_markdown(&mut md);
        let _ = writeln!(md, "## Per view\n");
        for scene in self.scenes() {
            for view in self.views() {
                let _ = writeln!(md, "### `{scene}`, `{view}`\n");
                let _ = writeln!(
                    md,
                    "| method | coverage | flip | hit error | silhouette | wall acc. | wall flip | GPU ms | fetches/px |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|"
                );
                for e in self.table.iter().filter(|e| e.scene == scene && e.view == view) {
                    let m = &e.metrics;
                    let _ = writeln!(
                        md,
                        "| `{}` | {:.4} | {:.4} | {} | {} | {} | {:.4} | {} | {} |",
                        m.method,
                        m.coverage_mismatch,
                        m.flip_mean,
                        opt(m.hit_error_mean, 4),
                        opt(m.silhouette, 3),
                        opt(m.wall_accuracy, 3),
                        m.wall_flip,
                        opt(m.gpu_ms, 2),
                        opt(m.fetches_per_pixel, 1)
                    );
                }
                let _ = writeln!(md);
            }
        }
        md
    }

    /// Past the paper: `protruded-exact` beside the paper's full method.
    fn precision_markdown(&self, md: &mut String) {
        if self.precision.is_empty() {
            return;
        }
        let _ = writeln!(md, "## Precision: past the paper\n");
        let _ = writeln!(
            md,
            "`protruded-exact` (an exact walk of a maximum pyramid inside per-tile boxes, walls told \
             from roofs by the face entered) beside `protruded-aux`, the paper's method with its \
             auxiliary faces, at 32+8 steps (our default) and 50+8 (the paper's finer setting). Means \
             over the standard views and `street` (an eye 1.5 storeys above the scene's longest \
             street, looking along it) and `courtyard` (standing in an enclosed yard, looking up at a \
             wall); the last columns are those two views alone. `iterations` counts search steps per \
             covered pixel (linear and binary steps, or traversal steps).\n"
        );
        let mut scenes: Vec<&'static str> = Vec::new();
        for e in &self.precision {
            if !scenes.contains(&e.scene) {
                scenes.push(e.scene);
            }
        }
        for scene in scenes {
            let _ = writeln!(md, "### Scene `{scene}`\n");
            let _ = writeln!(
                md,
                "| method | coverage | worst coverage | flip | hit error | wall acc. | GPU ms | fetches/px | \
                 iterations | street coverage | courtyard coverage |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            );
            let mut labels: Vec<&'static str> = Vec::new();
            for e in self.precision.iter().filter(|e| e.scene == scene) {
                if !labels.contains(&e.label) {
                    labels.push(e.label);
                }
            }
            for label in labels {
                let entries: Vec<&PrecisionEntry> =
                    self.precision.iter().filter(|e| e.scene == scene && e.label == label).collect();
                let at = |view: &str| {
                    entries.iter().find(|e| e.view == view).map(|e| format!("{:.4}", e.metrics.coverage_mismatch))
                };
                let rows: Vec<&MethodReport> = entries.iter().map(|e| &e.metrics).collect();
                let _ = writeln!(
                    md,
                    "| `{label}` | {:.4} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} | {} |",
                    mean(rows.iter().map(|r| r.coverage_mismatch)),
                    rows.iter().map(|r| r.coverage_mismatch).fold(0.0, f64::max),
                    mean(rows.iter().map(|r| r.flip_mean)),
                    opt(mean_opt(rows.iter().map(|r| r.hit_error_mean)), 4),
                    opt(mean_opt(rows.iter().map(|r| r.wall_accuracy)), 4),
                    opt(mean_opt(rows.iter().map(|r| r.gpu_ms)), 2),
                    opt(mean_opt(rows.iter().map(|r| r.fetches_per_pixel)), 1),
                    opt(mean_opt(rows.iter().map(|r| r.iterations_mean)), 1),
                    at("street").unwrap_or_else(|| "-".into()),
                    at("courtyard").unwrap_or_else(|| "-".into()),
                );
            }
            let _ = writeln!(md);
        }
    }

    fn scenes(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Vec::new();
        for e in &self.table {
            if !v.contains(&e.scene) {
                v.push(e.scene);
            }
        }
        v
    }

    fn views(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Vec::new();
        for e in &self.table {
            if !v.contains(&e.view) {
                v.push(e.view);
            }
        }
        v
    }

    fn methods(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Vec::new();
        for e in &self.table {
            if !v.contains(&e.metrics.method) {
                v.push(e.metrics.method);
            }
        }
        v
    }
}
