//! Ground areas (green, forest, water, paved squares) from closed ways and
//! multipolygons, projected, in drawing order.

use super::rings::relation_rings;
use super::tags::{area_kind, is_building, is_part, AreaKind};
use crate::geometry::ring_points;
use crate::model::{ElementId, Nodes, OsmData, Way};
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

/// Green, water and paved areas, in drawing order ([`draw_order`]); those that cannot
/// be drawn are counted, not warned about (large areas are routinely cut by an
/// extract's border).
pub(super) fn project_areas(
    data: &OsmData,
    nodes: &Nodes,
    ways: &HashMap<i64, &Way>,
    relation_members: &HashSet<i64>,
    projection: &Projection,
    report: &mut ImportReport,
) -> Vec<Area> {
    let mut areas = Vec::new();
    let mut push =
        |id: ElementId, kind: AreaKind, outer: &[Vec<i64>], inner: &[Vec<i64>], report: &mut ImportReport| {
            let points = |rings: &[Vec<i64>]| -> Vec<Vec<DVec2>> {
                rings.iter().filter_map(|r| ring_points(r, nodes, projection).ok()).collect()
            };
            let mut rings = points(outer);
            if rings.is_empty() {
                report.areas_skipped += 1;
            } else {
                rings.extend(points(inner));
                areas.push(Area { id, kind, rings });
            }
        };
    for w in &data.ways {
        let Some(kind) = area_kind(&w.tags) else { continue };
        if is_building(&w.tags) || is_part(&w.tags) {
            continue;
        }
        if w.is_closed() {
            push(ElementId::Way(w.id), kind, std::slice::from_ref(&w.nodes), &[], report);
        } else if !relation_members.contains(&w.id) {
            report.areas_skipped += 1;
        }
    }
    for r in &data.relations {
        let Some(kind) = area_kind(&r.tags) else { continue };
        if r.tags.get("type") != Some("multipolygon") || is_building(&r.tags) || is_part(&r.tags) {
            continue;
        }
        match relation_rings(r, ways) {
            Ok((outer, inner, _)) => push(ElementId::Relation(r.id), kind, &outer, &inner, report),
            Err(_) => report.areas_skipped += 1,
        }
    }
    for a in &areas {
        match a.kind {
            AreaKind::Water => report.water_areas += 1,
            AreaKind::Green | AreaKind::Forest => report.green_areas += 1,
            AreaKind::Pavement => report.paved_areas += 1,
        }
    }
    areas.sort_by_key(|a| draw_order(a.kind));
    areas
}
