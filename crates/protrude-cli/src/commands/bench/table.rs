//! The table `protrude bench` prints.

use super::report::Report;
use crate::measure::opt;

/// The report as text: a header, a line per measurement, the heightmap-size series.
pub fn text(r: &Report) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "adapter {} ({}), {} clock, {}", r.adapter, r.backend, r.clock, timing_note(r));
    let _ = writeln!(
        s,
        "{:<8} {:>9} {:<13} {:<24} {:>9} {:>19} {:>8} {:>8} {:>9} {:>8} {:>7}",
        "scene", "size", "view", "contender", "ms", "min-max", "fetch/px", "iter/px", "coverage", "x aux50", "x mesh"
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{:<8} {:>9} {:<13} {:<24} {:>9.3} {:>19} {:>8} {:>8} {:>9} {:>8} {:>7}",
            row.scene,
            format!("{}x{}", row.size[0], row.size[1]),
            row.view,
            row.contender,
            row.gpu_ms.median,
            format!("{:.3}-{:.3}", row.gpu_ms.min, row.gpu_ms.max),
            opt(row.fetches_per_pixel, 1),
            opt(row.iterations_per_pixel, 1),
            opt(row.coverage_mismatch, 5),
            opt(row.ratio_to_aux_50_8, 2),
            opt(row.ratio_to_mesh, 2),
        );
    }
    if let Some(setup) = &r.scaling_setup {
        let _ = writeln!(
            s,
            "heightmap sizes: {} upsampled, {}x{}, view {}",
            setup.scene, setup.size[0], setup.size[1], setup.view
        );
        let _ = writeln!(
            s,
            "{:<24} {:>10} {:>7} {:>9} {:>19} {:>8} {:>8}",
            "contender", "heightmap", "tiles", "ms", "min-max", "fetch/px", "iter/px"
        );
        for row in &r.scaling {
            let _ = writeln!(
                s,
                "{:<24} {:>10} {:>7} {:>9.3} {:>19} {:>8} {:>8}",
                row.contender,
                format!("{}²", row.side),
                format!("{}x{}", row.ground_tiles[0], row.ground_tiles[1]),
                row.gpu_ms.median,
                format!("{:.3}-{:.3}", row.gpu_ms.min, row.gpu_ms.max),
                opt(row.fetches_per_pixel, 1),
                opt(row.iterations_per_pixel, 1),
            );
        }
    }
    for m in &r.meshes {
        let _ = writeln!(
            s,
            "mesh of {}: {} triangles, {:.2} MiB of vertices and indices in {} chunks, built in {:.0} ms",
            m.scene,
            m.triangles,
            (m.vertex_bytes + m.index_bytes) as f64 / (1u64 << 20) as f64,
            m.chunks,
            m.build_ms
        );
    }
    for skipped in &r.skipped {
        let _ = writeln!(s, "skipped: {skipped}");
    }
    s
}

/// How the times were taken, in words.
pub fn timing_note(r: &Report) -> String {
    format!(
        "ms: median of {} frames after {} warm-up, spread {}{}",
        r.frames,
        r.warmup,
        r.spread,
        if r.truth { "" } else { ", coverage not measured (--no-truth)" }
    )
}
