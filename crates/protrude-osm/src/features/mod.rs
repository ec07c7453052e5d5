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
mod rings;
mod streets;
mod tags;

pub use areas::{draw_order, Area};
pub use buildings::Building;
pub use streets::Street;
pub use tags::{
    area_kind, is_building, is_part, relation_is_wanted, street_class, way_is_wanted, AreaKind, StreetClass,
};

use crate::error::{Error, Result};
use crate::height::HeightRules;
use crate::model::{MemberKind, Nodes, OsmData, Way};
use crate::report::ImportReport;
use areas::project_areas;
use buildings::{candidates, project_building, projection_for};
use protrude::scene::geo::Projection;
use std::collections::{HashMap, HashSet};
use streets::project_streets;

/// Everything drawn, in metres around the projection's origin.
#[derive(Clone, Debug)]
pub struct Features {
    /// The projection used.
    pub projection: Projection,
    /// The buildings that could be drawn.
    pub buildings: Vec<Building>,
    /// The streets.
    pub streets: Vec<Street>,
    /// The ground areas.
    pub areas: Vec<Area>,
}

/// Takes buildings, streets and areas out of the model; counts and warnings go to
/// `report`. Fails when no building can be drawn, or when buildings lie beyond
/// ±[`MAX_GEO_LATITUDE`](protrude::scene::geo::MAX_GEO_LATITUDE).
pub fn extract(data: &OsmData, rules: &HeightRules, report: &mut ImportReport) -> Result<Features> {
    let ways: HashMap<i64, &Way> = data.ways.iter().map(|w| (w.id, w)).collect();
    let mut relation_members: HashSet<i64> = HashSet::new();
    for r in &data.relations {
        relation_members.extend(r.members.iter().filter(|m| m.kind == MemberKind::Way).map(|m| m.id));
    }
    let mut candidates = candidates(data, &ways, &relation_members, report);
    if !candidates.iter().any(|c| !c.part) {
        candidates.clear();
    }
    if candidates.is_empty() {
        return Err(Error::NoBuildings {
            source_name: data.source.clone(),
            reason: format!(
                "no closed way or multipolygon relation is tagged building=* (read {} ways, {} relations{})",
                data.ways.len(),
                data.relations.len(),
                skipped_note(report)
            ),
        });
    }

    let filtered = finite_nodes(data);
    let nodes = filtered.as_ref().unwrap_or(&data.nodes);
    let projection = projection_for(data, &candidates)?;
    let mut buildings = Vec::new();
    for c in candidates {
        if let Some(b) = project_building(c, nodes, &projection, rules, report) {
            buildings.push(b);
        }
    }
    if !buildings.iter().any(|b| !b.part) {
        return Err(Error::NoBuildings {
            source_name: data.source.clone(),
            reason: format!("every building found had to be skipped{}", skipped_note(report)),
        });
    }
    let streets = project_streets(data, nodes, &projection, report);
    let areas = project_areas(data, nodes, &ways, &relation_members, &projection, report);
    Ok(Features { projection, buildings, streets, areas })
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
