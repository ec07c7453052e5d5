//! What the map holds: buildings, streets and areas, taken from the OSM model and
//! projected to the local metric plane.
//!
//! - **Buildings**: closed ways tagged `building=*` (any value but `no`) and
//!   `type=multipolygon` relations tagged `building=*`, whose `outer` (or empty-role)
//!   and `inner` member ways are stitched into rings; inner rings are holes. A closed way
//!   that carries its own `building` tag and is also an outer member of a building
//!   relation is the same building mapped twice: the relation is kept, the way skipped.
//! - **Building parts**: closed ways and multipolygons tagged `building:part=*` (and not
//!   `building`), with heights by the same rules. As Simple 3D Buildings asks, a part
//!   replaces its building where it lies: inside the building that holds most of its
//!   texels, the part's height wins even when it is lower than the outline's (a podium
//!   beside a tower); the outline's height remains only where no part covers it. A part
//!   that lies in no building is drawn like a building.
//! - **Streets**: `highway=*` ways (not `tunnel=yes|building_passage`), drawn as strokes
//!   whose width depends on the class, see [`street_class`].
//! - **Areas**: green (`leisure=park|garden`, `landuse=grass|forest|meadow|village_green`,
//!   `natural=wood|scrub|grassland`), water (`natural=water`, `waterway=riverbank`,
//!   `landuse=basin|reservoir`) and paved squares (`highway=pedestrian|footway` with
//!   `area=yes`), from closed ways and multipolygons. The sea (`natural=coastline`) is
//!   not assembled: coastlines need closing along the extract's border.
//!
//! A building that cannot be drawn (not closed, fewer than 3 distinct nodes, nodes or
//! member ways missing from the extract, rings that do not close) is skipped with a
//! warning naming its id; the rest of the city is imported. A footprint that crosses
//! itself is kept, with a warning, and filled by the even-odd rule.
//!
//! Each concern in its own module: the tag rules (`tags`: buildings, parts, area kinds,
//! street classes), multipolygon ring stitching (`rings`), and the projection of
//! [`Building`]s, [`Street`]s and [`Area`]s (`buildings`, `streets`, `areas`, each in
//! its drawing order); the colors they are drawn in are in [`crate::palette`].

mod areas;
mod buildings;
mod points;
mod rings;
mod streets;
mod tags;

pub use areas::{draw_order, Area};
pub use buildings::Building;
pub use points::{Points, PointsWriter};
pub use streets::Street;
pub use tags::{
    area_kind, is_building, is_part, relation_is_wanted, street_class, way_is_wanted, AreaKind, StreetClass,
};

use crate::error::{Error, Result};
use crate::height::HeightRules;
use crate::model::{MemberKind, Nodes, OsmData, Relation, Way};
use crate::report::ImportReport;
use crate::scratch::Scratch;
use areas::{count_area, relation_area, way_area};
use buildings::{project_building, projection_for_points, projection_points, relation_candidates, way_candidate};
use protrude::scene::geo::Projection;
use std::collections::{HashMap, HashSet};
use streets::{is_street, street_pieces};

/// Where the importer reads an extract's ways from, as often as it needs: the in-memory
/// [`OsmData`], or the ways resolved on disk ([`crate::resolve::ResolvedWays`]).
pub trait WaySource {
    /// The source's name, for messages.
    fn source(&self) -> &str;
    /// The kept multipolygon relations.
    fn relations(&self) -> &[Relation];
    /// How many ways [`WaySource::each_way`] gives.
    fn way_count(&self) -> usize;
    /// Calls `f` with every way in order and a node table holding (at least) the
    /// positions of those of its nodes that the data has, with finite coordinates.
    fn each_way(&self, f: &mut dyn FnMut(&Way, &Nodes) -> Result<()>) -> Result<()>;
}

impl WaySource for OsmData {
    fn source(&self) -> &str {
        &self.source
    }

    fn relations(&self) -> &[Relation] {
        &self.relations
    }

    fn way_count(&self) -> usize {
        self.ways.len()
    }

    fn each_way(&self, f: &mut dyn FnMut(&Way, &Nodes) -> Result<()>) -> Result<()> {
        let filtered = finite_nodes(self);
        let nodes = filtered.as_ref().unwrap_or(&self.nodes);
        self.ways.iter().try_for_each(|w| f(w, nodes))
    }
}

/// Where the importer puts the features it projects, in drawing order: buildings by
/// their order of coming, streets and areas by their keys.
pub trait FeatureSink {
    /// Takes the next building, with its facade's storey height in decimetres.
    fn building(&mut self, b: Building, storey_dm: u8) -> Result<()>;
    /// Takes a street drawn in the order of `key`.
    fn street(&mut self, key: u64, s: Street) -> Result<()>;
    /// Takes an area drawn in the order of `key`.
    fn area(&mut self, key: u64, a: Area) -> Result<()>;
}

/// A drawing-order key: a rank, then the order of finding.
fn order_key(rank: u8, seq: u64) -> u64 {
    (u64::from(rank) << 40) | seq
}

