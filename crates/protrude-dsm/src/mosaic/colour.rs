//! The colour of a mosaic laid from ortho images, a block at a time.
//!
//! One image that is not a georeferenced GeoTIFF (a PNG, a JPEG, a TIFF without
//! georeference) is stretched over the elevation mosaic's extent, as `import-dsm` does.
//! Otherwise every ortho file is a georeferenced RGB(A) or grey GeoTIFF in the
//! elevations' CRS; they lie on one grid of their own (as the elevation files do, see
//! [`super::grid`]), later files winning where they overlap, and each must overlap the
//! elevation mosaic.
//!
//! The colour grid has [`super::Mosaic`]'s `colour_ratio` texels per elevation texel
//! along each axis: 1, unless the ortho is finer, then its texels per elevation texel
//! rounded, at most [`MAX_COLOUR_RATIO`]. Each colour texel is resampled from the ortho
//! pixels around its centre, along each axis: linear between the two nearest pixel
//! centres where the ortho is as coarse as the colour grid or coarser, the mean of the
//! pixels it covers (weighted by how much of each it covers) where the ortho is finer.
//! Pixels without data (outside every ortho file, or fully transparent) take no part;
//! a colour texel none reaches takes the hillshade of its elevation texel.

use super::grid::{lay_out, Header, Rect};
use super::layer::{Layer, Source, Texel};
use super::MAX_GAP_RATIO;
use crate::error::{Error, Result};
use crate::georef::{Affine, GeoInfo};
use crate::read::{open, Chunk, ChunkGrid};
use protrude::region::BlockRect;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tiff::decoder::DecodingResult;

/// The most colour texels per elevation texel, along each axis.
pub const MAX_COLOUR_RATIO: u32 = 4;

/// The largest side of an ortho mosaic, pixels.
pub const MAX_ORTHO_SIDE: u32 = 1 << 24;

/// The most ortho pixels read at once for one band of a block's colour rows.
const BAND_PIXELS: i64 = 1 << 24;

impl Texel for [u8; 4] {
    /// Channels per pixel: 1 (grey), 3 (RGB) or 4 (RGBA).
    type Format = usize;
    const NONE: Self = [0; 4];

    fn is_data(&self) -> bool {
        self[3] != 0
    }

    fn decode(channels: &usize, chunk: &Chunk) -> Vec<Self> {
        let channels = *channels;
        let byte = |k: usize| -> u8 {
            match &chunk.data {
                DecodingResult::U8(v) => v.get(k).copied().unwrap_or(0),
                DecodingResult::U16(v) => v.get(k).map(|s| (s >> 8) as u8).unwrap_or(0),
                _ => 0,
            }
        };
        let mut out = Vec::with_capacity(chunk.width as usize * chunk.height as usize);
        for cj in 0..chunk.height as usize {
            for ci in 0..chunk.width as usize {
                let k = (cj * chunk.stride as usize + ci) * chunk.samples;
                out.push(match channels {
                    1 => [byte(k), byte(k), byte(k), 255],
                    3 => [byte(k), byte(k + 1), byte(k + 2), 255],
                    _ => [byte(k), byte(k + 1), byte(k + 2), byte(k + 3)],
                });
            }
        }
        out
    }
}

/// Where the elevation mosaic lies, for laying the ortho over it.
pub(crate) struct Elevations<'a> {
    /// Its texel corners in model coordinates (`None`: no georeference).
    pub transform: Option<Affine>,
    /// Its size, texels.
    pub size: [u32; 2],
    /// Its first file's tags (the CRS every file shares).
    pub geo: &'a GeoInfo,
    /// Its first file.
    pub path: &'a Path,
}

/// The ortho layer and how it maps onto the elevation grid.
pub(crate) struct Ortho {
    layer: Layer<[u8; 4]>,
    /// Colour texels per elevation texel along each axis.
    pub ratio: u32,
    /// Ortho pixels per elevation texel, x and y.
    scale: [f64; 2],
    /// The ortho pixel coordinates of the elevation mosaic's north-west corner.
    offset: [f64; 2],
    /// The files, in order.
    pub files: Vec<PathBuf>,
    /// Their `Copyright` tags.
    pub copyright: Vec<String>,
}

