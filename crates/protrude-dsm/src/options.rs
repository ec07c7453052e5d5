//! The import options.

use crate::error::{Error, Result};
use protrude::import::Error as ImportError;
use protrude::scene::MAX_IMAGE_SIDE;
use std::path::PathBuf;

/// The percentile of the elevations that `--ground auto` puts at height 0: low enough
/// that the terrain's floor (streets, yards, valley bottoms) is at or near the base
/// polygon, high enough that a few pits, wells or noise spikes below the ground do not
/// lift everything else off it. The elevations below it are clamped to 0 and counted.
pub const GROUND_PERCENTILE: f64 = 2.0;

/// The lowest and highest elevation `--ground` accepts, metres.
pub const GROUND_RANGE_M: (f64, f64) = (-12_000.0, 12_000.0);

/// Where height 0 (the base polygon) lies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ground {
    /// At the [`GROUND_PERCENTILE`]-th percentile of the elevations.
    Auto,
    /// At this elevation, in metres (after the vertical unit is converted).
    Metres(f64),
}

impl Ground {
    /// Parses `auto` or a number of metres.
    pub fn parse(text: &str) -> Result<Self> {
        let text = text.trim();
        if text.eq_ignore_ascii_case("auto") {
            return Ok(Ground::Auto);
        }
        let bad = || {
            Error::from(ImportError::InvalidOption {
                name: "ground",
                value: text.into(),
                reason: format!(
                    "must be auto or an elevation in metres between {} and {}",
                    GROUND_RANGE_M.0, GROUND_RANGE_M.1
                ),
            })
        };
        let m: f64 = text.parse().map_err(|_| bad())?;
        if !(m.is_finite() && (GROUND_RANGE_M.0..=GROUND_RANGE_M.1).contains(&m)) {
            return Err(bad());
        }
        Ok(Ground::Metres(m))
    }
}

/// How to turn an elevation raster into a scene. [`ImportOptions::default`] gives the
/// documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportOptions {
    /// Where height 0 lies. Default [`Ground::Auto`].
    pub ground: Ground,
    /// A colour image laid over the terrain instead of the hillshade: a PNG or JPEG, or an
    /// RGB(A) or greyscale GeoTIFF, resampled to the heightmap's size. Default none.
    pub ortho: Option<PathBuf>,
    /// The largest side of the heightmap, texels (1..=[`MAX_IMAGE_SIDE`], the default).
    /// A larger raster is reduced by the smallest whole factor that fits, each texel the
    /// mean of the block of samples it covers.
    pub max_side: u32,
    /// Replace an output folder that exists and is not empty. Default false.
    pub force: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions { ground: Ground::Auto, ortho: None, max_side: MAX_IMAGE_SIDE, force: false }
    }
}

impl ImportOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_IMAGE_SIDE).contains(&self.max_side) {
            return Err(Error::from(ImportError::InvalidOption {
                name: "largest side",
                value: self.max_side.to_string(),
                reason: format!("must be between 1 and {MAX_IMAGE_SIDE} texels"),
            }));
        }
        if let Ground::Metres(m) = self.ground {
            if !(m.is_finite() && (GROUND_RANGE_M.0..=GROUND_RANGE_M.1).contains(&m)) {
                return Err(Error::from(ImportError::InvalidOption {
                    name: "ground",
                    value: m.to_string(),
                    reason: format!("must be between {} and {} metres", GROUND_RANGE_M.0, GROUND_RANGE_M.1),
                }));
            }
        }
        Ok(())
    }
}
