//! `bench.md`: the run's setting, the charts, the summary over views, every
//! measurement, and the heightmap-size series.

use super::contenders::{BOUNDED, MESH, REFERENCE};

/// The exact walk's contender label.
const EXACT: &str = "protruded-exact";
use super::report::{distinct, summarise, Report};
use super::table::timing_note;
use crate::measure::opt;
use std::fmt::Write;

/// The chart files `bench.md` shows, if they were written: (per method and size,
/// against heightmap size), relative to the markdown file.
pub struct ChartLinks<'a> {
    /// GPU ms per contender and image size.
    pub methods: Option<&'a str>,
    /// GPU ms against heightmap size.
    pub scaling: Option<&'a str>,
}

/// The whole of `bench.md`.
pub fn markdown(r: &Report, charts: &ChartLinks) -> String {
    let mut s = String::new();
    let clock = match r.clock {
        "gpu" => "GPU time of the render pass (timestamp queries)",
        _ => "wall clock from submit to idle (this adapter has no timestamp queries)",
    };
    let _ = writeln!(s, "# protrude bench\n");
    let _ = writeln!(s, "- adapter: **{}** ({})", r.adapter, r.backend);
    let _ = writeln!(s, "- date: {} (UTC); the run took {:.0} s", r.date, r.seconds);
    let _ = writeln!(s, "- command: `{}`", r.command);
    let _ = writeln!(s, "- clock: {clock}; {}", timing_note(r));
    let _ = writeln!(
        s,
        "- contenders at their default settings; `{REFERENCE}` is `protruded-aux` at the paper's setting, \
         searching as published (from the top plane), the reference of the `× aux 50+8` ratios; `{BOUNDED}` is the \
         same with the project's search bounds (the same image, fewer steps); `× mesh` is the ratio to `{MESH}` \
         where it ran"
    );
    if r.meshes.is_empty() {
        let _ = writeln!(s);
    } else {
        let _ = writeln!(s, "\n`{MESH}`'s triangles (greedy-meshed column surface, one chunk per ground tile):\n");
        let _ = writeln!(s, "| scene | triangles | vertex MiB | index MiB | chunks | build ms |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        for m in &r.meshes {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {:.2} | {} | {:.0} |",
                m.scene,
                m.triangles,
                mib(m.vertex_bytes),
                mib(m.index_bytes),
                m.chunks,
                m.build_ms
            );
        }
        let _ = writeln!(s);
    }
    if let Some(c) = &r.hybrid_costs {
        let _ = writeln!(
            s,
            "`hybrid`'s cost model fitted to this run (`hybrid-costs.toml`; ns): a mesh frame {:.0} + {:.1} a \
             triangle + {:.1} a triangle facing the eye on screen + {:.1} a triangle reaching a pixel + {:.2} a \
             fragment; a walked frame {:.0} + {:.2} a pixel + {:.2} a step. Each frame it was fitted to, measured \
             and predicted (ms):\n",
            c.mesh_frame,
            c.per_triangle,
            c.per_facing_triangle,
            c.per_drawn_triangle,
            c.per_mesh_fragment,
            c.walk_frame,
            c.per_walk_pixel,
            c.per_walk_step,
        );
        let _ =
            writeln!(s, "| scene | size | view | `{MESH}` | predicted | `{EXACT}` | predicted | cheaper | predicted |");
        let _ = writeln!(s, "|---|---|---|---:|---:|---:|---:|---|---|");
        let way = |mesh: f64, walk: f64| if mesh < walk { MESH } else { EXACT };
        for f in &r.hybrid_fit {
            let _ = writeln!(
                s,
                "| {} | {}x{} | {} | {:.1} | {:.1} | {:.1} | {:.1} | `{}` | `{}` |",
                f.scene,
                f.size[0],
                f.size[1],
                f.view,
                f.mesh_ms,
                f.mesh_predicted_ms,
                f.walk_ms,
                f.walk_predicted_ms,
                way(f.mesh_ms, f.walk_ms),
                way(f.mesh_predicted_ms, f.walk_predicted_ms),
            );
        }
        let _ = writeln!(s);
    }
    if let Some(p) = charts.methods {
        let _ = writeln!(s, "![GPU ms per method and image size, median over the views]({p})\n");
    }
    if let Some(p) = charts.scaling {
        let _ = writeln!(s, "![GPU ms against heightmap size]({p})\n");
    }

    let _ = writeln!(s, "## Summary (median over the views)\n");
    let summary = summarise(&r.rows);
    for scene in distinct(&summary, |x| x.scene.clone()) {
        let _ = writeln!(s, "### Scene `{scene}`\n");
        let _ = writeln!(s, "| contender | size | ms | × aux 50+8 | × mesh |");
        let _ = writeln!(s, "|---|---|---:|---:|---:|");
        for x in summary.iter().filter(|x| x.scene == scene) {
            let _ = writeln!(
                s,
                "| `{}` | {}x{} | {:.3} | {} | {} |",
                x.contender,
                x.size[0],
                x.size[1],
                x.ms,
                opt(x.ratio_to_aux_50_8, 2),
                opt(x.ratio_to_mesh, 2)
            );
        }
        let _ = writeln!(s);
    }

    let _ = writeln!(s, "## Every measurement\n");
    let _ = writeln!(s, "<details><summary>{} rows</summary>\n", r.rows.len());
    let _ = writeln!(
        s,
        "| scene | size | view | contender | ms | min–max | fetches/px | iterations/px | coverage mismatch | × aux \
         50+8 | × mesh |"
    );
    let _ = writeln!(s, "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for row in &r.rows {
        let _ = writeln!(
            s,
            "| {} | {}x{} | {} | `{}` | {:.3} | {:.3}–{:.3} | {} | {} | {} | {} | {} |",
            row.scene,
            row.size[0],
            row.size[1],
            row.view,
            row.contender,
            row.gpu_ms.median,
            row.gpu_ms.min,
            row.gpu_ms.max,
            opt(row.fetches_per_pixel, 1),
            opt(row.iterations_per_pixel, 1),
            opt(row.coverage_mismatch, 5),
            opt(row.ratio_to_aux_50_8, 2),
            opt(row.ratio_to_mesh, 2)
        );
    }
    let _ = writeln!(s, "\n</details>\n");

    if let Some(setup) = &r.scaling_setup {
        let _ = writeln!(s, "## Heightmap size\n");
        let _ = writeln!(
            s,
            "The `{}` scene sampled down to 256² texels and blown up texel by texel to each size (the same \
             columns at every size), {}x{}, view `{}`.\n",
            setup.scene, setup.size[0], setup.size[1], setup.view
        );
        let _ = writeln!(
            s,
            "| contender | heightmap | ground tiles | heightmap MiB | ms | min–max | fetches/px | iterations/px |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for row in &r.scaling {
            let _ = writeln!(
                s,
                "| `{}` | {}² | {}x{} | {:.1} | {:.3} | {:.3}–{:.3} | {} | {} |",
                row.contender,
                row.side,
                row.ground_tiles[0],
                row.ground_tiles[1],
                row.heightmap_bytes as f64 / (1u64 << 20) as f64,
                row.gpu_ms.median,
                row.gpu_ms.min,
                row.gpu_ms.max,
                opt(row.fetches_per_pixel, 1),
                opt(row.iterations_per_pixel, 1)
            );
        }
        let _ = writeln!(s);
    }
    if !r.skipped.is_empty() {
        let _ = writeln!(s, "## Skipped\n");
        for skipped in &r.skipped {
            let _ = writeln!(s, "- {skipped}");
        }
    }
    s
}

/// Today's date in UTC, YYYY-MM-DD, from the system clock.
pub fn utc_date() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let (y, m, d) = civil_from_days((secs / 86_400) as i64);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a count of days since 1970-01-01 (Howard
/// Hinnant's `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn days_become_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(59), (1970, 3, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_000), (2024, 10, 4));
    }
}
