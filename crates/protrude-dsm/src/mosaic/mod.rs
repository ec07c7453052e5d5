//! Mosaics: many GeoTIFF elevation files (a national surface model comes as thousands
//! of tiles) read as one [`Region`], a block at a time, never holding the whole area.
//!
//! [`Mosaic::open`] reads every file's header and georeference, lays the files out on
//! one grid and makes one pass over their samples for what the whole region needs (the
//! ground level and the height scale); [`Region::block`] then decodes only the strips
//! or tiles a block and its halo touch. One file is a mosaic of one: it goes the same
//! way, so a mosaic of pieces and the one file they were cut from give the same blocks,
//! texel for texel.
//!
//! ## The rules
//! - **One grid.** Every file has the first file's CRS and texel size (to
//!   [`TEXEL_TOLERANCE`], relative), a north-up grid (neither rotated nor flipped), and
//!   a corner a whole number of texels from the first file's (to [`GRID_TOLERANCE`]
//!   texels). Anything else is an [`Error::Mosaic`] naming the file and both values. A
//!   file without a georeference may only stand alone (it is then taken as 1 m texels,
//!   as `import-dsm` does).
//! - **The union.** The region is the smallest rectangle holding every file, row 0 at
//!   its north edge, at most [`MAX_MOSAIC_SIDE`] texels a side and at most
//!   [`MAX_GAP_RATIO`] times the texels the files hold (a misplaced file would otherwise
//!   make a region of gaps): beyond either, an error names the file lying farthest from
//!   the others. Files need not touch: gaps are holes like nodata.
//! - **Overlaps.** Where files overlap, the later file in the list wins where it has an
//!   elevation; where it has nodata, an earlier file's elevation shows through.
//! - **Holes** (nodata in every file there, or a gap) are filled ring by ring from their
//!   rim, as [`crate::nodata`] fills a whole raster, but only from known texels within
//!   [`MosaicOptions::fill_halo`] texels (Chebyshev distance): each block reads that
//!   halo (plus one texel for the hillshade's slopes) around itself and fills within it,
//!   which gives every texel within the halo of a known one exactly the value the whole
//!   region's fill would. Texels farther from every known texel are put at the ground
//!   level (height 0). So a hole of up to twice the halo across closes smoothly; a
//!   wider one (a lake, a gap between files) has a flat floor at the ground.
//! - **Ground and height scale** come from the elevations the files hold, each texel
//!   counted once (from the file that wins there), not from filled texels: the ground
//!   at [`crate::GROUND_PERCENTILE`] of them (to the histogram's bin, at most a few
//!   centimetres, see `levels`) or as given, the height scale the range above it (at
//!   least what the core accepts for the region's size). Heights are
//!   [`protrude::region::quantise_height`] of `(elevation - ground) / height_scale`.
//! - **Colour**: without an ortho, the hillshade of [`crate::hillshade`], one colour
//!   texel per texel; with one, the ortho resampled per block (see `colour`), at a
//!   colour ratio of 1 or, for a finer ortho, its texels per elevation texel rounded,
//!   up to [`MAX_COLOUR_RATIO`]. Every texel carries the facade of
//!   [`crate::terrain::FACADE_STYLE`] with storeys of [`crate::terrain::STOREY_M`], as
//!   an imported terrain's.
//! - **Reading.** Blocks may be asked for from many threads. Decoded chunks are kept in
//!   a cache of [`MosaicOptions::cache_bytes`]; at most a few files are open at a time.
//!   A file that cannot be read when a block needs it fails that block, naming it.
//!
//! Bad input never panics: a missing file, a non-TIFF, a truncated or corrupt file, a
//! colour image given as elevations, mismatched grids and a mosaic without a single
//! elevation are errors naming the file.

mod colour;
mod grid;
mod layer;
mod levels;
mod report;

pub use colour::{MAX_COLOUR_RATIO, MAX_ORTHO_SIDE};
pub use grid::{expand_paths, GRID_TOLERANCE, TEXEL_TOLERANCE};
pub use layer::MAX_OPEN_FILES;
pub use levels::BINS as GROUND_HISTOGRAM_BINS;
pub use report::{MosaicFile, MosaicReport};

