//! The kept ways of an extract with their nodes' positions, on disk: what a tileset
//! build reads instead of the whole [`OsmData`](crate::model::OsmData).
//!
//! A way holds only node ids, and the nodes of a large extract are more than a build
//! should keep in memory. So, as the classic external join does (the file read in
//! separate passes for ways and for nodes, whatever their order in it):
//! 1. while the ways are read, each way is written to a scratch file as it is, and each
//!    of its node references, `(node id, way number)`, goes to a sorter of runs
//!    ([`crate::runs`]);
//! 2. while the nodes are read, every node goes to a second sorter, by id (a repeated id
//!    keeps its last position, as [`Nodes`] does; one with a coordinate that is not
//!    finite counts as missing, as the importer treats it);
//! 3. the two sorted streams are merged: each reference meets its node, if the extract
//!    has it, giving `(way number, node id, position)`, sorted again by way;
//! 4. the ways file is read back beside that stream, and each way is written to the
//!    final file with the positions of its nodes.
//!
//! Memory is a run's buffer at any step, whatever the extract's size; the disk holds
//! some 60 bytes a node reference. [`ResolvedWays`] then gives the ways, each with a
//! small node table of its own, as often as the importer reads them
//! ([`crate::features::WaySource`]).

use crate::error::Result;
use crate::features::WaySource;
use crate::model::{LatLon, Nodes, Relation, Tags, Way};
use crate::runs::{Record, Sorter};
use crate::scratch::{scratch_error, Scratch};
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Records a sorter holds in memory before it writes a run (some 16-24 MiB).
pub const RUN_RECORDS: usize = 1 << 20;

/// A node reference of way number `seq`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Ref {
    node: i64,
    seq: u32,
}

impl Record for Ref {
    type Key = Ref;
    const SIZE: usize = 12;
    fn key(&self) -> Ref {
        *self
    }
    fn put(&self, out: &mut [u8]) {
        out[..8].copy_from_slice(&self.node.to_le_bytes());
        out[8..12].copy_from_slice(&self.seq.to_le_bytes());
    }
    fn get(b: &[u8]) -> Self {
        Ref { node: i64_at(b, 0), seq: u32::from_le_bytes([b[8], b[9], b[10], b[11]]) }
    }
}

/// A node as read, sorted by id only (so a stable sort keeps repeats in file order).
#[derive(Clone, Copy, Debug)]
struct Node {
    id: i64,
    at: LatLon,
}

impl Record for Node {
    type Key = i64;
    const SIZE: usize = 24;
    fn key(&self) -> i64 {
        self.id
    }
    fn put(&self, out: &mut [u8]) {
        out[..8].copy_from_slice(&self.id.to_le_bytes());
        out[8..16].copy_from_slice(&self.at.lat.to_le_bytes());
        out[16..24].copy_from_slice(&self.at.lon.to_le_bytes());
    }
    fn get(b: &[u8]) -> Self {
        Node { id: i64_at(b, 0), at: LatLon { lat: f64_at(b, 8), lon: f64_at(b, 16) } }
    }
}

/// A node found for way number `seq`, sorted by `(seq, id)`.
#[derive(Clone, Copy, Debug)]
struct Found {
    seq: u32,
    node: Node,
}

impl Record for Found {
    type Key = (u32, i64);
    const SIZE: usize = 28;
    fn key(&self) -> (u32, i64) {
        (self.seq, self.node.id)
    }
    fn put(&self, out: &mut [u8]) {
        out[..4].copy_from_slice(&self.seq.to_le_bytes());
        self.node.put(&mut out[4..28]);
    }
    fn get(b: &[u8]) -> Self {
        Found { seq: u32::from_le_bytes([b[0], b[1], b[2], b[3]]), node: Node::get(&b[4..28]) }
    }
}

fn i64_at(b: &[u8], at: usize) -> i64 {
    let mut v = [0u8; 8];
    v.copy_from_slice(&b[at..at + 8]);
    i64::from_le_bytes(v)
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    f64::from_bits(i64_at(b, at) as u64)
}

/// Gathers ways and then nodes (see the module docs) into [`ResolvedWays`].
pub struct Resolver<'a> {
    scratch: &'a Scratch,
    raw_path: PathBuf,
    raw: BufWriter<File>,
    refs: Sorter<Ref>,
    nodes: Sorter<Node>,
    ways: u32,
    run: usize,
}

