//! The region-wide statistics of a mosaic, from one pass over its samples: the lowest
//! and highest elevation and a histogram for the ground percentile, without holding
//! the area.
//!
//! The histogram's bins are whole centimetres times a power of two, counted from 0 m: a
//! sample of `v` metres falls in bin `floor(100 v) >> k`. It starts at `k = 0` and
//! doubles its bins (merging pairs) whenever the samples seen span more than
//! [`BINS`] of them, so its final bins depend only on the lowest and highest sample and
//! its counts only on the samples, never on the order they came in: a mosaic of pieces
//! and one file of the same samples get the same ground level to the last bit.

use super::grid::Rect;
use super::layer::Layer;
use crate::error::{Error, Result};
use crate::progress::{Progress, Stage};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

/// The most bins the histogram holds (their width doubles to keep within it).
pub const BINS: usize = 1 << 18;

/// Counts of elevations in bins of `2^k` centimetres (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct Histogram {
    /// `k`: bins are `2^k` cm wide.
    shift: u32,
    /// The absolute bin index of `bins[0]`.
    start: i64,
    bins: Vec<u64>,
    /// Elevations counted.
    pub count: u64,
    /// The lowest and highest elevation counted, metres.
    pub range: (f32, f32),
}

impl Histogram {
    /// An empty histogram.
    pub fn new() -> Self {
        Histogram { shift: 0, start: 0, bins: Vec::new(), count: 0, range: (f32::MAX, f32::MIN) }
    }

    /// Counts an elevation of `v` metres (finite).
    pub fn add(&mut self, v: f32) {
        let cm = (v as f64 * 100.0).floor() as i64;
        let b = (cm >> self.shift) - self.start;
        if self.bins.is_empty() || b < 0 || b >= self.bins.len() as i64 {
            self.make_room(cm);
        }
        let b = ((cm >> self.shift) - self.start) as usize;
        self.bins[b] += 1;
        self.count += 1;
        self.range = (self.range.0.min(v), self.range.1.max(v));
    }

    /// Widens the bins and moves the window so that centimetre `cm` and every sample
    /// counted fit.
    fn make_room(&mut self, cm: i64) {
        self.make_room_for(cm, cm, self.shift)
    }

    /// Widens the bins to at least `2^least` cm and moves the window so that the
    /// centimetres `lo_cm..=hi_cm` and every sample counted fit.
    fn make_room_for(&mut self, lo_cm: i64, hi_cm: i64, least: u32) {
        let (lo, hi) = (lo_cm >> self.shift, hi_cm >> self.shift);
        let occupied = self.bins.iter().position(|&c| c > 0).zip(self.bins.iter().rposition(|&c| c > 0));
        let (lo, hi) = match occupied {
            Some((first, last)) => ((self.start + first as i64).min(lo), (self.start + last as i64).max(hi)),
            None => (lo, hi),
        };
        let mut grow = least.saturating_sub(self.shift);
        while (hi >> grow) - (lo >> grow) >= BINS as i64 {
            grow += 1;
        }
        // The span centred in the window, so that nearby samples need no move.
        let span = (hi >> grow) - (lo >> grow) + 1;
        let start = (lo >> grow) - (BINS as i64 - span) / 2;
        let mut bins = vec![0u64; BINS];
        for (k, &c) in self.bins.iter().enumerate() {
            if c > 0 {
                bins[(((self.start + k as i64) >> grow) - start) as usize] += c;
            }
        }
        (self.shift, self.start, self.bins) = (self.shift + grow, start, bins);
    }

    /// Adds the counts of `other`: the histogram of all the samples, the same as if
    /// they had been counted here one by one.
    pub fn merge(&mut self, other: &Histogram) {
        let Some((first, last)) = other.bins.iter().position(|&c| c > 0).zip(other.bins.iter().rposition(|&c| c > 0))
        else {
            return;
        };
        // Bins at least as wide as the other's, holding both its ends.
        let (lo, hi) = ((other.start + first as i64) << other.shift, (other.start + last as i64) << other.shift);
        self.make_room_for(lo, hi, other.shift);
        let down = self.shift - other.shift;
        for (b, &c) in other.bins.iter().enumerate() {
            if c > 0 {
                self.bins[(((other.start + b as i64) >> down) - self.start) as usize] += c;
            }
        }
        self.count += other.count;
        self.range = (self.range.0.min(other.range.0), self.range.1.max(other.range.1));
    }

    /// The non-empty bins: absolute index and count.
    #[cfg(test)]
    fn counts(&self) -> Vec<(i64, u64)> {
        self.bins.iter().enumerate().filter(|(_, &c)| c > 0).map(|(k, &c)| (self.start + k as i64, c)).collect()
    }

    /// The elevation at percentile `p` (0..=100): the lower edge of the bin holding the
    /// sample of that rank, within the range counted; `None` when nothing was counted.
    pub fn percentile(&self, p: f64) -> Option<f64> {
        if self.count == 0 {
            return None;
        }
        let (lo, hi) = (self.range.0 as f64, self.range.1 as f64);
        let rank = ((p.clamp(0.0, 100.0) / 100.0) * (self.count - 1) as f64).round() as u64;
        let mut seen = 0u64;
        for (k, &c) in self.bins.iter().enumerate() {
            if seen + c > rank {
                let edge = ((self.start + k as i64) << self.shift) as f64 / 100.0;
                return Some(edge.clamp(lo, hi));
            }
            seen += c;
        }
        Some(hi)
    }

