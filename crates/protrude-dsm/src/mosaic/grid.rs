//! Laying files out on one grid: each file's texel size, CRS and corner checked against
//! the first file's, its place on the grid found, and the union of their extents
//! bounded (see [`super`]'s rules).

use crate::error::{Error, Result};
use crate::georef::{Affine, GeoInfo};
use std::path::{Path, PathBuf};

/// How far a file's corner may lie from the grid of the first file, texels.
pub const GRID_TOLERANCE: f64 = 0.01;

/// How much two files' texel sizes may differ, relative to the first file's: printed
/// values of the same size differ in their last digits only.
pub const TEXEL_TOLERANCE: f64 = 1e-7;

/// A rectangle of whole texels, `x0..x1` by `y0..y1` (x east, y south).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Rect {
    /// First column.
    pub x0: i64,
    /// First row.
    pub y0: i64,
    /// One past the last column.
    pub x1: i64,
    /// One past the last row.
    pub y1: i64,
}

impl Rect {
    /// The rectangle of `width x height` texels from `(x, y)`.
    pub fn at(x: i64, y: i64, width: i64, height: i64) -> Self {
        Rect { x0: x, y0: y, x1: x + width, y1: y + height }
    }

    /// Columns.
    pub fn width(&self) -> i64 {
        self.x1 - self.x0
    }

    /// Rows.
    pub fn height(&self) -> i64 {
        self.y1 - self.y0
    }

    /// Texels.
    pub fn area(&self) -> u64 {
        (self.width().max(0) as u64) * (self.height().max(0) as u64)
    }

    /// The texels both hold, if any.
    pub fn intersect(&self, other: &Rect) -> Option<Rect> {
        let r = Rect {
            x0: self.x0.max(other.x0),
            y0: self.y0.max(other.y0),
            x1: self.x1.min(other.x1),
            y1: self.y1.min(other.y1),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: &Rect) -> Rect {
        Rect {
            x0: self.x0.min(other.x0),
            y0: self.y0.min(other.y0),
            x1: self.x1.max(other.x1),
            y1: self.y1.max(other.y1),
        }
    }

    /// The rectangle grown by `by` texels on every side.
    pub fn grow(&self, by: i64) -> Rect {
        Rect { x0: self.x0 - by, y0: self.y0 - by, x1: self.x1 + by, y1: self.y1 + by }
    }
}

/// A file to lay out: its path, GeoTIFF tags and raster size.
pub(crate) struct Header<'a> {
    /// The file.
    pub path: &'a Path,
    /// Its GeoTIFF tags.
    pub geo: &'a GeoInfo,
    /// Its raster, texels.
    pub size: [u32; 2],
}

/// The files laid out on one grid.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    /// Model coordinates of the union's texel corners (`None`: a single file without a
    /// georeference, laid at the origin).
    pub transform: Option<Affine>,
    /// The union's size, texels.
    pub size: [u32; 2],
    /// Each file's rectangle in the union's texels (row 0 at its north edge).
    pub rects: Vec<Rect>,
}

fn name(path: &Path) -> String {
    path.display().to_string()
}

