//! Universal Transverse Mercator grids to latitude and longitude, so that a raster in one
//! (as most national surface models are) can say where it lies on the Earth.
//!
//! The inverse transverse Mercator series of Snyder, *Map Projections: A Working Manual*
//! (1987), §8, on the GRS 80 ellipsoid (WGS 84's differs by 0.1 mm): within a zone it
//! is good to well under a millimetre of latitude. Known grids: WGS 84 / UTM
//! (EPSG:32601-32660 north, 32701-32760 south), ETRS89 / UTM (EPSG:25801-25860) and
//! ETRS-TM35FIN (EPSG:3067, UTM zone 35 north).

/// Semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// First eccentricity squared (GRS 80).
const E2: f64 = 0.006_694_380_022_90;
/// Scale on the central meridian.
const K0: f64 = 0.9996;
/// False easting, metres.
const FALSE_EASTING: f64 = 500_000.0;
/// False northing of the southern zones, metres.
const FALSE_NORTHING_SOUTH: f64 = 10_000_000.0;

/// The zone (1-60) and hemisphere (true: north) of an EPSG code, where it is a UTM grid
/// this module knows.
pub fn utm_zone(epsg: u16) -> Option<(u32, bool)> {
    match epsg {
        32601..=32660 => Some(((epsg - 32600) as u32, true)),
        32701..=32760 => Some(((epsg - 32700) as u32, false)),
        25801..=25860 => Some(((epsg - 25800) as u32, true)),
        3067 => Some((35, true)),
        _ => None,
    }
}

/// The latitude and longitude (degrees) of grid coordinates `(east, north)` in metres
/// of UTM zone `zone` (1-60) in the northern or southern hemisphere.
pub fn utm_to_lat_lon(zone: u32, north_hemisphere: bool, east: f64, north: f64) -> (f64, f64) {
    let central = ((zone as f64 - 1.0) * 6.0 - 180.0 + 3.0).to_radians();
    let x = east - FALSE_EASTING;
    let y = if north_hemisphere { north } else { north - FALSE_NORTHING_SOUTH };
    let e4 = E2 * E2;
    let e6 = e4 * E2;
    let mu = y / K0 / (A * (1.0 - E2 / 4.0 - 3.0 * e4 / 64.0 - 5.0 * e6 / 256.0));
    let e1 = (1.0 - (1.0 - E2).sqrt()) / (1.0 + (1.0 - E2).sqrt());
    let phi1 = mu
        + (3.0 * e1 / 2.0 - 27.0 * e1.powi(3) / 32.0) * (2.0 * mu).sin()
        + (21.0 * e1 * e1 / 16.0 - 55.0 * e1.powi(4) / 32.0) * (4.0 * mu).sin()
        + (151.0 * e1.powi(3) / 96.0) * (6.0 * mu).sin()
        + (1097.0 * e1.powi(4) / 512.0) * (8.0 * mu).sin();
    let ep2 = E2 / (1.0 - E2);
    let (s, c) = phi1.sin_cos();
    let t1 = (s / c).powi(2);
    let c1 = ep2 * c * c;
    let n1 = A / (1.0 - E2 * s * s).sqrt();
    let r1 = A * (1.0 - E2) / (1.0 - E2 * s * s).powf(1.5);
    let d = x / (n1 * K0);
    let lat = phi1
        - (n1 * s / c / r1)
            * (d * d / 2.0 - (5.0 + 3.0 * t1 + 10.0 * c1 - 4.0 * c1 * c1 - 9.0 * ep2) * d.powi(4) / 24.0
                + (61.0 + 90.0 * t1 + 298.0 * c1 + 45.0 * t1 * t1 - 252.0 * ep2 - 3.0 * c1 * c1) * d.powi(6) / 720.0);
    let lon = central
        + (d - (1.0 + 2.0 * t1 + c1) * d.powi(3) / 6.0
            + (5.0 - 2.0 * c1 + 28.0 * t1 - 3.0 * c1 * c1 + 8.0 * ep2 + 24.0 * t1 * t1) * d.powi(5) / 120.0)
            / c;
    (lat.to_degrees(), lon.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_points() {
        assert_eq!(utm_zone(32632), Some((32, true)));
        assert_eq!(utm_zone(32733), Some((33, false)));
        assert_eq!(utm_zone(3067), Some((35, true)));
        assert_eq!(utm_zone(4326), None);
        // On the central meridian: the northing is k0 times the meridian arc, 4984944.378 m to 45°.
        let (lat, lon) = utm_to_lat_lon(32, true, 500_000.0, K0 * 4_984_944.378);
        assert!((lat - 45.0).abs() < 1e-6 && (lon - 9.0).abs() < 1e-12, "{lat} {lon}");
        // On the equator 100 km east of it: longitude x / (k0 a) radians, to the series' D³ term.
        let (lat, lon) = utm_to_lat_lon(32, true, 600_000.0, 0.0);
        assert!(lat.abs() < 1e-9, "{lat}");
        assert!((lon - 9.0 - (100_000.0 / (K0 * A)).to_degrees()).abs() < 1e-4, "{lon}");
        // The southern hemisphere mirrors the northern.
        let (s, _) = utm_to_lat_lon(33, false, 500_000.0, FALSE_NORTHING_SOUTH - K0 * 4_984_944.378);
        assert!((s + 45.0).abs() < 1e-6, "{s}");
        // Central Helsinki in ETRS-TM35FIN.
        let (lat, lon) = utm_to_lat_lon(35, true, 385_700.0, 6_672_000.0);
        assert!((lat - 60.17).abs() < 0.01 && (lon - 24.94).abs() < 0.02, "{lat} {lon}");
    }
}
