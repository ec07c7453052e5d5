//! Geometry: rings from ways (multipolygon stitching), ring clean-up and the
//! self-intersection check. The local metric projection the rings are put into is the
//! core's ([`protrude::scene::geo::Projection`]), shared with the GeoTIFF importer.

use crate::model::Nodes;
use glam::DVec2;
use protrude::scene::geo::Projection;

/// Rings stitched from way node lists, and the pieces left open.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stitched {
    /// Closed rings (first node id equals the last).
    pub rings: Vec<Vec<i64>>,
    /// Chains that could not be closed, each as far as it was joined.
    pub open: Vec<Vec<i64>>,
}

/// Joins ways end to end into closed rings, reversing ways where needed, as a
/// multipolygon's members must be. A way that is already closed is a ring by itself.
pub fn stitch_rings(parts: impl IntoIterator<Item = Vec<i64>>) -> Stitched {
    let mut out = Stitched::default();
    let mut pool: Vec<Option<Vec<i64>>> = Vec::new();
    for part in parts {
        match part.len() {
            0 => {}
            _ if part.len() > 1 && part.first() == part.last() => out.rings.push(part),
            _ => pool.push(Some(part)),
        }
    }
    for start in 0..pool.len() {
        let Some(mut chain) = pool[start].take() else { continue };
        loop {
            if chain.len() > 1 && chain.first() == chain.last() {
                out.rings.push(chain);
                break;
            }
            let (first, last) = (chain[0], chain[chain.len() - 1]);
            let found = pool.iter_mut().flatten().position(|p| p[0] == last || p[p.len() - 1] == last);
            if let Some(k) = found {
                let part = take_nth(&mut pool, k);
                if part[0] == last {
                    chain.extend_from_slice(&part[1..]);
                } else {
                    chain.extend(part.iter().rev().skip(1));
                }
                continue;
            }
            let found = pool.iter_mut().flatten().position(|p| p[0] == first || p[p.len() - 1] == first);
            if let Some(k) = found {
                let mut part = take_nth(&mut pool, k);
                if part[0] == first {
                    part.reverse();
                }
                part.pop();
                part.extend_from_slice(&chain);
                chain = part;
                continue;
            }
            out.open.push(chain);
            break;
        }
    }
    out
}

/// Takes the `k`-th remaining part out of the pool.
fn take_nth(pool: &mut [Option<Vec<i64>>], k: usize) -> Vec<i64> {
    pool.iter_mut().filter(|p| p.is_some()).nth(k).and_then(Option::take).expect("k counts the remaining parts")
}

/// Why a ring cannot be drawn.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RingProblem {
    /// Node references that are not in the data (the extract was cut through it).
    MissingNodes {
        /// How many references are missing.
        count: usize,
        /// The first missing node id.
        first: i64,
    },
    /// Fewer than three distinct positions, or no area at all.
    Degenerate {
        /// The distinct positions found.
        distinct: usize,
    },
}

impl std::fmt::Display for RingProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RingProblem::MissingNodes { count, first } => {
                let verb = if *count == 1 { "is" } else { "are" };
                write!(f, "{count} of its nodes {verb} missing from the data (first: node {first})")
            }
            RingProblem::Degenerate { distinct } if *distinct < 3 => {
                write!(f, "it has only {distinct} distinct nodes; a footprint needs at least 3")
            }
            RingProblem::Degenerate { .. } => write!(f, "its nodes are collinear; it has no area"),
        }
    }
}

/// Turns a closed node-id ring into projected points (the closing point not repeated,
/// consecutive duplicates removed), or says why it cannot be drawn.
pub fn ring_points(ring: &[i64], nodes: &Nodes, projection: &Projection) -> Result<Vec<DVec2>, RingProblem> {
    let missing: Vec<i64> = ring.iter().copied().filter(|id| !nodes.contains_key(id)).collect();
    if let Some(&first) = missing.first() {
        return Err(RingProblem::MissingNodes { count: missing.len(), first });
    }
    let mut points: Vec<DVec2> = Vec::with_capacity(ring.len());
    for id in ring {
        let p = projection.project(nodes[id]);
        if points.last() != Some(&p) {
            points.push(p);
        }
    }
    while points.len() > 1 && points.first() == points.last() {
        points.pop();
    }
    let mut distinct = points.clone();
    distinct.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    distinct.dedup();
    if distinct.len() < 3 || collinear(&points) {
        return Err(RingProblem::Degenerate { distinct: distinct.len() });
    }
    Ok(points)
}

