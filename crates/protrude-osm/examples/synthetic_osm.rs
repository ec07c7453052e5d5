//! Writes a synthetic OpenStreetMap extract of any size, for measuring `protrude tiles
//! build` on an extract larger than one image (the shipped Helsinki extract is 1 x 1.7
//! km).
//!
//! ```text
//! cargo run --release -p protrude-osm --example synthetic_osm -- OUT.osm.pbf [KM] [SEED]
//! ```
//!
//! The extract is `KM x KM` kilometres (default 4) around 60.17 N, 24.94 E: a street grid
//! every 100 m (residential, a primary every kilometre), and in each block a few
//! buildings of random size and height (a third with a `building:part`), or a park.
//! About 7 buildings, 35 nodes per block, so 16 km is some 180 000 buildings.

use protrude::random::Rng;
use protrude_test_support::pbf::Extract;

const LAT0: f64 = 60.17;
const LON0: f64 = 24.94;
const BLOCK_M: f64 = 100.0;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        eprintln!("usage: synthetic_osm OUT.osm.pbf [KM] [SEED]");
        std::process::exit(2);
    };
    let km: u32 = args.get(1).map_or(4, |s| s.parse().expect("KM is a whole number of kilometres"));
    let seed: u64 = args.get(2).map_or(1, |s| s.parse().expect("SEED is a whole number"));
    let mut rng = Rng::new(seed);
    let mut x = Extract::new();
    let m_per_lon = 111_320.0 * LAT0.to_radians().cos();
    // (east, north) metres from the extract's south-west corner to latitude, longitude.
    let at = |e: f64, n: f64| (LAT0 + n / 111_132.0, LON0 + e / m_per_lon);
    let side = f64::from(km) * 1000.0;
    let blocks = km * 10;
    // The street grid: one way per line and kilometre.
    for line in 0..=blocks {
        let d = f64::from(line) * BLOCK_M;
        let class = if line % 10 == 0 { "primary" } else { "residential" };
        for k in 0..km {
            let s0 = f64::from(k) * 1000.0;
            let along: Vec<f64> = (0..=10).map(|s| s0 + f64::from(s) * BLOCK_M).collect();
            let east: Vec<i64> = along
                .iter()
                .map(|&e| {
                    let (a, b) = at(e, d);
                    x.node(a, b)
                })
                .collect();
            x.way(&east, &[("highway", class)]);
            let north: Vec<i64> = along
                .iter()
                .map(|&n| {
                    let (a, b) = at(d, n);
                    x.node(a, b)
                })
                .collect();
            x.way(&north, &[("highway", class)]);
        }
    }
    // The blocks.
    for bj in 0..blocks {
        for bi in 0..blocks {
            let (e0, n0) = (f64::from(bi) * BLOCK_M + 10.0, f64::from(bj) * BLOCK_M + 10.0);
            let inner = BLOCK_M - 20.0;
            if rng.chance(0.08) {
                let ring = rect(&mut x, &at, e0 + inner / 2.0, n0 + inner / 2.0, inner, inner);
                x.way(&ring, &[("leisure", "park")]);
                continue;
            }
            for _ in 0..rng.int(3, 11) {
                let (w, h) = (f64::from(rng.range(8.0, 40.0)), f64::from(rng.range(8.0, 40.0)));
                let ce = e0 + w / 2.0 + f64::from(rng.unit()) * (inner - w);
                let cn = n0 + h / 2.0 + f64::from(rng.unit()) * (inner - h);
                let tallest = if rng.chance(0.05) { 150 } else { 40 };
                let height = format!("{}", rng.int(6, tallest));
                let ring = rect(&mut x, &at, ce, cn, w, h);
                x.way(&ring, &[("building", "yes"), ("height", &height)]);
                if rng.chance(0.3) {
                    let ring = rect(&mut x, &at, ce, cn, w * 0.5, h * 0.5);
                    let part = format!("{}", rng.int(3, 60));
                    x.way(&ring, &[("building:part", "yes"), ("height", &part)]);
                }
            }
        }
    }
    let bytes = x.encode(true);
    std::fs::write(out, &bytes).unwrap_or_else(|e| panic!("{out}: {e}"));
    println!(
        "wrote {out}: {km} x {km} km ({side} m), {} nodes, {} ways, {:.1} MiB",
        x.nodes.len(),
        x.ways.len(),
        bytes.len() as f64 / (1 << 20) as f64
    );
}

/// A closed rectangle `w x h` metres centred at (east, north) `ce, cn`.
fn rect(x: &mut Extract, at: &impl Fn(f64, f64) -> (f64, f64), ce: f64, cn: f64, w: f64, h: f64) -> Vec<i64> {
    let corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
    let mut ring: Vec<i64> = corners
        .iter()
        .map(|&(fe, fn_)| {
            let (lat, lon) = at(ce + fe * w, cn + fn_ * h);
            x.node(lat, lon)
        })
        .collect();
    ring.push(ring[0]);
    ring
}
