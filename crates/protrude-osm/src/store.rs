//! The projected features on disk, indexed by place: what the rasteriser reads a window
//! at a time instead of holding the city's vector data.
//!
//! [`StoreWriter`] takes the features as they are projected and appends each to its
//! kind's records file (buildings, streets, areas), keeping only the buildings' extent.
//! Once the grid is laid over them, [`StoreWriter::finish`] reads the records back,
//! computes each one's texel box and writes an index by bin of the grid: one entry per
//! bin a box reaches, sorted by bin and drawing order through [`crate::runs`], with a
//! directory of where each bin's entries start. A window ([`Store::query`]) reads the
//! entries of the bins it meets and the records of the features whose box meets it, so
//! a feature spanning blocks is found from every block it reaches. Memory is the
//! directory (at most 512 x 512 bins) and a window's features.
//!
//! The drawing order is a feature's key: a building's index, a street's and an area's
//! draw rank followed by the order they were found in (see [`crate::features`]).

use crate::error::Result;
use crate::features::{Area, AreaKind, Building, FeatureSink, Street};
use crate::runs::{Record, Sorter};
use crate::scratch::{scratch_error, Scratch};
use glam::DVec2;
use protrude::region::BlockRect;
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The three kinds of feature, each in its own records file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Buildings and building parts.
    Building = 0,
    /// Street strokes.
    Street = 1,
    /// Ground areas.
    Area = 2,
}

const KINDS: [Kind; 3] = [Kind::Building, Kind::Street, Kind::Area];
const NAMES: [&str; 3] = ["buildings", "streets", "areas"];

/// A building as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredBuilding {
    /// Its index in drawing order.
    pub index: u32,
    /// [`crate::model::ElementId::key`] of the way or relation.
    pub id_key: u64,
    /// Its top, metres.
    pub top: f32,
    /// Whether it is a building part.
    pub part: bool,
    /// Levels for the facade map (0: untagged).
    pub levels: u8,
    /// Storey height for the facade map, decimetres.
    pub storey_dm: u8,
    /// Its rings, projected metres.
    pub rings: Vec<Vec<DVec2>>,
}

/// A street stroke as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredStreet {
    /// Full width, metres.
    pub width_m: f64,
    /// Colour.
    pub color: [u8; 3],
    /// The centre line, projected metres.
    pub line: Vec<DVec2>,
}

/// A ground area as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredArea {
    /// What it is.
    pub kind: AreaKind,
    /// Its rings, projected metres.
    pub rings: Vec<Vec<DVec2>>,
}

/// One bin's reference to a feature: where its record is and the texels it can reach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Entry {
    bin: u32,
    key: u64,
    offset: u64,
    len: u32,
    boxed: [u32; 4],
}

impl Record for Entry {
    type Key = Entry;
    const SIZE: usize = 40;
    fn key(&self) -> Entry {
        *self
    }
    fn put(&self, out: &mut [u8]) {
        out[..4].copy_from_slice(&self.bin.to_le_bytes());
        out[4..12].copy_from_slice(&self.key.to_le_bytes());
        out[12..20].copy_from_slice(&self.offset.to_le_bytes());
        out[20..24].copy_from_slice(&self.len.to_le_bytes());
        for (k, v) in self.boxed.iter().enumerate() {
            out[24 + 4 * k..28 + 4 * k].copy_from_slice(&v.to_le_bytes());
        }
    }
    fn get(b: &[u8]) -> Self {
        let u32_at = |at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
        let u64_at = |at: usize| u64::from(u32_at(at)) | (u64::from(u32_at(at + 4)) << 32);
        Entry {
            bin: u32_at(0),
            key: u64_at(4),
            offset: u64_at(12),
            len: u32_at(20),
            boxed: [u32_at(24), u32_at(28), u32_at(32), u32_at(36)],
        }
    }
}

/// Appends little-endian values to a record.
#[derive(Default)]
struct Bytes(Vec<u8>);

