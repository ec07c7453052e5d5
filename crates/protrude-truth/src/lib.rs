//! # protrude-truth
//!
//! The exact CPU reference for protrude, and the metrics that compare a rendered
//! [`Frame`](protrude::Frame) with it.
//!
//! - [`trace`] / [`trace_ray`] ([`tracer`]) intersect view rays **exactly** with the
//!   surface [`protrude::scene`] defines: nearest-texel columns with vertical walls,
//!   standing on the base polygon at `z = 0`, nothing outside the quad. There is no
//!   step count and no tolerance: the first intersection along each ray is computed in
//!   closed form, in `f64`, by walking the texel grid cell by cell. Images are
//!   **unlit**: a pixel's colour is the colour texture's bilinear sample at the hit's uv
//!   (walls included), the same rule every GPU method follows, so a difference in
//!   colour is a difference in *where* the ray landed. [`trace_with`] can paint walls
//!   with the facade atlas instead, as `protruded-steep` does. The scene's models
//!   ([`protrude::model`]) are intersected too ([`models`]): a triangle nearer than the
//!   volume's point shows, class [`protrude::PixelClass::Mesh`], in its own colour.
//! - [`compare`] ([`metrics`]) measures a frame against the reference: coverage
//!   (what each pixel shows), FLIP (how different it looks) and depth (whether what it
//!   shows is at the right distance).
//! - [`measure`] holds a method to the truth the way every report does: the truth in
//!   both colourings, the per-method report, the one median and the timing.

pub mod measure;
pub mod metrics;
pub mod models;
pub mod tracer;

pub use measure::{median, MethodReport, Timing, Truth};
pub use metrics::{compare, coverage_mismatch, overflow_recall, wall_flip_mean, Measured, Metrics, MetricsError};
pub use models::{ModelHit, ModelSet};
pub use tracer::{
    trace, trace_ray, trace_ray_over, trace_surface, trace_with, Heights, Hit, PixelRays, Surface, TilesetSurface,
    TraceOptions, MIN_WALL_STEP,
};
