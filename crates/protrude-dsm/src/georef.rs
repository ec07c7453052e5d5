//! Georeferencing: what a GeoTIFF's tags say about where its texels lie, and how large
//! they are in metres.
//!
//! The tags read (GeoTIFF 1.1, OGC 19-008r4):
//! - `ModelPixelScale` (33550) with `ModelTiepoint` (33922), or `ModelTransformation`
//!   (34264): the affine map from raster (column, row) to model (x, y);
//! - the `GeoKeyDirectory` (34735) with its double (34736) and ASCII (34737) parameters:
//!   the model type (1024: projected or geographic), the CRS codes (3072 projected,
//!   2048 geographic, 4096 vertical), the projected linear unit (3076, size in 3077) and
//!   the vertical unit (4099; without it, the feet of the vertical CRSs NAVD88 ftUS 6360
//!   and ft 8228);
//! - `GDAL_NODATA` (42113, ASCII), and `Copyright` (33432) as the scene's attribution.
//!
//! A projected CRS in metres is used as it is; one in feet is converted. A geographic CRS
//! (degrees: x longitude, y latitude, e.g. EPSG:4326) is converted to metres about the
//! raster's centre with the local projection both importers use
//! ([`protrude::scene::geo::Projection`]): texels are `Δλ·N(φ0)·cos φ0` by `Δφ·M(φ0)`
//! metres, exact through the centre, off by `cos φ0 / cos φ` east-west away from it.
//! Heights are in the vertical unit's metres (feet converted); metres when the keys say
//! nothing.

use crate::error::{Error, Result};
use protrude::scene::geo::{LatLon, Projection, MAX_GEO_LATITUDE};
use std::io::{Read, Seek};
use std::path::Path;
use tiff::decoder::{ifd::Value, Decoder};
use tiff::tags::Tag;

/// The GDAL tag that holds the nodata value as ASCII.
const GDAL_NODATA: u16 = 42113;

/// Metres in one international foot (EPSG:9002).
pub const FOOT_M: f64 = 0.3048;
/// Metres in one US survey foot (EPSG:9003).
pub const US_SURVEY_FOOT_M: f64 = 1200.0 / 3937.0;

/// A length unit of the GeoKeys, with its size in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Its name, e.g. "metre".
    pub name: &'static str,
    /// Metres per unit.
    pub metres: f64,
}

impl Unit {
    /// The metre.
    pub const METRE: Unit = Unit { name: "metre", metres: 1.0 };

    /// The unit of an EPSG unit code, `size_m` giving the size of a user-defined one
    /// (32767). `None` for codes that are not lengths this importer knows.
    pub fn from_epsg(code: u16, size_m: Option<f64>) -> Option<Unit> {
        Some(match code {
            9001 => Unit::METRE,
            9002 => Unit { name: "foot", metres: FOOT_M },
            9003 => Unit { name: "US survey foot", metres: US_SURVEY_FOOT_M },
            9036 => Unit { name: "kilometre", metres: 1000.0 },
            32767 => Unit { name: "user-defined unit", metres: size_m.filter(|s| s.is_finite() && *s > 0.0)? },
            _ => return None,
        })
    }
}

/// What kind of coordinates the model space has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crs {
    /// Projected: x east, y north in a linear unit.
    Projected {
        /// The EPSG code of the projected CRS (`ProjectedCSTypeGeoKey`), if given.
        epsg: Option<u16>,
        /// The linear unit.
        unit: Unit,
    },
    /// Geographic: x longitude, y latitude, degrees.
    Geographic {
        /// The EPSG code of the geographic CRS (`GeographicTypeGeoKey`), if given.
        epsg: Option<u16>,
    },
    /// The keys do not say.
    Unknown,
}

