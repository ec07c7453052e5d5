//! Streets: `highway=*` ways projected to centre lines, in drawing order.

use super::tags::{area_kind, is_building, street_class, StreetClass};
use crate::model::{Nodes, OsmData};
use crate::report::ImportReport;
use glam::DVec2;
use protrude::scene::geo::Projection;

/// A street stroke, projected.
#[derive(Clone, Debug, PartialEq)]
pub struct Street {
    /// The way it comes from.
    pub id: i64,
    /// How it is drawn.
    pub class: StreetClass,
    /// The centre line (a way cut by the extract's border becomes several).
    pub line: Vec<DVec2>,
}

/// Streets, cut where their nodes leave the extract, in drawing order (by rank, the
/// higher over the lower); counts them in `report`.
pub(super) fn project_streets(
    data: &OsmData,
    nodes: &Nodes,
    projection: &Projection,
    report: &mut ImportReport,
) -> Vec<Street> {
    report.streets =
        data.ways.iter().filter(|w| street_class(&w.tags).is_some() && area_kind(&w.tags).is_none()).count();
    let mut streets = Vec::new();
    for w in &data.ways {
        let Some(class) = street_class(&w.tags) else { continue };
        if area_kind(&w.tags).is_some() || is_building(&w.tags) {
            continue;
        }
        let mut line = Vec::new();
        for id in w.nodes.iter().chain([&i64::MIN]) {
            match nodes.get(id) {
                Some(&p) => line.push(projection.project(p)),
                None => {
                    if line.len() >= 2 {
                        streets.push(Street { id: w.id, class, line: std::mem::take(&mut line) });
                    }
                    line.clear();
                }
            }
        }
    }
    streets.sort_by_key(|s| s.class.rank);
    streets
}
