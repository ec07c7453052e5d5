//! Where a scene lies on the Earth, for scenes imported from geographic data: the
//! latitude and longitude of the world origin and the metres a degree spans there, the
//! linear (equirectangular) map the importers use (`protrude_osm::geometry::Projection`).
//! World x is east and y north, in metres.

use crate::error::{Error, Result};
use glam::Vec2;

/// The largest latitude a georeferenced scene's origin may have, degrees (the
/// importers' limit: the local map degenerates toward the poles).
pub const MAX_GEO_LATITUDE: f64 = 85.0;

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
    fn bad_origins_are_refused() {
        assert!(GeoOrigin::new(89.0, 0.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 181.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(f64::NAN, 0.0, [1.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 0.0, [0.0, 1.0]).is_err());
        assert!(GeoOrigin::new(0.0, 0.0, [1.0, f64::INFINITY]).is_err());
    }
}
