//! Reading `.osm.pbf` files into the [`OsmData`] model, keeping only what a city needs.
//!
//! The file is read in three passes so that memory holds only the kept elements, never
//! the whole file (nodes come before the ways that use them, and ways before the
//! relations that use them):
//! 1. every block is decoded; multipolygon relations of buildings, water and green areas
//!    are kept, and the reader notes which blocks hold ways and which hold nodes;
//! 2. the way blocks again: ways that are buildings, streets or areas, or members of a
//!    kept relation, are kept;
//! 3. the node blocks again: the positions of the nodes the kept ways use.
//!
//! Plain nodes and DenseNodes are both read. Only the tag keys in
//! [`crate::model::KEPT_KEYS`] are kept.
//!
//! ## Bad files
//! A file is recognised as PBF by its first block header (`OSMHeader`); anything else is
//! [`Error::NotPbf`], with a hint for the formats people confuse with it (OSM XML, gzip,
//! bzip2). A file that ends inside a block, or has stray bytes after its last complete
//! block, is [`ImportError::Truncated`]. A file cut exactly between two blocks cannot be told
//! from a complete one (PBF has no end marker): it reads as a smaller extract. A block
//! that does not decode (a bad length, a broken zlib stream, whose Adler-32 checksum
//! catches changed bytes, or malformed protobuf) is [`Error::Corrupt`], with its offset.
//! osmpbf 0.3 can panic on some malformed data that decodes (an unknown member type, an
//! overflowing delta); such a panic is caught and reported as [`Error::Corrupt`] too.

use crate::error::{Error, Result};
use crate::features::{relation_is_wanted, way_is_wanted};
use crate::model::{LatLon, Member, MemberKind, Nodes, OsmData, Relation, Tags, Way};
use crate::progress::{Progress, Stage};
use osmpbf::{BlobDecode, BlobReader, BlobType, ByteOffset, PrimitiveBlock, RelMemberType};
use protrude::import::Error as ImportError;
use std::collections::HashSet;
use std::fs::File;
use std::io::{BufReader, Read};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The header features this reader understands.
const SUPPORTED_FEATURES: &[&str] = &["OsmSchema-V0.6", "DenseNodes"];

/// The most ways a file may give the importer (buildings, streets, areas and the members
/// of multipolygons; other ways are not kept): a country's worth. More is refused
/// ([`Error::TooMany`]) rather than read until memory runs out.
pub const MAX_WAYS: usize = 10_000_000;

/// The most nodes the kept ways may use (about 40 bytes of memory each).
pub const MAX_NODES: usize = 100_000_000;

/// What one data block holds.
#[derive(Clone, Copy, Debug)]
struct BlockInfo {
    offset: u64,
    has_nodes: bool,
    has_ways: bool,
}