/// Lays `files` out on the grid of the first (see the module docs). `what` names them
/// in messages ("elevation files", "ortho images"); `max_side` bounds the union and
/// `max_gap` the ratio of its area to the files' total.
pub(crate) fn lay_out(files: &[Header<'_>], what: &str, max_side: u32, max_gap: f64) -> Result<Layout> {
    let first = files.first().expect("at least one file");
    let fail = |path: &Path, reason: String| Error::Mosaic { path: path.to_owned(), reason };
    let Some(t0) = first.geo.transform else {
        if files.len() > 1 {
            return Err(no_georeference(first.path, what));
        }
        let [w, h] = first.size;
        return Ok(Layout { transform: None, size: [w, h], rects: vec![Rect::at(0, 0, w as i64, h as i64)] });
    };
    let mut offsets = Vec::with_capacity(files.len());
    for file in files {
        let Some(t) = file.geo.transform else { return Err(no_georeference(file.path, what)) };
        if t.b != 0.0 || t.d != 0.0 {
            return Err(fail(
                file.path,
                format!(
                    "its grid is rotated or sheared (x per row {}, y per column {}); {what} of a mosaic must be \
                     north-up",
                    t.b, t.d
                ),
            ));
        }
        if !(t.a > 0.0 && t.e < 0.0) {
            return Err(fail(
                file.path,
                format!(
                    "its grid is not north-up (x per column {}, y per row {}): {what} of a mosaic need columns \
                     running east and rows running south",
                    t.a, t.e
                ),
            ));
        }
        if file.geo.crs != first.geo.crs {
            return Err(fail(
                file.path,
                format!(
                    "its CRS is {}, but the first file's ({}) is {}; {what} of a mosaic must share one CRS",
                    file.geo.crs_description(),
                    name(first.path),
                    first.geo.crs_description()
                ),
            ));
        }
        let differs = |x: f64, x0: f64| (x - x0).abs() > TEXEL_TOLERANCE * x0.abs();
        if differs(t.a, t0.a) || differs(t.e, t0.e) {
            return Err(fail(
                file.path,
                format!(
                    "its texels are {} x {} model units, but the first file's ({}) are {} x {}; {what} of a mosaic \
                     must have one texel size",
                    t.a,
                    -t.e,
                    name(first.path),
                    t0.a,
                    -t0.e
                ),
            ));
        }
        let (ox, oy) = ((t.c - t0.c) / t0.a, (t.f - t0.f) / t0.e);
        let limit = 2f64.powi(40);
        let off = |o: f64| if o.is_finite() && o.abs() < limit { (o - o.round()).abs() } else { f64::INFINITY };
        if off(ox) > GRID_TOLERANCE || off(oy) > GRID_TOLERANCE {
            return Err(fail(
                file.path,
                format!(
                    "its corner ({}, {}) lies {:.3} x {:.3} texels from the grid of the first file ({}, corner \
                     ({}, {})); {what} of a mosaic must lie on one grid, their corners a whole number of texels apart",
                    t.c,
                    t.f,
                    ox - ox.round(),
                    oy - oy.round(),
                    name(first.path),
                    t0.c,
                    t0.f
                ),
            ));
        }
        offsets.push((ox.round() as i64, oy.round() as i64));
    }
    let rects: Vec<Rect> =
        files.iter().zip(&offsets).map(|(f, &(x, y))| Rect::at(x, y, f.size[0] as i64, f.size[1] as i64)).collect();
    let union = rects.iter().skip(1).fold(rects[0], |u, r| u.union(r));
    let covered: f64 = rects.iter().map(|r| r.area() as f64).sum();
    let (uw, uh) = (union.width(), union.height());
    if uw > max_side as i64 || uh > max_side as i64 {
        return Err(fail(
            farthest(files, &rects),
            format!(
                "the {} {what} span {uw} x {uh} texels, more than the {max_side} a side a mosaic may have; this \
                 file lies farthest from the others",
                files.len()
            ),
        ));
    }
    if union.area() as f64 > max_gap * covered {
        return Err(fail(
            farthest(files, &rects),
            format!(
                "the {} {what} span {uw} x {uh} texels, more than {max_gap} times the {covered} texels they hold: \
                 the mosaic would be mostly gaps; this file lies farthest from the others",
                files.len()
            ),
        ));
    }
    // The union's corner taken from the files that lie on its edges, so that the same
    // samples cut differently give the same numbers.
    let west = files[rects.iter().position(|r| r.x0 == union.x0).expect("a file on the west edge")].geo;
    let north = files[rects.iter().position(|r| r.y0 == union.y0).expect("a file on the north edge")].geo;
    let (c, f) = (west.transform.expect("checked").c, north.transform.expect("checked").f);
    let transform = Affine { c, f, ..t0 };
    let rects = rects.iter().map(|r| Rect::at(r.x0 - union.x0, r.y0 - union.y0, r.width(), r.height())).collect();
    Ok(Layout { transform: Some(transform), size: [uw as u32, uh as u32], rects })
}

fn no_georeference(path: &Path, what: &str) -> Error {
    Error::Mosaic {
        path: path.to_owned(),
        reason: format!(
            "it has no georeference (neither ModelPixelScale + ModelTiepoint nor ModelTransformation); {what} of a \
             mosaic of several files must say where they lie"
        ),
    }
}

/// The file whose leaving out shrinks the union the most.
fn farthest<'a>(files: &[Header<'a>], rects: &[Rect]) -> &'a Path {
    if files.len() < 2 {
        return files[0].path;
    }
    // The two most extreme files on each side: leaving one out gives the second.
    let extremes = |key: &dyn Fn(&Rect) -> i64| {
        let mut order: Vec<usize> = (0..rects.len()).collect();
        order.sort_by_key(|&k| key(&rects[k]));
        (order[0], key(&rects[order[0]]), key(&rects[order[1]]))
    };
    let sides = [extremes(&|r| r.x0), extremes(&|r| r.y0), extremes(&|r| -r.x1), extremes(&|r| -r.y1)];
    let area_without = |k: usize| {
        let v: Vec<i64> = sides.iter().map(|&(at, best, second)| if at == k { second } else { best }).collect();
        ((-v[2] - v[0]) as f64) * ((-v[3] - v[1]) as f64)
    };
    let best = (0..files.len()).min_by(|&a, &b| area_without(a).total_cmp(&area_without(b))).expect("files");
    files[best].path
}

