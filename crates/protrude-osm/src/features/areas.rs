//! Ground areas (green, forest, water, paved squares) from closed ways and
//! multipolygons, projected, in drawing order.

use super::rings::relation_rings;
use super::tags::{area_kind, is_building, is_part, AreaKind};
use crate::geometry::ring_points;
use crate::model::{ElementId, Nodes, Relation, Way};
use crate::report::ImportReport;
use glam::DVec2;
use protrude::scene::geo::Projection;
use std::collections::{HashMap, HashSet};

/// A ground area, projected.
#[derive(Clone, Debug, PartialEq)]
pub struct Area {
    /// The way or relation it comes from.
    pub id: ElementId,
    /// What it is.
    pub kind: AreaKind,
    /// Its rings, filled even-odd.
    pub rings: Vec<Vec<DVec2>>,
}

/// The order areas are drawn in, later over earlier: green and forest first, water over
/// them (a pond in a park stays visible), paved squares over both.
pub fn draw_order(kind: AreaKind) -> u8 {
    match kind {
        AreaKind::Green | AreaKind::Forest => 0,
        AreaKind::Water => 1,
        AreaKind::Pavement => 2,
    }
}

/// An area's rings: the outer ones that can be drawn, then the inner ones; `None` (to be
/// counted as skipped) when no outer ring can be drawn.
fn area_rings(
    outer: &[Vec<i64>],
    inner: &[Vec<i64>],
    nodes: &Nodes,
    projection: &Projection,
) -> Option<Vec<Vec<DVec2>>> {
    let points = |rings: &[Vec<i64>]| -> Vec<Vec<DVec2>> {
        rings.iter().filter_map(|r| ring_points(r, nodes, projection).ok()).collect()
    };
    let mut rings = points(outer);
    if rings.is_empty() {
        return None;
    }
    rings.extend(points(inner));
    Some(rings)
}

/// A way as a ground area: `None` for a way that is not one; `Some(None)` for one that
/// cannot be drawn and is counted as skipped (not closed, and no relation's member, or
/// with no ring left).
pub(super) fn way_area(
    w: &Way,
    nodes: &Nodes,
    relation_members: &HashSet<i64>,
    projection: &Projection,
) -> Option<Option<Area>> {
    let kind = area_kind(&w.tags)?;
    if is_building(&w.tags) || is_part(&w.tags) {
        return None;
    }
    if w.is_closed() {
        let rings = area_rings(std::slice::from_ref(&w.nodes), &[], nodes, projection);
        Some(rings.map(|rings| Area { id: ElementId::Way(w.id), kind, rings }))
    } else if !relation_members.contains(&w.id) {
        Some(None)
    } else {
        None
    }
}

/// A multipolygon as a ground area, as [`way_area`] gives a way's.
pub(super) fn relation_area(
    r: &Relation,
    ways: &HashMap<i64, &Way>,
    nodes: &Nodes,
    projection: &Projection,
) -> Option<Option<Area>> {
    let kind = area_kind(&r.tags)?;
    if r.tags.get("type") != Some("multipolygon") || is_building(&r.tags) || is_part(&r.tags) {
        return None;
    }
    let rings = match relation_rings(r, ways) {
        Ok((outer, inner, _)) => area_rings(&outer, &inner, nodes, projection),
        Err(_) => None,
    };
    Some(rings.map(|rings| Area { id: ElementId::Relation(r.id), kind, rings }))
}

/// Counts a drawn area in the report.
pub(super) fn count_area(a: &Area, report: &mut ImportReport) {
    match a.kind {
        AreaKind::Water => report.water_areas += 1,
        AreaKind::Green | AreaKind::Forest => report.green_areas += 1,
        AreaKind::Pavement => report.paved_areas += 1,
    }
}
