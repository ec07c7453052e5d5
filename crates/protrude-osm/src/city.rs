//! The imported city: the rasters, their place in the world, and the report.

use crate::attribution::ATTRIBUTION;
use crate::error::{Error, Result};
use crate::features::extract;
use crate::features::WaySource;
use crate::model::{LatLon, OsmData};
use crate::options::ImportOptions;
use crate::progress::Progress;
use crate::raster::{feature_box, CityRasteriser, Grid};
use crate::report::ImportReport;
use crate::scratch::Scratch;
use crate::store::StoreWriter;
use glam::{DVec2, Vec2};
use protrude::import::ImportedScene;
use protrude::scene::geo::{GeoOrigin, Projection};
use protrude::scene::MAX_IMAGE_SIDE;
use protrude::{BaseQuad, ColorTexture, Heightfield, Scene};
use std::ops::Deref;
use std::time::Instant;

/// A city ready to render or write: heightmap, colour texture and facade map over a base
/// quad in metres centred on the origin, with x east, y north and z up, georeferenced
/// and credited to OpenStreetMap. Its scene's fields ([`ImportedScene`]: `heightfield`,
/// `texture`, `facade_map`, `height_scale`, ...) read as the city's own.
#[derive(Clone, Debug)]
pub struct City {
    /// The scene: named after the input file's stem (e.g. "helsinki"); building tops
    /// divided by the height scale, the tallest building in metres; the texture shows
    /// ground, streets, green areas, water and roofs; the facade map each building's
    /// facade style, storey height and levels (no entry on the ground).
    pub scene: ImportedScene,
    /// What was read, drawn and skipped.
    pub report: ImportReport,
    projection: Projection,
    centre: DVec2,
}

impl Deref for City {
    type Target = ImportedScene;

    fn deref(&self) -> &ImportedScene {
        &self.scene
    }
}

impl City {
    /// Where a position lies in the scene's world coordinates (metres).
    pub fn world_position(&self, p: LatLon) -> Vec2 {
        (self.projection.project(p) - self.centre).as_vec2()
    }

    /// The geographic position of the scene's origin.
    pub fn origin(&self) -> LatLon {
        self.projection.unproject(self.centre)
    }

    /// The city as a core [`Scene`], with its facade map, georeference and the OSM
    /// attribution.
    pub fn to_scene(&self) -> Result<Scene> {
        Ok(self.scene.to_scene()?)
    }
}

/// The features of an extract, projected and indexed on disk, and the grid over them:
/// what both the whole city ([`build_city`]) and a region read a block at a time
/// ([`crate::region`]) start from.
pub(crate) struct Plan {
    pub(crate) rasteriser: CityRasteriser,
    pub(crate) report: ImportReport,
    /// The tallest building, metres: the height scale.
    pub(crate) top: f32,
    /// The scene's name: the input file's stem.
    pub(crate) name: String,
    pub(crate) base: BaseQuad,
    pub(crate) geo: GeoOrigin,
    pub(crate) centre: DVec2,
    pub(crate) projection: Projection,
}

/// Projects the buildings, streets and areas of `src` into a feature store in a new
/// scratch directory and lays the grid over them, at most `max_side` texels a side.
/// `warnings` are the reader's, carried into the report.
pub(crate) fn plan(src: &dyn WaySource, warnings: &[String], options: &ImportOptions, max_side: u32) -> Result<Plan> {
    options.validate()?;
    let start = Instant::now();
    let source = src.source().to_owned();
    let mut report = ImportReport::new(&source);
    report.warnings.extend(warnings.iter().cloned());
    let rules = options.height_rules();
    let scratch = Scratch::new()?;
    let mut store = StoreWriter::new(&scratch)?;
    let projection = extract(src, &rules, &mut report, &scratch, &mut store)?;

    let (lo, hi) = store.extent();
    let margin = DVec2::splat(options.margin_m);
    let (lo, hi) = (lo - margin, hi + margin);
    let size = hi - lo;
    let r = options.resolution_m;
    let need = ((size / r).ceil()).max(DVec2::ONE);
    if need.x > max_side as f64 || need.y > max_side as f64 {
        let suggested = (size.max_element() / max_side as f64 * 10.0).ceil() / 10.0;
        return Err(Error::TooLarge {
            source_name: source.clone(),
            width_m: size.x,
            height_m: size.y,
            resolution: r,
            width: need.x as u64,
            height: need.y as u64,
            max: max_side,
            suggested,
        });
    }
    let (w, h) = (need.x as u32, need.y as u32);
    let centre = 0.5 * (lo + hi);
    let half = DVec2::new(w as f64, h as f64) * r * 0.5;
    let grid = Grid { width: w, height: h, resolution: r, min: centre - half };
    let base = BaseQuad::new(-half.as_vec2(), half.as_vec2())?;

    report.extent_m = [w as f64 * r, h as f64 * r];
    report.resolution_m = r;
    report.heightmap_size = [w, h];
    report.origin = Some(projection.unproject(centre));
    let name = source.split('.').next().filter(|s| !s.is_empty()).unwrap_or("osm").to_string();
    // Where it lies: the origin and the projection's metres per degree (the projection
    // is linear, so this maps every world point back exactly as `unproject` does).
    let (origin, m) = (projection.unproject(centre), projection.metres_per_degree());
    let geo = GeoOrigin::new(origin.lat, origin.lon, [m.x, m.y])?;
    let top = report.max_height_m as f32;
    let store = store.finish(grid.width, grid.height, &|f| feature_box(&grid, f))?;
    let rasteriser = CityRasteriser::new(grid, store, scratch)?;
    report.time.build = start.elapsed();
    Ok(Plan { rasteriser, report, top, name, base, geo, centre, projection })
}

/// Projects and rasterises the buildings, streets and areas of `data`.
///
/// Fails on bad options, when no building can be drawn, for extracts beyond ±85°
/// latitude, and when the buildings need more than the core crate's largest image side
/// at this resolution. Problems with single buildings are warnings in the report.
pub fn build_city(data: &OsmData, options: &ImportOptions, progress: &mut dyn FnMut(Progress)) -> Result<City> {
    let start = Instant::now();
    let Plan { rasteriser, mut report, top, name, base, geo, centre, projection } =
        plan(data, &data.warnings, options, MAX_IMAGE_SIDE)?;
    let grid = *rasteriser.grid();
    let rasters = rasteriser.draw(grid.whole(), progress)?;
    let (w, h) = (grid.width, grid.height);
    let values = rasters.heights_m.iter().map(|&v| (v / top).clamp(0.0, 1.0)).collect();
    let heightfield = Heightfield::new(w, h, values)?;
    let texture = ColorTexture::new(w, h, rasters.texture)?;
    let facade_map = ColorTexture::new(w, h, rasters.facade)?;
    report.time.build = start.elapsed();
    let scene = ImportedScene {
        attribution: Some(ATTRIBUTION.into()),
        geo: Some(geo),
        ..ImportedScene::new(name, base, heightfield, texture, facade_map, top)
    };
    Ok(City { scene, report, projection, centre })
}