/// The files a list of paths names: a folder stands for every `*.tif` and `*.tiff` in
/// it (not its subfolders), sorted by name; a file stands for itself, whatever its
/// name. A folder without one is an error naming it.
pub fn expand_paths(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for path in paths {
        if !path.is_dir() {
            files.push(path.clone());
            continue;
        }
        let read_err = |error| Error::from(protrude::import::Error::Io { path: path.clone(), error });
        let mut found = Vec::new();
        for entry in std::fs::read_dir(path).map_err(read_err)? {
            let p = entry.map_err(read_err)?.path();
            let tiff = p
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .is_some_and(|e| e == "tif" || e == "tiff");
            if tiff && p.is_file() {
                found.push(p);
            }
        }
        if found.is_empty() {
            return Err(Error::Mosaic {
                path: path.clone(),
                reason: "the folder holds no GeoTIFF (*.tif or *.tiff)".into(),
            });
        }
        found.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
        files.extend(found);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::georef::{Crs, Unit};

    fn geo(c: f64, f: f64, a: f64) -> GeoInfo {
        GeoInfo {
            transform: Some(Affine { a, b: 0.0, c, d: 0.0, e: -a, f }),
            crs: Crs::Projected { epsg: Some(25832), unit: Unit::METRE },
            vertical_unit: Unit::METRE,
            vertical_unit_given: false,
            nodata: None,
            citation: None,
            copyright: None,
            warnings: Vec::new(),
        }
    }

    #[test]
    fn files_are_placed_on_the_first_files_grid_and_the_union_starts_at_zero() {
        let (g0, g1) = (geo(100.0, 200.0, 0.5), geo(90.0, 205.0, 0.5));
        let (p0, p1) = (Path::new("a.tif"), Path::new("b.tif"));
        let files = [Header { path: p0, geo: &g0, size: [40, 30] }, Header { path: p1, geo: &g1, size: [10, 10] }];
        let layout = lay_out(&files, "files", 1000, 16.0).unwrap();
        assert_eq!(layout.size, [60, 40]);
        assert_eq!(layout.rects, vec![Rect::at(20, 10, 40, 30), Rect::at(0, 0, 10, 10)]);
        let t = layout.transform.unwrap();
        assert_eq!((t.c, t.f), (90.0, 205.0));
        // Off the grid by a third of a texel.
        let g2 = geo(100.0 + 0.5 / 3.0, 200.0, 0.5);
        let files = [Header { path: p0, geo: &g0, size: [4, 4] }, Header { path: p1, geo: &g2, size: [4, 4] }];
        let e = lay_out(&files, "files", 1000, 16.0).unwrap_err().to_string();
        assert!(e.starts_with("b.tif") && e.contains("one grid"), "{e}");
        // Far away: the far file is named.
        let g3 = geo(100.0 + 0.5 * 900.0, 200.0, 0.5);
        let files = [
            Header { path: p0, geo: &g0, size: [4, 4] },
            Header { path: p0, geo: &g0, size: [4, 4] },
            Header { path: p1, geo: &g3, size: [4, 4] },
        ];
        let e = lay_out(&files, "files", 1000, 16.0).unwrap_err().to_string();
        assert!(e.starts_with("b.tif") && e.contains("gaps"), "{e}");
    }
}
