//! Sharp when still, responsive when moving: which kind of frame to draw next.
//!
//! While the view changes, frames are drawn at the automatic render scale. Once it
//! has not changed for [`STILL_AFTER`], the next frame is drawn at the window's full
//! resolution; with the exact method (`protruded-exact`, whose pixels are point
//! samples of the exact surface) a few more follow, each with the camera shifted by
//! a sub-pixel offset, and the viewer shows their running mean: anti-aliasing by
//! accumulation, as a path tracer's viewer does when the camera rests.

use glam::Vec2;
use protrude::{Camera, ImageSize, Method, RenderSettings};
use std::time::{Duration, Instant};

/// How long the view must rest before it is refined.
pub const STILL_AFTER: Duration = Duration::from_millis(150);
/// Samples per pixel a still view of the exact method is refined to (the
/// full-resolution frame is the first).
pub const SAMPLES: u32 = 5;
/// The sub-pixel offsets of samples 2.. (pixels, from the pixel centre): a rotated
/// grid, which covers edges of every direction with few samples.
const JITTER: [[f32; 2]; 4] = [[-0.125, -0.375], [0.375, -0.125], [0.125, 0.375], [-0.375, 0.125]];

/// Everything a frame's image depends on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FrameKey {
    pub camera: Camera,
    pub method: Method,
    pub settings: RenderSettings,
    pub height_scale: f32,
    pub window: ImageSize,
    /// The ground's generation (a streamed tileset's tile writes change the image).
    pub ground: u64,
}

/// The frame to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Pass {
    /// At the render scale: the view is changing.
    Moving,
    /// At full resolution, the `n`-th sample of the mean (`n` = 1: the first,
    /// unjittered), shifted by `jitter` pixels.
    Full { n: u32, jitter: Vec2 },
    /// Nothing new to draw: the display already holds the refined view.
    Done,
}

/// The refinement state of the view shown.
#[derive(Clone, Debug)]
pub(crate) struct Refiner {
    key: Option<FrameKey>,
    changed_at: Option<Instant>,
    /// Full-resolution samples drawn of this view.
    samples: u32,
    /// Samples wanted for this view's method.
    wanted: u32,
}

impl Default for Refiner {
    fn default() -> Self {
        Refiner { key: None, changed_at: None, samples: 0, wanted: 1 }
    }
}

impl Refiner {
    /// The frame to draw at `now` of the view `key`; `busy`: something is moving it
    /// (a key held, a drag, a damped zoom), so it is not to be refined yet.
    pub fn plan(&mut self, key: FrameKey, now: Instant, busy: bool) -> Pass {
        if self.key != Some(key) || busy {
            self.key = Some(key);
            self.changed_at = Some(now);
            self.samples = 0;
            self.wanted = if key.method == Method::ProtrudedExact { SAMPLES } else { 1 };
            return Pass::Moving;
        }
        if self.changed_at.is_some_and(|t| now.saturating_duration_since(t) < STILL_AFTER) {
            return if self.samples == 0 { Pass::Moving } else { Pass::Done };
        }
        if self.samples >= self.wanted {
            return Pass::Done;
        }
        self.samples += 1;
        let jitter = match self.samples {
            1 => Vec2::ZERO,
            n => Vec2::from(JITTER[(n as usize - 2) % JITTER.len()]),
        };
        Pass::Full { n: self.samples, jitter }
    }

    /// When the next frame is wanted for the refinement, if it is not done: once
    /// the view has rested, or straight away while samples are being added.
    pub fn next_frame(&self) -> Option<Instant> {
        let changed_at = self.changed_at?;
        if self.samples >= self.wanted {
            return None;
        }
        Some(if self.samples == 0 { changed_at + STILL_AFTER } else { changed_at })
    }

    /// Full-resolution samples of the view shown so far (0 while it moves).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Whether the view shown is refined as far as it will be.
    pub fn done(&self) -> bool {
        self.samples >= self.wanted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(method: Method, x: f32) -> FrameKey {
        FrameKey {
            camera: Camera::new(glam::Vec3::new(x, -3.0, 2.0), glam::Vec3::ZERO, 45.0).unwrap(),
            method,
            settings: RenderSettings::default(),
            height_scale: 0.5,
            window: ImageSize::new(64, 48).unwrap(),
            ground: 0,
        }
    }

    #[test]
    fn a_still_view_refines_to_full_resolution_then_to_several_samples() {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut r = Refiner::default();
        assert_eq!(r.plan(key(Method::ProtrudedExact, 0.0), at(0), false), Pass::Moving);
        assert_eq!(r.next_frame(), Some(at(0) + STILL_AFTER));
        assert_eq!(r.plan(key(Method::ProtrudedExact, 0.0), at(50), false), Pass::Moving, "not rested yet");
        let mut jitters = Vec::new();
        for k in 0..SAMPLES {
            match r.plan(key(Method::ProtrudedExact, 0.0), at(200 + k as u64), false) {
                Pass::Full { n, jitter } => {
                    assert_eq!(n, k + 1);
                    jitters.push(jitter);
                }
                other => panic!("{other:?}"),
            }
        }
        assert_eq!(jitters[0], Vec2::ZERO, "the first full frame is the plain one");
        assert!(jitters[1..].iter().all(|j| j.abs().max_element() < 0.5 && *j != Vec2::ZERO));
        assert!(r.done() && r.next_frame().is_none());
        assert_eq!(r.plan(key(Method::ProtrudedExact, 0.0), at(300), false), Pass::Done);
        // Moving again starts over; other methods stop at one full frame.
        assert_eq!(r.plan(key(Method::ProtrudedExact, 1.0), at(400), false), Pass::Moving);
        assert_eq!(r.plan(key(Method::Relief, 1.0), at(600), false), Pass::Moving);
        assert!(matches!(r.plan(key(Method::Relief, 1.0), at(800), false), Pass::Full { n: 1, .. }));
        assert_eq!(r.plan(key(Method::Relief, 1.0), at(900), false), Pass::Done);
        assert_eq!(r.plan(key(Method::Relief, 1.0), at(1000), true), Pass::Moving, "busy: moving");
    }
}