use crate::error::{Error, Result};
use crate::georef::{place, GeoInfo};
use crate::hillshade::Shader;
use crate::nodata::fill_holes_within;
use crate::options::{Ground, GROUND_PERCENTILE, GROUND_RANGE_M};
use crate::progress::{no_progress, Progress};
use crate::read::{open, Chunk, ElevationFormat};
use crate::terrain::{FACADE_STYLE, STOREY_M};
use colour::{Elevations, Ortho};
use glam::Vec2;
use grid::{lay_out, Header, Rect};
use layer::{block_error, Layer, Source, Texel};
use protrude::facade::FacadeTexel;
use protrude::import::Error as ImportError;
use protrude::region::{quantise_height, BlockRect, Region, RegionBlock, RegionInfo};
use protrude::scene::{check_height_scale, BaseQuad, MIN_RELATIVE_HEIGHT_SCALE};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The largest side of a mosaic, texels.
pub const MAX_MOSAIC_SIDE: u32 = 1 << 22;

/// The largest ratio of a mosaic's area to the texels its files hold.
pub const MAX_GAP_RATIO: f64 = 16.0;

/// The default halo of the nodata filling, texels.
pub const DEFAULT_FILL_HALO: u32 = 64;

/// The largest halo of the nodata filling, texels.
pub const MAX_FILL_HALO: u32 = 1024;

/// The default budget of the decoded-chunk cache, bytes.
pub const DEFAULT_CACHE_BYTES: usize = 256 << 20;

/// How to read a mosaic. [`MosaicOptions::default`] gives the documented defaults.
/// Of [`crate::ImportOptions`], the ground and the ortho apply; a mosaic is never
/// reduced (a tileset's levels do that) and writes nothing (so has no `force`).
#[derive(Clone, Debug, PartialEq)]
pub struct MosaicOptions {
    /// Where height 0 lies. Default [`Ground::Auto`].
    pub ground: Ground,
    /// Colour laid over the elevations instead of the hillshade: none (the default),
    /// one image (a PNG or JPEG, or a TIFF, stretched over the mosaic unless it is a
    /// georeferenced GeoTIFF), or georeferenced RGB(A) or grey GeoTIFFs laid out as a
    /// mosaic of their own; a folder stands for its `*.tif` and `*.tiff` files.
    pub ortho: Vec<PathBuf>,
    /// How far from a known texel holes are filled from their rim, texels
    /// (0..=[`MAX_FILL_HALO`], default [`DEFAULT_FILL_HALO`]); farther, they lie at
    /// the ground. Each block reads this many texels around itself.
    pub fill_halo: u32,
    /// The most bytes of decoded strips and tiles kept for later blocks. Default
    /// [`DEFAULT_CACHE_BYTES`].
    pub cache_bytes: usize,
}

impl Default for MosaicOptions {
    fn default() -> Self {
        MosaicOptions {
            ground: Ground::Auto,
            ortho: Vec::new(),
            fill_halo: DEFAULT_FILL_HALO,
            cache_bytes: DEFAULT_CACHE_BYTES,
        }
    }
}