/// The affine map from raster coordinates (column `i`, row `j`, texel corners at whole
/// numbers) to model coordinates: `x = a·i + b·j + c`, `y = d·i + e·j + f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// x per column.
    pub a: f64,
    /// x per row.
    pub b: f64,
    /// x of the raster's corner.
    pub c: f64,
    /// y per column.
    pub d: f64,
    /// y per row (negative for the usual north-up raster).
    pub e: f64,
    /// y of the raster's corner.
    pub f: f64,
}

impl Affine {
    /// The model coordinates of raster point `(i, j)`.
    pub fn apply(&self, i: f64, j: f64) -> (f64, f64) {
        (self.a * i + self.b * j + self.c, self.d * i + self.e * j + self.f)
    }
}

/// What the GeoTIFF's tags say (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct GeoInfo {
    /// Raster to model coordinates, if the file has a georeference.
    pub transform: Option<Affine>,
    /// The model space.
    pub crs: Crs,
    /// The unit of the samples; [`Unit::METRE`] when the keys say nothing.
    pub vertical_unit: Unit,
    /// Whether the vertical unit came from the keys (else it is assumed).
    pub vertical_unit_given: bool,
    /// The GDAL nodata value.
    pub nodata: Option<f64>,
    /// The `GTCitationGeoKey` or `PCSCitationGeoKey` text (e.g. the CRS's name).
    pub citation: Option<String>,
    /// The TIFF `Copyright` tag.
    pub copyright: Option<String>,
    /// Warnings about keys that were present but unusable.
    pub warnings: Vec<String>,
}

