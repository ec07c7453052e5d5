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

use crate::error::{Error, Result};
use crate::geometry::{ring_points, self_intersects, stitch_rings, Projection, RingProblem, MAX_LATITUDE};
use crate::height::{building_height, BuildingHeight, HeightRules, HeightSource};
use crate::model::{ElementId, LatLon, MemberKind, OsmData, Relation, Tags, Way};
use crate::report::{ImportReport, SkipReason};
use glam::DVec2;
use std::collections::{HashMap, HashSet};

/// Whether the tags make a building: `building=*` with any value but `no`.
pub fn is_building(tags: &Tags) -> bool {
    tags.get("building").is_some_and(|v| v != "no")
}

/// Whether the tags make a building part: `building:part=*` (not `no`) without a
/// `building` tag (an element with both is a building).
pub fn is_part(tags: &Tags) -> bool {
    tags.get("building:part").is_some_and(|v| v != "no") && !is_building(tags)
}

/// The kinds of ground area drawn in the texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AreaKind {
    /// Parks, grass, meadows, scrub.
    Green,
    /// Woods and forests.
    Forest,
    /// Lakes, ponds, rivers.
    Water,
    /// Paved pedestrian squares.
    Pavement,
}

/// The area kind the tags describe, if any.
pub fn area_kind(tags: &Tags) -> Option<AreaKind> {
    match (tags.get("leisure"), tags.get("landuse"), tags.get("natural")) {
        (_, _, Some("water")) | (_, Some("basin" | "reservoir"), _) => return Some(AreaKind::Water),
        (_, Some("forest"), _) | (_, _, Some("wood")) => return Some(AreaKind::Forest),
        (Some("park" | "garden"), _, _)
        | (_, Some("grass" | "meadow" | "village_green"), _)
        | (_, _, Some("scrub" | "grassland")) => return Some(AreaKind::Green),
        _ => {}
    }
    if tags.get("waterway") == Some("riverbank") {
        return Some(AreaKind::Water);
    }
    if matches!(tags.get("highway"), Some("pedestrian" | "footway")) && tags.get("area") == Some("yes") {
        return Some(AreaKind::Pavement);
    }
    None
}

/// How a street class is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreetClass {
    /// Full width of the stroke, metres.
    pub width_m: f64,
    /// Colour of the stroke.
    pub color: [u8; 3],
    /// Drawing order: higher ranks are drawn over lower ones.
    pub rank: u8,
}

const MAJOR: [u8; 3] = [92, 92, 98];
const MINOR: [u8; 3] = [116, 116, 120];
const SERVICE: [u8; 3] = [138, 138, 140];
const PATH: [u8; 3] = [214, 205, 186];
const TRACK: [u8; 3] = [170, 152, 124];

/// The stroke for a `highway=*` way, or `None` for classes that are not drawn
/// (proposed, under construction, abandoned, platforms) and for tunnels.
///
/// Widths (metres): motorway 16, trunk 14, primary 12, secondary 10, tertiary 9,
/// residential/unclassified/road/busway 7, living street 6, pedestrian street 5,
/// service 4.5, track 3, footway/path/cycleway/steps 2.5, `*_link` 70 % of their road;
/// any other class 4.
pub fn street_class(tags: &Tags) -> Option<StreetClass> {
    let highway = tags.get("highway")?;
    if matches!(tags.get("tunnel"), Some("yes" | "building_passage" | "culvert")) {
        return None;
    }
    let (base, link) = match highway.strip_suffix("_link") {
        Some(b) => (b, true),
        None => (highway, false),
    };
    let (width_m, color, rank) = match base {
        "motorway" => (16.0, MAJOR, 9),
        "trunk" => (14.0, MAJOR, 8),
        "primary" => (12.0, MAJOR, 7),
        "secondary" => (10.0, MAJOR, 6),
        "tertiary" => (9.0, MINOR, 5),
        "residential" | "unclassified" | "road" | "busway" => (7.0, MINOR, 4),
        "living_street" => (6.0, MINOR, 4),
        "pedestrian" => (5.0, PATH, 3),
        "service" => (4.5, SERVICE, 2),
        "track" => (3.0, TRACK, 1),
        "footway" | "path" | "cycleway" | "steps" | "bridleway" | "corridor" => (2.5, PATH, 0),
        "proposed" | "construction" | "abandoned" | "disused" | "razed" | "platform" | "bus_stop" | "elevator" => {
            return None
        }
        _ => (4.0, SERVICE, 2),
    };
    Some(StreetClass { width_m: if link { width_m * 0.7 } else { width_m }, color, rank })
}

