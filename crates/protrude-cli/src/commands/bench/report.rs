//! The bench's results: one row per contender, scene, size and view, the heightmap-size
//! series, the ratios to the two references, and the summary over views that the
//! charts and `bench.md` show.

use super::contenders::{MESH, REFERENCE};
use protrude_truth::{median, Timing};
use serde::Serialize;

/// One measurement: a contender on a scene, at a size, from a view.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The contender's label (the method's name, with its steps where it runs at two).
    pub contender: String,
    /// The method's name.
    pub method: &'static str,
    /// Linear search steps.
    pub linear_steps: u32,
    /// Binary search steps.
    pub binary_steps: u32,
    /// The scene's name.
    pub scene: String,
    /// Image width and height.
    pub size: [u32; 2],
    /// The view's name.
    pub view: String,
    /// Frame time in milliseconds (GPU or wall clock: [`Report::clock`]).
    pub gpu_ms: Timing,
    /// Mean texture reads per covered pixel, counted by the shaders.
    pub fetches_per_pixel: Option<f64>,
    /// Mean search iterations per covered pixel, counted by the shaders.
    pub iterations_per_pixel: Option<f64>,
    /// The most iterations any pixel made.
    pub iterations_max: Option<u32>,
    /// Fraction of pixels whose coverage differs from the exact CPU truth (`None` with
    /// `--no-truth`).
    pub coverage_mismatch: Option<f64>,
    /// Median time over that of [`REFERENCE`] in the same scene, size and view.
    pub ratio_to_aux_50_8: Option<f64>,
    /// Median time over that of [`MESH`] in the same scene, size and view.
    pub ratio_to_mesh: Option<f64>,
}

/// One point of the heightmap-size series: the same content at `side`² texels.
#[derive(Clone, Debug, Serialize)]
pub struct ScalingRow {
    /// The contender's label.
    pub contender: String,
    /// The method's name.
    pub method: &'static str,
    /// Heightmap side in texels.
    pub side: u32,
    /// Ground tiles across and down.
    pub ground_tiles: [u32; 2],
    /// Bytes of the heightmap on the GPU.
    pub heightmap_bytes: u64,
    /// Frame time in milliseconds.
    pub gpu_ms: Timing,
    /// Mean texture reads per covered pixel.
    pub fetches_per_pixel: Option<f64>,
    /// Mean search iterations per covered pixel.
    pub iterations_per_pixel: Option<f64>,
}

/// Everything a bench run found, as `--json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The adapter's name.
    pub adapter: String,
    /// The backend (vulkan, gl, ...).
    pub backend: String,
    /// `gpu` (timestamp queries round the render pass) or `wall` (the adapter has none:
    /// submit to idle, wall clock).
    pub clock: &'static str,
    /// Timed frames per measurement.
    pub frames: u32,
    /// Untimed frames before them (after the one read back).
    pub warmup: u32,
    /// What the spread in `gpu_ms` is.
    pub spread: &'static str,
    /// Whether coverage was measured against the CPU truth.
    pub truth: bool,
    /// The UTC date of the run, YYYY-MM-DD.
    pub date: String,
    /// Wall-clock seconds the whole run took.
    pub seconds: f64,
    /// The command line.
    pub command: String,
    /// The main table.
    pub rows: Vec<Row>,
    /// The heightmap-size series' scene, image size and view, if it ran.
    pub scaling_setup: Option<ScalingSetup>,
    /// The heightmap-size series.
    pub scaling: Vec<ScalingRow>,
    /// Measurements that could not be made, and why (e.g. a heightmap too large for
    /// the device).
    pub skipped: Vec<String>,
    /// The `mesh` method's triangles, per scene it drew.
    pub meshes: Vec<MeshRow>,
    /// `hybrid`'s costs fitted to this run's `mesh` and `protruded-exact` frames
    /// (written to `hybrid-costs.toml`), where both ran on enough views.
    pub hybrid_costs: Option<protrude::HybridCosts>,
    /// How well those costs explain each frame they were fitted to.
    pub hybrid_fit: Vec<CostFitRow>,
    /// The files written.
    pub files: Vec<String>,
}

/// One view's `mesh` and `protruded-exact` frames against what `hybrid`'s fitted cost
/// model predicts for them.
#[derive(Clone, Debug, Serialize)]
pub struct CostFitRow {
    /// The scene.
    pub scene: String,
    /// The view.
    pub view: String,
    /// Image width and height.
    pub size: [u32; 2],
    /// `mesh`'s median GPU ms, and the model's.
    pub mesh_ms: f64,
    pub mesh_predicted_ms: f64,
    /// `protruded-exact`'s median GPU ms, and the model's.
    pub walk_ms: f64,
    pub walk_predicted_ms: f64,
}

/// What the `mesh` method built for one scene.
#[derive(Clone, Debug, Serialize)]
pub struct MeshRow {
    /// The scene.
    pub scene: String,
    /// Triangles drawn (two per merged quad).
    pub triangles: u64,
    /// Vertex buffer bytes.
    pub vertex_bytes: u64,
    /// Index buffer bytes.
    pub index_bytes: u64,
    /// Chunks (one per ground tile).
    pub chunks: u32,
    /// CPU time to build and upload it, milliseconds.
    pub build_ms: f64,
}