/// Takes the buildings, streets and areas out of `src` into `sink`, in drawing order,
/// in three passes over the ways (the multipolygons' member ways; the candidates and the
/// projection's points; the projection), so that memory holds only the relations and
/// their members; counts and warnings go to `report`. Returns the projection. Fails
/// when no building can be drawn, or when buildings lie beyond
/// ±[`MAX_GEO_LATITUDE`](protrude::scene::geo::MAX_GEO_LATITUDE).
pub fn extract(
    src: &dyn WaySource,
    rules: &HeightRules,
    report: &mut ImportReport,
    scratch: &Scratch,
    sink: &mut dyn FeatureSink,
) -> Result<Projection> {
    let relations = src.relations();
    let mut relation_members: HashSet<i64> = HashSet::new();
    for r in relations {
        relation_members.extend(r.members.iter().filter(|m| m.kind == MemberKind::Way).map(|m| m.id));
    }
    // The member ways and their nodes.
    let mut members: HashMap<i64, Way> = HashMap::new();
    let mut member_nodes = Vec::new();
    src.each_way(&mut |w, nodes| {
        if relation_members.contains(&w.id) {
            member_nodes.extend(w.nodes.iter().filter_map(|id| nodes.get(id).map(|p| (*id, *p))));
            members.insert(w.id, w.clone());
        }
        Ok(())
    })?;
    let member_nodes = Nodes::from_unsorted(member_nodes);
    let ways: HashMap<i64, &Way> = members.iter().map(|(id, w)| (*id, w)).collect();

    // The candidates, relations first, and the points the projection is laid around.
    let (relation_candidates, relation_outers) = relation_candidates(relations, &ways, report);
    let mut any_building = relation_candidates.iter().any(|c| !c.part);
    let mut points = Points::create(scratch)?;
    let mut too_far = None;
    for c in &relation_candidates {
        if too_far.is_none() {
            too_far = projection_points(src.source(), c, &member_nodes, &mut |p| points.push(p)).err();
        }
    }
    src.each_way(&mut |w, nodes| {
        if let Some(c) = way_candidate(w, &relation_outers, &relation_members, Some(&mut *report)) {
            any_building |= !c.part;
            if too_far.is_none() {
                too_far = projection_points(src.source(), &c, nodes, &mut |p| points.push(p)).err();
            }
        }
        Ok(())
    })?;
    if !any_building {
        return Err(Error::NoBuildings {
            source_name: src.source().to_owned(),
            reason: format!(
                "no closed way or multipolygon relation is tagged building=* (read {} ways, {} relations{})",
                src.way_count(),
                relations.len(),
                skipped_note(report)
            ),
        });
    }
    if let Some(e) = too_far {
        return Err(e);
    }
    let projection = projection_for_points(src.source(), points.finish()?)?;

    // The projection: buildings (relations first), streets and areas.
    let mut drawn = false;
    for c in relation_candidates {
        if let Some(b) = project_building(c, &member_nodes, &projection, rules, report) {
            drawn |= !b.part;
            let storey = b.height.storey_dm(rules);
            sink.building(b, storey)?;
        }
    }
    let (mut street_seq, mut area_seq) = (0u64, 0u64);
    src.each_way(&mut |w, nodes| {
        if let Some(c) = way_candidate(w, &relation_outers, &relation_members, None) {
            if let Some(b) = project_building(c, nodes, &projection, rules, report) {
                drawn |= !b.part;
                let storey = b.height.storey_dm(rules);
                sink.building(b, storey)?;
            }
        }
        report.streets += usize::from(is_street(w));
        for s in street_pieces(w, nodes, &projection) {
            sink.street(order_key(s.class.rank, street_seq), s)?;
            street_seq += 1;
        }
        take_area(way_area(w, nodes, &relation_members, &projection), report, sink, &mut area_seq)
    })?;
    if !drawn {
        return Err(Error::NoBuildings {
            source_name: src.source().to_owned(),
            reason: format!("every building found had to be skipped{}", skipped_note(report)),
        });
    }
    for r in relations {
        take_area(relation_area(r, &ways, &member_nodes, &projection), report, sink, &mut area_seq)?;
    }
    Ok(projection)
}

/// An area found (`Some(Some)`, counted and passed to `sink` as the next in order),
/// skipped (`Some(None)`, counted), or not an area at all (`None`).
fn take_area(
    found: Option<Option<Area>>,
    report: &mut ImportReport,
    sink: &mut dyn FeatureSink,
    seq: &mut u64,
) -> Result<()> {
    match found {
        Some(Some(a)) => {
            count_area(&a, report);
            sink.area(order_key(draw_order(a.kind), *seq), a)?;
            *seq += 1;
        }
        Some(None) => report.areas_skipped += 1,
        None => {}
    }
    Ok(())
}

fn skipped_note(report: &ImportReport) -> String {
    let list: Vec<String> = report.skipped.iter().map(|(reason, n)| format!("{n} {reason}")).collect();
    if list.is_empty() {
        String::new()
    } else {
        format!("; skipped: {}", list.join(", "))
    }
}

/// Only nodes with finite coordinates count as present.
fn finite_nodes(data: &OsmData) -> Option<Nodes> {
    data.nodes.values().any(|p| !(p.lat.is_finite() && p.lon.is_finite())).then(|| {
        data.nodes.iter().filter(|(_, p)| p.lat.is_finite() && p.lon.is_finite()).map(|(k, v)| (*k, *v)).collect()
    })
}
