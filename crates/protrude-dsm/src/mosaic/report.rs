//! What opening a mosaic read: its files, grid, extent, nodata and ground level.

use protrude::import::report::write_warnings;
use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// The files a report lists one by one; beyond, it says how many more there are.
const LISTED_FILES: usize = 8;

/// One elevation file of a mosaic, as read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MosaicFile {
    /// The file.
    pub path: PathBuf,
    /// Its raster, texels.
    pub size: [u32; 2],
    /// Its north-west texel on the mosaic's grid: column, row.
    pub offset: [u32; 2],
    /// Its sample type, chunking, compression and predictor.
    pub layout: String,
    /// Its samples that hold an elevation.
    pub valid_samples: u64,
    /// Its samples that are nodata (or NaN, or beyond any elevation).
    pub nodata_samples: u64,
}

/// The figures of an opened [`super::Mosaic`]. `Display` prints a short summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MosaicReport {
    /// The elevation files, in order (later ones win where they overlap).
    pub files: Vec<MosaicFile>,
    /// The CRS every file shares, e.g. "EPSG:25832 (projected, metre)".
    pub crs: String,
    /// How the georeference was read (the whole mosaic's).
    pub georeference: String,
    /// The texel size in model units (the CRS's), east-west and north-south.
    pub texel_model: [f64; 2],
    /// The texel size in metres, east-west and north-south.
    pub texel_m: [f64; 2],
    /// The mosaic's size, texels.
    pub size: [u32; 2],
    /// Its extent east-west and north-south, metres.
    pub extent_m: [f64; 2],
    /// The model coordinates of its north-west corner (`None` without a georeference).
    pub corner_model: Option<[f64; 2]>,
    /// The files' vertical units.
    pub vertical_units: String,
    /// Texels with an elevation (from the file that wins there).
    pub elevation_texels: u64,
    /// Texels without one: nodata in every file there, or in no file at all (a gap).
    pub empty_texels: u64,
    /// The lowest and highest elevation, metres (of the samples; filling adds none
    /// beyond them).
    pub elevation_range_m: [f64; 2],
    /// The elevation at height 0, metres.
    pub ground_m: f64,
    /// How the ground was chosen.
    pub ground_rule: String,
    /// The height scale (the range above the ground), metres.
    pub height_scale_m: f64,
    /// The 16-bit heights' step, metres.
    pub step_m: f64,
    /// Texels with an elevation below the ground, clamped to 0 (exact for an automatic
    /// ground, to within one histogram bin for a given one).
    pub below_ground: u64,
    /// The halo of the nodata filling, texels.
    pub fill_halo: u32,
    /// The ortho files laid over the mosaic (none: the hillshade).
    pub ortho: Vec<PathBuf>,
    /// Colour texels per elevation texel along each axis.
    pub colour_ratio: u32,
    /// One line per thing that had to be assumed.
    pub warnings: Vec<String>,
    /// Time spent opening the files and reading every sample once.
    pub read_time: Duration,
}

impl MosaicReport {
    /// The mosaic's texels.
    pub fn texels(&self) -> u64 {
        self.size[0] as u64 * self.size[1] as u64
    }
}

fn percent(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

impl fmt::Display for MosaicReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [w, h] = self.size;
        writeln!(f, "mosaic of {} elevation file(s): {w}x{h} texels", self.files.len())?;
        for file in self.files.iter().take(LISTED_FILES) {
            let [fw, fh] = file.size;
            let [x, y] = file.offset;
            writeln!(
                f,
                "  {}: {fw}x{fh} at column {x}, row {y}; {}; nodata {} samples",
                file.path.display(),
                file.layout,
                file.nodata_samples
            )?;
        }
        if self.files.len() > LISTED_FILES {
            writeln!(f, "  ... and {} more", self.files.len() - LISTED_FILES)?;
        }
        writeln!(f, "  georeference: {}; heights in {}", self.georeference, self.vertical_units)?;
        let corner =
            self.corner_model.map(|[x, y]| format!(", north-west corner x {x:.2}, y {y:.2}")).unwrap_or_default();
        writeln!(
            f,
            "  texels {} x {} model units ({:.3} x {:.3} m){corner}; extent {:.1} x {:.1} m",
            self.texel_model[0],
            self.texel_model[1],
            self.texel_m[0],
            self.texel_m[1],
            self.extent_m[0],
            self.extent_m[1]
        )?;
        writeln!(
            f,
            "  elevations {:.2} .. {:.2} m; {} texels ({:.2} %) without one (nodata or gaps), filled from known \
             texels within {} texels, else at the ground",
            self.elevation_range_m[0],
            self.elevation_range_m[1],
            self.empty_texels,
            percent(self.empty_texels, self.texels()),
            self.fill_halo
        )?;
        writeln!(
            f,
            "  ground {:.2} m ({}); {} texels below it clamped to 0; height scale {:.2} m; 16-bit steps of {:.3} mm",
            self.ground_m,
            self.ground_rule,
            self.below_ground,
            self.height_scale_m,
            self.step_m * 1000.0
        )?;
        match self.ortho.len() {
            0 => writeln!(f, "  colour: hillshade")?,
            n => writeln!(
                f,
                "  colour: ortho of {n} file(s) ({}{}), {} colour texels per texel",
                self.ortho[0].display(),
                if n > 1 { ", ..." } else { "" },
                self.colour_ratio
            )?,
        }
        writeln!(f, "  read in {:.2} s", self.read_time.as_secs_f64())?;
        write_warnings(f, &self.warnings)
    }
}
