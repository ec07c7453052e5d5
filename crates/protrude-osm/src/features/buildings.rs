//! Buildings and building parts: gathered from closed ways and multipolygons, checked,
//! projected to the local plane, their heights taken from the tags.

use super::rings::{is_outer, relation_rings};
use super::tags::{is_building, is_part, relation_is_wanted};
use crate::error::{Error, Result};
use crate::geometry::{ring_points, self_intersects, RingProblem};
use crate::height::{building_height, BuildingHeight, HeightRules, HeightSource};
use crate::model::{ElementId, LatLon, Nodes, Relation, Tags, Way};
use crate::report::{ImportReport, SkipReason};
use glam::DVec2;
use protrude::scene::geo::{Projection, MAX_GEO_LATITUDE};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

/// A building, projected.
#[derive(Clone, Debug, PartialEq)]
pub struct Building {
    /// The way or relation it comes from.
    pub id: ElementId,
    /// Outer rings and holes alike (the closing point not repeated); filled even-odd.
    pub rings: Vec<Vec<DVec2>>,
    /// Its height.
    pub height: BuildingHeight,
    /// Whether a ring crosses or touches itself.
    pub self_intersecting: bool,
    /// Whether it is a `building:part` (drawn over the building it lies in).
    pub part: bool,
}

/// A building before projection: node-id rings.
pub(super) struct Candidate<'a> {
    pub(super) id: ElementId,
    /// Rings of node ids: a closed way's own list, borrowed; a multipolygon's stitched.
    pub(super) outer: Vec<Cow<'a, [i64]>>,
    pub(super) inner: Vec<Cow<'a, [i64]>>,
    pub(super) tags: &'a Tags,
    pub(super) part: bool,
    /// Problems with its rings, reported if it is drawn, folded into the skip otherwise.
    pub(super) notes: Vec<String>,
}

/// The building and part multipolygons of `relations`, before projection, and the
/// outer members of each kind (`(way id, is a part)`), whose closed ways of that kind are
/// the same buildings mapped twice. Relations that cannot be drawn are reported as
/// skipped.
pub(super) fn relation_candidates<'a>(
    relations: &'a [Relation],
    ways: &HashMap<i64, &'a Way>,
    report: &mut ImportReport,
) -> (Vec<Candidate<'a>>, HashSet<(i64, bool)>) {
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut relation_outers: HashSet<(i64, bool)> = HashSet::new();
    for r in relations.iter().filter(|r| relation_is_wanted(&r.tags)) {
        let part = is_part(&r.tags);
        if !(part || is_building(&r.tags)) {
            continue;
        }
        let id = ElementId::Relation(r.id);
        relation_outers.extend(r.members.iter().filter(|m| is_outer(&m.role)).map(|m| (m.id, part)));
        match relation_rings(r, ways) {
            Ok((outer, inner, notes)) => {
                let (outer, inner) =
                    (outer.into_iter().map(Cow::Owned).collect(), inner.into_iter().map(Cow::Owned).collect());
                candidates.push(Candidate { id, outer, inner, tags: &r.tags, part, notes })
            }
            Err((reason, why)) => report.skip(reason, format!("{id}: {why}; skipped")),
        }
    }
    (candidates, relation_outers)
}

/// A way as a building or part before projection, if it is a closed one that is not also
/// a multipolygon's outer ring of its kind (skipped as a duplicate). Open building ways
/// that no relation uses are skipped. The skips go to `report` when one is given (the
/// first of the importer's passes over the ways; later passes decide alike, silently).
pub(super) fn way_candidate<'a>(
    w: &'a Way,
    relation_outers: &HashSet<(i64, bool)>,
    relation_members: &HashSet<i64>,
    report: Option<&mut ImportReport>,
) -> Option<Candidate<'a>> {
    let part = is_part(&w.tags);
    if !(part || is_building(&w.tags)) {
        return None;
    }
    let id = ElementId::Way(w.id);
    let what = if part { "building:part" } else { "building" };
    if relation_outers.contains(&(w.id, part)) && w.is_closed() {
        if let Some(report) = report {
            report.skip(
                SkipReason::DuplicateOfRelation,
                format!("{id}: also the outer ring of a {what} multipolygon; drawn once, as the multipolygon"),
            );
        }
    } else if w.is_closed() {
        return Some(Candidate {
            id,
            outer: vec![Cow::Borrowed(&w.nodes[..])],
            inner: Vec::new(),
            tags: &w.tags,
            part,
            notes: Vec::new(),
        });
    } else if !relation_members.contains(&w.id) {
        if let Some(report) = report {
            let ends = match (w.nodes.first(), w.nodes.last()) {
                (Some(a), Some(b)) => format!(" (starts at node {a}, ends at node {b})"),
                _ => " (it has no nodes)".into(),
            };
            report.skip(SkipReason::NotClosed, format!("{id}: tagged {what} but not closed{ends}; skipped"));
        }
    }
    None
}

