//! Sorting more fixed-size records than memory should hold: the records are gathered a
//! bounded buffer at a time, each buffer sorted and written to a scratch file (a run),
//! and the runs merged when read back. Memory is the buffer (or, while merging, one
//! buffered reader a run), whatever the count.
//!
//! Records are ordered by their [`Record::key`]. The sort is stable: records of equal
//! keys come back in the order they were pushed (within a run by a stable sort, across
//! runs by the run's number).

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// A record of a fixed size on disk, sorted by its key.
pub trait Record: Sized {
    /// What records are sorted by.
    type Key: Ord;
    /// Bytes a record takes on disk.
    const SIZE: usize;
    /// The record's key.
    fn key(&self) -> Self::Key;
    /// Writes the record into `out`, [`Record::SIZE`] bytes.
    fn put(&self, out: &mut [u8]);
    /// Reads back what [`Record::put`] wrote.
    fn get(bytes: &[u8]) -> Self;
}

/// Gathers records into sorted runs (see the module docs).
pub struct Sorter<T: Record> {
    dir: PathBuf,
    name: String,
    buffer: Vec<T>,
    capacity: usize,
    runs: Vec<PathBuf>,
}

impl<T: Record> Sorter<T> {
    /// A sorter writing its runs into `dir` as `name-N`, `capacity` records a run.
    pub fn new(dir: &Path, name: &str, capacity: usize) -> Sorter<T> {
        Sorter {
            dir: dir.to_owned(),
            name: name.to_owned(),
            buffer: Vec::new(),
            capacity: capacity.max(1),
            runs: Vec::new(),
        }
    }

    /// Adds a record.
    pub fn push(&mut self, record: T) -> io::Result<()> {
        self.buffer.push(record);
        if self.buffer.len() >= self.capacity {
            self.spill()?;
        }
        Ok(())
    }

    /// The path the next run would be written to (where an error names).
    pub fn next_path(&self) -> PathBuf {
        self.dir.join(format!("{}-{}", self.name, self.runs.len()))
    }

    fn spill(&mut self) -> io::Result<()> {
        self.buffer.sort_by_key(T::key);
        let path = self.next_path();
        let mut out = BufWriter::new(File::create(&path)?);
        let mut bytes = vec![0u8; T::SIZE];
        for r in self.buffer.drain(..) {
            r.put(&mut bytes);
            out.write_all(&bytes)?;
        }
        out.flush()?;
        self.runs.push(path);
        Ok(())
    }

    /// Every record pushed, in order. Records held in memory stay there when no run was
    /// written.
    pub fn finish(mut self) -> io::Result<Merged<T>> {
        if self.runs.is_empty() {
            self.buffer.sort_by_key(T::key);
            return Ok(Merged {
                memory: std::mem::take(&mut self.buffer).into_iter(),
                readers: Vec::new(),
                heap: BinaryHeap::new(),
                runs: Vec::new(),
            });
        }
        if !self.buffer.is_empty() {
            self.spill()?;
        }
        let mut merged = Merged {
            memory: Vec::new().into_iter(),
            readers: Vec::new(),
            heap: BinaryHeap::new(),
            runs: std::mem::take(&mut self.runs),
        };
        for (k, path) in merged.runs.iter().enumerate() {
            let mut reader = BufReader::with_capacity(64 * 1024, File::open(path)?);
            if let Some(first) = read_record(&mut reader)? {
                merged.heap.push(Reverse(Head::new(first, k)));
            }
            merged.readers.push(reader);
        }
        Ok(merged)
    }
}

impl<T: Record> Drop for Sorter<T> {
    fn drop(&mut self) {
        for path in &self.runs {
            let _ = std::fs::remove_file(path);
        }
    }
}

