//! An extract as a [`Region`]: the city drawn a block at a time, for tilesets of any area.
//!
//! [`OsmRegion`] keeps what the extract holds (the projected buildings, streets and areas)
//! on disk, indexed by place ([`crate::store`]), and rasterises a block only when it is
//! asked for, reading the features that reach it; so a tileset of a metropolitan region
//! never holds its rasters or its vector data whole: the builder's memory is the blocks
//! in flight, the run buffers of the on-disk node join ([`crate::resolve`]) while the
//! file is read, and 11 bytes a building. A block's texels are those the whole-city
//! import ([`crate::build_city`]) gives for the same texels, by the same rasteriser;
//! only the largest side differs (the tileset's, not one image's).

use crate::attribution::ATTRIBUTION;
use crate::city::{plan, Plan};
use crate::error::{Error, Result};
use crate::features::WaySource;
use crate::model::OsmData;
use crate::options::ImportOptions;
use crate::progress::Progress;
use crate::raster::CityRasteriser;
use crate::report::ImportReport;
use crate::resolve;
use crate::scratch::Scratch;
use protrude::import::Error as ImportError;
use protrude::region::{quantise_height, BlockRect, Region, RegionBlock, RegionInfo};
use std::path::Path;
use std::time::Instant;

/// The largest side, in texels, of an extract read as a region: a tileset's.
pub const MAX_REGION_SIDE: u32 = protrude::tileset::meta::MAX_AREA_SIDE;

/// An OpenStreetMap extract, drawn a block at a time (see the module docs).
pub struct OsmRegion {
    info: RegionInfo,
    rasteriser: CityRasteriser,
    report: ImportReport,
}

impl OsmRegion {
    /// Projects and indexes the features of `data`, which it frees once they are taken;
    /// fails as [`crate::build_city`] does, with the region's larger limit on the side.
    pub fn new(data: OsmData, options: &ImportOptions) -> Result<OsmRegion> {
        OsmRegion::from_source(&data, &data.warnings, options)
    }

    fn from_source(src: &dyn WaySource, warnings: &[String], options: &ImportOptions) -> Result<OsmRegion> {
        let source = src.source().to_owned();
        let Plan { rasteriser, report, top, name, base, geo, .. } = plan(src, warnings, options, MAX_REGION_SIDE)?;
        let grid = rasteriser.grid();
        let info = RegionInfo {
            name,
            width: grid.width,
            height: grid.height,
            colour_ratio: 1,
            base,
            height_scale: top,
            has_facade: true,
            attribution: Some(ATTRIBUTION.into()),
            geo: Some(geo),
            crs: None,
            sources: vec![source],
        };
        Ok(OsmRegion { info, rasteriser, report })
    }

    /// Reads a `.osm.pbf` file and makes its region, holding no more of it in memory
    /// than its relations: the ways are resolved on disk ([`crate::resolve`]) in a
    /// scratch directory removed before this returns, and the features indexed on disk
    /// ([`crate::store`]) in one removed with the region.
    pub fn open(path: &Path, options: &ImportOptions, progress: &mut dyn FnMut(Progress)) -> Result<OsmRegion> {
        options.validate()?;
        let start = Instant::now();
        let scratch = Scratch::new()?;
        let (ways, warnings) = resolve::read_pbf(path, &scratch, progress)?;
        let read = start.elapsed();
        let mut region = OsmRegion::from_source(&ways, &warnings, options)?;
        drop(scratch);
        region.report.time.read = read;
        Ok(region)
    }

    /// What was read and skipped (the warnings included); nothing is written.
    pub fn report(&self) -> &ImportReport {
        &self.report
    }
}

impl Region for OsmRegion {
    fn info(&self) -> &RegionInfo {
        &self.info
    }

    fn block(&self, rect: BlockRect) -> protrude::Result<RegionBlock> {
        self.info.check_block(rect)?;
        let rasters = self.rasteriser.draw(rect, &mut |_| {}).map_err(|e| match e {
            Error::Import(ImportError::Io { path, error }) => protrude::Error::Io { path, source: error },
            other => protrude::Error::Io { path: Default::default(), source: std::io::Error::other(other.to_string()) },
        })?;
        let heights =
            rasters.heights_m.iter().map(|&v| quantise_height((v / self.info.height_scale).clamp(0.0, 1.0))).collect();
        Ok(RegionBlock { rect, heights, colour: rasters.texture, facade: Some(rasters.facade) })
    }
}