impl Bytes {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: usize) {
        self.0.extend_from_slice(&(v as u32).to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn points(&mut self, points: &[DVec2]) {
        self.u32(points.len());
        for p in points {
            self.f64(p.x);
            self.f64(p.y);
        }
    }
    fn rings(&mut self, rings: &[Vec<DVec2>]) {
        self.u32(rings.len());
        for r in rings {
            self.points(r);
        }
    }
}

/// Reads back what [`Bytes`] wrote; an error where the record is short.
struct Cursor<'a>(&'a [u8]);

impl Cursor<'_> {
    fn take(&mut self, n: usize) -> io::Result<&[u8]> {
        if self.0.len() < n {
            return Err(io::Error::new(io::ErrorKind::InvalidData, "a feature record is cut short"));
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u8(&mut self) -> io::Result<u8> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> io::Result<usize> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    }
    fn u64(&mut self) -> io::Result<u64> {
        let mut v = [0u8; 8];
        v.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(v))
    }
    fn f64(&mut self) -> io::Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn points(&mut self) -> io::Result<Vec<DVec2>> {
        let n = self.u32()?;
        if n > self.0.len() / 16 {
            return Err(io::Error::new(io::ErrorKind::InvalidData, "a feature record is cut short"));
        }
        (0..n).map(|_| Ok(DVec2::new(self.f64()?, self.f64()?))).collect()
    }
    fn rings(&mut self) -> io::Result<Vec<Vec<DVec2>>> {
        let n = self.u32()?;
        if n > self.0.len() / 4 {
            return Err(io::Error::new(io::ErrorKind::InvalidData, "a feature record is cut short"));
        }
        (0..n).map(|_| self.points()).collect()
    }
}

fn area_code(kind: AreaKind) -> u8 {
    match kind {
        AreaKind::Green => 0,
        AreaKind::Forest => 1,
        AreaKind::Water => 2,
        AreaKind::Pavement => 3,
    }
}

fn area_kind(code: u8) -> io::Result<AreaKind> {
    Ok(match code {
        0 => AreaKind::Green,
        1 => AreaKind::Forest,
        2 => AreaKind::Water,
        3 => AreaKind::Pavement,
        _ => return Err(io::Error::new(io::ErrorKind::InvalidData, "an unknown area kind in a feature record")),
    })
}

impl StoredBuilding {
    fn encode(&self, out: &mut Bytes) {
        out.u32(self.index as usize);
        out.u64(self.id_key);
        out.u32(self.top.to_bits() as usize);
        out.u8(u8::from(self.part));
        out.u8(self.levels);
        out.u8(self.storey_dm);
        out.rings(&self.rings);
    }
    fn decode(c: &mut Cursor<'_>) -> io::Result<StoredBuilding> {
        Ok(StoredBuilding {
            index: c.u32()? as u32,
            id_key: c.u64()?,
            top: f32::from_bits(c.u32()? as u32),
            part: c.u8()? != 0,
            levels: c.u8()?,
            storey_dm: c.u8()?,
            rings: c.rings()?,
        })
    }
}

/// A feature of any kind, as its records file holds it.
#[derive(Clone, Debug, PartialEq)]
pub enum Stored {
    /// A building or part.
    Building(StoredBuilding),
    /// A street stroke.
    Street(StoredStreet),
    /// A ground area.
    Area(StoredArea),
}

fn decode(kind: Kind, bytes: &[u8]) -> io::Result<(u64, Stored)> {
    let mut c = Cursor(bytes);
    let key = c.u64()?;
    let f = match kind {
        Kind::Building => Stored::Building(StoredBuilding::decode(&mut c)?),
        Kind::Street => {
            let width_m = c.f64()?;
            let color = [c.u8()?, c.u8()?, c.u8()?];
            Stored::Street(StoredStreet { width_m, color, line: c.points()? })
        }
        Kind::Area => {
            let kind = area_kind(c.u8()?)?;
            Stored::Area(StoredArea { kind, rings: c.rings()? })
        }
    };
    Ok((key, f))
}