impl GeoInfo {
    /// Reads the tags of the decoder's current image. Malformed GeoTIFF tags are
    /// warnings (and ignored), not errors: the raster may still be imported.
    pub fn read<R: Read + Seek>(decoder: &mut Decoder<R>, path: &Path) -> Result<Self> {
        let mut warnings = Vec::new();
        let tag = |decoder: &mut Decoder<R>, tag: Tag| -> Result<Option<Value>> {
            decoder.find_tag(tag).map_err(|e| Error::from_tiff(path, e))
        };
        let doubles = |v: Option<Value>, name: &str, warnings: &mut Vec<String>| -> Option<Vec<f64>> {
            let v = v?;
            match v.into_f64_vec() {
                Ok(v) if v.iter().all(|x| x.is_finite()) => Some(v),
                _ => {
                    warnings.push(format!("{name} is not a list of finite doubles; ignored"));
                    None
                }
            }
        };
        let scale = doubles(tag(decoder, Tag::ModelPixelScaleTag)?, "ModelPixelScale", &mut warnings);
        let tiepoint = doubles(tag(decoder, Tag::ModelTiepointTag)?, "ModelTiepoint", &mut warnings);
        let matrix = doubles(tag(decoder, Tag::ModelTransformationTag)?, "ModelTransformation", &mut warnings);
        let transform = match (&matrix, &scale, &tiepoint) {
            (Some(m), _, _) if m.len() >= 8 => Some(Affine { a: m[0], b: m[1], c: m[3], d: m[4], e: m[5], f: m[7] }),
            (_, Some(s), Some(t)) if s.len() >= 2 && t.len() >= 6 => {
                if t.len() > 6 {
                    warnings.push(format!(
                        "{} tiepoints found; the first is used with ModelPixelScale (the grid is taken as regular)",
                        t.len() / 6
                    ));
                }
                // Raster point (I, J) is model point (X, Y); rows run south (y decreasing).
                let (i, j, x, y) = (t[0], t[1], t[3], t[4]);
                Some(Affine { a: s[0], b: 0.0, c: x - i * s[0], d: 0.0, e: -s[1], f: y + j * s[1] })
            }
            (None, Some(_), None) | (None, None, Some(_)) => {
                warnings.push("ModelPixelScale and ModelTiepoint must come together; the one found is ignored".into());
                None
            }
            _ => None,
        };

        let keys = match tag(decoder, Tag::GeoKeyDirectoryTag)? {
            Some(v) => match v.into_u16_vec() {
                Ok(k) => k,
                Err(_) => {
                    warnings.push("the GeoKeyDirectory is not a list of shorts; ignored".into());
                    Vec::new()
                }
            },
            None => Vec::new(),
        };
        let double_params =
            tag(decoder, Tag::GeoDoubleParamsTag)?.and_then(|v| v.into_f64_vec().ok()).unwrap_or_default();
        let ascii_params = tag(decoder, Tag::GeoAsciiParamsTag)?.and_then(|v| v.into_string().ok()).unwrap_or_default();
        let keys = GeoKeys::parse(&keys, &double_params, &ascii_params, &mut warnings);

        let nodata = match tag(decoder, Tag::Unknown(GDAL_NODATA))? {
            Some(v) => {
                let text = match v {
                    Value::Ascii(s) => s,
                    other => format!("{other:?}"),
                };
                let t = text.trim().trim_end_matches('\0').trim();
                match t.to_ascii_lowercase().as_str() {
                    "nan" | "-nan" => Some(f64::NAN),
                    "inf" | "+inf" => Some(f64::INFINITY),
                    "-inf" => Some(f64::NEG_INFINITY),
                    _ => match t.parse::<f64>() {
                        Ok(v) => Some(v),
                        Err(_) => {
                            warnings.push(format!("GDAL_NODATA '{t}' is not a number; no nodata value is used"));
                            None
                        }
                    },
                }
            }
            None => None,
        };
        let copyright = tag(decoder, Tag::Copyright)?
            .and_then(|v| v.into_string().ok())
            .map(|s| s.trim_matches(|c: char| c == '\0' || c.is_whitespace()).to_owned())
            .filter(|s| !s.is_empty());

        let linear = keys.get(3076).map(|code| {
            let size = keys.double(3077);
            Unit::from_epsg(code, size).unwrap_or_else(|| {
                warnings.push(format!("projected linear unit EPSG:{code} is unknown; metres assumed"));
                Unit::METRE
            })
        });
        let crs = match keys.get(1024) {
            Some(1) => {
                Crs::Projected { epsg: keys.get(3072).filter(|&c| c != 32767), unit: linear.unwrap_or(Unit::METRE) }
            }
            Some(2) => Crs::Geographic { epsg: keys.get(2048).filter(|&c| c != 32767) },
            Some(3) => {
                warnings.push("the model is geocentric (GTModelType 3); it is treated as projected metres".into());
                Crs::Projected { epsg: None, unit: Unit::METRE }
            }
            _ if keys.get(3072).is_some() => {
                Crs::Projected { epsg: keys.get(3072), unit: linear.unwrap_or(Unit::METRE) }
            }
            _ if keys.get(2048).is_some() => Crs::Geographic { epsg: keys.get(2048) },
            _ => Crs::Unknown,
        };
        let vertical = keys
            .get(4099)
            .map(|code| {
                Unit::from_epsg(code, None).unwrap_or_else(|| {
                    warnings.push(format!("vertical unit EPSG:{code} is unknown; metres assumed"));
                    Unit::METRE
                })
            })
            .or_else(|| match keys.get(4096) {
                // Vertical CRSs whose unit is a foot, named without a unit key: NAVD88
                // height in US survey feet (6360) and in international feet (8228).
                Some(6360) => Unit::from_epsg(9003, None),
                Some(8228) => Unit::from_epsg(9002, None),
                _ => None,
            });
        let citation = keys.ascii(1026).or_else(|| keys.ascii(3073)).or_else(|| keys.ascii(2049));
        Ok(GeoInfo {
            transform,
            crs,
            vertical_unit: vertical.unwrap_or(Unit::METRE),
            vertical_unit_given: vertical.is_some(),
            nodata,
            citation,
            copyright,
            warnings,
        })
    }

