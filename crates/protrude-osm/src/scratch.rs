//! A scratch directory for what an import keeps on disk instead of in memory: the sorted
//! runs of the node join ([`crate::runs`], [`crate::resolve`]) and the features indexed by
//! place ([`crate::store`]).
//!
//! It lies in the system's temporary directory and is removed, with everything in it,
//! when the [`Scratch`] is dropped: on success, on failure (the error unwinds past it) and
//! on a panic alike.

use crate::error::{Error, Result};
use protrude::import::Error as ImportError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// Tells scratch directories of one process apart.
static NEXT: AtomicU64 = AtomicU64::new(0);

/// A directory of scratch files, removed when dropped.
#[derive(Debug)]
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// Creates a new, empty scratch directory in the system's temporary directory.
    pub fn new() -> Result<Scratch> {
        let base = std::env::temp_dir();
        let nanos = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
        let mut last = None;
        for _ in 0..16 {
            let n = NEXT.fetch_add(1, Ordering::Relaxed);
            let dir = base.join(format!("protrude-osm-{}-{n}-{nanos}", std::process::id()));
            match std::fs::create_dir(&dir) {
                Ok(()) => return Ok(Scratch { dir }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some((dir, e)),
                Err(error) => return Err(Error::from(ImportError::Io { path: dir, error })),
            }
        }
        let (path, error) = last.expect("16 tries made");
        Err(Error::from(ImportError::Io { path, error }))
    }

    /// The path of the scratch file `name`.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// An error on scratch file `path` as the importer's error, naming the file.
pub(crate) fn scratch_error(path: &Path, error: std::io::Error) -> Error {
    Error::from(ImportError::Io { path: path.to_owned(), error })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scratch_directory_is_removed_with_its_files() {
        let (a, b) = (Scratch::new().unwrap(), Scratch::new().unwrap());
        assert_ne!(a.path(), b.path());
        std::fs::write(a.file("x"), b"data").unwrap();
        let dir = a.path().to_owned();
        drop(a);
        assert!(!dir.exists());
        assert!(b.path().is_dir());
    }
}
