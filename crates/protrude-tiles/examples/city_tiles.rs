//! Builds the tileset of the generated city of a given size through the library and
//! prints the build's time and the process's peak memory: the benchmark of how a
//! build's memory grows (or does not) with the area, without the command line's GPU
//! dependencies.
//!
//! ```text
//! cargo run --release -p protrude-tiles --example city_tiles -- KM OUT.pmtiles [--trace SECONDS]
//! ```
//!
//! `--trace` also prints the tiles done and the resident memory (`VmRSS`) every so many
//! seconds on stderr. The archive is left at `OUT` (replaced if it exists).

use protrude::builtin::city::{CityRegion, DEFAULT_SEED};
use protrude_tiles::BuildOptions;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

const USAGE: &str = "usage: city_tiles KM OUT.pmtiles [--trace SECONDS]";

/// A `/proc/self/status` figure (`VmRSS:`, `VmHWM:`), in MiB; 0 where there is none.
fn status_mib(key: &str) -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status.lines().find_map(|l| l.strip_prefix(key)?.split_whitespace().next()?.parse::<f64>().ok());
    kib.unwrap_or(0.0) / 1024.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (km, out, trace) = match args.as_slice() {
        [km, out] => (km, out, None),
        [km, out, flag, every] if flag == "--trace" => (km, out, Some(every.parse::<f64>().map_err(|_| USAGE)?)),
        _ => return Err(USAGE.into()),
    };
    let km: u32 = km.parse().map_err(|_| USAGE)?;
    let region = CityRegion::new(DEFAULT_SEED, km, None)?;
    let options = BuildOptions { force: true, ..Default::default() };
    let (done, total) = (AtomicU64::new(0), AtomicU64::new(0));
    let start = Instant::now();
    let report = std::thread::scope(|s| {
        let building = s.spawn(|| {
            protrude_tiles::build(&region, &PathBuf::from(out), &options, &|d, t| {
                done.store(d, Ordering::Relaxed);
                total.store(t, Ordering::Relaxed);
                true
            })
        });
        let mut next = trace.unwrap_or(f64::INFINITY);
        while !building.is_finished() {
            std::thread::sleep(Duration::from_millis(50));
            let t = start.elapsed().as_secs_f64();
            if t >= next {
                let (d, n) = (done.load(Ordering::Relaxed), total.load(Ordering::Relaxed));
                eprintln!("{t:7.1} s  {d:>6}/{n:<6} tiles  rss {:6.1} MiB", status_mib("VmRSS:"));
                next += trace.unwrap_or(f64::INFINITY);
            }
        }
        building.join().expect("the build panicked")
    })?;
    println!(
        "city {km} km: {} tiles in {} levels, {:.1} MiB, {:.1} s, peak memory {:.1} MiB",
        report.tiles,
        report.levels,
        report.bytes as f64 / (1 << 20) as f64,
        report.seconds,
        status_mib("VmHWM:"),
    );
    Ok(())
}
