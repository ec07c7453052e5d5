//! Frame timing: the interval from one frame to the next, the CPU time a frame
//! takes, and the method pass's GPU time; smoothed for the panel, averaged for the
//! report.
//!
//! The numbers only: what they steer (the automatic render scale) and where they
//! are shown (the panel) is the app's.

use std::time::{Duration, Instant};

/// Read the method pass's GPU time back every this many frames.
const GPU_TIME_EVERY: u64 = 5;
/// Read it back at least this often, however few frames are drawn.
const GPU_TIME_MAX_AGE: Duration = Duration::from_millis(500);
/// GPU time samples the automatic render scale takes at one scale before changing it.
pub(crate) const SETTLE_GPU_SAMPLES: u32 = 2;
/// Frame intervals it takes instead where there are no timestamp queries.
pub(crate) const SETTLE_FRAMES: u32 = 8;
/// Frames left out of the report's means: the first ones compile pipelines and
/// fill caches.
const WARM_UP_FRAMES: u64 = 5;

/// The CPU time of one frame: the time since it started, less the waits it was
/// told of (for a swapchain image; inside a submit, where lavapipe finishes earlier
/// GPU work).
pub(crate) struct CpuClock {
    start: Instant,
    waited: Duration,
}

impl CpuClock {
    /// A clock for a frame that started at `start`.
    pub fn new(start: Instant) -> Self {
        CpuClock { start, waited: Duration::ZERO }
    }

    /// Runs `wait`, a wait that is not CPU work, and leaves its time out.
    pub fn wait<T>(&mut self, wait: impl FnOnce() -> T) -> T {
        let begun = Instant::now();
        let out = wait();
        self.waited += begun.elapsed();
        out
    }

    /// The CPU time so far, ms.
    pub fn ms(&self) -> f64 {
        self.start.elapsed().saturating_sub(self.waited).as_secs_f64() * 1e3
    }
}

/// A running mean.
#[derive(Clone, Copy, Debug, Default)]
struct Mean {
    sum: f64,
    n: u64,
}

impl Mean {
    fn add(&mut self, value: f64) {
        self.sum += value;
        self.n += 1;
    }

