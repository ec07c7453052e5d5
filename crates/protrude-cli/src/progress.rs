//! Progress bars for the importers: one bar per stage on stderr (drawn only when stderr
//! is a terminal), replaced when the stage changes.

use indicatif::{ProgressBar, ProgressStyle};

/// The bar of the current stage.
#[derive(Default)]
pub struct StageBars {
    current: Option<(String, ProgressBar)>,
}

impl StageBars {
    /// Shows `done` of `total` for the stage named `stage`, counted in bytes or in units.
    pub fn update(&mut self, stage: &str, bytes: bool, done: u64, total: u64) {
        if self.current.as_ref().map(|(s, _)| s.as_str()) != Some(stage) {
            if let Some((_, old)) = self.current.take() {
                old.finish_and_clear();
            }
            let template = if bytes {
                "{msg:24} [{bar:40}] {binary_bytes}/{binary_total_bytes}"
            } else {
                "{msg:24} [{bar:40}] {pos}/{len}"
            };
            let style = ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar());
            let bar = ProgressBar::new(total).with_style(style).with_message(stage.to_owned());
            self.current = Some((stage.to_owned(), bar));
        }
        if let Some((_, bar)) = &self.current {
            bar.set_length(total);
            bar.set_position(done);
        }
    }

    /// Clears the last bar.
    pub fn finish(self) {
        if let Some((_, bar)) = self.current {
            bar.finish_and_clear();
        }
    }
}