/// Takes the features as they are projected (see the module docs).
pub struct StoreWriter<'a> {
    scratch: &'a Scratch,
    files: Vec<(PathBuf, BufWriter<File>, u64)>,
    buildings: u32,
    lo: DVec2,
    hi: DVec2,
}

impl<'a> StoreWriter<'a> {
    /// A writer of records files in `scratch`.
    pub fn new(scratch: &'a Scratch) -> Result<StoreWriter<'a>> {
        let mut files = Vec::new();
        for name in NAMES {
            let path = scratch.file(name);
            let file = File::create(&path).map_err(|e| scratch_error(&path, e))?;
            files.push((path, BufWriter::with_capacity(256 * 1024, file), 0));
        }
        Ok(StoreWriter { scratch, files, buildings: 0, lo: DVec2::splat(f64::MAX), hi: DVec2::splat(f64::MIN) })
    }

    fn append(&mut self, kind: Kind, key: u64, record: Bytes) -> Result<()> {
        let (path, out, offset) = &mut self.files[kind as usize];
        let len = 8 + record.0.len() as u64;
        out.write_all(&(len as u32).to_le_bytes())
            .and_then(|()| out.write_all(&key.to_le_bytes()))
            .and_then(|()| out.write_all(&record.0))
            .map_err(|e| scratch_error(path, e))?;
        *offset += 4 + len;
        Ok(())
    }

    /// Adds the next building in drawing order; its index is the count before it.
    pub fn push_building(&mut self, mut b: StoredBuilding) -> Result<()> {
        b.index = self.buildings;
        self.buildings += 1;
        for p in b.rings.iter().flatten() {
            self.lo = self.lo.min(*p);
            self.hi = self.hi.max(*p);
        }
        let mut bytes = Bytes::default();
        b.encode(&mut bytes);
        self.append(Kind::Building, u64::from(b.index), bytes)
    }

    /// Adds a street drawn in the order of `key`.
    pub fn push_street(&mut self, key: u64, s: StoredStreet) -> Result<()> {
        let mut bytes = Bytes::default();
        bytes.f64(s.width_m);
        s.color.iter().for_each(|&c| bytes.u8(c));
        bytes.points(&s.line);
        self.append(Kind::Street, key, bytes)
    }

    /// Adds an area drawn in the order of `key`.
    pub fn push_area(&mut self, key: u64, a: StoredArea) -> Result<()> {
        let mut bytes = Bytes::default();
        bytes.u8(area_code(a.kind));
        bytes.rings(&a.rings);
        self.append(Kind::Area, key, bytes)
    }

    /// Buildings added.
    pub fn buildings(&self) -> u32 {
        self.buildings
    }

    /// The south-west and north-east corners of the buildings' points (`lo > hi` when
    /// there are none).
    pub fn extent(&self) -> (DVec2, DVec2) {
        (self.lo, self.hi)
    }

    /// Closes the records files and indexes them over a grid of `width x height` texels,
    /// each feature by the texel box `boxed` gives it (`None`: it misses the grid).
    pub fn finish(self, width: u32, height: u32, boxed: &dyn Fn(&Stored) -> Option<BlockRect>) -> Result<Store> {
        let bin_side = width.max(height).div_ceil(512).next_power_of_two().max(256);
        let (bins_x, bins_y) = (width.div_ceil(bin_side), height.div_ceil(bin_side));
        let bins = bins_x as usize * bins_y as usize;
        let mut kinds = Vec::new();
        for ((path, out, _), kind) in self.files.into_iter().zip(KINDS) {
            out.into_inner().map_err(|e| scratch_error(&path, e.into_error()))?;
            let mut sorter: Sorter<Entry> =
                Sorter::new(self.scratch.path(), &format!("{}-bins", NAMES[kind as usize]), 1 << 19);
            let mut input =
                BufReader::with_capacity(256 * 1024, File::open(&path).map_err(|e| scratch_error(&path, e))?);
            let mut offset = 0u64;
            while let Some(bytes) = next_record(&mut input).map_err(|e| scratch_error(&path, e))? {
                let (key, feature) = decode(kind, &bytes).map_err(|e| scratch_error(&path, e))?;
                let len = bytes.len() as u32;
                if let Some(b) = boxed(&feature) {
                    for y in b.y / bin_side..=(b.y + b.height - 1) / bin_side {
                        for x in b.x / bin_side..=(b.x + b.width - 1) / bin_side {
                            let e = Entry {
                                bin: y * bins_x + x,
                                key,
                                offset: offset + 4,
                                len,
                                boxed: [b.x, b.y, b.width, b.height],
                            };
                            let run = sorter.next_path();
                            sorter.push(e).map_err(|e| scratch_error(&run, e))?;
                        }
                    }
                }
                offset += 4 + u64::from(len);
            }
            let index_path = self.scratch.file(&format!("{}-index", NAMES[kind as usize]));
            let mut index = BufWriter::new(File::create(&index_path).map_err(|e| scratch_error(&index_path, e))?);
            let mut starts = vec![0u64; bins + 1];
            let run = sorter.next_path();
            let mut bytes = [0u8; Entry::SIZE];
            for (count, e) in sorter.finish().map_err(|e| scratch_error(&run, e))?.enumerate() {
                let e = e.map_err(|e| scratch_error(&run, e))?;
                starts[e.bin as usize + 1] = count as u64 + 1;
                e.put(&mut bytes);
                index.write_all(&bytes).map_err(|e| scratch_error(&index_path, e))?;
            }
            index.into_inner().map_err(|e| scratch_error(&index_path, e.into_error()))?;
            // Each bin's end is where the last bin before it that has entries ends.
            for k in 1..=bins {
                starts[k] = starts[k].max(starts[k - 1]);
            }
            kinds.push(KindFiles { records: path, index: index_path, starts });
        }
        Ok(Store { bin_side, bins_x, kinds, buildings: self.buildings })
    }
}

impl FeatureSink for StoreWriter<'_> {
    fn building(&mut self, b: Building, storey_dm: u8) -> Result<()> {
        self.push_building(StoredBuilding {
            index: 0,
            id_key: b.id.key(),
            top: b.height.top as f32,
            part: b.part,
            levels: b.height.levels.map_or(0, |l| l.round().clamp(0.0, 255.0) as u8),
            storey_dm,
            rings: b.rings,
        })
    }