impl<'a> Resolver<'a> {
    /// A resolver writing into `scratch`, `run` records a sorted run.
    pub fn new(scratch: &'a Scratch, run: usize) -> Result<Resolver<'a>> {
        let raw_path = scratch.file("ways-read");
        let raw = BufWriter::new(File::create(&raw_path).map_err(|e| scratch_error(&raw_path, e))?);
        Ok(Resolver {
            scratch,
            raw_path,
            raw,
            refs: Sorter::new(scratch.path(), "refs", run),
            nodes: Sorter::new(scratch.path(), "nodes", run),
            ways: 0,
            run,
        })
    }

    /// Adds a kept way (all ways come before the first node).
    pub fn add_way(&mut self, way: &Way) -> Result<()> {
        let seq = self.ways;
        self.ways = self
            .ways
            .checked_add(1)
            .ok_or_else(|| scratch_error(&self.raw_path, io::Error::other("more than 4 294 967 295 kept ways")))?;
        write_way(&mut self.raw, way).map_err(|e| scratch_error(&self.raw_path, e))?;
        for &node in &way.nodes {
            let path = self.refs.next_path();
            self.refs.push(Ref { node, seq }).map_err(|e| scratch_error(&path, e))?;
        }
        Ok(())
    }

    /// Adds a node of the file (a repeated id keeps the last position added).
    pub fn add_node(&mut self, id: i64, at: LatLon) -> Result<()> {
        let path = self.nodes.next_path();
        self.nodes.push(Node { id, at }).map_err(|e| scratch_error(&path, e))
    }

    /// Joins the references with the nodes and writes the final ways file.
    pub fn finish(self, source: String, relations: Vec<Relation>) -> Result<ResolvedWays> {
        let Resolver { scratch, raw_path, raw, refs, nodes, ways, run } = self;
        raw.into_inner().map_err(|e| scratch_error(&raw_path, e.into_error()))?;
        let err = |path: &Path| {
            let path = path.to_owned();
            move |e: io::Error| scratch_error(&path, e)
        };
        let (refs_path, nodes_path) = (refs.next_path(), nodes.next_path());
        let mut refs = refs.finish().map_err(err(&refs_path))?;
        let mut nodes = nodes.finish().map_err(err(&nodes_path))?;
        let mut found: Sorter<Found> = Sorter::new(scratch.path(), "found", run);
        let mut next = nodes.next().transpose().map_err(err(&nodes_path))?;
        let mut hit: Option<Node> = None;
        for r in refs.by_ref() {
            let r = r.map_err(err(&refs_path))?;
            if hit.is_none_or(|h| h.id != r.node) {
                hit = None;
                while let Some(n) = next {
                    if n.id > r.node {
                        break;
                    }
                    next = nodes.next().transpose().map_err(err(&nodes_path))?;
                    if n.id == r.node {
                        hit = Some(n);
                    }
                }
            }
            if let Some(node) = hit.filter(|n| n.at.lat.is_finite() && n.at.lon.is_finite()) {
                let path = found.next_path();
                found.push(Found { seq: r.seq, node }).map_err(err(&path))?;
            }
        }
        drop((refs, nodes));

        let found_path = found.next_path();
        let mut found = found.finish().map_err(err(&found_path))?.peekable();
        let path = scratch.file("ways");
        let mut out = BufWriter::new(File::create(&path).map_err(err(&path))?);
        let mut raw = BufReader::new(File::open(&raw_path).map_err(err(&raw_path))?);
        let mut own: Vec<(i64, LatLon)> = Vec::new();
        for seq in 0..ways {
            let way = read_way(&mut raw).and_then(|w| w.ok_or_else(short)).map_err(err(&raw_path))?;
            own.clear();
            while let Some(f) = found.next_if(|f| f.as_ref().map_or(true, |f| f.seq == seq)) {
                let f = f.map_err(err(&found_path))?;
                own.push((f.node.id, f.node.at));
            }
            write_way(&mut out, &way).and_then(|()| write_nodes(&mut out, &own)).map_err(err(&path))?;
        }
        out.into_inner().map_err(|e| scratch_error(&path, e.into_error()))?;
        drop(raw);
        let _ = std::fs::remove_file(&raw_path);
        Ok(ResolvedWays { source, relations, path, count: ways as usize })
    }
}

fn short() -> io::Error {
    io::Error::new(io::ErrorKind::UnexpectedEof, "a scratch file ends inside a way")
}

fn write_u32(out: &mut impl Write, v: usize) -> io::Result<()> {
    let v = u32::try_from(v).map_err(|_| io::Error::other("a way too large for the scratch file"))?;
    out.write_all(&v.to_le_bytes())
}

fn write_way(out: &mut impl Write, way: &Way) -> io::Result<()> {
    out.write_all(&way.id.to_le_bytes())?;
    let tags: Vec<(&str, &str)> = way.tags.iter().collect();
    write_u32(out, tags.len())?;
    for (k, v) in tags {
        for s in [k, v] {
            write_u32(out, s.len())?;
            out.write_all(s.as_bytes())?;
        }
    }
    write_u32(out, way.nodes.len())?;
    for id in &way.nodes {
        out.write_all(&id.to_le_bytes())?;
    }
    Ok(())
}

fn write_nodes(out: &mut impl Write, nodes: &[(i64, LatLon)]) -> io::Result<()> {
    write_u32(out, nodes.len())?;
    let mut bytes = [0u8; Node::SIZE];
    for &(id, at) in nodes {
        Node { id, at }.put(&mut bytes);
        out.write_all(&bytes)?;
    }
    Ok(())
}

/// Reads `n` bytes; an error where the file ends first.
fn read_bytes(input: &mut impl Read, n: usize) -> io::Result<Vec<u8>> {
    let mut bytes = vec![0u8; n];
    input.read_exact(&mut bytes).map_err(|e| if e.kind() == io::ErrorKind::UnexpectedEof { short() } else { e })?;
    Ok(bytes)
}

fn read_u32(input: &mut impl Read) -> io::Result<usize> {
    let b = read_bytes(input, 4)?;
    Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
}

/// A way as [`write_way`] wrote it; `None` at the end of the file.
fn read_way(input: &mut impl Read) -> io::Result<Option<Way>> {
    let mut id = [0u8; 8];
    let mut got = 0;
    while got < 8 {
        match input.read(&mut id[got..])? {
            0 if got == 0 => return Ok(None),
            0 => return Err(short()),
            n => got += n,
        }
    }
    let count = read_u32(input)?;
    let mut pairs = Vec::with_capacity(count.min(64));
    for _ in 0..count {
        let mut text = || -> io::Result<String> {
            let n = read_u32(input)?;
            String::from_utf8(read_bytes(input, n)?).map_err(|_| io::Error::other("a tag that is not UTF-8"))
        };
        let k = text()?;
        pairs.push((k, text()?));
    }
    let n = read_u32(input)?;
    let bytes = read_bytes(input, 8 * n)?;
    let nodes = bytes.chunks_exact(8).map(|b| i64_at(b, 0)).collect();
    Ok(Some(Way { id: i64::from_le_bytes(id), nodes, tags: Tags::from_pairs(pairs) }))
}

fn read_nodes(input: &mut impl Read) -> io::Result<Nodes> {
    let n = read_u32(input)?;
    let bytes = read_bytes(input, Node::SIZE * n)?;
    Ok(Nodes::from_unsorted(bytes.chunks_exact(Node::SIZE).map(Node::get).map(|n| (n.id, n.at)).collect()))
}

/// The kept ways of an extract, each with the positions of those of its nodes that the
/// extract holds, in a scratch file (see the module docs); and its kept relations.
pub struct ResolvedWays {
    source: String,
    relations: Vec<Relation>,
    path: PathBuf,
    count: usize,
}

impl ResolvedWays {
    /// Ways held.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no way is held.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl WaySource for ResolvedWays {
    fn source(&self) -> &str {
        &self.source
    }