    /// A short description of the CRS, e.g. "EPSG:25832 (projected, metre)".
    pub fn crs_description(&self) -> String {
        let code = |c: Option<u16>| c.map(|c| format!("EPSG:{c}")).unwrap_or_else(|| "no EPSG code".into());
        match self.crs {
            Crs::Projected { epsg, unit } => format!("{} (projected, {})", code(epsg), unit.name),
            Crs::Geographic { epsg } => format!("{} (geographic, degrees)", code(epsg)),
            Crs::Unknown => "unknown CRS".into(),
        }
    }
}

/// The GeoKey directory, resolved: key id to a short, a double or a string.
struct GeoKeys {
    shorts: Vec<(u16, u16)>,
    doubles: Vec<(u16, f64)>,
    ascii: Vec<(u16, String)>,
}

impl GeoKeys {
    fn parse(dir: &[u16], doubles: &[f64], ascii: &str, warnings: &mut Vec<String>) -> Self {
        let mut keys = GeoKeys { shorts: Vec::new(), doubles: Vec::new(), ascii: Vec::new() };
        if dir.len() < 4 {
            return keys;
        }
        let count = dir[3] as usize;
        if dir.len() < 4 + 4 * count {
            warnings.push(format!(
                "the GeoKeyDirectory announces {count} keys but holds {}; the keys present are read",
                (dir.len() - 4) / 4
            ));
        }
        for entry in dir[4..].chunks_exact(4).take(count) {
            let (id, location, n, value) = (entry[0], entry[1], entry[2] as usize, entry[3] as usize);
            match location {
                0 => keys.shorts.push((id, entry[3])),
                34736 => match doubles.get(value) {
                    Some(&d) => keys.doubles.push((id, d)),
                    None => warnings.push(format!("GeoKey {id} points past the double parameters; ignored")),
                },
                34737 => match ascii.get(value..value + n) {
                    Some(s) => {
                        let s = s.trim_end_matches(['|', '\0']).trim();
                        if !s.is_empty() {
                            keys.ascii.push((id, s.to_owned()));
                        }
                    }
                    None => warnings.push(format!("GeoKey {id} points past the ASCII parameters; ignored")),
                },
                34735 => match dir.get(value) {
                    Some(&v) => keys.shorts.push((id, v)),
                    None => warnings.push(format!("GeoKey {id} points past the key directory; ignored")),
                },
                other => warnings.push(format!("GeoKey {id} is stored in tag {other}, which is not read; ignored")),
            }
        }
        keys
    }

    fn get(&self, id: u16) -> Option<u16> {
        self.shorts.iter().find(|(k, _)| *k == id).map(|(_, v)| *v)
    }

    fn double(&self, id: u16) -> Option<f64> {
        self.doubles.iter().find(|(k, _)| *k == id).map(|(_, v)| *v)
    }

    fn ascii(&self, id: u16) -> Option<String> {
        self.ascii.iter().find(|(k, _)| *k == id).map(|(_, v)| v.clone())
    }
}

/// Where the raster lies and how large its texels are, in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The size of one source texel, metres: east-west (along a row), north-south.
    pub texel_m: [f64; 2],
    /// The raster's centre: model coordinates of a projected CRS, or `None`.
    pub centre_model: Option<(f64, f64)>,
    /// The raster's centre in latitude and longitude (geographic rasters only).
    pub centre_latlon: Option<LatLon>,
    /// The scene's georeference: north-up rasters in geographic coordinates or in a
    /// transverse Mercator grid [`crate::utm`] knows (UTM and national grids like it);
    /// another projected CRS would need its inverse projection, which is not here.
    pub geo: Option<protrude::scene::geo::GeoOrigin>,
    /// How the georeference was interpreted, for the report.
    pub description: String,
    /// What had to be assumed.
    pub warnings: Vec<String>,
}

