//! Where a scene lies on the Earth, for scenes imported from geographic data: the
//! latitude and longitude of the world origin and the metres a degree spans there
//! ([`GeoOrigin`]), and the local metric projection both importers use to put degrees
//! into metres ([`Projection`]). World x is east and y north, in metres.
//!
//! ## Projection
//! [`Projection`] is a local equirectangular projection on the WGS84 ellipsoid around an
//! origin `(φ0, λ0)`: `x = N(φ0)·cos φ0·Δλ`, `y = M(φ0)·Δφ`, with `N` and `M` the
//! ellipsoid's prime-vertical and meridional radii of curvature at `φ0`, so distances
//! along the meridian and the parallel through the origin are exact. Away from the
//! origin's parallel, east-west distances are off by a factor `cos φ0 / cos φ`, a
//! relative error of about `tan φ0 · Δφ`: 0.02 % at 1 km from the origin at Helsinki's
//! 60°N, 0.08 % at 78°N, 0.4 % for a 10 km extract at 78°N. North-south distances are
//! off by the change of `M` over the extract, under 0.01 % for any city. Longitudes are
//! unwrapped relative to the extract's centre, so an extract across the antimeridian is
//! as compact as any other. Latitudes beyond ±[`MAX_GEO_LATITUDE`] are refused by the
//! importers. The projection is linear, so a [`GeoOrigin`] (its origin and metres per
//! degree) maps every world point back exactly as [`Projection::unproject`] does.

use crate::error::{Error, Result};
use glam::{DVec2, Vec2};

/// The largest latitude a georeferenced scene's origin may have, degrees (the
/// importers' limit: the local map degenerates toward the poles).
pub const MAX_GEO_LATITUDE: f64 = 85.0;

const WGS84_A: f64 = 6_378_137.0;
const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// A position in WGS84 degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatLon {
    /// Latitude in degrees, north positive.
    pub lat: f64,
    /// Longitude in degrees, east positive.
    pub lon: f64,
}

/// Wraps a longitude difference into `[-180, 180)` degrees.
pub fn wrap_degrees(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// A local metric projection (see the module docs): x east, y north, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    origin: LatLon,
    metres_per_degree_lon: f64,
    metres_per_degree_lat: f64,
}

impl Projection {
    /// The projection with its origin at `origin`.
    pub fn new(origin: LatLon) -> Self {
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let (sin, cos) = origin.lat.to_radians().sin_cos();
        let w = (1.0 - e2 * sin * sin).sqrt();
        let n = WGS84_A / w;
        let m = WGS84_A * (1.0 - e2) / (w * w * w);
        let per_degree = std::f64::consts::PI / 180.0;
        Projection { origin, metres_per_degree_lon: n * cos * per_degree, metres_per_degree_lat: m * per_degree }
    }

    /// The projection centred on the bounding box of `points`, with longitudes unwrapped
    /// around their circular mean (so points on both sides of ±180° stay together).
    /// `None` for no points.
    pub fn around(points: impl IntoIterator<Item = LatLon> + Clone) -> Option<Self> {
        let (mut sin, mut cos, mut count) = (0.0, 0.0, 0usize);
        for p in points.clone() {
            let (s, c) = p.lon.to_radians().sin_cos();
            sin += s;
            cos += c;
            count += 1;
        }
        if count == 0 {
            return None;
        }
        let mean = f64::atan2(sin, cos).to_degrees();
        let (mut lat_min, mut lat_max, mut lon_min, mut lon_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            let lon = mean + wrap_degrees(p.lon - mean);
            lat_min = lat_min.min(p.lat);
            lat_max = lat_max.max(p.lat);
            lon_min = lon_min.min(lon);
            lon_max = lon_max.max(lon);
        }
        let lon = wrap_degrees(0.5 * (lon_min + lon_max));
        Some(Projection::new(LatLon { lat: 0.5 * (lat_min + lat_max), lon }))
    }

    /// Metres per degree of longitude (x) and of latitude (y): the projection's scale.
    pub fn metres_per_degree(&self) -> DVec2 {
        DVec2::new(self.metres_per_degree_lon, self.metres_per_degree_lat)
    }

    /// The origin (maps to `(0, 0)`).
    pub fn origin(&self) -> LatLon {
        self.origin
    }

    /// Projects a position to metres east and north of the origin.
    pub fn project(&self, p: LatLon) -> DVec2 {
        DVec2::new(
            wrap_degrees(p.lon - self.origin.lon) * self.metres_per_degree_lon,
            (p.lat - self.origin.lat) * self.metres_per_degree_lat,
        )
    }