/// Whether all points lie on one line (to within a micrometre).
fn collinear(points: &[DVec2]) -> bool {
    let p0 = points[0];
    let far = points.iter().copied().max_by(|a, b| (*a - p0).length_squared().total_cmp(&(*b - p0).length_squared()));
    let Some(far) = far else { return true };
    let axis = (far - p0).normalize_or_zero();
    points.iter().all(|&p| axis.perp_dot(p - p0).abs() < 1e-6)
}

/// The signed area of a ring (counter-clockwise positive), in square units.
pub fn signed_area(ring: &[DVec2]) -> f64 {
    let n = ring.len();
    (0..n).map(|i| ring[i].perp_dot(ring[(i + 1) % n])).sum::<f64>() * 0.5
}

/// Whether a ring (closing point not repeated) crosses or touches itself: two edges
/// that are not neighbours intersect, or a vertex is visited twice.
pub fn self_intersects(ring: &[DVec2]) -> bool {
    let n = ring.len();
    if n < 4 {
        return false;
    }
    // Sweep along x: only edges whose x ranges overlap can meet.
    let mut edges: Vec<(f64, f64, usize)> = (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (a.x.min(b.x), a.x.max(b.x), i)
        })
        .collect();
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(_, xmax, i)) in edges.iter().enumerate() {
        for &(xmin_j, _, j) in &edges[k + 1..] {
            if xmin_j > xmax {
                break;
            }
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if !adjacent && segments_meet(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]) {
                return true;
            }
        }
    }
    false
}

fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

fn on_segment(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether segments `ab` and `cd` share a point.
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)) {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring_of(s: &Stitched) -> Vec<Vec<i64>> {
        s.rings.clone()
    }

    #[test]
    fn closed_ways_are_rings_and_open_ones_are_joined() {
        let s = stitch_rings([vec![1, 2, 3, 1], vec![10, 11, 12], vec![12, 13, 10]]);
        assert_eq!(ring_of(&s), vec![vec![1, 2, 3, 1], vec![10, 11, 12, 13, 10]]);
        assert!(s.open.is_empty());
    }

    #[test]
    fn reversed_ways_are_turned_around() {
        // 1-2-3, then 5-4-3 (reversed), then 5-6-1.
        let s = stitch_rings([vec![1, 2, 3], vec![5, 4, 3], vec![5, 6, 1]]);
        assert_eq!(s.rings, vec![vec![1, 2, 3, 4, 5, 6, 1]]);
        // Joined at the front: the first way's start meets another's start.
        let s = stitch_rings([vec![3, 4, 1], vec![3, 2, 1]]);
        assert_eq!(s.rings.len(), 1);
        assert_eq!(s.rings[0].len(), 5);
        assert!(s.open.is_empty());
    }

    #[test]
    fn a_gap_leaves_an_open_chain() {
        let s = stitch_rings([vec![1, 2, 3], vec![3, 4], vec![7, 8, 9, 7]]);
        assert_eq!(s.rings, vec![vec![7, 8, 9, 7]]);
        assert_eq!(s.open, vec![vec![1, 2, 3, 4]]);
    }

    #[test]
    fn bow_tie_and_pinch_are_self_intersecting_and_a_square_is_not() {
        let p = |x: f64, y: f64| DVec2::new(x, y);
        let square = [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)];
        let bow_tie = [p(0.0, 0.0), p(1.0, 1.0), p(1.0, 0.0), p(0.0, 1.0)];
        let pinch = [p(0.0, 0.0), p(2.0, 0.0), p(1.0, 1.0), p(2.0, 2.0), p(0.0, 2.0), p(1.0, 1.0)];
        let concave = [p(0.0, 0.0), p(3.0, 0.0), p(3.0, 3.0), p(1.5, 1.0), p(0.0, 3.0)];
        assert!(!self_intersects(&square));
        assert!(!self_intersects(&concave));
        assert!(self_intersects(&bow_tie));
        assert!(self_intersects(&pinch));
    }
}