    fn relations(&self) -> &[Relation] {
        &self.relations
    }

    fn way_count(&self) -> usize {
        self.count
    }

    fn each_way(&self, f: &mut dyn FnMut(&Way, &Nodes) -> Result<()>) -> Result<()> {
        let err = |e| scratch_error(&self.path, e);
        let mut input = BufReader::with_capacity(256 * 1024, File::open(&self.path).map_err(err)?);
        for _ in 0..self.count {
            let way = read_way(&mut input).and_then(|w| w.ok_or_else(short)).map_err(err)?;
            let nodes = read_nodes(&mut input).map_err(err)?;
            f(&way, &nodes)?;
        }
        Ok(())
    }
}

/// Reads a `.osm.pbf` file's kept ways and relations ([`crate::pbf`]'s three passes) and
/// resolves the ways' nodes on disk, in `scratch`.
pub fn read_pbf(
    path: &Path,
    scratch: &Scratch,
    progress: &mut dyn FnMut(crate::progress::Progress),
) -> Result<(ResolvedWays, Vec<String>)> {
    let scan = crate::pbf::scan(path, progress)?;
    let mut resolver = Resolver::new(scratch, RUN_RECORDS)?;
    let mut ways = 0usize;
    crate::pbf::kept_ways(path, &scan, progress, &mut |way| {
        ways += 1;
        if ways > crate::pbf::MAX_WAYS {
            return Err(crate::error::Error::TooMany {
                path: path.to_owned(),
                what: "ways",
                count: ways,
                max: crate::pbf::MAX_WAYS,
            });
        }
        resolver.add_way(&way)
    })?;
    crate::pbf::all_nodes(path, &scan, progress, &mut |id, at| resolver.add_node(id, at))?;
    let warnings = scan.warnings.clone();
    Ok((resolver.finish(scan.name.clone(), scan.relations)?, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::random::Rng;

    /// Random ways over node ids in `-30..300`, and nodes for some of those ids (and
    /// others), in random order, some repeated with another position, some not finite.
    fn random(seed: u64) -> (Vec<Way>, Vec<(i64, LatLon)>) {
        let mut rng = Rng::new(seed);
        let ways = (0..rng.int(0, 60))
            .map(|k| Way {
                id: i64::from(rng.int(-5, 40)),
                nodes: (0..rng.int(0, 9)).map(|_| i64::from(rng.int(-30, 300))).collect(),
                tags: Tags::from_pairs([("building", format!("{k}"))]),
            })
            .collect();
        let nodes = (0..rng.int(0, 400))
            .map(|_| {
                let id = i64::from(rng.int(-40, 310));
                let lat = if rng.chance(0.05) { f64::NAN } else { f64::from(rng.range(-80.0, 80.0)) };
                (id, LatLon { lat, lon: f64::from(rng.range(-180.0, 180.0)) })
            })
            .collect();
        (ways, nodes)
    }

    /// The ways and node tables `Resolver` gives, `run` records a sorted run.
    fn resolved(ways: &[Way], nodes: &[(i64, LatLon)], run: usize) -> Vec<(Way, Nodes)> {
        let scratch = Scratch::new().unwrap();
        let mut r = Resolver::new(&scratch, run).unwrap();
        ways.iter().for_each(|w| r.add_way(w).unwrap());
        nodes.iter().for_each(|&(id, at)| r.add_node(id, at).unwrap());
        let resolved = r.finish("test".into(), Vec::new()).unwrap();
        assert_eq!(resolved.len(), ways.len());
        let mut out = Vec::new();
        resolved
            .each_way(&mut |w, n| {
                out.push((w.clone(), n.clone()));
                Ok(())
            })
            .unwrap();
        // Read twice alike.
        let mut again = 0;
        resolved
            .each_way(&mut |w, n| {
                assert_eq!((w, n), (&out[again].0, &out[again].1));
                again += 1;
                Ok(())
            })
            .unwrap();
        drop(resolved);
        let left: Vec<_> = std::fs::read_dir(scratch.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, ["ways"], "only the final ways file is left once resolved");
        out
    }

    #[test]
    fn random_ways_get_the_positions_the_node_table_gives() {
        for seed in 1..=40u64 {
            let (ways, nodes) = random(seed);
            // The importer's table: the last of a repeated id, finite coordinates only.
            let table = Nodes::from_unsorted(nodes.clone());
            let run = 1 + (seed as usize * 7) % 50;
            let out = resolved(&ways, &nodes, run);
            for ((way, own), expected) in out.iter().zip(&ways) {
                assert_eq!(way, expected, "seed {seed}");
                for id in &way.nodes {
                    let want = table.get(id).filter(|p| p.lat.is_finite() && p.lon.is_finite());
                    assert_eq!(own.get(id), want, "seed {seed}, way {}, node {id}", way.id);
                }
                assert!(own.iter().all(|(id, _)| way.nodes.contains(id)), "a way's table holds its own nodes only");
            }
        }
    }

    #[test]
    fn empty_extracts_and_ways_without_nodes_resolve() {
        assert!(resolved(&[], &[], 4).is_empty());
        let at = LatLon { lat: 1.0, lon: 2.0 };
        assert!(resolved(&[], &[(1, at), (1, at)], 1).is_empty());
        let way = Way { id: 7, nodes: vec![3, 1, 3], tags: Tags::default() };
        let out = resolved(std::slice::from_ref(&way), &[], 1);
        assert_eq!(out.len(), 1);
        assert!(out[0].1.is_empty(), "no node of the extract: every one missing");
        let empty = Way { id: 8, nodes: vec![], tags: Tags::default() };
        let out = resolved(&[empty.clone(), way.clone()], &[(3, at)], 1);
        assert_eq!((out[0].0.clone(), out[0].1.len()), (empty, 0));
        assert_eq!(out[1].1.get(&3), Some(&at));
        assert_eq!(out[1].1.get(&1), None);
    }
}
