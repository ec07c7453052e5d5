//! Streets: `highway=*` ways projected to centre lines, in drawing order.

use super::tags::{area_kind, is_building, street_class, StreetClass};
use crate::model::{Nodes, Way};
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

/// Whether a way is counted as a street (one that is not an area).
pub(super) fn is_street(w: &Way) -> bool {
    street_class(&w.tags).is_some() && area_kind(&w.tags).is_none()
}

/// A way's street strokes, cut where its nodes leave the extract (none for a way that is
/// not a street).
pub(super) fn street_pieces(w: &Way, nodes: &Nodes, projection: &Projection) -> Vec<Street> {
    let mut streets = Vec::new();
    let Some(class) = street_class(&w.tags) else { return streets };
    if area_kind(&w.tags).is_some() || is_building(&w.tags) {
        return streets;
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
    streets
}
