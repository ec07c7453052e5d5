//! A minimal `.osm.pbf` writer for tests: protobuf encoded by hand, blocks stored raw
//! (uncompressed, which the PBF format allows and osmpbf reads), so that tests can make
//! small real PBF files (no buildings, odd coordinates, malformed members) without a
//! PBF-writing dependency.

use protrude_osm::model::{MemberKind, OsmData};

fn varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn key(buf: &mut Vec<u8>, field: u32, wire: u8) {
    varint(buf, (u64::from(field) << 3) | u64::from(wire));
}

fn uint(buf: &mut Vec<u8>, field: u32, v: u64) {
    key(buf, field, 0);
    varint(buf, v);
}

fn bytes(buf: &mut Vec<u8>, field: u32, data: &[u8]) {
    key(buf, field, 2);
    varint(buf, data.len() as u64);
    buf.extend_from_slice(data);
}

fn packed(buf: &mut Vec<u8>, field: u32, values: impl IntoIterator<Item = u64>) {
    let mut inner = Vec::new();
    values.into_iter().for_each(|v| varint(&mut inner, v));
    bytes(buf, field, &inner);
}

fn delta(values: impl IntoIterator<Item = i64>) -> Vec<u64> {
    let mut last = 0;
    values
        .into_iter()
        .map(|v| {
            let d = zigzag(v - last);
            last = v;
            d
        })
        .collect()
}

/// Appends one blob (header length, `BlobHeader`, raw `Blob`) to `out`.
pub fn blob(out: &mut Vec<u8>, kind: &str, data: &[u8]) {
    let mut body = Vec::new();
    bytes(&mut body, 1, data); // raw
    uint(&mut body, 2, data.len() as u64); // raw_size
    let mut header = Vec::new();
    bytes(&mut header, 1, kind.as_bytes()); // type
    uint(&mut header, 3, body.len() as u64); // datasize
    out.extend_from_slice(&(header.len() as u32).to_be_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&body);
}

/// A `HeaderBlock` requiring the given features.
pub fn header_block(required: &[&str]) -> Vec<u8> {
    let mut b = Vec::new();
    for f in required {
        bytes(&mut b, 4, f.as_bytes());
    }
    bytes(&mut b, 16, b"protrude-osm tests");
    b
}

/// Key-value pairs.
pub type TagList = Vec<(String, String)>;
/// A way: id, node ids, tags.
pub type WayRow = (i64, Vec<i64>, TagList);
/// A relation: id, members as (type code, id, role), tags.
pub type RelationRow = (i64, Vec<(u64, i64, String)>, TagList);

/// A `PrimitiveBlock` under construction: a string table and groups.
#[derive(Default)]
pub struct Block {
    strings: Vec<String>,
    groups: Vec<Vec<u8>>,
}

impl Block {
    /// An empty block (string 0 is the empty string, as the format expects).
    pub fn new() -> Self {
        Block { strings: vec![String::new()], groups: Vec::new() }
    }

    fn sid(&mut self, s: &str) -> u64 {
        match self.strings.iter().position(|t| t == s) {
            Some(i) => i as u64,
            None => {
                self.strings.push(s.into());
                self.strings.len() as u64 - 1
            }
        }
    }

    fn tag_fields(&mut self, buf: &mut Vec<u8>, tags: &[(String, String)]) {
        let keys: Vec<u64> = tags.iter().map(|(k, _)| self.sid(k)).collect();
        let vals: Vec<u64> = tags.iter().map(|(_, v)| self.sid(v)).collect();
        if !keys.is_empty() {
            packed(buf, 2, keys);
            packed(buf, 3, vals);
        }
    }

    /// A group of DenseNodes `(id, lat, lon)`, untagged.
    pub fn dense_nodes(&mut self, nodes: &[(i64, f64, f64)]) {
        let mut dense = Vec::new();
        packed(&mut dense, 1, delta(nodes.iter().map(|n| n.0)));
        packed(&mut dense, 8, delta(nodes.iter().map(|n| (n.1 * 1e7).round() as i64)));
        packed(&mut dense, 9, delta(nodes.iter().map(|n| (n.2 * 1e7).round() as i64)));
        let mut group = Vec::new();
        bytes(&mut group, 2, &dense);
        self.groups.push(group);
    }

