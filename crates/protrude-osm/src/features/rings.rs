//! A multipolygon's member ways stitched into node-id rings, outer and inner, with notes
//! about the rings that could not be closed.

use crate::geometry::stitch_rings;
use crate::model::{MemberKind, Relation, Way};
use crate::report::SkipReason;
use std::collections::HashMap;

pub(super) fn is_outer(role: &str) -> bool {
    role == "outer" || role.is_empty()
}

/// Node-id rings.
pub(super) type Rings = Vec<Vec<i64>>;

/// A multipolygon's rings as node ids, outer and inner, with notes about rings that
/// were dropped; or the reason the relation cannot be drawn at all.
pub(super) fn relation_rings(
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

/// "1 ring", "2 rings".
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}
