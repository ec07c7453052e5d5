//! The internal render resolution: a fraction of the window, lowered automatically
//! when frames are slow.
//!
//! On a software rasteriser (lavapipe, llvmpipe) the per-pixel ray search costs
//! tens of milliseconds per megapixel, so the scene is drawn at a reduced size and
//! stretched to the window; the panel and its text are always drawn at full size.

use protrude::ImageSize;

/// The smallest render scale accepted.
pub const MIN_SCALE: f32 = 0.1;
/// The smallest scale the automatic control goes down to: below it a frame costs
/// little more than the fixed per-pass overhead anyway, and the image is mush.
pub const MIN_AUTO_SCALE: f32 = 0.2;
/// Scales are kept on a grid of this step, so the targets are not rebuilt for
/// every small change.
const STEP: f32 = 0.05;

/// The render scale and its automatic control.
#[derive(Clone, Debug)]
pub struct RenderScale {
    /// The fraction of the window's width and height the scene is drawn at.
    pub value: f32,
    /// Whether the scale follows the frame time.
    pub auto: bool,
    /// The time the automatic control aims for, in milliseconds.
    pub budget_ms: f32,
    /// Smoothed frame time.
    smoothed_ms: Option<f32>,
    samples_since_change: u32,
}

impl RenderScale {
    /// A scale starting at `value` (clamped to `MIN_SCALE..=1`).
    pub fn new(value: f32, auto: bool, budget_ms: f32) -> Self {
        RenderScale {
            value: quantise(value),
            auto,
            budget_ms: budget_ms.max(1.0),
            smoothed_ms: None,
            samples_since_change: 0,
        }
    }

    /// The size to draw at for a window of `window` pixels.
    pub fn internal_size(&self, window: ImageSize) -> ImageSize {
        let side = |s: u32| ((s as f32 * self.value).round() as u32).clamp(1, s.max(1));
        ImageSize { width: side(window.width), height: side(window.height) }
    }

    /// Feeds one measured time (the method pass's GPU time, or a frame interval);
    /// in auto mode, once `settle` samples have been taken at the current scale,
    /// lowers the scale when the smoothed time is well over the budget and raises it
    /// when well under. Returns whether the scale changed.
    pub fn observe(&mut self, ms: f32, settle: u32) -> bool {
        if !ms.is_finite() || ms <= 0.0 {
            return false;
        }
        let s = match self.smoothed_ms {
            Some(s) => 0.6 * s + 0.4 * ms,
            None => ms,
        };
        self.smoothed_ms = Some(s);
        self.samples_since_change += 1;
        if !self.auto || self.samples_since_change < settle.max(1) {
            return false;
        }
        // Time grows with the pixel count, i.e. with the square of the scale.
        let wanted = if s > 1.2 * self.budget_ms {
            self.value * (self.budget_ms / s).sqrt().max(0.7)
        } else if s < 0.6 * self.budget_ms {
            // At least one grid step up: 0.20 x 1.1 rounds back to 0.20 on the grid.
            (self.value * 1.1).max(self.value + STEP)
        } else {
            return false;
        };
        let new = quantise(wanted).max(MIN_AUTO_SCALE.min(self.value));
        if new == self.value {
            return false;
        }
        self.value = new;
        self.smoothed_ms = None;
        self.samples_since_change = 0;
        true
    }

    /// Sets the scale by hand (from the slider).
    pub fn set(&mut self, value: f32) {
        self.value = quantise(value);
        self.smoothed_ms = None;
        self.samples_since_change = 0;
    }
}

fn quantise(v: f32) -> f32 {
    let v = if v.is_finite() { v } else { 1.0 };
    ((v / STEP).round() * STEP).clamp(MIN_SCALE, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_internal_size_follows_the_scale_and_never_vanishes() {
        let w = ImageSize::new(800, 600).unwrap();
        assert_eq!(RenderScale::new(0.5, false, 40.0).internal_size(w), ImageSize::new(400, 300).unwrap());
        assert_eq!(RenderScale::new(1.0, false, 40.0).internal_size(w), w);
        let tiny = ImageSize::new(3, 2).unwrap();
        let s = RenderScale::new(0.1, false, 40.0).internal_size(tiny);
        assert!(s.width >= 1 && s.height >= 1);
    }

    #[test]
    fn slow_frames_lower_the_scale_and_fast_ones_raise_it() {
        let mut s = RenderScale::new(1.0, true, 40.0);
        for _ in 0..3 {
            s.observe(160.0, 3);
        }
        assert!(s.value < 1.0 && s.value >= 0.7 - 1e-6, "{}", s.value);
        let low = s.value;
        for _ in 0..3 {
            s.observe(5.0, 3);
        }
        assert!(s.value > low);
        for _ in 0..200 {
            s.observe(1000.0, 1);
        }
        assert!((s.value - MIN_AUTO_SCALE).abs() < 1e-6, "auto stops at {MIN_AUTO_SCALE}: {}", s.value);
    }

    #[test]
    fn cheap_frames_raise_the_scale_back_to_one_from_the_bottom() {
        let mut s = RenderScale::new(MIN_AUTO_SCALE, true, 20.0);
        for _ in 0..100 {
            s.observe(2.5, 2);
        }
        assert_eq!(s.value, 1.0, "2.5 ms frames at a 20 ms budget go back to full resolution");
    }

    #[test]
    fn manual_mode_and_bad_times_change_nothing() {
        let mut s = RenderScale::new(0.5, false, 40.0);
        for _ in 0..50 {
            assert!(!s.observe(500.0, 1));
        }
        assert_eq!(s.value, 0.5);
        let mut s = RenderScale::new(0.5, true, 40.0);
        assert!(!s.observe(f32::NAN, 1));
        assert!(!s.observe(-1.0, 1));
        assert_eq!(RenderScale::new(f32::NAN, true, 40.0).value, 1.0);
        assert_eq!(RenderScale::new(0.0, true, 40.0).value, MIN_SCALE);
    }
}