    fn street(&mut self, key: u64, s: Street) -> Result<()> {
        self.push_street(key, StoredStreet { width_m: s.class.width_m, color: s.class.color, line: s.line })
    }

    fn area(&mut self, key: u64, a: Area) -> Result<()> {
        self.push_area(key, StoredArea { kind: a.kind, rings: a.rings })
    }
}

/// The next length-prefixed record of a records file; `None` at its end.
fn next_record(input: &mut impl Read) -> io::Result<Option<Vec<u8>>> {
    let mut len = [0u8; 4];
    match input.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    let mut bytes = vec![0u8; u32::from_le_bytes(len) as usize];
    input.read_exact(&mut bytes)?;
    Ok(Some(bytes))
}

/// One kind's records and index.
#[derive(Debug)]
struct KindFiles {
    records: PathBuf,
    index: PathBuf,
    /// Per bin, where its entries start in the index (in entries); one more at the end.
    starts: Vec<u64>,
}

/// The indexed features (see the module docs); its files lie in the scratch directory
/// that owns them.
#[derive(Debug)]
pub struct Store {
    bin_side: u32,
    bins_x: u32,
    kinds: Vec<KindFiles>,
    buildings: u32,
}

/// Open files of a [`Store`], for one thread's queries.
pub struct StoreReader<'a> {
    store: &'a Store,
    files: Vec<Option<(File, File)>>,
}

fn overlaps(a: [u32; 4], b: BlockRect) -> bool {
    a[0] < b.x + b.width && b.x < a[0] + a[2] && a[1] < b.y + b.height && b.y < a[1] + a[3]
}

impl Store {
    /// Buildings held.
    pub fn buildings(&self) -> u32 {
        self.buildings
    }