    /// The position of a projected point; the inverse of [`Projection::project`].
    pub fn unproject(&self, p: DVec2) -> LatLon {
        LatLon {
            lat: self.origin.lat + p.y / self.metres_per_degree_lat,
            lon: wrap_degrees(self.origin.lon + p.x / self.metres_per_degree_lon),
        }
    }
}

/// The geographic position of a scene's world origin and the local scale there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoOrigin {
    /// Latitude of world (0, 0), degrees north.
    pub lat: f64,
    /// Longitude of world (0, 0), degrees east.
    pub lon: f64,
    /// Metres per degree of longitude (east) and of latitude (north) at the origin.
    pub metres_per_degree: [f64; 2],
}

impl GeoOrigin {
    /// Checks the origin: a latitude within ±[`MAX_GEO_LATITUDE`], a longitude within
    /// ±180, and metres per degree positive and finite.
    pub fn new(lat: f64, lon: f64, metres_per_degree: [f64; 2]) -> Result<Self> {
        let value = format!("{lat}, {lon}");
        if !(lat.is_finite() && lat.abs() <= MAX_GEO_LATITUDE) {
            return Err(Error::invalid("geo_origin", value, "the latitude must lie within ±85 degrees"));
        }
        if !(lon.is_finite() && lon.abs() <= 180.0) {
            return Err(Error::invalid("geo_origin", value, "the longitude must lie within ±180 degrees"));
        }
        if !metres_per_degree.iter().all(|m| m.is_finite() && *m > 0.0) {
            return Err(Error::invalid(
                "metres_per_degree",
                format!("{:?}", metres_per_degree),
                "both must be positive numbers of metres",
            ));
        }
        Ok(GeoOrigin { lat, lon, metres_per_degree })
    }

    /// The latitude and longitude (degrees) of world point `p` (metres), longitude
    /// wrapped into `[-180, 180)`.
    pub fn lat_lon(&self, p: Vec2) -> (f64, f64) {
        let lat = self.lat + p.y as f64 / self.metres_per_degree[1];
        let lon = self.lon + p.x as f64 / self.metres_per_degree[0];
        let lon = if (-180.0..180.0).contains(&lon) { lon } else { (lon + 180.0).rem_euclid(360.0) - 180.0 };
        (lat, lon)
    }

    /// `lat_lon` as people write it: `60.16952° N, 24.93545° E` (5 decimals: about
    /// a metre).
    pub fn format(&self, p: Vec2) -> String {
        let (lat, lon) = self.lat_lon(p);
        let ns = if lat < 0.0 { 'S' } else { 'N' };
        let ew = if lon < 0.0 { 'W' } else { 'E' };
        format!("{:.5}° {ns}, {:.5}° {ew}", lat.abs(), lon.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_points_map_to_degrees_about_the_origin() {
        let g = GeoOrigin::new(60.0, 24.9, [55_800.0, 111_400.0]).unwrap();
        assert_eq!(g.lat_lon(Vec2::ZERO), (60.0, 24.9));
        let (lat, lon) = g.lat_lon(Vec2::new(558.0, -1114.0));
        assert!((lat - 59.99).abs() < 1e-9 && (lon - 24.91).abs() < 1e-9, "{lat} {lon}");
        assert_eq!(g.format(Vec2::ZERO), "60.00000° N, 24.90000° E");
        let west = GeoOrigin::new(-33.9, -179.999, [92_000.0, 110_900.0]).unwrap();
        // Across the antimeridian, the longitude wraps.
        let (_, lon) = west.lat_lon(Vec2::new(-920.0, 0.0));
        assert!((lon - 179.991).abs() < 1e-6, "{lon}");
        assert!(west.format(Vec2::ZERO).starts_with("33.90000° S, 179.99900° W"));
    }

    #[test]
    fn wrap_and_unproject() {
        assert_eq!(wrap_degrees(359.0), -1.0);
        assert_eq!(wrap_degrees(-181.0), 179.0);
        let proj = Projection::new(LatLon { lat: 60.17, lon: 179.99 });
        let q = proj.unproject(proj.project(LatLon { lat: 60.171, lon: -179.995 }));
        assert!((q.lat - 60.171).abs() < 1e-9 && (q.lon + 179.995).abs() < 1e-9, "{q:?}");
    }

    #[test]
    fn bad_origins_are_refused() {
        assert!(GeoOrigin::new(89.0, 0.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 181.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(f64::NAN, 0.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 0.0, [0.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 0.0, [1.0, f64::INFINITY]).is_err());
    }
}
