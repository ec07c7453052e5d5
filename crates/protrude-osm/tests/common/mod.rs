//! Helpers shared by the integration tests: scratch folders, a builder of synthetic OSM
//! data, and a minimal PBF writer.

#![allow(dead_code)]

pub mod pbf_writer;

use protrude_osm::model::OsmData;
use std::path::PathBuf;

/// A fresh folder for one test's files.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-osm-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The Helsinki extract shipped with the repository.
pub fn helsinki() -> PathBuf {
    protrude_osm::shipped::helsinki_path()
}

/// Builds synthetic OSM data with fresh ids.
pub struct Synth {
    /// The data built so far.
    pub data: OsmData,
    next: i64,
}

impl Synth {
    /// Empty data named `source`.
    pub fn new(source: &str) -> Self {
        Synth { data: OsmData::new(source), next: 1 }
    }

    /// A fresh id.
    pub fn id(&mut self) -> i64 {
        self.next += 1;
        self.next
    }

    /// A node at `lat, lon`; returns its id.
    pub fn node(&mut self, lat: f64, lon: f64) -> i64 {
        let id = self.id();
        self.data.add_node(id, lat, lon);
        id
    }

    /// Nodes of a closed rectangle about `w` m east-west and `h` m north-south, centred at
    /// `lat, lon` (placed with a rough spherical scale; tests measure exactly).
    pub fn rect(&mut self, lat: f64, lon: f64, w: f64, h: f64) -> Vec<i64> {
        let dlat = 0.5 * h / 111_132.0;
        let dlon = 0.5 * w / (111_320.0 * lat.to_radians().cos());
        let ids = vec![
            self.node(lat - dlat, lon - dlon),
            self.node(lat - dlat, lon + dlon),
            self.node(lat + dlat, lon + dlon),
            self.node(lat + dlat, lon - dlon),
        ];
        let mut ring = ids.clone();
        ring.push(ids[0]);
        ring
    }

    /// A way over `nodes` with `tags`; returns its id.
    pub fn way(&mut self, nodes: &[i64], tags: &[(&str, &str)]) -> i64 {
        let id = self.id();
        self.data.add_way(id, nodes, tags);
        id
    }

    /// A rectangular building; returns the way id.
    pub fn building(&mut self, lat: f64, lon: f64, w: f64, h: f64, tags: &[(&str, &str)]) -> i64 {
        let ring = self.rect(lat, lon, w, h);
        let mut all = vec![("building", "yes")];
        all.extend_from_slice(tags);
        self.way(&ring, &all)
    }
}
