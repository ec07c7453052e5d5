//! Children's quarters kept on disk while their siblings are built.
//!
//! A parent waits for its four children, so a depth-first build holds the quarters of
//! up to three finished children on every level of a thread's path: about 4 MiB a
//! level and a thread at 512² tiles, one level more each time the area's side doubles.
//! The quarters of children at [`SPILL_LEVEL`] or above (one tile in sixteen) are
//! written to a scratch file beside the output instead, and read back when their parent
//! is assembled; so what a thread holds in memory is bounded by the levels below, not
//! by the area, for the price of writing and reading a sixteenth of the tiles' quarters.

use crate::levels::Quarter;
use crate::TilesError;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::PathBuf;

/// Quarters of children at this level or above are spilled to disk.
pub(crate) const SPILL_LEVEL: u8 = 2;

/// A finished child's quarter until its parent is assembled.
pub(crate) enum Held {
    /// Kept in memory.
    Memory(Quarter),
    /// Written to a scratch file.
    Disk(Spilled),
}

/// A quarter's shape, kept in memory; its texels are in the file at `path`, which is
/// removed when this is dropped.
pub(crate) struct Spilled {
    path: PathBuf,
    side: usize,
    valid: (usize, usize),
    colour_len: usize,
    has_facade: bool,
}

impl Held {
    /// Writes `quarter` to the scratch file `path`.
    pub fn spill(quarter: Quarter, path: PathBuf) -> Result<Held, TilesError> {
        let spilled = Spilled {
            path,
            side: quarter.side,
            valid: quarter.valid,
            colour_len: quarter.colour.len(),
            has_facade: quarter.facade.is_some(),
        };
        write_texels(&spilled.path, &quarter)
            .map_err(|source| TilesError::Io { path: spilled.path.clone(), source })?;
        Ok(Held::Disk(spilled))
    }

    /// The quarter, read back if it was spilled (its file then removed).
    pub fn into_quarter(self) -> Result<Quarter, TilesError> {
        match self {
            Held::Memory(quarter) => Ok(quarter),
            Held::Disk(spilled) => {
                read_texels(&spilled).map_err(|source| TilesError::Io { path: spilled.path.clone(), source })
            }
        }
    }
}

impl Drop for Spilled {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Writes a quarter's texels: maximum and mean heights (little-endian), colour, facade.
fn write_texels(path: &PathBuf, q: &Quarter) -> std::io::Result<()> {
    let mut out = BufWriter::new(File::create(path)?);
    for v in q.max.iter().chain(&q.mean) {
        out.write_all(&v.to_le_bytes())?;
    }
    out.write_all(q.colour.as_flattened())?;
    if let Some(facade) = &q.facade {
        out.write_all(facade.as_flattened())?;
    }
    out.flush()
}

/// Reads back what [`write_texels`] wrote.
fn read_texels(s: &Spilled) -> std::io::Result<Quarter> {
    let mut file = BufReader::new(File::open(&s.path)?);
    let n = s.side * s.side;
    let mut heights = vec![0u8; 4 * n];
    file.read_exact(&mut heights)?;
    let mut values = heights.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]));
    let max: Vec<u16> = values.by_ref().take(n).collect();
    let mean: Vec<u16> = values.collect();
    let mut colour = vec![[0u8; 3]; s.colour_len];
    file.read_exact(colour.as_flattened_mut())?;
    let facade = if s.has_facade {
        let mut facade = vec![[0u8; 4]; n];
        file.read_exact(facade.as_flattened_mut())?;
        Some(facade)
    } else {
        None
    };
    Ok(Quarter { side: s.side, valid: s.valid, max, mean, colour, facade })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spilled_quarter_comes_back_as_it_was_and_leaves_no_file() {
        let (side, n) = (8, 64);
        let quarter = || Quarter {
            side,
            valid: (5, 7),
            max: (0..n).map(|k| k as u16 * 1000).collect(),
            mean: (0..n).map(|k| 65535 - k as u16).collect(),
            colour: (0..4 * n).map(|k| [k as u8, (k / 3) as u8, 7]).collect(),
            facade: Some((0..n).map(|k| [k as u8, 1, 2, 255]).collect()),
        };
        let path = std::env::temp_dir().join(format!("protrude-spill-test-{}", std::process::id()));
        let held = Held::spill(quarter(), path.clone()).unwrap();
        assert!(path.exists());
        let back = held.into_quarter().unwrap();
        assert!(!path.exists(), "the scratch file is removed once read");
        let q = quarter();
        assert_eq!((back.side, back.valid), (q.side, q.valid));
        assert_eq!((back.max, back.mean, back.colour, back.facade), (q.max, q.mean, q.colour, q.facade));
    }
}
