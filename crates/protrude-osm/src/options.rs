//! The import options.

use crate::error::{Error, Result};
use crate::height::{HeightRules, MAX_HEIGHT_M};
use protrude::import::Error as ImportError;

/// How to turn OSM data into a scene. [`ImportOptions::default`] gives the documented
/// defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// Metres per texel of the heightmap, texture and facade map. Default 1.0: central
    /// Helsinki (about 1.0 x 1.65 km) becomes about 1060 x 1680 texels, under 2048 on a
    /// side, with streets and courtyards still several texels wide.
    pub resolution_m: f64,
    /// Metres per storey, for heights estimated from `building:levels`. Default 3.0.
    pub storey_height_m: f64,
    /// Height of a building with neither a height nor levels, metres. Default 9.0
    /// (three storeys).
    pub default_height_m: f64,
    /// Ground added around the buildings' bounding box on every side, metres. Default 20.
    pub margin_m: f64,
    /// Replace an existing, non-empty output folder. Default false: such a folder is an
    /// error ([`protrude::import::Error::OutputExists`]) and nothing is written.
    pub force: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { resolution_m: 1.0, storey_height_m: 3.0, default_height_m: 9.0, margin_m: 20.0, force: false }
    }
}

impl ImportOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<()> {
        check("resolution", self.resolution_m, 0.05, 100.0, "metres per texel")?;
        check("storey height", self.storey_height_m, 1.0, 20.0, "metres")?;
        check("default height", self.default_height_m, 0.5, MAX_HEIGHT_M, "metres")?;
        check("margin", self.margin_m, 0.0, 10_000.0, "metres")?;
        Ok(())
    }

    /// The height rules these options give.
    pub fn height_rules(&self) -> HeightRules {
        HeightRules { storey_height: self.storey_height_m, default_height: self.default_height_m }
    }
}

fn check(name: &'static str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(Error::from(ImportError::InvalidOption {
            name,
            value: v.to_string(),
            reason: format!("must be between {lo} and {hi} {unit}"),
        }))
    }
}
