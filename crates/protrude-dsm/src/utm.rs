//! Transverse Mercator grids to latitude and longitude, so that a raster in one (as most
//! national surface models are) can say where it lies on the Earth.
//!
//! The inverse transverse Mercator series of Snyder, *Map Projections: A Working Manual*
//! (1987), §8, on the GRS 80 ellipsoid (WGS 84's differs by 0.1 mm): within a zone it
//! is good to well under a millimetre of latitude. Known grids ([`tm_grid`]): WGS 84 /
//! UTM (EPSG:32601-32660 north, 32701-32760 south), ETRS89 / UTM (EPSG:25801-25860),
//! ETRS89 / UTM with the zone before the easting (EPSG:4647 zone 32, 5650 zone 33, as
//! German states deliver), ETRS-TM35FIN (EPSG:3067), SWEREF99 TM (EPSG:3006) and NZTM2000
//! (EPSG:2193). Their datums (WGS 84, ETRS89, SWEREF99, NZGD2000) agree with WGS 84 to
//! well under a metre, which is far below what a place on a map needs.

use protrude::scene::geo::{GeoOrigin, LatLon, Projection};

/// Semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// First eccentricity squared (GRS 80).
const E2: f64 = 0.006_694_380_022_90;
/// Scale on the central meridian of UTM and the grids like it.
const K0: f64 = 0.9996;
/// False easting of UTM, metres.
const FALSE_EASTING: f64 = 500_000.0;
/// False northing of the southern zones, metres.
const FALSE_NORTHING_SOUTH: f64 = 10_000_000.0;

/// One transverse Mercator grid on GRS 80.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TmGrid {
    /// The central meridian, degrees east.
    pub central_meridian: f64,
    /// Scale on the central meridian.
    pub scale: f64,
    /// Added to the eastings, metres.
    pub false_easting: f64,
    /// Added to the northings, metres.
    pub false_northing: f64,
}

impl TmGrid {
    /// UTM zone `zone` (1-60) of the northern or southern hemisphere.
    pub fn utm(zone: u32, north_hemisphere: bool) -> TmGrid {
        TmGrid {
            central_meridian: (zone as f64 - 1.0) * 6.0 - 180.0 + 3.0,
            scale: K0,
            false_easting: FALSE_EASTING,
            false_northing: if north_hemisphere { 0.0 } else { FALSE_NORTHING_SOUTH },
        }
    }

    /// The latitude and longitude (degrees) of grid coordinates `(east, north)`, metres.
    pub fn to_lat_lon(&self, east: f64, north: f64) -> (f64, f64) {
        inverse(self, east - self.false_easting, north - self.false_northing)
    }

    /// Where grid coordinates `(east, north)` lie, as a scene's origin: its latitude and
    /// longitude and the local metres per degree there.
    pub fn geo_origin(&self, east: f64, north: f64) -> Option<GeoOrigin> {
        let (lat, lon) = self.to_lat_lon(east, north);
        let m = Projection::new(LatLon { lat, lon }).metres_per_degree();
        GeoOrigin::new(lat, lon, [m.x, m.y]).ok()
    }
}

/// The grid of an EPSG code, where it is one this module knows (see the module docs).
pub fn tm_grid(epsg: u16) -> Option<TmGrid> {
    let with = |central_meridian: f64, false_easting: f64, false_northing: f64| TmGrid {
        central_meridian,
        scale: K0,
        false_easting,
        false_northing,
    };
    match epsg {
        32601..=32660 => Some(TmGrid::utm((epsg - 32600) as u32, true)),
        32701..=32760 => Some(TmGrid::utm((epsg - 32700) as u32, false)),
        25801..=25860 => Some(TmGrid::utm((epsg - 25800) as u32, true)),
        3067 => Some(TmGrid::utm(35, true)),
        4647 => Some(with(9.0, 32_500_000.0, 0.0)),
        5650 => Some(with(15.0, 33_500_000.0, 0.0)),
        3006 => Some(with(15.0, 500_000.0, 0.0)),
        2193 => Some(with(173.0, 1_600_000.0, 10_000_000.0)),
        _ => None,
    }
}

/// Snyder's inverse series for `grid`, at `x, y` metres from its false origin.
fn inverse(grid: &TmGrid, x: f64, y: f64) -> (f64, f64) {
    let (central, k0) = (grid.central_meridian.to_radians(), grid.scale);
    let e4 = E2 * E2;
    let e6 = e4 * E2;
    let mu = y / k0 / (A * (1.0 - E2 / 4.0 - 3.0 * e4 / 64.0 - 5.0 * e6 / 256.0));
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
    let d = x / (n1 * k0);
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
        let utm_to_lat_lon = |zone, north, e, n| TmGrid::utm(zone, north).to_lat_lon(e, n);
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

    #[test]
    fn national_grids() {
        // Every UTM code gives the grid of its zone.
        for (code, zone, north) in [(32632u16, 32, true), (32733, 33, false), (25833, 33, true), (3067, 35, true)] {
            assert_eq!(tm_grid(code), Some(TmGrid::utm(zone, north)), "EPSG:{code}");
        }
        let utm_to_lat_lon = |zone, north, e, n| TmGrid::utm(zone, north).to_lat_lon(e, n);
        assert_eq!(tm_grid(4326), None);
        // The zone-prefixed German grids are UTM 32 and 33 with the zone before the easting.
        let (a, b) = (
            tm_grid(4647).unwrap().to_lat_lon(32_565_000.0, 5_933_000.0),
            utm_to_lat_lon(32, true, 565_000.0, 5_933_000.0),
        );
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
        let (a, b) = (
            tm_grid(5650).unwrap().to_lat_lon(33_390_000.0, 5_820_000.0),
            utm_to_lat_lon(33, true, 390_000.0, 5_820_000.0),
        );
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
        // Landmarks, to a kilometre or two (the grid parameters are what is checked): Stockholm in SWEREF99 TM, Wellington in NZTM2000,
        // Hamburg in EPSG:4647.
        let near =
            |(lat, lon): (f64, f64), want: (f64, f64)| (lat - want.0).abs() < 0.01 && (lon - want.1).abs() < 0.02;
        let stockholm = tm_grid(3006).unwrap().to_lat_lon(674_000.0, 6_580_800.0);
        assert!(near(stockholm, (59.33, 18.07)), "{stockholm:?}");
        let wellington = tm_grid(2193).unwrap().to_lat_lon(1_748_700.0, 5_428_000.0);
        assert!(near(wellington, (-41.29, 174.78)), "{wellington:?}");
        let hamburg = tm_grid(4647).unwrap().to_lat_lon(32_566_000.0, 5_934_000.0);
        assert!(near(hamburg, (53.55, 10.0)), "{hamburg:?}");
    }
}
