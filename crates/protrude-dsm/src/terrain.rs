//! The imported terrain: heightmap and texture over a base quad in metres, and the
//! report; built from a GeoTIFF by [`build_terrain`].

use crate::error::{Error, Result};
use crate::georef::place;
use crate::ground::normalise;
use crate::hillshade::hillshade;
use crate::nodata::fill_holes;
use crate::options::{Ground, ImportOptions};
use crate::ortho::load_ortho;
use crate::progress::Progress;
use crate::read::{open, read_elevation};
use crate::report::DsmReport;
use glam::Vec2;
use protrude::facade::FacadeTexel;
use protrude::import::{ImportedScene, Timings};
use protrude::{BaseQuad, ColorTexture, Heightfield, Scene};
use std::ops::Deref;
use std::path::Path;
use std::time::Instant;

/// The facade style of every wall of an imported raster (the atlas's first).
pub const FACADE_STYLE: u32 = 1;
/// The storey height of every wall of an imported raster, metres (the OpenStreetMap
/// importer's default storey).
pub const STOREY_M: f32 = 3.0;

/// A terrain ready to render or write: x east, y north (along the raster's columns and
/// rows), z up, metres; the base quad centred on the origin, height 0 at the ground. Its
/// scene's fields ([`ImportedScene`]: `heightfield`, `texture`, `height_scale`, `geo`,
/// ...) read as the terrain's own.
#[derive(Clone, Debug)]
pub struct Terrain {
    /// The scene: named after the input file's stem; heights above the ground divided
    /// by the height scale, the range above the ground in metres; the texture is the
    /// hillshade or the ortho image; the facade map gives every texel [`FACADE_STYLE`]
    /// with storeys of [`STOREY_M`], so the walls of a DSM's buildings get windows at a
    /// real storey's scale (a raster says nothing of styles or storeys; without a map the
    /// renderer's default panel is sized for unit scenes, centimetres here); the
    /// attribution is the file's `Copyright` tag, if it has one; the georeference is
    /// known for geographic, north-up rasters.
    pub scene: ImportedScene,
    /// What was read, filled and clamped.
    pub report: DsmReport,
}

impl Deref for Terrain {
    type Target = ImportedScene;

    fn deref(&self) -> &ImportedScene {
        &self.scene
    }
}

impl Terrain {
    /// The terrain as a core [`Scene`].
    pub fn to_scene(&self) -> Result<Scene> {
        Ok(self.scene.to_scene()?)
    }
}

/// Reads a GeoTIFF elevation raster and makes the terrain: reads and georeferences it,
/// fills its nodata holes, puts the ground at height 0 and colours it (or lays the ortho
/// image over it). Fails with an [`Error`] naming the file on anything it cannot read.
pub fn build_terrain(input: &Path, options: &ImportOptions, progress: &mut dyn FnMut(Progress)) -> Result<Terrain> {
    options.validate()?;
    let start = Instant::now();
    let (mut decoder, geo) = open(input)?;
    let elevation = read_elevation(&mut decoder, &geo, input, options.max_side, progress)?;
    drop(decoder);
    let read_time = start.elapsed();
    let start = Instant::now();
    let source = input.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "raster".into());
    let [sw, sh] = elevation.source_size;
    let placement = place(&geo, sw, sh, input)?;
    let (w, h, factor) = (elevation.width, elevation.height, elevation.factor);
    let mut values = elevation.values;
    let valid = values.iter().filter(|v| !v.is_nan()).count();
    if valid == 0 {
        let nodata = geo.nodata.map(|v| format!(", the nodata value is {v}")).unwrap_or_default();
        return Err(Error::NoData { path: input.to_owned(), texels: sw as u64 * sh as u64, nodata });
    }
    let filled = fill_holes(&mut values, w, h, progress);
    // Samples to metres.
    let unit = geo.vertical_unit.metres;
    if unit != 1.0 {
        values.iter_mut().for_each(|v| *v = (*v as f64 * unit) as f32);
    }
    let (lo, hi) = values.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let level = normalise(&mut values, options.ground);
    let heightfield = Heightfield::new(w, h, values)?;

    // Texel size of the grid: the source texel times the reduction, spread over the
    // grid's (rounded-up) size so the extent stays the raster's.
    let extent = [placement.texel_m[0] * sw as f64, placement.texel_m[1] * sh as f64];
    let resolution = [extent[0] / w as f64, extent[1] / h as f64];
    let half = Vec2::new(extent[0] as f32, extent[1] as f32) * 0.5;
    let base = BaseQuad::new(-half, half)?;

    let mut warnings = elevation.warnings;
    warnings.extend(placement.warnings.iter().cloned());
    let (texture, texture_name) = match &options.ortho {
        Some(path) => {
            let (t, w_ortho) = load_ortho(path, w, h, geo.transform.map(|t| (t, [sw, sh])), progress)?;
            warnings.extend(w_ortho);
            (t, path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default())
        }
        None => (hillshade(&heightfield, level.height_scale_m, resolution, progress), "hillshade".to_string()),
    };
    if level.clamped as f64 > 0.25 * (w as f64 * h as f64) {
        warnings.push(format!(
            "{} of {} texels lie below the ground and were clamped to 0",
            level.clamped,
            w as u64 * h as u64
        ));
    }
    let vertical_unit = if geo.vertical_unit_given {
        format!("{}s (from the GeoKeys)", geo.vertical_unit.name)
    } else {
        "metres (assumed: no vertical unit in the GeoKeys)".to_string()
    };
    let ground_rule = match (options.ground, level.percentile) {
        (Ground::Auto, Some(p)) => format!("auto: the {p} % percentile of the elevations"),
        _ => "given".to_string(),
    };
    let report = DsmReport {
        source,
        source_size: elevation.source_size,
        layout: elevation.layout,
        heightmap_size: [w, h],
        factor,
        resolution_m: resolution,
        extent_m: extent,
        georeference: placement.description.clone(),
        vertical_unit,
        elevation_range_m: [lo as f64, hi as f64],
        ground_m: level.ground_m,
        ground_rule,
        height_scale_m: level.height_scale_m,
        step_m: level.step_m,
        clamped: level.clamped,
        nodata_samples: elevation.nodata_samples,
        filled,
        texture: texture_name,
        warnings,
        time: Timings { read: read_time, build: start.elapsed(), ..Default::default() },
        ..Default::default()
    };
    let name = input
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "terrain".into());
    let facade = FacadeTexel::new(FACADE_STYLE, STOREY_M, 0).expect("a valid style and storey").encode();
    let facade_map = ColorTexture::new(w, h, vec![facade; w as usize * h as usize])?;
    let height_scale = level.height_scale_m as f32;
    let scene = ImportedScene {
        attribution: geo.copyright.clone(),
        geo: placement.geo,
        ..ImportedScene::new(name, base, heightfield, texture, facade_map, height_scale)
    };
    Ok(Terrain { scene, report })
}
