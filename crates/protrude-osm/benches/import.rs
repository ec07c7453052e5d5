//! Import time of the shipped Helsinki extract: reading the PBF, and building the
//! city (projection, footprints, rasterising heightmap, texture and facade map).
//! Peak memory is not something criterion measures; see the README for the
//! `/usr/bin/time -v` figure of `cargo run --example import`.
//!
//! `cargo bench -p protrude-osm --bench import`

#![allow(missing_docs)] // criterion_group! generates undocumented items.

use criterion::{criterion_group, criterion_main, Criterion};
use protrude_osm::{build_city, pbf, ImportOptions};
use std::time::Duration;

fn import(c: &mut Criterion) {
    let path = protrude_osm::shipped::helsinki_path();
    let mut group = c.benchmark_group("helsinki");
    group.sample_size(10).measurement_time(Duration::from_secs(3));
    group.bench_function("read-pbf", |b| b.iter(|| pbf::read(&path, &mut |_| {}).expect("read")));
    let data = pbf::read(&path, &mut |_| {}).expect("read");
    group.bench_function("build-city-1m", |b| {
        b.iter(|| build_city(&data, &ImportOptions::default(), &mut |_| {}).expect("build"))
    });
    group.finish();
}

criterion_group!(benches, import);
criterion_main!(benches);
