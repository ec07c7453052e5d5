//! The parts of an import's report that every importer has, and the helpers that print
//! them the same way: the time each step took, the warnings, and the line naming the
//! files written. Each importer's report holds its own figures beside these.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How many warnings a report prints before summarising the rest ([`write_warnings`]).
pub const WARNINGS_SHOWN: usize = 12;

/// The time an import spent in each of its three steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Timings {
    /// Reading the input.
    pub read: Duration,
    /// Building the rasters (projecting, filling, rasterising, colouring).
    pub build: Duration,
    /// Writing the files.
    pub write: Duration,
}

impl Timings {
    /// The total time.
    pub fn total(&self) -> Duration {
        self.read + self.build + self.write
    }
}

impl fmt::Display for Timings {
    /// `time 1.23 s (read 0.50 s, build 0.70 s, write 0.03 s)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "time {:.2} s (read {:.2} s, build {:.2} s, write {:.2} s)",
            self.total().as_secs_f64(),
            self.read.as_secs_f64(),
            self.build.as_secs_f64(),
            self.write.as_secs_f64()
        )
    }
}

/// Prints the warnings of a report, indented under it: their count, the first
/// [`WARNINGS_SHOWN`], and how many more there are. Nothing when there are none.
pub fn write_warnings(f: &mut fmt::Formatter<'_>, warnings: &[String]) -> fmt::Result {
    if warnings.is_empty() {
        return Ok(());
    }
    writeln!(f, "  {} warnings:", warnings.len())?;
    for w in warnings.iter().take(WARNINGS_SHOWN) {
        writeln!(f, "    {w}")?;
    }
    if warnings.len() > WARNINGS_SHOWN {
        writeln!(f, "    ... and {} more", warnings.len() - WARNINGS_SHOWN)?;
    }
    Ok(())
}

/// The scene file among the `files` an import wrote into `out` (the first; `scene.toml`
/// in `out` if there are none), and the line that announces them:
/// `wrote OUT/scene.toml (OUT/heightmap.png, OUT/texture.png, OUT/facade.png)`.
pub fn wrote(files: &[PathBuf], out: &Path) -> (PathBuf, String) {
    let scene = files.first().cloned().unwrap_or_else(|| out.join(crate::scene::folder::SCENE_FILE));
    let others: Vec<String> = files.iter().skip(1).map(|f| f.display().to_string()).collect();
    let line = format!("wrote {} ({})", scene.display(), others.join(", "));
    (scene, line)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Shown<'a>(&'a [String]);

    impl fmt::Display for Shown<'_> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write_warnings(f, self.0)
        }
    }

    #[test]
    fn warnings_beyond_the_first_dozen_are_counted_not_shown() {
        assert_eq!(Shown(&[]).to_string(), "");
        let many: Vec<String> = (0..15).map(|k| format!("w{k}")).collect();
        let text = Shown(&many).to_string();
        assert!(text.starts_with("  15 warnings:\n    w0\n"), "{text}");
        assert!(text.contains("    w11\n") && !text.contains("w12"), "{text}");
        assert!(text.ends_with("    ... and 3 more\n"), "{text}");
    }

    #[test]
    fn times_and_files_print_as_the_importers_always_did() {
        let t = Timings { read: Duration::from_millis(500), build: Duration::from_millis(700), write: Duration::ZERO };
        assert_eq!(t.to_string(), "time 1.20 s (read 0.50 s, build 0.70 s, write 0.00 s)");
        let files = [PathBuf::from("o/scene.toml"), PathBuf::from("o/heightmap.png"), PathBuf::from("o/texture.png")];
        let (scene, line) = wrote(&files, Path::new("o"));
        assert_eq!(scene, PathBuf::from("o/scene.toml"));
        assert_eq!(line, "wrote o/scene.toml (o/heightmap.png, o/texture.png)");
        assert_eq!(wrote(&[], Path::new("o")).1, "wrote o/scene.toml ()");
    }
}