/// Counts the bytes read through it.
struct Counting<R> {
    inner: R,
    count: Arc<AtomicU64>,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.count.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

/// Reads the buildings, streets and areas of a PBF file (see the module docs).
pub fn read(path: &Path, progress: &mut dyn FnMut(Progress)) -> Result<OsmData> {
    let scan = scan(path, progress)?;
    let mut data = OsmData::new(scan.name.clone());
    data.warnings.clone_from(&scan.warnings);
    data.relations.clone_from(&scan.relations);

    // Pass 2: ways.
    let mut needed: HashSet<i64> = HashSet::new();
    kept_ways(path, &scan, progress, &mut |way| {
        needed.extend(way.nodes.iter().copied());
        data.ways.push(way);
        if data.ways.len() > MAX_WAYS || needed.len() > MAX_NODES {
            return Err(too_many(path, data.ways.len(), needed.len()));
        }
        Ok(())
    })?;

    // Pass 3: the nodes those ways use, gathered and then sorted into the table once.
    let mut found: Vec<(i64, LatLon)> = Vec::with_capacity(needed.len());
    all_nodes(path, &scan, progress, &mut |id, p| {
        if needed.contains(&id) {
            found.push((id, p));
        }
        Ok(())
    })?;
    drop(needed);
    data.nodes = Nodes::from_unsorted(found);
    Ok(data)
}

/// What the first pass learns of a file: where its blocks are and what they hold, the
/// kept relations and the ways they use.
pub(crate) struct Scan {
    /// The file's name, for messages.
    pub(crate) name: String,
    blocks: Vec<BlockInfo>,
    /// The kept multipolygon relations, in file order.
    pub(crate) relations: Vec<Relation>,
    member_ways: HashSet<i64>,
    /// Blocks of unknown types, skipped.
    pub(crate) warnings: Vec<String>,
}

/// Pass 1: every block; keeps the relations, notes what each block holds.
pub(crate) fn scan(path: &Path, progress: &mut dyn FnMut(Progress)) -> Result<Scan> {
    let io = |error| Error::from(ImportError::Io { path: path.to_owned(), error });
    let len = std::fs::metadata(path).map_err(io)?.len();
    sniff(path, len)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string());
    let mut scan =
        Scan { name, blocks: Vec::new(), relations: Vec::new(), member_ways: HashSet::new(), warnings: Vec::new() };
    let count = Arc::new(AtomicU64::new(0));
    let file = File::open(path).map_err(io)?;
    let reader = BlobReader::new(Counting { inner: BufReader::new(file), count: count.clone() });
    let mut end_of_last = 0u64;
    for item in reader {
        let offset = end_of_last;
        let blob = item.map_err(|e| {
            if count.load(Ordering::Relaxed) >= len {
                Error::from(ImportError::Truncated {
                    path: path.to_owned(),
                    reason: format!("it ends inside the block that starts at byte {offset} ({len} bytes in all)"),
                })
            } else {
                corrupt(path, offset, e.to_string())
            }
        })?;
        end_of_last = count.load(Ordering::Relaxed);
        match blob.get_type() {
            BlobType::OsmHeader => {
                let header = blob.to_headerblock().map_err(|e| corrupt(path, offset, e.to_string()))?;
                if let Some(f) = header.required_features().iter().find(|f| !SUPPORTED_FEATURES.contains(&f.as_str())) {
                    return Err(Error::UnsupportedFeature { path: path.to_owned(), feature: f.clone() });
                }
            }
            BlobType::OsmData => {
                let info = guarded(path, offset, || {
                    let block = decode(&blob, path, offset)?;
                    let mut info = BlockInfo { offset, has_nodes: false, has_ways: false };
                    for group in block.groups() {
                        info.has_nodes |= group.nodes().len() > 0 || group.dense_nodes().next().is_some();
                        info.has_ways |= group.ways().len() > 0;
                        for r in group.relations() {
                            let tags = Tags::kept(r.tags());
                            if !relation_is_wanted(&tags) {
                                continue;
                            }
                            let members: Vec<Member> = r
                                .members()
                                .filter(|m| m.member_type == RelMemberType::Way)
                                .map(|m| Member {
                                    kind: MemberKind::Way,
                                    id: m.member_id,
                                    role: m.role().unwrap_or("").to_owned(),
                                })
                                .collect();
                            scan.member_ways.extend(members.iter().map(|m| m.id));
                            scan.relations.push(Relation { id: r.id(), members, tags });
                        }
                    }
                    Ok(info)
                })?;
                scan.blocks.push(info);
            }
            BlobType::Unknown(kind) => {
                scan.warnings.push(format!("the block at byte {offset} has the unknown type '{kind}'; skipped"))
            }
        }
        progress(Progress { stage: Stage::ScanFile, done: end_of_last, total: len });
    }
    if end_of_last != len {
        return Err(Error::from(ImportError::Truncated {
            path: path.to_owned(),
            reason: format!(
                "its last complete block ends at byte {end_of_last} but the file has {len} bytes; \
                 the rest is not a whole block"
            ),
        }));
    }
    Ok(scan)
}

/// Pass 2: calls `keep` with every way that is a building, street or area, or a member
/// of a kept relation, in file order.
pub(crate) fn kept_ways(
    path: &Path,
    scan: &Scan,
    progress: &mut dyn FnMut(Progress),
    keep: &mut dyn FnMut(Way) -> Result<()>,
) -> Result<()> {
    let mut seek = BlobReader::seekable_from_path(path).map_err(|e| corrupt(path, 0, e.to_string()))?;
    let way_blocks: Vec<BlockInfo> = scan.blocks.iter().copied().filter(|b| b.has_ways).collect();
    for (k, info) in way_blocks.iter().enumerate() {
        guarded(path, info.offset, || {
            let block = decode_at(&mut seek, path, info.offset)?;
            for group in block.groups() {
                for w in group.ways() {
                    let tags = Tags::kept(w.tags());
                    if way_is_wanted(&tags) || scan.member_ways.contains(&w.id()) {
                        keep(Way { id: w.id(), nodes: w.refs().collect(), tags })?;
                    }
                }
            }
            Ok(())
        })?;
        progress(Progress { stage: Stage::ReadWays, done: k as u64 + 1, total: way_blocks.len() as u64 });
    }
    Ok(())
}

