//! The in-memory OpenStreetMap model the importer works on: nodes, ways and relations
//! with their tags, holding only what a city scene needs.
//!
//! [`crate::pbf`] fills it from a `.osm.pbf` file; tests build it by hand. Everything
//! after reading (geometry, heights, rasterising) takes this model, so every rule can be
//! tested without a PBF file.

use std::borrow::Cow;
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

/// An element's tags, in the order they were read. Held compactly, as a city's ways are
/// many: a boxed slice (no spare capacity), each key borrowed from [`KEPT_KEYS`] where it
/// is one of them, each value one allocation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tags(Box<[(Cow<'static, str>, Box<str>)]>);

/// `key` as a kept key's static name where it is one, so it costs no allocation.
fn key_of(key: String) -> Cow<'static, str> {
    match KEPT_KEYS.iter().find(|k| **k == key) {
        Some(k) => Cow::Borrowed(k),
        None => Cow::Owned(key),
    }
}

impl Tags {
    /// Tags from key-value pairs.
    pub fn from_pairs<K: Into<String>, V: Into<String>>(pairs: impl IntoIterator<Item = (K, V)>) -> Self {
        Tags(pairs.into_iter().map(|(k, v)| (key_of(k.into()), v.into().into_boxed_str())).collect())
    }

    /// Tags from key-value pairs, keeping only the [`KEPT_KEYS`].
    pub fn kept<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Self {
        Tags(
            pairs
                .into_iter()
                .filter_map(|(k, v)| {
                    KEPT_KEYS.iter().find(|kept| **kept == k).map(|kept| (Cow::Borrowed(*kept), v.into()))
                })
                .collect(),
        )
    }

    /// The value of `key`, if the element carries it.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| &**v)
    }

    /// Whether there are no tags.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Sets `key` to `value`, replacing an earlier value.
    pub fn insert(&mut self, key: impl Into<String>, value: impl Into<String>) {
        let (key, value) = (key.into(), value.into().into_boxed_str());
        match self.0.iter_mut().find(|(k, _)| *k == key) {
            Some(slot) => slot.1 = value,
            None => {
                let mut all = std::mem::take(&mut self.0).into_vec();
                all.push((key_of(key), value));
                self.0 = all.into_boxed_slice();
            }
        }
    }

    /// The key-value pairs.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str)> {
        self.0.iter().map(|(k, v)| (&**k, &**v))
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

/// Node positions by id: a table sorted by id, looked up by binary search (24 bytes a
/// node, against some 50 in a hash map at its usual load). Nodes are added in any order;
/// a node added twice keeps its last position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Nodes {
    /// Ids, ascending, each once.
    ids: Vec<i64>,
    /// The positions, in the ids' order.
    positions: Vec<LatLon>,
}

impl Nodes {
    /// A table of `(id, position)` pairs in any order (a repeated id keeps its last).
    pub fn from_unsorted(mut pairs: Vec<(i64, LatLon)>) -> Nodes {
        // A stable sort keeps repeats in the order given, so the last is the one kept.
        pairs.sort_by_key(|p| p.0);
        let mut nodes = Nodes { ids: Vec::with_capacity(pairs.len()), positions: Vec::with_capacity(pairs.len()) };
        for (id, p) in pairs {
            if nodes.ids.last() == Some(&id) {
                *nodes.positions.last_mut().expect("a position per id") = p;
            } else {
                nodes.ids.push(id);
                nodes.positions.push(p);
            }
        }
        nodes
    }

    /// Adds or replaces a node (in constant time when ids come in ascending order).
    pub fn insert(&mut self, id: i64, p: LatLon) {
        match self.ids.last() {
            Some(&last) if last >= id => match self.ids.binary_search(&id) {
                Ok(k) => self.positions[k] = p,
                Err(k) => {
                    self.ids.insert(k, id);
                    self.positions.insert(k, p);
                }
            },
            _ => {
                self.ids.push(id);
                self.positions.push(p);
            }
        }
    }

    /// The position of node `id`.
    pub fn get(&self, id: &i64) -> Option<&LatLon> {
        self.ids.binary_search(id).ok().map(|k| &self.positions[k])
    }

    /// Whether node `id` is known.
    pub fn contains_key(&self, id: &i64) -> bool {
        self.ids.binary_search(id).is_ok()
    }

    /// Nodes held.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The positions, in id order.
    pub fn values(&self) -> impl Iterator<Item = &LatLon> {
        self.positions.iter()
    }

    /// `(id, position)` pairs in id order.
    pub fn iter(&self) -> impl Iterator<Item = (&i64, &LatLon)> {
        self.ids.iter().zip(&self.positions)
    }
}

impl std::ops::Index<&i64> for Nodes {
    type Output = LatLon;

    fn index(&self, id: &i64) -> &LatLon {
        self.get(id).expect("a node the table holds")
    }
}

impl FromIterator<(i64, LatLon)> for Nodes {
    fn from_iter<I: IntoIterator<Item = (i64, LatLon)>>(iter: I) -> Nodes {
        Nodes::from_unsorted(iter.into_iter().collect())
    }
}

/// Nodes, ways and relations, as read from one source.
#[derive(Clone, Debug, Default)]
pub struct OsmData {
    /// Where the data came from (a file name), used in messages.
    pub source: String,
    /// Node positions by id (only the nodes that kept ways refer to).
    pub nodes: Nodes,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_node_table_finds_nodes_added_in_any_order_and_keeps_the_last_of_a_repeat() {
        let at = |lat: f64| LatLon { lat, lon: 0.0 };
        let mut nodes = Nodes::default();
        for (id, lat) in [(5, 1.0), (9, 2.0), (2, 3.0), (7, 4.0), (9, 5.0), (-3, 6.0)] {
            nodes.insert(id, at(lat));
        }
        assert_eq!(nodes.len(), 5);
        assert_eq!(nodes.get(&9), Some(&at(5.0)));
        assert_eq!(nodes[&-3], at(6.0));
        assert!(nodes.get(&4).is_none() && !nodes.contains_key(&8));
        assert_eq!(nodes.iter().map(|(k, _)| *k).collect::<Vec<_>>(), [-3, 2, 5, 7, 9]);
        let bulk = Nodes::from_unsorted(vec![
            (5, at(1.0)),
            (9, at(2.0)),
            (2, at(3.0)),
            (7, at(4.0)),
            (9, at(5.0)),
            (-3, at(6.0)),
        ]);
        assert_eq!(bulk, nodes);
    }
}