impl MosaicOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<()> {
        if self.fill_halo > MAX_FILL_HALO {
            return Err(Error::from(ImportError::InvalidOption {
                name: "fill halo",
                value: self.fill_halo.to_string(),
                reason: format!("must be between 0 and {MAX_FILL_HALO} texels"),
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

impl Texel for f32 {
    /// What makes a sample an elevation, and metres per sample unit.
    type Format = (ElevationFormat, f64);
    const NONE: Self = f32::NAN;

    fn is_data(&self) -> bool {
        !self.is_nan()
    }

    fn decode((format, unit): &(ElevationFormat, f64), chunk: &Chunk) -> Vec<Self> {
        format.values(chunk, *unit).0
    }
}

/// Many GeoTIFF elevation files read as one region (see the module docs).
pub struct Mosaic {
    info: RegionInfo,
    report: MosaicReport,
    elevation: Layer<f32>,
    ground_m: f64,
    shader: Shader,
    halo: u32,
    ortho: Option<Ortho>,
    facade: [u8; 4],
}

impl Mosaic {
    /// Opens every file of `paths` (a folder stands for every `*.tif` and `*.tiff` in
    /// it, sorted by name), reads their headers and georeference, lays them out on one
    /// grid and reads every sample once for the region-wide ground level and height
    /// scale (reporting [`crate::Stage::ReadRaster`] progress in strips or tiles),
    /// without holding the whole area. The ortho files are checked too. Fails with an
    /// [`Error`] naming the file on anything it cannot use.
    pub fn open(paths: &[PathBuf], options: &MosaicOptions, progress: &mut dyn FnMut(Progress)) -> Result<Mosaic> {
        options.validate()?;
        let start = Instant::now();
        let files = expand_paths(paths)?;
        if files.is_empty() {
            return Err(Error::from(ImportError::InvalidOption {
                name: "mosaic files",
                value: "none".into(),
                reason: "give at least one GeoTIFF or folder of GeoTIFFs".into(),
            }));
        }
        // Headers only; the files are closed again (thousands may be listed).
        let mut heads: Vec<(GeoInfo, ElevationFormat, crate::read::ChunkGrid)> = Vec::with_capacity(files.len());
        for path in &files {
            let (mut decoder, geo) = open(path)?;
            let format = ElevationFormat::of(&mut decoder, &geo, path)?;
            let grid = crate::read::ChunkGrid::of(&mut decoder, path)?;
            heads.push((geo, format, grid));
        }
        let headers: Vec<Header<'_>> = files
            .iter()
            .zip(&heads)
            .map(|(path, (geo, _, grid))| Header { path, geo, size: [grid.width, grid.height] })
            .collect();
        let layout = lay_out(&headers, "elevation files", MAX_MOSAIC_SIDE, MAX_GAP_RATIO)?;
        let first = &files[0];
        let first_geo = &heads[0].0;
        let [w, h] = layout.size;

        let mut warnings: Vec<String> = Vec::new();
        for (path, (_, format, _)) in files.iter().zip(&heads) {
            warnings.extend(format.warnings.iter().map(|x| format!("{}: {x}", path.display())));
        }
        let ortho = if options.ortho.is_empty() {
            None
        } else {
            let elevations = Elevations { transform: layout.transform, size: layout.size, geo: first_geo, path: first };
            Some(Ortho::open(&options.ortho, &elevations, options.cache_bytes, &mut warnings)?)
        };

        let sources: Vec<Source<f32>> = files
            .iter()
            .zip(&heads)
            .zip(&layout.rects)
            .map(|((path, (geo, format, grid)), rect)| Source {
                path: path.clone(),
                grid: *grid,
                rect: *rect,
                format: (format.clone(), geo.vertical_unit.metres),
                memory: None,
            })
            .collect();
        let elevation = Layer::new(sources, options.cache_bytes);
        let survey = levels::survey(&elevation, progress)?;
        let hist = &survey.histogram;
        if hist.count == 0 {
            let samples: u64 = survey.per_file.iter().map(|(v, n)| v + n).sum();
            if files.len() == 1 {
                let nodata = first_geo.nodata.map(|v| format!(", the nodata value is {v}")).unwrap_or_default();
                return Err(Error::NoData { path: first.clone(), texels: samples, nodata });
            }
            return Err(Error::Mosaic {
                path: first.clone(),
                reason: format!(
                    "none of the {} files holds an elevation: all {samples} samples are nodata",
                    files.len()
                ),
            });
        }
        for (path, &(valid, _)) in files.iter().zip(&survey.per_file) {
            if valid == 0 {
                warnings.push(format!("{} holds no elevation: all its samples are nodata", path.display()));
            }
        }

        // Height 0 and the scale above it.
        let (ground_m, percentile) = match options.ground {
            Ground::Auto => (hist.percentile(GROUND_PERCENTILE).expect("elevations"), Some(GROUND_PERCENTILE)),
            Ground::Metres(m) => (m, None),
        };
        let (lo, hi) = (hist.range.0 as f64, hist.range.1 as f64);
        let range = hi - ground_m;
        let mut height_scale_m = if range > 1e-6 { range } else { 1.0 };

        // Where the region lies, in metres.
        let union_geo = GeoInfo { transform: layout.transform, ..first_geo.clone() };
        let placement = place(&union_geo, w, h, first)?;
        warnings.extend(placement.warnings.iter().cloned());
        let texel_m = placement.texel_m;
        let extent = [texel_m[0] * w as f64, texel_m[1] * h as f64];
        let half = Vec2::new(extent[0] as f32, extent[1] as f32) * 0.5;
        let base = BaseQuad::new(-half, half).map_err(|e| Error::Mosaic {
            path: first.clone(),
            reason: format!(
                "the mosaic's extent of {:.1} x {:.1} m cannot be a scene's base: {e}",
                extent[0], extent[1]
            ),
        })?;
        let least = MIN_RELATIVE_HEIGHT_SCALE as f64 * base.size().max_element() as f64 * 1.001;
        if height_scale_m < least {
            warnings.push(format!(
                "the elevations span {range:.3} m above the ground; the height scale is raised to {least:.3} m, the \
                 least a region of this size may have"
            ));
            height_scale_m = least;
        }
        check_height_scale(&base, height_scale_m as f32).map_err(|e| Error::Mosaic {
            path: first.clone(),
            reason: format!("its elevations give a height scale the core refuses: {e}"),
        })?;

        let name = match paths {
            [one] => one.file_stem().map(|s| s.to_string_lossy().into_owned()).filter(|s| !s.is_empty()),
            _ => None,
        }
        .unwrap_or_else(|| "mosaic".into());
        let mut copyright: Vec<String> = heads.iter().filter_map(|(g, _, _)| g.copyright.clone()).collect();
        if let Some(o) = &ortho {
            copyright.extend(o.copyright.iter().cloned());
        }
        let mut unique: Vec<String> = Vec::new();
        for c in copyright {
            if !unique.contains(&c) {
                unique.push(c);
            }
        }
        // File names, never paths: the metadata of a tileset must not depend on where
        // the files lie (the shards of a cluster build see them at other paths).
        let file_name =
            |p: &Path| p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned());
        let mut sources: Vec<String> = files.iter().map(|p| file_name(p)).collect();
        if let Some(o) = &ortho {
            sources.extend(o.files.iter().map(|p| format!("ortho {}", file_name(p))));
        }
        let colour_ratio = ortho.as_ref().map_or(1, |o| o.ratio);
        let info = RegionInfo {
            name,
            width: w,
            height: h,
            colour_ratio,
            base,
            height_scale: height_scale_m as f32,
            has_facade: true,
            attribution: (!unique.is_empty()).then(|| unique.join("; ")),
            geo: placement.geo,
            crs: None, // set below, from the report
            sources,
        };

        let mut units: Vec<String> = Vec::new();
        for (geo, _, _) in &heads {
            let u = if geo.vertical_unit_given {
                format!("{}s (from the GeoKeys)", geo.vertical_unit.name)
            } else {
                "metres (assumed: no vertical unit in the GeoKeys)".to_string()
            };
            if !units.contains(&u) {
                units.push(u);
            }
        }
        let report = MosaicReport {
            files: files
                .iter()
                .zip(&heads)
                .zip(&layout.rects)
                .zip(&survey.per_file)
                .map(|(((path, (_, format, grid)), rect), &(valid, holes))| MosaicFile {
                    path: path.clone(),
                    size: [grid.width, grid.height],
                    offset: [rect.x0 as u32, rect.y0 as u32],
                    layout: format.layout.clone(),
                    valid_samples: valid,
                    nodata_samples: holes,
                })
                .collect(),
            crs: first_geo.crs_description(),
            georeference: placement.description.clone(),
            texel_model: layout.transform.map_or([1.0, 1.0], |t| [t.a, -t.e]),
            texel_m,
            size: [w, h],
            extent_m: extent,
            corner_model: layout.transform.map(|t| [t.c, t.f]),
            vertical_units: units.join(", "),
            elevation_texels: hist.count,
            empty_texels: w as u64 * h as u64 - hist.count,
            elevation_range_m: [lo, hi],
            ground_m,
            ground_rule: match percentile {
                Some(p) => format!("auto: the {p} % percentile of the elevations"),
                None => "given".into(),
            },
            height_scale_m,
            step_m: height_scale_m / 65535.0,
            below_ground: hist.below(ground_m),
            fill_halo: options.fill_halo,
            ortho: ortho.as_ref().map(|o| o.files.clone()).unwrap_or_default(),
            colour_ratio,
            warnings,
            read_time: start.elapsed(),
        };
        let mut info = info;
        info.crs = layout.transform.map(|t| protrude::region::Crs {
            name: report.crs.clone(),
            origin: [t.c + t.a * w as f64 / 2.0, t.f + t.e * h as f64 / 2.0],
            units_per_world: [t.a / texel_m[0], -t.e / texel_m[1]],
        });
        if info.geo.is_none() {
            info.geo = info.crs.as_ref().and_then(|c| crate::georef::grid_origin(first_geo.crs, c.origin));
        }
        let facade = FacadeTexel::new(FACADE_STYLE, STOREY_M, 0).expect("a valid style and storey").encode();
        Ok(Mosaic {
            info,
            report,
            elevation,
            ground_m,
            shader: Shader::new(height_scale_m, texel_m),
            halo: options.fill_halo,
            ortho,
            facade,
        })
    }

    /// What was read: the files, the CRS, the texel size, the extent, the nodata and
    /// the ground level.
    pub fn report(&self) -> &MosaicReport {
        &self.report
    }

    /// The elevation files, in order.
    pub fn files(&self) -> impl Iterator<Item = &Path> {
        self.elevation.sources.iter().map(|s| s.path.as_path())
    }
}

impl Region for Mosaic {
    fn info(&self) -> &RegionInfo {
        &self.info
    }

    fn block(&self, rect: BlockRect) -> protrude::Result<RegionBlock> {
        let (w, h) = (self.info.width, self.info.height);
        if !rect.fits(w, h) {
            return Err(protrude::Error::invalid(
                "block",
                format!("{rect:?}"),
                format!("must lie inside the {w}x{h} region"),
            ));
        }
        // The block, its fill halo and one texel more for the hillshade's slopes.
        let inner = Rect::at(rect.x as i64, rect.y as i64, rect.width as i64, rect.height as i64);
        let region = Rect::at(0, 0, w as i64, h as i64);
        let win = inner.grow(self.halo as i64 + 1).intersect(&region).expect("the block lies inside");
        let (ww, wh) = (win.width() as usize, win.height() as usize);
        let mut metres = vec![f32::NAN; ww * wh];
        self.elevation.window(&win, |_| true, &mut metres).map_err(block_error)?;
        fill_holes_within(&mut metres, ww as u32, wh as u32, self.halo, &mut no_progress);
        let scale = self.report.height_scale_m;
        let values: Vec<f32> = metres
            .iter()
            .map(|&m| if m.is_nan() { 0.0 } else { ((m as f64 - self.ground_m) / scale).clamp(0.0, 1.0) as f32 })
            .collect();
        let at = |i: usize, j: usize| values[(j - win.y0 as usize) * ww + (i - win.x0 as usize)];
        let mut heights = Vec::with_capacity(rect.texels());
        let mut shade = Vec::with_capacity(rect.texels());
        for j in rect.y as usize..(rect.y + rect.height) as usize {
            for i in rect.x as usize..(rect.x + rect.width) as usize {
                heights.push(quantise_height(at(i, j)));
                shade.push(self.shader.texel(i, j, w as usize, h as usize, at));
            }
        }
        let colour = match &self.ortho {
            Some(o) => o.colour(rect, &shade).map_err(block_error)?,
            None => shade,
        };
        Ok(RegionBlock { rect, heights, colour, facade: Some(vec![self.facade; rect.texels()]) })
    }
}