/// The largest texel side accepted, metres (a 100 km texel is a mistake, not a DEM).
pub const MAX_TEXEL_M: f64 = 100_000.0;
/// The smallest texel side accepted, metres.
pub const MIN_TEXEL_M: f64 = 1e-4;

/// Where grid coordinates `origin` of a projected CRS in metres lie on the Earth, for a
/// transverse Mercator grid [`crate::utm`] knows (`None` for any other CRS). The scene's
/// metres are the grid's, so the local readout is off by the grid's convergence (up to
/// about 2° at a UTM zone's edge).
pub fn grid_origin(crs: Crs, origin: [f64; 2]) -> Option<protrude::scene::geo::GeoOrigin> {
    let Crs::Projected { epsg: Some(code), unit } = crs else { return None };
    if unit.metres != 1.0 {
        return None;
    }
    crate::utm::tm_grid(code)?.geo_origin(origin[0], origin[1])
}

/// Texel sizes in metres for a `width x height` raster with `geo`'s georeference (see
/// the module docs). A raster without one is taken as 1 m texels, and said so.
pub fn place(geo: &GeoInfo, width: u32, height: u32, path: &Path) -> Result<Placement> {
    let mut warnings = Vec::new();
    let Some(t) = geo.transform else {
        warnings.push(
            "no georeference (neither ModelPixelScale + ModelTiepoint nor ModelTransformation): \
             texels are taken as 1 x 1 m"
                .into(),
        );
        return Ok(Placement {
            texel_m: [1.0, 1.0],
            centre_model: None,
            centre_latlon: None,
            geo: None,
            description: "no georeference, 1 m texels assumed".into(),
            warnings,
        });
    };
    let (cw, ch) = (width as f64 / 2.0, height as f64 / 2.0);
    let centre = t.apply(cw, ch);
    if t.b != 0.0 || t.d != 0.0 {
        let angle = t.d.atan2(t.a).to_degrees();
        warnings.push(format!(
            "the raster grid is rotated or sheared ({angle:.2}° from east); the scene's x and y follow its \
             columns and rows, not east and north"
        ));
    }
    let crs = match geo.crs {
        Crs::Unknown => {
            let corner_a = t.apply(0.0, 0.0);
            let corner_b = t.apply(width as f64, height as f64);
            let degrees_like = [corner_a, corner_b].iter().all(|(x, y)| x.abs() <= 360.0 && y.abs() <= 90.0)
                && t.a.abs().max(t.e.abs()) < 1.0;
            if degrees_like {
                warnings.push(
                    "no GeoKeys say what the coordinates are; they look like degrees, so the raster is taken as \
                     geographic (longitude, latitude)"
                        .into(),
                );
                Crs::Geographic { epsg: None }
            } else {
                warnings.push("no GeoKeys say what the coordinates are; they are taken as projected metres".into());
                Crs::Projected { epsg: None, unit: Unit::METRE }
            }
        }
        other => other,
    };
    let mut geo_origin = None;
    let (texel_m, centre_model, centre_latlon, description) = match crs {
        Crs::Projected { unit, .. } => {
            let sx = (t.a * t.a + t.d * t.d).sqrt() * unit.metres;
            let sy = (t.b * t.b + t.e * t.e).sqrt() * unit.metres;
            let desc = format!("{}, centre at x {:.2}, y {:.2}", geo_desc(geo, crs), centre.0, centre.1);
            if t.b == 0.0 && t.d == 0.0 {
                geo_origin = grid_origin(crs, [centre.0, centre.1]);
            }
            ([sx, sy], Some(centre), None, desc)
        }
        Crs::Geographic { .. } => {
            let (lon, lat) = centre;
            if !(lat.is_finite() && lat.abs() <= MAX_GEO_LATITUDE) {
                return Err(Error::Georeference {
                    path: path.to_owned(),
                    reason: format!(
                        "the raster's centre lies at latitude {lat:.5}°; geographic rasters beyond ±{MAX_GEO_LATITUDE}° \
                         are not supported (the local projection degenerates near the poles)"
                    ),
                });
            }
            let origin = LatLon { lat, lon };
            let projection = Projection::new(origin);
            if t.b == 0.0 && t.d == 0.0 {
                let m = projection.metres_per_degree();
                geo_origin = protrude::scene::geo::GeoOrigin::new(lat, lon, [m.x, m.y]).ok();
            }
            let per_lon = projection.project(LatLon { lat, lon: lon + 1e-3 }).x / 1e-3;
            let per_lat = projection.project(LatLon { lat: lat + 1e-3, lon }).y / 1e-3;
            let sx = ((t.a * per_lon).powi(2) + (t.d * per_lat).powi(2)).sqrt();
            let sy = ((t.b * per_lon).powi(2) + (t.e * per_lat).powi(2)).sqrt();
            let (ns, ew) = (if lat < 0.0 { 'S' } else { 'N' }, if lon < 0.0 { 'W' } else { 'E' });
            let desc = format!(
                "{}, converted to metres about the centre {:.6}°{ns} {:.6}°{ew} ({:.3e}° x {:.3e}° texels)",
                geo_desc(geo, crs),
                lat.abs(),
                lon.abs(),
                t.a.abs(),
                t.e.abs()
            );
            ([sx, sy], None, Some(origin), desc)
        }
        Crs::Unknown => unreachable!("resolved above"),
    };
    if !texel_m.iter().all(|s| s.is_finite() && (MIN_TEXEL_M..=MAX_TEXEL_M).contains(s)) {
        return Err(Error::Georeference {
            path: path.to_owned(),
            reason: format!(
                "texels of {:.6} x {:.6} m; each side must be between {MIN_TEXEL_M} and {MAX_TEXEL_M} m",
                texel_m[0], texel_m[1]
            ),
        });
    }
    warnings.extend(geo.warnings.iter().cloned());
    Ok(Placement { texel_m, centre_model, centre_latlon, geo: geo_origin, description, warnings })
}

