//! What `protrude bench` measures and writes, apart from the command that runs it:
//!
//! - [`contenders`]: the methods and settings timed, and the two references the
//!   ratios are taken to (`protruded-aux` at the paper's 50+8 steps, and `mesh`);
//! - [`timing`]: timing one contender's frames, and the coverage mismatch;
//! - [`report`]: the rows, the ratios, and the per-view summary the charts show;
//! - [`table`], [`markdown`] and [`charts`]: the printed table, `bench.md`, and the
//!   two SVG charts.

pub mod charts;
pub mod contenders;
pub mod markdown;
pub mod report;
pub mod table;
pub mod timing;
