//! Scratch folders: a fresh, empty folder per test, under the system's temporary folder.

use std::path::PathBuf;

/// A fresh, empty folder for one test's files: `protrude-PID-NAME` under the system's
/// temporary folder, emptied if a run before this one left it behind. The process id
/// keeps test binaries running side by side apart; `name` keeps the tests of one
/// binary apart, so give each test its own.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("cannot make scratch folder {}: {e}", dir.display()));
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scratch_folder_is_fresh_and_empty() {
        let dir = scratch("scratch-self-test");
        std::fs::write(dir.join("left-behind"), b"x").unwrap();
        let again = scratch("scratch-self-test");
        assert_eq!(dir, again);
        assert_eq!(std::fs::read_dir(&again).unwrap().count(), 0);
        std::fs::remove_dir_all(&again).unwrap();
    }
}