impl MeshRow {
    /// The row of a scene's mesh statistics.
    pub fn new(scene: &str, s: &protrude_gpu::mesh::MeshStats) -> Self {
        MeshRow {
            scene: scene.into(),
            triangles: s.triangles,
            vertex_bytes: s.vertex_bytes,
            index_bytes: s.index_bytes,
            chunks: s.chunks,
            build_ms: s.build_ms,
        }
    }
}

/// What the heightmap-size series rendered.
#[derive(Clone, Debug, Serialize)]
pub struct ScalingSetup {
    /// The scene whose content is upsampled.
    pub scene: String,
    /// Image width and height.
    pub size: [u32; 2],
    /// The view's name.
    pub view: String,
}

/// Fills every row's ratios to [`REFERENCE`] and [`MESH`] in the same scene, size and
/// view (left `None` where that reference did not run).
pub fn fill_ratios(rows: &mut [Row]) {
    let find = |rows: &[Row], r: &Row, label: &str| {
        rows.iter()
            .find(|o| o.contender == label && o.scene == r.scene && o.size == r.size && o.view == r.view)
            .map(|o| o.gpu_ms.median)
    };
    for i in 0..rows.len() {
        let reference = find(rows, &rows[i], REFERENCE);
        let mesh = find(rows, &rows[i], MESH);
        let ms = rows[i].gpu_ms.median;
        rows[i].ratio_to_aux_50_8 = reference.map(|r| ms / r);
        rows[i].ratio_to_mesh = mesh.map(|m| ms / m);
    }
}

/// A contender on a scene at a size, summarised over the views: the median of the
/// views' median times, and of their ratios.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The contender's label.
    pub contender: String,
    /// The scene's name.
    pub scene: String,
    /// Image width and height.
    pub size: [u32; 2],
    /// Median over the views of the median frame time.
    pub ms: f64,
    /// Median over the views of the ratio to [`REFERENCE`].
    pub ratio_to_aux_50_8: Option<f64>,
    /// Median over the views of the ratio to [`MESH`].
    pub ratio_to_mesh: Option<f64>,
}

/// The rows summarised over their views, in the order they first appear.
pub fn summarise(rows: &[Row]) -> Vec<Summary> {
    let mut keys: Vec<(&str, &str, [u32; 2])> = Vec::new();
    for r in rows {
        let key = (r.contender.as_str(), r.scene.as_str(), r.size);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(contender, scene, size)| {
            let of: Vec<&Row> =
                rows.iter().filter(|r| r.contender == contender && r.scene == scene && r.size == size).collect();
            let ms: Vec<f64> = of.iter().map(|r| r.gpu_ms.median).collect();
            let ratio = |get: fn(&Row) -> Option<f64>| {
                let v: Option<Vec<f64>> = of.iter().map(|r| get(r)).collect();
                v.and_then(|v| median(&v))
            };
            Summary {
                contender: contender.to_string(),
                scene: scene.to_string(),
                size,
                ms: median(&ms).unwrap_or(f64::NAN),
                ratio_to_aux_50_8: ratio(|r| r.ratio_to_aux_50_8),
                ratio_to_mesh: ratio(|r| r.ratio_to_mesh),
            }
        })
        .collect()
}

/// The distinct values of `key` over `items`, in the order they first appear.
pub fn distinct<T, K: PartialEq>(items: &[T], key: impl Fn(&T) -> K) -> Vec<K> {
    let mut out = Vec::new();
    for item in items {
        let k = key(item);
        if !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A row with a median time and nothing else measured.
    pub(crate) fn row(contender: &str, scene: &str, view: &str, ms: f64) -> Row {
        Row {
            contender: contender.into(),
            method: "texture",
            linear_steps: 32,
            binary_steps: 8,
            scene: scene.into(),
            size: [64, 48],
            view: view.into(),
            gpu_ms: Timing { median: ms, min: ms, max: ms },
            fetches_per_pixel: None,
            iterations_per_pixel: None,
            iterations_max: None,
            coverage_mismatch: None,
            ratio_to_aux_50_8: None,
            ratio_to_mesh: None,
        }
    }

    #[test]
    fn ratios_are_taken_within_the_same_scene_size_and_view() {
        let mut rows = vec![
            row("texture", "box", "a", 1.0),
            row(REFERENCE, "box", "a", 4.0),
            row("texture", "box", "b", 3.0),
            row(REFERENCE, "box", "b", 6.0),
            row("texture", "city", "a", 2.0),
        ];
        fill_ratios(&mut rows);
        assert_eq!(rows[0].ratio_to_aux_50_8, Some(0.25));
        assert_eq!(rows[1].ratio_to_aux_50_8, Some(1.0));
        assert_eq!(rows[2].ratio_to_aux_50_8, Some(0.5));
        assert_eq!(rows[4].ratio_to_aux_50_8, None, "no reference ran on the city");
        assert!(rows.iter().all(|r| r.ratio_to_mesh.is_none()), "no mesh ran");
        let s = summarise(&rows);
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].contender.as_str(), s[0].ms, s[0].ratio_to_aux_50_8), ("texture", 2.0, Some(0.375)));
        assert_eq!(s[2].ratio_to_aux_50_8, None);
    }
}
