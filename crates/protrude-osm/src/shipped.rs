//! The OpenStreetMap extract shipped with the repository: central Helsinki
//! (`data/helsinki.osm.pbf`, © OpenStreetMap contributors, ODbL 1.0), the real city the
//! figures, the benchmarks and the tests draw. Found beside this crate's sources, or
//! under the working folder when the binary runs from elsewhere.

use crate::{build_city, pbf, ImportOptions, Result};
use protrude::Scene;
use std::path::PathBuf;

/// Where the shipped extract is, relative to the repository's root.
pub const HELSINKI_PBF: &str = "data/helsinki.osm.pbf";

/// The shipped extract's path: beside this crate's sources if it is there, else
/// [`HELSINKI_PBF`] under the working folder.
pub fn helsinki_path() -> PathBuf {
    let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..").join(HELSINKI_PBF);
    if beside.exists() {
        beside
    } else {
        PathBuf::from(HELSINKI_PBF)
    }
}

/// The shipped extract imported at the default options, in memory (no scene folder).
pub fn helsinki_scene() -> Result<Scene> {
    let data = pbf::read(&helsinki_path(), &mut |_| {})?;
    let city = build_city(&data, &ImportOptions::default(), &mut |_| {})?;
    city.to_scene()
}