fn ortho_err(path: &Path, e: Error) -> Error {
    match e {
        Error::Ortho { .. } => e,
        Error::Mosaic { path, reason } => Error::Ortho { path, reason },
        other => Error::Ortho { path: path.to_owned(), reason: other.to_string() },
    }
}

/// An ortho TIFF's header: its tags, chunks and channels.
fn header(path: &Path) -> Result<(GeoInfo, ChunkGrid, usize)> {
    let (mut decoder, geo) = open(path)?;
    let channels = crate::ortho::colour_channels(&mut decoder, path)?;
    let grid = ChunkGrid::of(&mut decoder, path)?;
    let side = crate::limits::MAX_SOURCE_SIDE;
    if grid.width > side || grid.height > side {
        return Err(Error::Ortho {
            path: path.to_owned(),
            reason: format!("it is {}x{}; at most {side} pixels a side are read", grid.width, grid.height),
        });
    }
    Ok((geo, grid, channels))
}

fn is_tiff(path: &Path) -> bool {
    path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).is_some_and(|e| e == "tif" || e == "tiff")
}

impl Ortho {
    /// Opens the ortho files (folders expanded) and lays them over `elevations`; says
    /// in `warnings` what was assumed.
    pub fn open(
        paths: &[PathBuf],
        elevations: &Elevations<'_>,
        cache_bytes: usize,
        warnings: &mut Vec<String>,
    ) -> Result<Ortho> {
        let files = super::grid::expand_paths(paths).map_err(|e| match e {
            Error::Mosaic { path, reason } => Error::Ortho { path, reason },
            other => other,
        })?;
        let [w, h] = elevations.size;
        let first = &files[0];
        // One image without a georeference is stretched over the elevations.
        if files.len() == 1 && !is_tiff(first) {
            let t = protrude::scene::file::load_texture(first)
                .map_err(|e| Error::Ortho { path: first.clone(), reason: e.to_string() })?;
            let (iw, ih) = (t.width(), t.height());
            let grid = ChunkGrid::whole(iw, ih);
            let source = Source {
                path: first.clone(),
                grid,
                rect: Rect::at(0, 0, iw as i64, ih as i64),
                format: 4,
                memory: Some(Arc::new(t.texels().to_vec())),
            };
            return Ok(Ortho::stretched(source, [w, h], cache_bytes, Vec::new()));
        }
        let mut heads = Vec::with_capacity(files.len());
        for path in &files {
            if !is_tiff(path) {
                return Err(Error::Ortho {
                    path: path.clone(),
                    reason: "an ortho of several files must be GeoTIFFs (*.tif, *.tiff); only a single image may \
                             be a PNG or JPEG"
                        .into(),
                });
            }
            heads.push(header(path).map_err(|e| ortho_err(path, e))?);
        }
        let copyright: Vec<String> = heads.iter().filter_map(|(g, _, _)| g.copyright.clone()).collect();
        if files.len() == 1 && (heads[0].0.transform.is_none() || elevations.transform.is_none()) {
            let (geo, grid, channels) = &heads[0];
            if geo.transform.is_some() {
                warnings.push(format!(
                    "the ortho {} is georeferenced but the elevations are not; it is stretched over them",
                    first.display()
                ));
            }
            let rect = Rect::at(0, 0, grid.width as i64, grid.height as i64);
            let source = Source { path: first.clone(), grid: *grid, rect, format: *channels, memory: None };
            return Ok(Ortho::stretched(source, [w, h], cache_bytes, copyright));
        }
        let Some(te) = elevations.transform else {
            return Err(Error::Ortho {
                path: first.clone(),
                reason: format!(
                    "the elevations ({}) have no georeference, so an ortho of several files cannot be placed",
                    elevations.path.display()
                ),
            });
        };
        for (path, (geo, _, _)) in files.iter().zip(&heads) {
            if geo.transform.is_some() && geo.crs != elevations.geo.crs {
                return Err(Error::Ortho {
                    path: path.clone(),
                    reason: format!(
                        "its CRS is {}, but the elevations' ({}) is {}; the ortho must be in the elevations' CRS",
                        geo.crs_description(),
                        elevations.path.display(),
                        elevations.geo.crs_description()
                    ),
                });
            }
        }
        let headers: Vec<Header<'_>> = files
            .iter()
            .zip(&heads)
            .map(|(path, (geo, grid, _))| Header { path, geo, size: [grid.width, grid.height] })
            .collect();
        let layout = lay_out(&headers, "ortho images", MAX_ORTHO_SIDE, MAX_GAP_RATIO).map_err(|e| match e {
            Error::Mosaic { path, reason } => Error::Ortho { path, reason },
            other => other,
        })?;
        let to = layout.transform.expect("georeferenced files");
        let scale = [te.a / to.a, te.e / to.e];
        let offset = [(te.c - to.c) / to.a, (te.f - to.f) / to.e];
        // Each file must overlap the elevations (in ortho pixels).
        let covers = [offset[0], offset[1], offset[0] + scale[0] * w as f64, offset[1] + scale[1] * h as f64];
        for (path, r) in files.iter().zip(&layout.rects) {
            let overlaps = (r.x0 as f64) < covers[2]
                && (r.x1 as f64) > covers[0]
                && (r.y0 as f64) < covers[3]
                && (r.y1 as f64) > covers[1];
            if !overlaps {
                let model = |i: f64, j: f64| to.apply(i, j);
                let (a, b) = (model(r.x0 as f64, r.y0 as f64), model(r.x1 as f64, r.y1 as f64));
                let (c, d) = (te.apply(0.0, 0.0), te.apply(w as f64, h as f64));
                return Err(Error::Ortho {
                    path: path.clone(),
                    reason: format!(
                        "it does not overlap the elevation mosaic: it covers x {:.2} .. {:.2}, y {:.2} .. {:.2}, the \
                         elevations x {:.2} .. {:.2}, y {:.2} .. {:.2} (model units)",
                        a.0, b.0, b.1, a.1, c.0, d.0, d.1, c.1
                    ),
                });
            }
        }
        let sources = files
            .iter()
            .zip(&heads)
            .zip(&layout.rects)
            .map(|((path, (_, grid, channels)), rect)| Source {
                path: path.clone(),
                grid: *grid,
                rect: *rect,
                format: *channels,
                memory: None,
            })
            .collect();
        let layer = Layer::new(sources, cache_bytes);
        Ok(Ortho { layer, ratio: ratio(scale), scale, offset, files, copyright })
    }

