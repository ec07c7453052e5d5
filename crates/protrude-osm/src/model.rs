//! The in-memory OpenStreetMap model the importer works on: nodes, ways and relations
//! with their tags, holding only what a city scene needs.
//!
//! [`crate::pbf`] fills it from a `.osm.pbf` file; tests build it by hand. Everything
//! after reading (geometry, heights, rasterising) takes this model, so every rule can be
//! tested without a PBF file.

use std::collections::HashMap;
use std::fmt;

/// The tag keys the importer reads; the PBF reader drops all others to save memory.
pub const KEPT_KEYS: &[&str] = &[
    "building",
    "building:part",
    "height",
    "building:height",
    "building:levels",
    "roof:levels",
    "min_height",
    "building:min_level",
    "highway",
    "area",
    "tunnel",
    "leisure",
    "landuse",
    "natural",
    "waterway",
    "type",
];

/// A node's position in WGS84 degrees (the core's, which the projection takes).
pub use protrude::scene::geo::LatLon;

/// An element's tags, in the order they were read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tags(Vec<(String, String)>);

impl Tags {
    /// Tags from key-value pairs.
    pub fn from_pairs<K: Into<String>, V: Into<String>>(pairs: impl IntoIterator<Item = (K, V)>) -> Self {
        Tags(pairs.into_iter().map(|(k, v)| (k.into(), v.into())).collect())
    }

    /// Tags from key-value pairs, keeping only the [`KEPT_KEYS`].
    pub fn kept<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Self {
        Tags(pairs.into_iter().filter(|(k, _)| KEPT_KEYS.contains(k)).map(|(k, v)| (k.into(), v.into())).collect())
    }

    /// The value of `key`, if the element carries it.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// Whether there are no tags.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Sets `key` to `value`, replacing an earlier value.
    pub fn insert(&mut self, key: impl Into<String>, value: impl Into<String>) {
        let (key, value) = (key.into(), value.into());
        match self.0.iter_mut().find(|(k, _)| *k == key) {
            Some(slot) => slot.1 = value,
            None => self.0.push((key, value)),
        }
    }

    /// The key-value pairs.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v.as_str()))
    }
}

/// A way: an ordered list of node references. Closed when the first and last are equal.
#[derive(Clone, Debug, PartialEq)]
pub struct Way {
    /// The OSM way id.
    pub id: i64,
    /// Node ids, in order.
    pub nodes: Vec<i64>,
    /// The kept tags.
    pub tags: Tags,
}

impl Way {
    /// Whether the way ends where it starts (and has at least one segment).
    pub fn is_closed(&self) -> bool {
        self.nodes.len() > 1 && self.nodes.first() == self.nodes.last()
    }
}

/// What a relation member refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MemberKind {
    /// A node.
    Node,
    /// A way.
    Way,
    /// Another relation.
    Relation,
}

/// One member of a relation.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// What the member is.
    pub kind: MemberKind,
    /// Its id.
    pub id: i64,
    /// Its role, e.g. `outer` or `inner` in a multipolygon.
    pub role: String,
}

/// A relation (only multipolygons are used).
#[derive(Clone, Debug, PartialEq)]
pub struct Relation {
    /// The OSM relation id.
    pub id: i64,
    /// The members, in order.
    pub members: Vec<Member>,
    /// The kept tags.
    pub tags: Tags,
}

/// An element that can become a building or an area: a way or a relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ElementId {
    /// A closed way.
    Way(i64),
    /// A multipolygon relation.
    Relation(i64),
}

impl ElementId {
    /// A 64-bit value unique per element, for hashing (ways and relations may share ids).
    pub fn key(self) -> u64 {
        match self {
            ElementId::Way(id) => (id as u64).wrapping_mul(2),
            ElementId::Relation(id) => (id as u64).wrapping_mul(2) | 1,
        }
    }
}

impl fmt::Display for ElementId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ElementId::Way(id) => write!(f, "way {id}"),
            ElementId::Relation(id) => write!(f, "relation {id}"),
        }
    }
}

/// Nodes, ways and relations, as read from one source.
#[derive(Clone, Debug, Default)]
pub struct OsmData {
    /// Where the data came from (a file name), used in messages.
    pub source: String,
    /// Node positions by id (only the nodes that kept ways refer to).
    pub nodes: HashMap<i64, LatLon>,
    /// The kept ways.
    pub ways: Vec<Way>,
    /// The kept relations.
    pub relations: Vec<Relation>,
    /// Problems met while reading that did not stop it (e.g. blocks of an unknown type).
    pub warnings: Vec<String>,
}

impl OsmData {
    /// An empty model; `source` names it in messages.
    pub fn new(source: impl Into<String>) -> Self {
        OsmData { source: source.into(), ..Default::default() }
    }

    /// Adds a node.
    pub fn add_node(&mut self, id: i64, lat: f64, lon: f64) {
        self.nodes.insert(id, LatLon { lat, lon });
    }

    /// Adds a way with its tags.
    pub fn add_way(&mut self, id: i64, nodes: &[i64], tags: &[(&str, &str)]) {
        self.ways.push(Way { id, nodes: nodes.to_vec(), tags: Tags::from_pairs(tags.iter().copied()) });
    }

    /// Adds a `type=multipolygon` relation whose members are all ways, given as
    /// `(way id, role)`, with the given tags besides `type`.
    pub fn add_multipolygon(&mut self, id: i64, ways: &[(i64, &str)], tags: &[(&str, &str)]) {
        let members = ways.iter().map(|&(id, role)| Member { kind: MemberKind::Way, id, role: role.into() }).collect();
        let mut tags = Tags::from_pairs(tags.iter().copied());
        tags.insert("type", "multipolygon");
        self.relations.push(Relation { id, members, tags });
    }
}