/// The positions of a candidate's outer rings that the projection is laid around, in
/// order (the nodes the data lacks left out); an error for a position too near a pole.
pub(super) fn projection_points(
    source: &str,
    c: &Candidate,
    nodes: &Nodes,
    point: &mut dyn FnMut(LatLon) -> Result<()>,
) -> Result<()> {
    for id in c.outer.iter().flat_map(|r| r.iter()) {
        let Some(&p) = nodes.get(id) else { continue };
        if p.lat.abs() > MAX_GEO_LATITUDE {
            return Err(Error::Latitude {
                source_name: source.to_owned(),
                element: c.id.to_string(),
                lat: p.lat,
                max: MAX_GEO_LATITUDE,
            });
        }
        point(p)?;
    }
    Ok(())
}

/// The projection around the buildings' points ([`projection_points`]).
pub(super) fn projection_for_points(source: &str, points: super::Points) -> Result<Projection> {
    let failed = points.failed();
    let projection = Projection::around(points);
    if let Some(e) = failed.borrow_mut().take() {
        return Err(e);
    }
    projection.ok_or_else(|| Error::NoBuildings {
        source_name: source.to_owned(),
        reason: "none of the building footprints' nodes is in the data".into(),
    })
}

pub(super) fn project_building(
    c: Candidate,
    nodes: &Nodes,
    projection: &Projection,
    rules: &HeightRules,
    report: &mut ImportReport,
) -> Option<Building> {
    let id = c.id;
    let mut notes = c.notes;
    let mut first_problem = None;
    let mut project = |rings: &[Cow<[i64]>], what: &str, notes: &mut Vec<String>| -> Vec<Vec<DVec2>> {
        let mut out = Vec::new();
        for ring in rings {
            match ring_points(ring, nodes, projection) {
                Ok(points) => out.push(points),
                Err(problem) => {
                    notes.push(format!("an {what} ring was dropped: {problem}"));
                    first_problem.get_or_insert(problem);
                }
            }
        }
        out
    };
    let mut rings = project(&c.outer, "outer", &mut notes);
    if rings.is_empty() {
        let problem = first_problem.expect("a ring failed");
        let reason = match problem {
            RingProblem::MissingNodes { .. } => SkipReason::MissingNodes,
            RingProblem::Degenerate { .. } => SkipReason::Degenerate,
        };
        notes.retain(|n| !n.starts_with("an outer ring was dropped"));
        let also = notes.iter().map(|n| format!("; {n}")).collect::<String>();
        report.skip(reason, format!("{id}: {problem}{also}; skipped"));
        return None;
    }
    rings.extend(project(&c.inner, "inner", &mut notes));
    for n in notes {
        report.warn(format!("{id}: {n}"));
    }
    let self_intersecting = rings.iter().any(|r| self_intersects(r));
    if self_intersecting {
        report.self_intersecting += 1;
        report.warn(format!("{id}: the footprint crosses or touches itself; filled by the even-odd rule"));
    }
    let (height, problems) = building_height(c.tags, rules);
    for p in problems {
        report.warn(format!("{id}: {p}"));
    }
    match height.source {
        HeightSource::Measured => report.measured += 1,
        HeightSource::Estimated => report.estimated += 1,
        HeightSource::Defaulted => report.defaulted += 1,
    }
    if height.min > 0.0 {
        report.with_min_height += 1;
    }
    match (c.part, id) {
        (true, _) => report.parts += 1,
        (false, ElementId::Way(_)) => report.from_ways += 1,
        (false, ElementId::Relation(_)) => report.from_relations += 1,
    }
    report.buildings += usize::from(!c.part);
    report.max_height_m = report.max_height_m.max(height.top);
    Some(Building { id, rings, height, self_intersecting, part: c.part })
}
