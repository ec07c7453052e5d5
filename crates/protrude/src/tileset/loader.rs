//! Tiles read and decoded in the background, in the order a frame needs them.
//!
//! A [`TileLoader`] owns a few worker threads and one queue. Each frame the renderer says
//! which tiles it still lacks, most needed first ([`TileLoader::want`], fed by
//! [`super::cache::load_order`]); the queue is replaced by that list, so a tile the view
//! has left behind is never read, and a tile already being read is not read twice.
//! Workers take the head of the queue, read and decode it ([`Archive::tile`]) off the
//! frame's thread, and hand the result back ([`TileLoader::take`]): the tile, or the
//! error that names it, so a damaged tile is reported and drawn from its ancestor rather
//! than stopping anything. A tile the archive does not hold arrives as `Ok(None)`.
//!
//! What a worker hands back may be the decoded [`TileData`] itself or whatever a
//! renderer makes of it before uploading ([`TileLoader::with_prepare`]: a GPU's layers,
//! say), so that work stays off the frame's thread too.

use super::archive::Archive;
use super::lod::TileKey;
use super::tile::TileData;
use super::TilesetError;
use std::collections::{HashSet, VecDeque};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// One finished read.
#[derive(Debug)]
pub struct Loaded<T = TileData> {
    /// The tile asked for.
    pub key: TileKey,
    /// Its data (`None`: the archive has no such tile), or why it could not be had.
    pub result: Result<Option<T>, TilesetError>,
}

/// What a worker makes of a decoded tile before handing it back.
type Prepare<T> = dyn Fn(TileKey, TileData) -> T + Send + Sync;

#[derive(Default)]
struct Queue {
    /// Tiles to read, most needed first.
    wanted: VecDeque<TileKey>,
    /// Tiles being read now.
    in_flight: HashSet<TileKey>,
    /// Tiles read whose results the caller has not taken yet.
    untaken: HashSet<TileKey>,
    stop: bool,
}

struct Shared<T> {
    archive: Archive,
    queue: Mutex<Queue>,
    ready: Condvar,
    prepare: Box<Prepare<T>>,
}

/// Background readers of one archive (see the module docs), handing back `T`s made of
/// the tiles they decode.
pub struct TileLoader<T: Send + 'static = TileData> {
    shared: Arc<Shared<T>>,
    results: Receiver<Loaded<T>>,
    workers: Vec<JoinHandle<()>>,
}

impl TileLoader<TileData> {
    /// Starts `threads` readers (at least one) of `archive`, handing back the tiles.
    pub fn new(archive: Archive, threads: usize) -> TileLoader<TileData> {
        TileLoader::with_prepare(archive, threads, |_, tile| tile)
    }
}

impl<T: Send + 'static> TileLoader<T> {
    /// Starts `threads` readers (at least one) of `archive`, each handing back
    /// `prepare(key, tile)` of what it decoded (on its own thread).
    pub fn with_prepare(
        archive: Archive,
        threads: usize,
        prepare: impl Fn(TileKey, TileData) -> T + Send + Sync + 'static,
    ) -> TileLoader<T> {
        let shared = Arc::new(Shared {
            archive,
            queue: Mutex::new(Queue::default()),
            ready: Condvar::new(),
            prepare: Box::new(prepare),
        });
        let (send, results) = channel();
        let workers = (0..threads.max(1))
            .map(|k| {
                let (shared, send) = (shared.clone(), send.clone());
                std::thread::Builder::new()
                    .name(format!("tile-loader-{k}"))
                    .spawn(move || work(&shared, &send))
                    .expect("a tile loader thread starts")
            })
            .collect();
        TileLoader { shared, results, workers }
    }

    /// The archive read.
    pub fn archive(&self) -> &Archive {
        &self.shared.archive
    }

    /// Replaces the queue with `keys`, most needed first; a key being read already, or
    /// read and not yet taken, is not queued again, and one given twice is queued once.
    pub fn want(&self, keys: &[TileKey]) {
        let mut q = self.shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        let mut seen = HashSet::new();
        let wanted =
            keys.iter().copied().filter(|k| !q.in_flight.contains(k) && !q.untaken.contains(k) && seen.insert(*k));
        q.wanted = wanted.collect();
        drop(q);
        self.shared.ready.notify_all();
    }

    /// Tiles queued or being read.
    pub fn pending(&self) -> usize {
        let q = self.shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.wanted.len() + q.in_flight.len()
    }

    /// Whether `key` is queued or being read.
    pub fn is_pending(&self, key: TileKey) -> bool {
        let q = self.shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.in_flight.contains(&key) || q.wanted.contains(&key)
    }

    /// The reads finished since the last call, without waiting.
    pub fn take(&self) -> Vec<Loaded<T>> {
        let loaded: Vec<Loaded<T>> = self.results.try_iter().collect();
        self.taken(&loaded);
        loaded
    }

    /// The next finished read, waiting at most `timeout` for one.
    pub fn next(&self, timeout: Duration) -> Option<Loaded<T>> {
        match self.results.recv_timeout(timeout) {
            Ok(loaded) => {
                self.taken(std::slice::from_ref(&loaded));
                Some(loaded)
            }
            Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => None,
        }
    }

    fn taken(&self, loaded: &[Loaded<T>]) {
        let mut q = self.shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        for l in loaded {
            q.untaken.remove(&l.key);
        }
    }
}

impl<T: Send + 'static> Drop for TileLoader<T> {
    fn drop(&mut self) {
        self.shared.queue.lock().unwrap_or_else(|e| e.into_inner()).stop = true;
        self.shared.ready.notify_all();
        for worker in self.workers.drain(..) {
            let _ = worker.join();
        }
    }
}

/// A reader's loop: the head of the queue, read, decoded and sent, until told to stop.
fn work<T>(shared: &Shared<T>, send: &Sender<Loaded<T>>) {
    loop {
        let key = {
            let mut q = shared.queue.lock().unwrap_or_else(|e| e.into_inner());
            loop {
                if q.stop {
                    return;
                }
                if let Some(key) = q.wanted.pop_front() {
                    q.in_flight.insert(key);
                    break key;
                }
                q = shared.ready.wait(q).unwrap_or_else(|e| e.into_inner());
            }
        };
        let result = shared.archive.tile(key.level, key.x, key.y).map(|t| t.map(|t| (shared.prepare)(key, t)));
        // Marked untaken and sent before it leaves the in-flight set, so a caller that
        // sees it gone from `pending` finds it in `take`, and does not queue it again
        // before taking it.
        let mut q = shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.untaken.insert(key);
        let sent = send.send(Loaded { key, result });
        q.in_flight.remove(&key);
        drop(q);
        if sent.is_err() {
            return;
        }
    }
}
