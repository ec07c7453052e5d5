//! Helpers shared by the integration tests: the shipped extract, and synthetic OSM data
//! built as an extract of the test-support crate's PBF writer
//! ([`protrude_test_support::pbf::Extract`]), read as the importer's model or encoded as
//! a PBF file.

#![allow(dead_code, unused_imports)]

use protrude_osm::model::{Member, MemberKind, OsmData, Relation, Tags};
use protrude_test_support::pbf::Extract;
use std::ops::{Deref, DerefMut};
use std::path::PathBuf;

pub use protrude_test_support::scratch;

/// The Helsinki extract shipped with the repository.
pub fn helsinki() -> PathBuf {
    protrude_osm::shipped::helsinki_path()
}

/// Synthetic OSM data: an [`Extract`] (nodes, ways, multipolygons with fresh ids; its
/// methods are this type's) and the data source's name.
pub struct Synth {
    /// The extract built so far.
    pub extract: Extract,
    source: String,
}

impl Deref for Synth {
    type Target = Extract;

    fn deref(&self) -> &Extract {
        &self.extract
    }
}

impl DerefMut for Synth {
    fn deref_mut(&mut self) -> &mut Extract {
        &mut self.extract
    }
}

impl Synth {
    /// Empty data named `source`.
    pub fn new(source: &str) -> Self {
        Synth { extract: Extract::new(), source: source.into() }
    }

    /// The data as the importer's model, as if read from a PBF file of it.
    pub fn data(&self) -> OsmData {
        let mut data = OsmData::new(&self.source);
        for &(id, lat, lon) in &self.nodes {
            data.add_node(id, lat, lon);
        }
        for (id, nodes, tags) in &self.ways {
            let tags: Vec<(&str, &str)> = tags.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
            data.add_way(*id, nodes, &tags);
        }
        for (id, members, tags) in &self.relations {
            let members = members
                .iter()
                .map(|(code, id, role)| {
                    let kind = match code {
                        0 => MemberKind::Node,
                        1 => MemberKind::Way,
                        _ => MemberKind::Relation,
                    };
                    Member { kind, id: *id, role: role.clone() }
                })
                .collect();
            let tags = Tags::from_pairs(tags.iter().map(|(k, v)| (k.as_str(), v.as_str())));
            data.relations.push(Relation { id: *id, members, tags });
        }
        data
    }
}