    /// Elevations counted in bins that lie wholly below `m` metres.
    pub fn below(&self, m: f64) -> u64 {
        let mut n = 0;
        for (k, &c) in self.bins.iter().enumerate() {
            let top = ((self.start + k as i64 + 1) << self.shift) as f64 / 100.0;
            if top > m {
                break;
            }
            n += c;
        }
        n
    }
}

/// What one pass over the elevation files found.
#[derive(Clone, Debug)]
pub(crate) struct Survey {
    /// The elevations of the texels (each counted once: the file that wins there).
    pub histogram: Histogram,
    /// Per file: its samples that hold an elevation, and those that are nodata.
    pub per_file: Vec<(u64, u64)>,
}

/// Reads every chunk of every file once and counts, at each texel, the elevation of the
/// file that wins there (the last file with data at that texel). Files are read on
/// every core, a file per thread at a time; the histogram is the same however they are
/// shared out, and an error is the first failing file's.
pub(crate) fn survey(layer: &Layer<f32>, progress: &mut dyn FnMut(Progress)) -> Result<Survey> {
    let n = layer.sources.len();
    let total: u64 = layer.sources.iter().map(|s| s.grid.count() as u64).sum();
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<()>();
    let worker = |tx: mpsc::Sender<()>| {
        let mut histogram = Histogram::new();
        let mut files = Vec::new();
        let mut later = Vec::new();
        while !stop.load(Ordering::Relaxed) {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                break;
            }
            let counts = survey_file(layer, k, &mut histogram, &mut later, &tx);
            if counts.is_err() {
                stop.store(true, Ordering::Relaxed);
            }
            files.push((k, counts));
        }
        (histogram, files)
    };
    let results = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn({
                    let tx = tx.clone();
                    move || worker(tx)
                })
            })
            .collect();
        drop(tx);
        for (done, ()) in rx.iter().enumerate() {
            progress(Progress { stage: Stage::ReadRaster, done: done as u64 + 1, total });
        }
        handles.into_iter().map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))).collect::<Vec<_>>()
    });
    let mut histogram = Histogram::new();
    let mut per_file = vec![(0, 0); n];
    let mut failed: Option<(usize, Error)> = None;
    for (h, files) in results {
        histogram.merge(&h);
        for (k, counts) in files {
            match counts {
                Ok(c) => per_file[k] = c,
                Err(e) if failed.as_ref().is_none_or(|(f, _)| k < *f) => failed = Some((k, e)),
                Err(_) => {}
            }
        }
    }
    match failed {
        Some((_, e)) => Err(e),
        None => Ok(Survey { histogram, per_file }),
    }
}

/// Counts file `k`'s texels into `histogram` (see [`survey`]), sending a message per
/// chunk read; returns its samples with an elevation and without.
fn survey_file(
    layer: &Layer<f32>,
    k: usize,
    histogram: &mut Histogram,
    later: &mut Vec<f32>,
    tx: &mpsc::Sender<()>,
) -> Result<(u64, u64)> {
    let (mut valid, mut holes) = (0u64, 0u64);
    layer.each_chunk(k, |rect: Rect, values: &[f32]| {
        // Texels a later file holds are counted with that file.
        let covered = layer.later_overlap(k, &rect);
        if covered {
            later.clear();
            later.resize(values.len(), f32::NAN);
            layer.window(&rect, |s| s > k, later)?;
        }
        for (i, &v) in values.iter().enumerate() {
            if v.is_nan() {
                holes += 1;
                continue;
            }
            valid += 1;
            if !covered || later[i].is_nan() {
                histogram.add(v);
            }
        }
        let _ = tx.send(());
        Ok(())
    })?;
    Ok((valid, holes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_histogram_is_the_same_whatever_the_order_and_widens_its_bins() {
        let values: Vec<f32> = (0..20_000).map(|k| ((k * 7919) % 20_000) as f32 * 0.37 - 900.0).collect();
        let (mut a, mut b) = (Histogram::new(), Histogram::new());
        values.iter().for_each(|&v| a.add(v));
        values.iter().rev().for_each(|&v| b.add(v));
        assert_eq!((a.shift, a.counts()), (b.shift, b.counts()));
        assert!(a.shift > 0, "a 7400 m span needs wider bins than 1 cm");
        let p = a.percentile(50.0).unwrap();
        assert!((p - (-900.0 + 0.37 * 10_000.0)).abs() < 0.1, "{p}");
        assert_eq!(a.percentile(0.0), Some(-900.0));
        // The lower edge of the top bin: within one bin (4 cm here) of the highest.
        let top = values.iter().copied().fold(f32::MIN, f32::max) as f64;
        assert!((a.percentile(100.0).unwrap() - top).abs() < 0.04, "{:?} vs {top}", a.percentile(100.0));
        // Counted in parts and merged, in any order: the same.
        for cut in [0, 1, 777, 19_999] {
            let (mut p, mut q) = (Histogram::new(), Histogram::new());
            values[..cut].iter().for_each(|&v| p.add(v));
            values[cut..].iter().rev().for_each(|&v| q.add(v));
            let mut pq = p.clone();
            pq.merge(&q);
            q.merge(&p);
            assert_eq!((pq.shift, pq.counts(), pq.count), (a.shift, a.counts(), a.count), "cut {cut}");
            assert_eq!((q.shift, q.counts(), q.range), (a.shift, a.counts(), a.range), "cut {cut}");
        }
        let mut flat = Histogram::new();
        (0..10).for_each(|_| flat.add(12.5));
        assert_eq!(flat.percentile(2.0), Some(12.5));
        assert_eq!(flat.below(12.5), 0);
        assert_eq!(flat.below(13.0), 10);
        assert_eq!(Histogram::new().percentile(2.0), None);
    }
}
