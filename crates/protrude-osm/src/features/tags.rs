//! The tag rules: which OSM elements are buildings, building parts, ground areas and
//! streets, how each street class is drawn, and what the PBF reader keeps.

use crate::model::Tags;
use crate::palette::{STREET_MAJOR, STREET_MINOR, STREET_PATH, STREET_SERVICE, STREET_TRACK};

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
    /// Color of the stroke.
    pub color: [u8; 3],
    /// Drawing order: higher ranks are drawn over lower ones.
    pub rank: u8,
}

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
        "motorway" => (16.0, STREET_MAJOR, 9),
        "trunk" => (14.0, STREET_MAJOR, 8),
        "primary" => (12.0, STREET_MAJOR, 7),
        "secondary" => (10.0, STREET_MAJOR, 6),
        "tertiary" => (9.0, STREET_MINOR, 5),
        "residential" | "unclassified" | "road" | "busway" => (7.0, STREET_MINOR, 4),
        "living_street" => (6.0, STREET_MINOR, 4),
        "pedestrian" => (5.0, STREET_PATH, 3),
        "service" => (4.5, STREET_SERVICE, 2),
        "track" => (3.0, STREET_TRACK, 1),
        "footway" | "path" | "cycleway" | "steps" | "bridleway" | "corridor" => (2.5, STREET_PATH, 0),
        "proposed" | "construction" | "abandoned" | "disused" | "razed" | "platform" | "bus_stop" | "elevator" => {
            return None
        }
        _ => (4.0, STREET_SERVICE, 2),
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