    /// One image stretched over the `size` elevation texels.
    fn stretched(source: Source<[u8; 4]>, size: [u32; 2], cache_bytes: usize, copyright: Vec<String>) -> Ortho {
        let scale = [source.rect.width() as f64 / size[0] as f64, source.rect.height() as f64 / size[1] as f64];
        let files = vec![source.path.clone()];
        let layer = Layer::new(vec![source], cache_bytes);
        Ortho { layer, ratio: ratio(scale), scale, offset: [0.0, 0.0], files, copyright }
    }

    /// The colour of the elevation texels `rect` (see the module docs), `fallback` the
    /// hillshade of its texels (row-major, `rect`-sized).
    pub fn colour(&self, rect: BlockRect, fallback: &[[u8; 4]]) -> Result<Vec<[u8; 4]>> {
        let r = self.ratio as u64;
        let (cw, ch) = (rect.width as u64 * r, rect.height as u64 * r);
        let axis = |k: usize, g0: u64, n: u64| -> Vec<Vec<(i64, f64)>> {
            let d = self.scale[k] / r as f64;
            (0..n).map(|c| weights(self.offset[k] + self.scale[k] * ((g0 + c) as f64 + 0.5) / r as f64, d)).collect()
        };
        let cols = axis(0, rect.x as u64 * r, cw);
        let rows = axis(1, rect.y as u64 * r, ch);
        let span = |w: &[Vec<(i64, f64)>]| {
            let lo = w.iter().flat_map(|v| v.iter().map(|p| p.0)).min().unwrap_or(0);
            let hi = w.iter().flat_map(|v| v.iter().map(|p| p.0)).max().unwrap_or(0);
            (lo, hi + 1)
        };
        let (x0, x1) = span(&cols);
        let per_row = (self.scale[1] / r as f64).max(1.0).ceil() as i64 + 2;
        let band = (BAND_PIXELS / ((x1 - x0).max(1) * per_row)).max(1) as usize;
        let mut out = Vec::with_capacity((cw * ch) as usize);
        let mut window: Vec<[u8; 4]> = Vec::new();
        for band_rows in rows.chunks(band).enumerate() {
            let (b, band_rows) = band_rows;
            let (y0, y1) = span(band_rows);
            let win = Rect { x0, y0, x1, y1 };
            window.clear();
            window.resize(win.area() as usize, <[u8; 4]>::NONE);
            self.layer.window(&win, |_| true, &mut window)?;
            let stride = win.width() as usize;
            for (j, row_w) in band_rows.iter().enumerate() {
                let cj = (b * band + j) as u64;
                for (ci, col_w) in cols.iter().enumerate() {
                    let (mut acc, mut total) = ([0f64; 4], 0f64);
                    for &(py, wy) in row_w {
                        for &(px, wx) in col_w {
                            let p = window[(py - y0) as usize * stride + (px - x0) as usize];
                            if p.is_data() {
                                let wt = wx * wy;
                                (0..4).for_each(|c| acc[c] += wt * p[c] as f64);
                                total += wt;
                            }
                        }
                    }
                    out.push(if total > 0.0 {
                        acc.map(|a| (a / total).round().clamp(0.0, 255.0) as u8)
                    } else {
                        fallback[(cj / r) as usize * rect.width as usize + ci / r as usize]
                    });
                }
            }
        }
        Ok(out)
    }
}