    /// A reader for queries (it opens the files a kind needs on its first query).
    pub fn reader(&self) -> StoreReader<'_> {
        StoreReader { store: self, files: vec![None, None, None] }
    }

    /// Every building, in drawing order.
    pub fn each_building(&self, f: &mut dyn FnMut(StoredBuilding) -> Result<()>) -> Result<()> {
        let path = &self.kinds[Kind::Building as usize].records;
        let mut input = BufReader::with_capacity(256 * 1024, File::open(path).map_err(|e| scratch_error(path, e))?);
        while let Some(bytes) = next_record(&mut input).map_err(|e| scratch_error(path, e))? {
            if let (_, Stored::Building(b)) = decode(Kind::Building, &bytes).map_err(|e| scratch_error(path, e))? {
                f(b)?;
            }
        }
        Ok(())
    }
}

impl StoreReader<'_> {
    /// The entries of `kind` whose box meets `window`, in drawing order, once each.
    fn entries(&mut self, kind: Kind, window: BlockRect) -> io::Result<Vec<Entry>> {
        let store = self.store;
        let files = &store.kinds[kind as usize];
        if self.files[kind as usize].is_none() {
            self.files[kind as usize] = Some((File::open(&files.index)?, File::open(&files.records)?));
        }
        let (index, _) = self.files[kind as usize].as_mut().expect("opened above");
        let s = store.bin_side;
        let mut found = Vec::new();
        let mut bytes = Vec::new();
        for y in window.y / s..=(window.y + window.height - 1) / s {
            let (x0, x1) = (window.x / s, (window.x + window.width - 1) / s);
            // A row's bins are consecutive in the index.
            let (first, last) = ((y * store.bins_x + x0) as usize, (y * store.bins_x + x1) as usize);
            let (start, end) = (files.starts[first], files.starts[last + 1]);
            if end == start {
                continue;
            }
            bytes.resize(((end - start) as usize) * Entry::SIZE, 0);
            index.seek(SeekFrom::Start(start * Entry::SIZE as u64))?;
            index.read_exact(&mut bytes)?;
            found.extend(bytes.chunks_exact(Entry::SIZE).map(Entry::get).filter(|e| overlaps(e.boxed, window)));
        }
        found.sort_unstable_by_key(|e| e.key);
        found.dedup_by_key(|e| e.key);
        Ok(found)
    }

    fn records(&mut self, kind: Kind, window: BlockRect) -> io::Result<Vec<Stored>> {
        let entries = self.entries(kind, window)?;
        let (_, records) = self.files[kind as usize].as_mut().expect("opened by entries");
        let mut out = Vec::with_capacity(entries.len());
        let mut bytes = Vec::new();
        for e in entries {
            bytes.resize(e.len as usize, 0);
            records.seek(SeekFrom::Start(e.offset))?;
            records.read_exact(&mut bytes)?;
            out.push(decode(kind, &bytes)?.1);
        }
        Ok(out)
    }

    /// The buildings whose box meets `window`, in drawing order.
    pub fn buildings(&mut self, window: BlockRect) -> io::Result<Vec<StoredBuilding>> {
        Ok(self
            .records(Kind::Building, window)?
            .into_iter()
            .filter_map(|f| if let Stored::Building(b) = f { Some(b) } else { None })
            .collect())
    }

    /// The streets whose box meets `window`, in drawing order.
    pub fn streets(&mut self, window: BlockRect) -> io::Result<Vec<StoredStreet>> {
        Ok(self
            .records(Kind::Street, window)?
            .into_iter()
            .filter_map(|f| if let Stored::Street(s) = f { Some(s) } else { None })
            .collect())
    }

    /// The areas whose box meets `window`, in drawing order.
    pub fn areas(&mut self, window: BlockRect) -> io::Result<Vec<StoredArea>> {
        Ok(self
            .records(Kind::Area, window)?
            .into_iter()
            .filter_map(|f| if let Stored::Area(a) = f { Some(a) } else { None })
            .collect())
    }

    /// The path of `kind`'s records, for messages.
    pub fn path(&self, kind: Kind) -> &Path {
        &self.store.kinds[kind as usize].records
    }
}