fn read_record<T: Record>(reader: &mut impl Read) -> io::Result<Option<T>> {
    let mut bytes = [0u8; 64];
    let bytes = &mut bytes[..T::SIZE];
    let mut got = 0;
    while got < bytes.len() {
        match reader.read(&mut bytes[got..])? {
            0 if got == 0 => return Ok(None),
            0 => return Err(io::Error::new(io::ErrorKind::UnexpectedEof, "a scratch run ends inside a record")),
            n => got += n,
        }
    }
    Ok(Some(T::get(bytes)))
}

/// A run's next record in the merge, ordered by its key and then its run (so equal keys
/// leave in the order they were pushed).
struct Head<T: Record> {
    key: T::Key,
    run: usize,
    record: T,
}

impl<T: Record> Head<T> {
    fn new(record: T, run: usize) -> Self {
        Head { key: record.key(), run, record }
    }
}

impl<T: Record> PartialEq for Head<T> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl<T: Record> Eq for Head<T> {}
impl<T: Record> PartialOrd for Head<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<T: Record> Ord for Head<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        (&self.key, self.run).cmp(&(&other.key, other.run))
    }
}

/// The records of a [`Sorter`], in order; its runs are removed when this is dropped.
pub struct Merged<T: Record> {
    memory: std::vec::IntoIter<T>,
    readers: Vec<BufReader<File>>,
    heap: BinaryHeap<Reverse<Head<T>>>,
    runs: Vec<PathBuf>,
}

impl<T: Record> Iterator for Merged<T> {
    type Item = io::Result<T>;

    fn next(&mut self) -> Option<io::Result<T>> {
        if let Some(r) = self.memory.next() {
            return Some(Ok(r));
        }
        let Reverse(Head { run, record, .. }) = self.heap.pop()?;
        match read_record(&mut self.readers[run]) {
            Ok(Some(next)) => self.heap.push(Reverse(Head::new(next, run))),
            Ok(None) => {}
            Err(e) => {
                self.heap.clear();
                return Some(Err(e));
            }
        }
        Some(Ok(record))
    }
}

impl<T: Record> Drop for Merged<T> {
    fn drop(&mut self) {
        for path in &self.runs {
            let _ = std::fs::remove_file(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scratch::Scratch;
    use protrude::random::Rng;

    /// A key and the order it was pushed in (not part of the key).
    #[derive(Debug, Clone, Copy)]
    struct Item(i64, u32);

    impl Record for Item {
        type Key = i64;
        const SIZE: usize = 12;
        fn key(&self) -> i64 {
            self.0
        }
        fn put(&self, out: &mut [u8]) {
            out[..8].copy_from_slice(&self.0.to_le_bytes());
            out[8..12].copy_from_slice(&self.1.to_le_bytes());
        }
        fn get(b: &[u8]) -> Self {
            Item(i64::from_le_bytes(b[..8].try_into().unwrap()), u32::from_le_bytes(b[8..12].try_into().unwrap()))
        }
    }

    #[test]
    fn random_records_come_back_sorted_and_stable_in_any_number_of_runs() {
        let scratch = Scratch::new().unwrap();
        for seed in 1..=6u64 {
            let mut rng = Rng::new(seed);
            let n = rng.int(0, 3000) as usize;
            let capacity = rng.int(1, 700) as usize;
            let items: Vec<Item> =
                (0..n).map(|k| Item(i64::from(rng.int(-50, 50)) * 1_000_000_007, k as u32)).collect();
            let mut sorter = Sorter::new(scratch.path(), &format!("t{seed}"), capacity);
            for &i in &items {
                sorter.push(i).unwrap();
            }
            let back: Vec<Item> = sorter.finish().unwrap().map(|r| r.unwrap()).collect();
            let mut expected = items.clone();
            expected.sort_by_key(|i| i.0);
            let pairs = |v: &[Item]| v.iter().map(|i| (i.0, i.1)).collect::<Vec<_>>();
            assert_eq!(pairs(&back), pairs(&expected), "seed {seed}: {n} records, {capacity} a run");
        }
        assert_eq!(std::fs::read_dir(scratch.path()).unwrap().count(), 0, "the runs are removed once merged");
    }
}
