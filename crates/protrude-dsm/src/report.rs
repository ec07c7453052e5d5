//! What an import read, filled, clamped and wrote. The parts every importer's report has
//! (the time of each step, the warnings) print with the core's helpers
//! ([`protrude::import::report`]), as `import-osm`'s do.

use protrude::import::report::{write_warnings, Timings};
use std::fmt;
use std::path::PathBuf;

/// The figures of one import. `Display` prints a short summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DsmReport {
    /// The input file's name.
    pub source: String,
    /// The file's raster size, texels.
    pub source_size: [u32; 2],
    /// The sample type, chunking, compression and predictor.
    pub layout: String,
    /// The heightmap's size, texels.
    pub heightmap_size: [u32; 2],
    /// The reduction factor (1: one texel per sample).
    pub factor: u32,
    /// Metres per heightmap texel, east-west and north-south.
    pub resolution_m: [f64; 2],
    /// The scene's extent east-west and north-south, metres.
    pub extent_m: [f64; 2],
    /// How the georeference was read.
    pub georeference: String,
    /// The vertical unit, and whether it came from the file.
    pub vertical_unit: String,
    /// The lowest and highest elevation (after filling), metres.
    pub elevation_range_m: [f64; 2],
    /// The elevation at height 0, metres.
    pub ground_m: f64,
    /// How the ground was chosen, e.g. "the 2nd percentile".
    pub ground_rule: String,
    /// The height scale (the range above the ground), metres.
    pub height_scale_m: f64,
    /// The 16-bit heightmap's step, metres.
    pub step_m: f64,
    /// Heightmap texels below the ground, clamped to 0.
    pub clamped: u64,
    /// Source samples that were nodata or NaN.
    pub nodata_samples: u64,
    /// Heightmap texels filled from their neighbours.
    pub filled: u64,
    /// The texture's origin: "hillshade" or the ortho image's name.
    pub texture: String,
    /// One line per thing that had to be assumed or left out.
    pub warnings: Vec<String>,
    /// Time spent reading the raster, filling, levelling and colouring (build), and
    /// writing the files.
    pub time: Timings,
    /// The process's peak resident memory at the end, bytes (Linux only).
    pub peak_memory: Option<u64>,
    /// The files written, the scene file first.
    pub files: Vec<PathBuf>,
}

impl DsmReport {
    /// The texels of the heightmap.
    pub fn texels(&self) -> u64 {
        self.heightmap_size[0] as u64 * self.heightmap_size[1] as u64
    }
}

/// The process's peak resident set size (`VmHWM` of `/proc/self/status`), bytes; `None`
/// where the system does not say.
pub fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn percent(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

impl fmt::Display for DsmReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [sw, sh] = self.source_size;
        writeln!(f, "{}: {sw}x{sh} samples, {}", self.source, self.layout)?;
        writeln!(f, "  georeference: {}; heights in {}", self.georeference, self.vertical_unit)?;
        let reduced = if self.factor > 1 { format!(" (reduced {}x: block means)", self.factor) } else { String::new() };
        writeln!(
            f,
            "  extent {:.1} x {:.1} m at {:.3} x {:.3} m per texel: {}x{} texels{reduced}",
            self.extent_m[0],
            self.extent_m[1],
            self.resolution_m[0],
            self.resolution_m[1],
            self.heightmap_size[0],
            self.heightmap_size[1]
        )?;
        let source_samples = sw as u64 * sh as u64;
        writeln!(
            f,
            "  elevations {:.2} .. {:.2} m; nodata {} samples ({:.2} %), {} texels filled from their neighbours",
            self.elevation_range_m[0],
            self.elevation_range_m[1],
            self.nodata_samples,
            percent(self.nodata_samples, source_samples),
            self.filled
        )?;
        let step = if self.step_m <= crate::ground::TARGET_STEP_M {
            format!("16-bit steps of {:.3} mm", self.step_m * 1000.0)
        } else {
            format!(
                "16-bit steps of {:.3} m: coarser than {} m (the range exceeds {:.1} m)",
                self.step_m,
                crate::ground::TARGET_STEP_M,
                crate::ground::TARGET_STEP_M * 65535.0
            )
        };
        writeln!(
            f,
            "  ground {:.2} m ({}); {} texels below it clamped to 0 ({:.2} %); height scale {:.2} m; {step}",
            self.ground_m,
            self.ground_rule,
            self.clamped,
            percent(self.clamped, self.texels()),
            self.height_scale_m
        )?;
        let memory = self.peak_memory.map(|b| format!(", peak memory {:.0} MB", b as f64 / 1e6)).unwrap_or_default();
        writeln!(f, "  texture: {}; {}{memory}", self.texture, self.time)?;
        write_warnings(f, &self.warnings)
    }
}