fn geo_desc(geo: &GeoInfo, crs: Crs) -> String {
    let g = GeoInfo { crs, ..geo.clone() };
    match &geo.citation {
        Some(c) => format!("{} \"{c}\"", g.crs_description()),
        None => g.crs_description(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_directory_entries_resolve_to_shorts_doubles_and_strings() {
        let dir = [1, 1, 0, 4, 1024, 0, 1, 1, 1026, 34737, 6, 0, 3072, 0, 1, 25832, 3077, 34736, 1, 1];
        let mut w = Vec::new();
        let keys = GeoKeys::parse(&dir, &[7.0, 0.5], "UTM32|junk", &mut w);
        assert_eq!(keys.get(1024), Some(1));
        assert_eq!(keys.get(3072), Some(25832));
        assert_eq!(keys.ascii(1026).as_deref(), Some("UTM32"));
        assert_eq!(keys.double(3077), Some(0.5));
        assert!(w.is_empty(), "{w:?}");
        // Keys pointing past their parameters are warnings, not panics.
        let bad = [1, 1, 0, 2, 1026, 34737, 60, 3, 3077, 34736, 1, 9];
        let keys = GeoKeys::parse(&bad, &[], "", &mut w);
        assert!(keys.ascii(1026).is_none() && keys.double(3077).is_none());
        assert_eq!(w.len(), 2);
    }

    #[test]
    fn feet_and_user_units() {
        assert_eq!(Unit::from_epsg(9002, None).unwrap().metres, 0.3048);
        assert!((Unit::from_epsg(9003, None).unwrap().metres - 0.304_800_609_6).abs() < 1e-9);
        assert_eq!(Unit::from_epsg(32767, Some(2.0)).unwrap().metres, 2.0);
        assert!(Unit::from_epsg(32767, None).is_none());
        assert!(Unit::from_epsg(9122, None).is_none());
    }
}