/// Colour texels per elevation texel for an ortho of `scale` pixels per elevation texel.
fn ratio(scale: [f64; 2]) -> u32 {
    (scale[0].min(scale[1]).round().clamp(1.0, MAX_COLOUR_RATIO as f64)) as u32
}

/// The pixels (index, weight) a colour texel centred at pixel coordinate `u` takes
/// along one axis, its side `d` pixels long (see the module docs).
fn weights(u: f64, d: f64) -> Vec<(i64, f64)> {
    if d <= 1.0 {
        let p = u - 0.5;
        let k = p.floor();
        let t = p - k;
        return vec![(k as i64, 1.0 - t), (k as i64 + 1, t)];
    }
    let (lo, hi) = (u - d / 2.0, u + d / 2.0);
    (lo.floor() as i64..hi.ceil() as i64)
        .filter_map(|k| {
            let w = hi.min(k as f64 + 1.0) - lo.max(k as f64);
            (w > 0.0).then_some((k, w))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_linear_when_coarse_and_cover_the_texel_when_fine() {
        assert_eq!(weights(3.5, 0.5), vec![(3, 1.0), (4, 0.0)]);
        assert_eq!(weights(4.0, 0.25), vec![(3, 0.5), (4, 0.5)]);
        assert_eq!(weights(5.0, 2.0), vec![(4, 1.0), (5, 1.0)]);
        assert_eq!(weights(5.0, 3.0), vec![(3, 0.5), (4, 1.0), (5, 1.0), (6, 0.5)]);
        assert_eq!(ratio([2.0, 2.0]), 2);
        assert_eq!(ratio([0.3, 0.3]), 1);
        assert_eq!(ratio([9.0, 10.0]), 4);
        assert_eq!(ratio([1.4, 3.0]), 1);
    }
}