    /// A group of plain (non-dense) nodes `(id, lat, lon)`, untagged.
    pub fn plain_nodes(&mut self, nodes: &[(i64, f64, f64)]) {
        let mut group = Vec::new();
        for &(id, lat, lon) in nodes {
            let mut node = Vec::new();
            uint(&mut node, 1, zigzag(id));
            uint(&mut node, 8, zigzag((lat * 1e7).round() as i64));
            uint(&mut node, 9, zigzag((lon * 1e7).round() as i64));
            bytes(&mut group, 1, &node);
        }
        self.groups.push(group);
    }

    /// A group of ways `(id, node ids, tags)`.
    pub fn ways(&mut self, ways: &[WayRow]) {
        let mut group = Vec::new();
        for (id, refs, tags) in ways {
            let mut way = Vec::new();
            uint(&mut way, 1, *id as u64);
            self.tag_fields(&mut way, tags);
            packed(&mut way, 8, delta(refs.iter().copied()));
            bytes(&mut group, 3, &way);
        }
        self.groups.push(group);
    }

    /// A group of relations `(id, members as (type code, id, role), tags)`; type codes:
    /// 0 node, 1 way, 2 relation (others are malformed).
    pub fn relations(&mut self, relations: &[RelationRow]) {
        let mut group = Vec::new();
        for (id, members, tags) in relations {
            let mut rel = Vec::new();
            uint(&mut rel, 1, *id as u64);
            self.tag_fields(&mut rel, tags);
            let roles: Vec<u64> = members.iter().map(|m| self.sid(&m.2)).collect();
            packed(&mut rel, 8, roles);
            packed(&mut rel, 9, delta(members.iter().map(|m| m.1)));
            packed(&mut rel, 10, members.iter().map(|m| m.0));
            bytes(&mut group, 4, &rel);
        }
        self.groups.push(group);
    }

    /// The encoded `PrimitiveBlock`.
    pub fn encode(&self) -> Vec<u8> {
        let mut table = Vec::new();
        for s in &self.strings {
            bytes(&mut table, 1, s.as_bytes());
        }
        let mut b = Vec::new();
        bytes(&mut b, 1, &table);
        for g in &self.groups {
            bytes(&mut b, 2, g);
        }
        b
    }
}

/// Encodes a whole model as a PBF file: a header block, then one block of nodes (dense,
/// or plain when `dense` is false), one of ways and one of relations, in that order.
pub fn encode(data: &OsmData, dense: bool) -> Vec<u8> {
    let mut out = Vec::new();
    blob(&mut out, "OSMHeader", &header_block(&["OsmSchema-V0.6", "DenseNodes"]));
    let mut nodes: Vec<(i64, f64, f64)> = data.nodes.iter().map(|(&id, p)| (id, p.lat, p.lon)).collect();
    nodes.sort_by_key(|n| n.0);
    let mut block = Block::new();
    if dense {
        block.dense_nodes(&nodes);
    } else {
        block.plain_nodes(&nodes);
    }
    blob(&mut out, "OSMData", &block.encode());
    let tags = |t: &protrude_osm::model::Tags| t.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let mut block = Block::new();
    block.ways(&data.ways.iter().map(|w| (w.id, w.nodes.clone(), tags(&w.tags))).collect::<Vec<_>>());
    blob(&mut out, "OSMData", &block.encode());
    let mut block = Block::new();
    let relations: Vec<_> = data
        .relations
        .iter()
        .map(|r| {
            let members = r
                .members
                .iter()
                .map(|m| {
                    let code = match m.kind {
                        MemberKind::Node => 0,
                        MemberKind::Way => 1,
                        MemberKind::Relation => 2,
                    };
                    (code, m.id, m.role.clone())
                })
                .collect();
            (r.id, members, tags(&r.tags))
        })
        .collect();
    block.relations(&relations);
    blob(&mut out, "OSMData", &block.encode());
    out
}
