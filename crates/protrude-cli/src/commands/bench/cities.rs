//! The generated cities the streaming benchmarks draw ([`super::areas`],
//! [`super::area_truth`]): one tileset a size, built once under `OUT/areas` and kept.

use anyhow::{bail, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The tileset of the `km` city under `out`.
pub fn city_tileset_path(out: &Path, km: u32) -> PathBuf {
    out.join("areas").join(format!("city-{km}km.pmtiles"))
}

/// The tileset of the `km` city under `out`, built by `exe` (`protrude tiles build`)
/// where it is missing.
pub fn city_tileset(exe: &Path, out: &Path, km: u32) -> Result<PathBuf> {
    let path = city_tileset_path(out, km);
    if !path.exists() {
        eprintln!("building the {km} km city's tileset into {}", path.display());
        let status = Command::new(exe)
            .args(["tiles", "build", "city", "--city-km", &km.to_string(), "--out"])
            .arg(&path)
            .status()?;
        if !status.success() {
            bail!("building {} failed", path.display());
        }
    }
    Ok(path)
}
