//! A minimal OpenStreetMap `.osm.pbf` writer: protobuf encoded by hand, blocks stored
//! raw (uncompressed, which the PBF format allows and osmpbf reads), so that tests can
//! make small real PBF files (no buildings, odd coordinates, malformed members) without
//! a PBF-writing dependency.
//!
//! It writes plain rows (nodes as `(id, lat, lon)`, ways and relations as tuples), so it
//! needs no protrude crate: an [`Extract`] builds a small city of them with fresh ids
//! and encodes it whole, and [`Block`] with [`blob`] and [`header_block`] make files
//! piece by piece (odd block types, required features).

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

    /// A group of elements, each encoded by `element` into its own message, stored
    /// under `field` (1 node, 3 way, 4 relation).
    fn group<T>(&mut self, field: u32, items: &[T], mut element: impl FnMut(&mut Self, &T, &mut Vec<u8>)) {
        let mut group = Vec::new();
        for item in items {
            let mut message = Vec::new();
            element(self, item, &mut message);
            bytes(&mut group, field, &message);
        }
        self.groups.push(group);
    }

    /// A group of plain (non-dense) nodes `(id, lat, lon)`, untagged.
    pub fn plain_nodes(&mut self, nodes: &[(i64, f64, f64)]) {
        self.group(1, nodes, |_, &(id, lat, lon), node| {
            uint(node, 1, zigzag(id));
            uint(node, 8, zigzag((lat * 1e7).round() as i64));
            uint(node, 9, zigzag((lon * 1e7).round() as i64));
        });
    }

    /// A group of ways `(id, node ids, tags)`.
    pub fn ways(&mut self, ways: &[WayRow]) {
        self.group(3, ways, |block, (id, refs, tags), way| {
            uint(way, 1, *id as u64);
            block.tag_fields(way, tags);
            packed(way, 8, delta(refs.iter().copied()));
        });
    }

    /// A group of relations `(id, members as (type code, id, role), tags)`; type codes:
    /// 0 node, 1 way, 2 relation (others are malformed).
    pub fn relations(&mut self, relations: &[RelationRow]) {
        self.group(4, relations, |block, (id, members, tags), rel| {
            uint(rel, 1, *id as u64);
            block.tag_fields(rel, tags);
            let roles: Vec<u64> = members.iter().map(|m| block.sid(&m.2)).collect();
            packed(rel, 8, roles);
            packed(rel, 9, delta(members.iter().map(|m| m.1)));
            packed(rel, 10, members.iter().map(|m| m.0));
        });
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

/// The member type code of a way in a [`RelationRow`].
pub const WAY: u64 = 1;

/// A small OpenStreetMap extract as plain rows, built with fresh ids; [`Extract::encode`]
/// writes it as a PBF file.
#[derive(Clone, Debug)]
pub struct Extract {
    /// Nodes `(id, lat, lon)`, in the order added.
    pub nodes: Vec<(i64, f64, f64)>,
    /// Ways, in the order added.
    pub ways: Vec<WayRow>,
    /// Relations, in the order added.
    pub relations: Vec<RelationRow>,
    next: i64,
}

impl Default for Extract {
    fn default() -> Self {
        Extract::new()
    }
}

fn tag_list(tags: &[(&str, &str)]) -> TagList {
    tags.iter().map(|&(k, v)| (k.to_owned(), v.to_owned())).collect()
}

impl Extract {
    /// An empty extract.
    pub fn new() -> Self {
        Extract { nodes: Vec::new(), ways: Vec::new(), relations: Vec::new(), next: 1 }
    }

    /// A fresh id.
    pub fn id(&mut self) -> i64 {
        self.next += 1;
        self.next
    }

    /// A node at `lat, lon`; returns its id.
    pub fn node(&mut self, lat: f64, lon: f64) -> i64 {
        let id = self.id();
        self.nodes.push((id, lat, lon));
        id
    }

    /// Nodes of a closed rectangle about `w` m east-west and `h` m north-south, centred at
    /// `lat, lon` (placed with a rough spherical scale; tests measure exactly).
    pub fn rect(&mut self, lat: f64, lon: f64, w: f64, h: f64) -> Vec<i64> {
        let dlat = 0.5 * h / 111_132.0;
        let dlon = 0.5 * w / (111_320.0 * lat.to_radians().cos());
        let ids = vec![
            self.node(lat - dlat, lon - dlon),
            self.node(lat - dlat, lon + dlon),
            self.node(lat + dlat, lon + dlon),
            self.node(lat + dlat, lon - dlon),
        ];
        let mut ring = ids.clone();
        ring.push(ids[0]);
        ring
    }

    /// A way over `nodes` with `tags`; returns its id.
    pub fn way(&mut self, nodes: &[i64], tags: &[(&str, &str)]) -> i64 {
        let id = self.id();
        self.ways.push((id, nodes.to_vec(), tag_list(tags)));
        id
    }

    /// A rectangular building; returns the way id.
    pub fn building(&mut self, lat: f64, lon: f64, w: f64, h: f64, tags: &[(&str, &str)]) -> i64 {
        let ring = self.rect(lat, lon, w, h);
        let mut all = vec![("building", "yes")];
        all.extend_from_slice(tags);
        self.way(&ring, &all)
    }

    /// A `type=multipolygon` relation `id` whose members are all ways, given as
    /// `(way id, role)`, with `tags` besides `type` (a `type` among them is replaced).
    pub fn multipolygon(&mut self, id: i64, ways: &[(i64, &str)], tags: &[(&str, &str)]) {
        let members = ways.iter().map(|&(way, role)| (WAY, way, role.to_owned())).collect();
        let mut tags = tag_list(tags);
        match tags.iter_mut().find(|(k, _)| k == "type") {
            Some(slot) => slot.1 = "multipolygon".into(),
            None => tags.push(("type".into(), "multipolygon".into())),
        }
        self.relations.push((id, members, tags));
    }

    /// The extract as a PBF file: a header block, then the nodes (dense, or plain when
    /// `dense` is false) sorted by id, the ways and the relations, in that order, in
    /// blocks of at most [`BLOCK_ELEMENTS`] elements (the format's recommendation; a small
    /// extract is one block of each).
    pub fn encode(&self, dense: bool) -> Vec<u8> {
        let mut out = Vec::new();
        blob(&mut out, "OSMHeader", &header_block(&["OsmSchema-V0.6", "DenseNodes"]));
        let mut nodes = self.nodes.clone();
        nodes.sort_by_key(|n| n.0);
        for chunk in chunks(&nodes) {
            let mut block = Block::new();
            if dense {
                block.dense_nodes(chunk);
            } else {
                block.plain_nodes(chunk);
            }
            blob(&mut out, "OSMData", &block.encode());
        }
        for chunk in chunks(&self.ways) {
            let mut block = Block::new();
            block.ways(chunk);
            blob(&mut out, "OSMData", &block.encode());
        }
        for chunk in chunks(&self.relations) {
            let mut block = Block::new();
            block.relations(chunk);
            blob(&mut out, "OSMData", &block.encode());
        }
        out
    }
}

/// The most elements [`Extract::encode`] puts in one block.
pub const BLOCK_ELEMENTS: usize = 8000;

/// `rows` in blocks of at most [`BLOCK_ELEMENTS`]; one (empty) block when there are none.
fn chunks<T>(rows: &[T]) -> Vec<&[T]> {
    if rows.is_empty() {
        vec![rows]
    } else {
        rows.chunks(BLOCK_ELEMENTS).collect()
    }
}