/// Whether the PBF reader should keep a way with these tags (before knowing relations).
pub fn way_is_wanted(tags: &Tags) -> bool {
    is_building(tags)
        || tags.get("building:part").is_some()
        || street_class(tags).is_some()
        || area_kind(tags).is_some()
}

/// Whether the PBF reader should keep a relation with these tags.
pub fn relation_is_wanted(tags: &Tags) -> bool {
    tags.get("type") == Some("multipolygon") && (is_building(tags) || is_part(tags) || area_kind(tags).is_some())
}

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

/// A building before projection: node-id rings.
struct Candidate<'a> {
    id: ElementId,
    outer: Vec<Vec<i64>>,
    inner: Vec<Vec<i64>>,
    tags: &'a Tags,
    part: bool,
    /// Problems with its rings, reported if it is drawn, folded into the skip otherwise.
    notes: Vec<String>,
}

/// Takes buildings, streets and areas out of the model; counts and warnings go to
/// `report`. Fails when no building can be drawn, or when buildings lie beyond
/// ±[`MAX_LATITUDE`].
pub fn extract(data: &OsmData, rules: &HeightRules, report: &mut ImportReport) -> Result<Features> {
    let ways: HashMap<i64, &Way> = data.ways.iter().map(|w| (w.id, w)).collect();
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut relation_outers: HashSet<(i64, bool)> = HashSet::new();
    let mut relation_members: HashSet<i64> = HashSet::new();
    for r in &data.relations {
        relation_members.extend(r.members.iter().filter(|m| m.kind == MemberKind::Way).map(|m| m.id));
    }

    for r in data.relations.iter().filter(|r| relation_is_wanted(&r.tags)) {
        let part = is_part(&r.tags);
        if !(part || is_building(&r.tags)) {
            continue;
        }
        let id = ElementId::Relation(r.id);
        relation_outers.extend(r.members.iter().filter(|m| is_outer(&m.role)).map(|m| (m.id, part)));
        match relation_rings(r, &ways) {
            Ok((outer, inner, notes)) => candidates.push(Candidate { id, outer, inner, tags: &r.tags, part, notes }),
            Err((reason, why)) => report.skip(reason, format!("{id}: {why}; skipped")),
        }
    }
    for w in &data.ways {
        let part = is_part(&w.tags);
        if !(part || is_building(&w.tags)) {
            continue;
        }
        let id = ElementId::Way(w.id);
        let what = if part { "building:part" } else { "building" };
        if relation_outers.contains(&(w.id, part)) && w.is_closed() {
            report.skip(
                SkipReason::DuplicateOfRelation,
                format!("{id}: also the outer ring of a {what} multipolygon; drawn once, as the multipolygon"),
            );
        } else if w.is_closed() {
            candidates.push(Candidate {
                id,
                outer: vec![w.nodes.clone()],
                inner: Vec::new(),
                tags: &w.tags,
                part,
                notes: Vec::new(),
            });
        } else if !relation_members.contains(&w.id) {
            let ends = match (w.nodes.first(), w.nodes.last()) {
                (Some(a), Some(b)) => format!(" (starts at node {a}, ends at node {b})"),
                _ => " (it has no nodes)".into(),
            };
            report.skip(SkipReason::NotClosed, format!("{id}: tagged {what} but not closed{ends}; skipped"));
        }
    }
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
    let streets = project_streets(data, nodes, &projection);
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

/// "1 ring", "2 rings".
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

fn is_outer(role: &str) -> bool {
    role == "outer" || role.is_empty()
}

/// Node-id rings.
type Rings = Vec<Vec<i64>>;

/// A multipolygon's rings as node ids, outer and inner, with notes about rings that
/// were dropped; or the reason the relation cannot be drawn at all.
fn relation_rings(
    r: &Relation,
    ways: &HashMap<i64, &Way>,
) -> Result<(Rings, Rings, Vec<String>), (SkipReason, String)> {
    let mut notes = Vec::new();
    let mut missing = Vec::new();
    let mut part_lists = (Vec::new(), Vec::new());
    for m in r.members.iter().filter(|m| m.kind == MemberKind::Way) {
        let list = match m.role.as_str() {
            role if is_outer(role) => &mut part_lists.0,
            "inner" => &mut part_lists.1,
            _ => continue,
        };
        match ways.get(&m.id) {
            Some(w) => list.push(w.nodes.clone()),
            None => missing.push(m.id),
        }
    }
    let outer = stitch_rings(part_lists.0);
    let inner = stitch_rings(part_lists.1);
    if let Some(first) = missing.first() {
        notes.push(format!("{} missing from the data (first: way {first})", plural(missing.len(), "member way")));
    }
    for (open, role) in [(&outer.open, "outer"), (&inner.open, "inner")] {
        if !open.is_empty() {
            notes.push(format!(
                "{} not closed (e.g. from node {} to node {}); dropped",
                plural(open.len(), &format!("{role} ring")),
                open[0][0],
                open[0][open[0].len() - 1]
            ));
        }
    }
    if outer.rings.is_empty() {
        let reason = if missing.is_empty() { SkipReason::UnclosedRing } else { SkipReason::MissingMembers };
        let why = if notes.is_empty() { "it has no outer ring".to_string() } else { notes.join("; ") };
        return Err((reason, why));
    }
    Ok((outer.rings, inner.rings, notes))
}

/// The projection around the buildings; refuses extracts too near a pole.
fn projection_for(data: &OsmData, candidates: &[Candidate]) -> Result<Projection> {
    let mut points = Vec::new();
    for c in candidates {
        for id in c.outer.iter().flatten() {
            let Some(&p) = data.nodes.get(id) else { continue };
            if !(p.lat.is_finite() && p.lon.is_finite()) {
                continue;
            }
            if p.lat.abs() > MAX_LATITUDE {
                return Err(Error::Latitude {
                    source_name: data.source.clone(),
                    element: c.id.to_string(),
                    lat: p.lat,
                    max: MAX_LATITUDE,
                });
            }
            points.push(p);
        }
    }
    Projection::around(points.iter().copied()).ok_or_else(|| Error::NoBuildings {
        source_name: data.source.clone(),
        reason: "none of the building footprints' nodes is in the data".into(),
    })
}

/// Only nodes with finite coordinates count as present.
fn finite_nodes(data: &OsmData) -> Option<HashMap<i64, LatLon>> {
    data.nodes.values().any(|p| !(p.lat.is_finite() && p.lon.is_finite())).then(|| {
        data.nodes.iter().filter(|(_, p)| p.lat.is_finite() && p.lon.is_finite()).map(|(k, v)| (*k, *v)).collect()
    })
}

fn project_building(
    c: Candidate,
    nodes: &HashMap<i64, LatLon>,
    projection: &Projection,
    rules: &HeightRules,
    report: &mut ImportReport,
) -> Option<Building> {
    let id = c.id;
    let mut notes = c.notes;
    let mut first_problem = None;
    let mut project = |rings: &[Vec<i64>], what: &str, notes: &mut Vec<String>| -> Vec<Vec<DVec2>> {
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

/// Streets, cut where their nodes leave the extract.
fn project_streets(data: &OsmData, nodes: &HashMap<i64, LatLon>, projection: &Projection) -> Vec<Street> {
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

/// Green, water and paved areas; those that cannot be drawn are counted, not warned
/// about (large areas are routinely cut by an extract's border).
fn project_areas(
    data: &OsmData,
    nodes: &HashMap<i64, LatLon>,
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
    report.streets =
        data.ways.iter().filter(|w| street_class(&w.tags).is_some() && area_kind(&w.tags).is_none()).count();
    // Water under green under pavement: a pond in a park stays visible.
    areas.sort_by_key(|a| match a.kind {
        AreaKind::Green | AreaKind::Forest => 0,
        AreaKind::Water => 1,
        AreaKind::Pavement => 2,
    });
    areas
}