/// Pass 3: calls `node` with every node of the file (plain and dense), in file order.
pub(crate) fn all_nodes(
    path: &Path,
    scan: &Scan,
    progress: &mut dyn FnMut(Progress),
    node: &mut dyn FnMut(i64, LatLon) -> Result<()>,
) -> Result<()> {
    let mut seek = BlobReader::seekable_from_path(path).map_err(|e| corrupt(path, 0, e.to_string()))?;
    let node_blocks: Vec<BlockInfo> = scan.blocks.iter().copied().filter(|b| b.has_nodes).collect();
    for (k, info) in node_blocks.iter().enumerate() {
        guarded(path, info.offset, || {
            let block = decode_at(&mut seek, path, info.offset)?;
            for group in block.groups() {
                for n in group.nodes() {
                    node(n.id(), LatLon { lat: n.lat(), lon: n.lon() })?;
                }
                for n in group.dense_nodes() {
                    node(n.id(), LatLon { lat: n.lat(), lon: n.lon() })?;
                }
            }
            Ok(())
        })?;
        progress(Progress { stage: Stage::ReadNodes, done: k as u64 + 1, total: node_blocks.len() as u64 });
    }
    Ok(())
}

/// The error for a file past [`MAX_WAYS`] or [`MAX_NODES`].
fn too_many(path: &Path, ways: usize, nodes: usize) -> Error {
    let (what, count, max) = if ways > MAX_WAYS { ("ways", ways, MAX_WAYS) } else { ("nodes", nodes, MAX_NODES) };
    Error::TooMany { path: path.to_owned(), what, count, max }
}

fn corrupt(path: &Path, offset: u64, reason: String) -> Error {
    Error::Corrupt { path: path.to_owned(), offset, reason }
}

fn decode(blob: &osmpbf::Blob, path: &Path, offset: u64) -> Result<PrimitiveBlock> {
    match blob.decode() {
        Ok(BlobDecode::OsmData(block)) => Ok(block),
        Ok(_) => Err(corrupt(path, offset, "the block changed type between passes".into())),
        Err(e) => Err(corrupt(path, offset, e.to_string())),
    }
}

fn decode_at(reader: &mut BlobReader<BufReader<File>>, path: &Path, offset: u64) -> Result<PrimitiveBlock> {
    let blob = reader.blob_from_offset(ByteOffset(offset)).map_err(|e| corrupt(path, offset, e.to_string()))?;
    decode(&blob, path, offset)
}

/// Runs `f`, turning a panic inside the PBF decoder into [`Error::Corrupt`].
fn guarded<T>(path: &Path, offset: u64, f: impl FnOnce() -> Result<T>) -> Result<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        Err(corrupt(path, offset, format!("the PBF decoder failed on malformed data ({what})")))
    })
}

/// Checks that the file starts like a PBF file: a 4-byte header length, then a
/// `BlobHeader` whose type is `OSMHeader`.
fn sniff(path: &Path, len: u64) -> Result<()> {
    let not_pbf = |reason: String| Error::NotPbf { path: path.to_owned(), reason };
    if len == 0 {
        return Err(not_pbf("the file is empty".into()));
    }
    let mut head = [0u8; 16];
    let mut file = File::open(path).map_err(|error| Error::from(ImportError::Io { path: path.to_owned(), error }))?;
    let mut got = 0;
    while got < head.len() {
        match file.read(&mut head[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(error) => return Err(Error::from(ImportError::Io { path: path.to_owned(), error })),
        }
    }
    let head = &head[..got];
    let signature = b"\x0a\x09OSMHeader";
    if head.len() >= 4 + signature.len() && &head[4..4 + signature.len()] == signature {
        return Ok(());
    }
    if head.len() >= 4 + 2 && head.len() < 4 + signature.len() && signature.starts_with(&head[4..]) {
        return Err(Error::from(ImportError::Truncated {
            path: path.to_owned(),
            reason: format!("it has only {len} bytes"),
        }));
    }
    let text = String::from_utf8_lossy(head);
    let looks_like = if text.trim_start().starts_with("<?xml") || text.trim_start().starts_with("<osm") {
        "it is XML (an .osm file?); convert it with e.g. `osmium cat FILE.osm -o FILE.osm.pbf`".to_string()
    } else if head.starts_with(&[0x1f, 0x8b]) {
        "it is gzip-compressed; an .osm.pbf file is not".to_string()
    } else if head.starts_with(b"BZh") {
        "it is bzip2-compressed (an .osm.bz2 file?)".to_string()
    } else if head.len() >= 5 && &head[4..5] == b"\x0a" {
        let name: String = head.get(6..).map(|t| String::from_utf8_lossy(t).into_owned()).unwrap_or_default();
        format!("its first block is not an OSMHeader block (it starts with '{}')", name.escape_default())
    } else {
        "it does not start with an OSMHeader block".to_string()
    };
    Err(not_pbf(looks_like))
}