    fn get(self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

/// The frames drawn and their times.
#[derive(Debug, Default)]
pub(crate) struct FrameTimer {
    frames: u64,
    last_frame_at: Option<Instant>,
    last_gpu_read: Option<Instant>,
    /// Whether the last frame was to be followed straight away, so the interval to
    /// the next measures drawing, not waiting for input.
    busy: bool,
    frame_ms: Option<f32>,
    cpu_ms: f32,
    mean_frame_ms: Mean,
    mean_cpu_ms: Mean,
    mean_gpu_ms: Mean,
}

impl FrameTimer {
    /// Frames drawn so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Seconds from the end of the last frame to `now` (0 before the first): the
    /// time step of damped motion (key motion is timed by the keys' own clock).
    pub fn since_last(&self, now: Instant) -> f32 {
        self.last_frame_at.map(|t| (now - t).as_secs_f32()).unwrap_or(0.0)
    }

    /// Whether a frame starting at `now` should read an earlier frame's GPU time:
    /// every [`GPU_TIME_EVERY`] frames, and when the last reading is old.
    pub fn gpu_time_due(&self, now: Instant) -> bool {
        self.frames.is_multiple_of(GPU_TIME_EVERY) || self.last_gpu_read.is_none_or(|t| now - t > GPU_TIME_MAX_AGE)
    }

    /// Notes a reading of the GPU time taken at `at`, which may have failed or
    /// found nothing. Returns the time in ms where there is one to use (a positive
    /// one), and the error as it came.
    pub fn gpu_time<E>(&mut self, at: Instant, read: Result<Option<f64>, E>) -> Result<Option<f64>, E> {
        self.last_gpu_read = Some(at);
        let ms = read?.filter(|&ms| ms > 0.0);
        if let Some(ms) = ms {
            self.mean_gpu_ms.add(ms);
        }
        Ok(ms)
    }

    /// Counts a frame that started at `start` and ended at `now` after `cpu_ms` of
    /// CPU time; `busy`: the next frame is to follow straight away. Returns the
    /// interval since the last frame where it measures drawing (the last frame was
    /// busy), ms. The panel's frame time is that interval, or for a frame drawn on
    /// demand after a wait, the frame's own time from start to end (what the frame
    /// cost; the wait before it is not drawing).
    pub fn frame_done(&mut self, start: Instant, now: Instant, cpu_ms: f64, busy: bool) -> Option<f32> {
        self.frames += 1;
        let warm = self.frames > WARM_UP_FRAMES;
        let interval = self.last_frame_at.filter(|_| self.busy).map(|last| (now - last).as_secs_f64() * 1e3);
        if let Some(ms) = interval {
            if warm {
                self.mean_frame_ms.add(ms);
            }
        }
        let shown = interval.unwrap_or_else(|| now.saturating_duration_since(start).as_secs_f64() * 1e3) as f32;
        self.frame_ms = Some(match self.frame_ms {
            Some(old) if interval.is_some() => smooth(old, shown),
            _ => shown,
        });
        self.cpu_ms = smooth(self.cpu_ms, cpu_ms as f32);
        if warm {
            self.mean_cpu_ms.add(cpu_ms);
        }
        self.last_frame_at = Some(now);
        self.busy = busy;
        interval.map(|ms| ms as f32)
    }

    /// The frame time, smoothed while frames follow each other, ms; `None` before
    /// the first frame.
    pub fn frame_ms(&self) -> Option<f32> {
        self.frame_ms
    }

    /// The CPU time per frame, smoothed, ms.
    pub fn cpu_ms(&self) -> f32 {
        self.cpu_ms
    }

    /// The mean frame interval after the warm-up frames, ms.
    pub fn mean_frame_ms(&self) -> Option<f64> {
        self.mean_frame_ms.get()
    }

    /// The mean CPU time per frame after the warm-up frames, ms.
    pub fn mean_cpu_ms(&self) -> Option<f64> {
        self.mean_cpu_ms.get()
    }

    /// The mean GPU time of the readings taken, ms.
    pub fn mean_gpu_ms(&self) -> Option<f64> {
        self.mean_gpu_ms.get()
    }
}

/// An exponential moving average; the first value (`old` still 0) is taken as is.
fn smooth(old: f32, new: f32) -> f32 {
    if old > 0.0 {
        0.8 * old + 0.2 * new
    } else {
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_count_only_after_busy_frames_and_means_skip_the_warm_up() {
        let mut timer = FrameTimer::default();
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        assert_eq!(timer.frame_done(at(0), at(0), 1.0, false), None, "no interval before the first frame");
        assert_eq!(timer.frame_done(at(990), at(1000), 1.0, true), None, "the last frame waited for input");
        let ms = timer.frame_done(at(1000), at(1010), 1.0, true).unwrap();
        assert!((ms - 10.0).abs() < 1e-3, "{ms}");
        assert_eq!(timer.frames(), 3);
        assert_eq!(timer.mean_frame_ms(), None, "warm-up frames are not averaged");
        for i in 0..4 {
            timer.frame_done(at(1010 + 10 * i), at(1020 + 10 * i), 2.0, true);
        }
        assert_eq!(timer.mean_cpu_ms(), Some(2.0));
        assert!((timer.mean_frame_ms().unwrap() - 10.0).abs() < 1e-6);
        assert!(timer.cpu_ms() > 1.0 && timer.cpu_ms() < 2.0, "smoothed: {}", timer.cpu_ms());
    }

    #[test]
    fn the_frame_time_is_known_from_the_first_frame_and_follows_frames_on_demand() {
        let mut timer = FrameTimer::default();
        assert_eq!(timer.frame_ms(), None, "nothing to show before a frame");
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        timer.frame_done(at(0), at(40), 1.0, false);
        assert!((timer.frame_ms().unwrap() - 40.0).abs() < 1e-3, "the first frame's own time");
        // Frames on demand, seconds apart: each shows its own cost, not the wait.
        timer.frame_done(at(5000), at(5012), 1.0, false);
        assert!((timer.frame_ms().unwrap() - 12.0).abs() < 1e-3, "{:?}", timer.frame_ms());
        timer.frame_done(at(9000), at(9030), 1.0, false);
        assert!((timer.frame_ms().unwrap() - 30.0).abs() < 1e-3, "{:?}", timer.frame_ms());
    }

    #[test]
    fn gpu_times_are_read_now_and_then_and_only_positive_ones_count() {
        let mut timer = FrameTimer::default();
        let t0 = Instant::now();
        assert!(timer.gpu_time_due(t0), "due at the start");
        assert_eq!(timer.gpu_time::<()>(t0, Ok(Some(0.0))), Ok(None));
        timer.frame_done(t0, t0, 1.0, true);
        assert!(!timer.gpu_time_due(t0), "just read, frame 1");
        assert!(timer.gpu_time_due(t0 + Duration::from_secs(1)), "an old reading is due again");
        assert_eq!(timer.gpu_time(t0, Err("lost")), Err("lost"));
        assert_eq!(timer.gpu_time::<()>(t0, Ok(Some(4.0))), Ok(Some(4.0)));
        assert_eq!(timer.mean_gpu_ms(), Some(4.0));
    }

    #[test]
    fn cpu_time_leaves_the_waits_out() {
        let start = Instant::now();
        let mut clock = CpuClock::new(start);
        clock.wait(|| std::thread::sleep(Duration::from_millis(30)));
        assert!(clock.ms() < 25.0, "{}", clock.ms());
    }
}
