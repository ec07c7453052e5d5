//! Scene folders: the names of their files, and writing one all at once. The files go
//! into a staging folder beside the target, which is renamed into place only when every
//! file is written, so a failed or interrupted import never leaves half a scene where
//! the scene should be. What the importers write into one is
//! [`crate::import::output`]'s.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The scene file's name in a scene folder.
pub const SCENE_FILE: &str = "scene.toml";
/// The heightmap's file name (16-bit greyscale PNG).
pub const HEIGHTMAP_FILE: &str = "heightmap.png";
/// The colour texture's file name (RGB8 PNG).
pub const TEXTURE_FILE: &str = "texture.png";
/// The facade map's file name (RGBA8 PNG).
pub const FACADE_FILE: &str = "facade.png";

/// A staging folder for a scene folder (see the module docs). Write the files into
/// [`StagedFolder::path`], then [`StagedFolder::commit`]; dropped without a commit, the
/// staging folder and what was written into it are removed.
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

/// Whether `path` is an existing folder with something in it (or an existing file):
/// what an importer must not replace unless told to.
pub fn is_occupied(path: &Path) -> bool {
    match std::fs::read_dir(path) {
        Ok(mut entries) => entries.next().is_some(),
        Err(_) => path.exists(),
    }
}

impl StagedFolder {
    /// Creates an empty staging folder beside `target` (its parent folders are created
    /// if needed). The target itself is not touched until [`StagedFolder::commit`].
    pub fn new(target: &Path) -> Result<Self> {
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|source| Error::Write { path: parent.clone(), source })?;
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|source| Error::Write { path: staging.clone(), source })?;
        }
        std::fs::create_dir(&staging).map_err(|source| Error::Write { path: staging.clone(), source })?;
        Ok(StagedFolder { target: target.to_owned(), staging, committed: false })
    }

    /// The staging folder to write the files into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Where the folder goes on [`StagedFolder::commit`].
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Renames the staging folder to the target. An existing target (the caller has
    /// decided it may be replaced) is moved aside first and removed after; if the rename
    /// fails, it is put back.
    pub fn commit(mut self) -> Result<PathBuf> {
        let fail = |path: &Path, source| Error::Write { path: path.to_owned(), source };
        let old = if self.target.exists() {
            let aside = self.staging.with_extension("old");
            std::fs::rename(&self.target, &aside).map_err(|e| fail(&self.target, e))?;
            Some(aside)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if let Some(aside) = &old {
                let _ = std::fs::rename(aside, &self.target);
            }
            return Err(fail(&self.target, e));
        }
        self.committed = true;
        if let Some(aside) = old {
            let removed = if aside.is_dir() { std::fs::remove_dir_all(&aside) } else { std::fs::remove_file(&aside) };
            removed.map_err(|e| fail(&aside, e))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude_test_support::scratch;

    #[test]
    fn a_commit_moves_the_files_into_place_and_replaces_an_old_folder() {
        let dir = scratch("scene-folder-commit");
        let target = dir.join("out/scene");
        let staged = StagedFolder::new(&target).unwrap();
        std::fs::write(staged.path().join("a.txt"), "new").unwrap();
        assert!(!target.exists(), "nothing appears before the commit");
        staged.commit().unwrap();
        assert_eq!(std::fs::read_to_string(target.join("a.txt")).unwrap(), "new");
        assert!(is_occupied(&target));
        let staged = StagedFolder::new(&target).unwrap();
        std::fs::write(staged.path().join("b.txt"), "newer").unwrap();
        staged.commit().unwrap();
        assert!(!target.join("a.txt").exists() && target.join("b.txt").exists());
        let left: Vec<_> = std::fs::read_dir(dir.join("out")).unwrap().collect();
        assert_eq!(left.len(), 1, "no staging folder is left beside the target");
    }

    #[test]
    fn a_folder_dropped_without_a_commit_leaves_nothing() {
        let dir = scratch("scene-folder-drop");
        let target = dir.join("scene");
        {
            let staged = StagedFolder::new(&target).unwrap();
            std::fs::write(staged.path().join("half.png"), "x").unwrap();
        }
        assert!(!target.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::create_dir(&target).unwrap();
        assert!(!is_occupied(&target), "an empty folder may be written into");
    }
}
