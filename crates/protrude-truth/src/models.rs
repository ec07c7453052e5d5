//! The exact intersection of rays with the scene's models ([`protrude::model`]): every
//! triangle, in `f64`, through a bounding volume hierarchy.
//!
//! Triangles are two-sided (the GPU draws them without face culling), and a ray
//! through an edge or a corner shared by two triangles hits one of them: the answer is
//! the same distance either way.

use glam::DVec3;
use protrude::Model;

/// Triangles per leaf of the hierarchy, at most.
const LEAF_TRIANGLES: usize = 4;

/// One triangle, in the form the intersection test uses.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    a: DVec3,
    ab: DVec3,
    ac: DVec3,
    color: [u8; 4],
}

/// A box of the hierarchy: its bounds, and either its two children or its triangles.
#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// A leaf's first triangle, or an inner node's second child (the first follows it).
    first: u32,
    /// A leaf's triangle count; 0 for an inner node.
    count: u32,
}

/// Where a ray meets a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelHit {
    /// Distance along the (unit) ray.
    pub t: f64,
    /// The point.
    pub point: DVec3,
    /// The triangle's display colour.
    pub color: [u8; 4],
    /// The triangle's unit normal, turned toward the ray's origin.
    pub normal: DVec3,
}

/// All of a scene's model triangles, ready to intersect.
#[derive(Clone, Debug, Default)]
pub struct ModelSet {
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
}

impl ModelSet {
    /// The triangles of `models`, in one hierarchy.
    pub fn new(models: &[Model]) -> Self {
        let mut triangles: Vec<Triangle> = models
            .iter()
            .flat_map(|m| {
                (0..m.triangle_count()).map(move |i| {
                    let [a, b, c] = m.triangle(i).map(|p| p.as_dvec3());
                    Triangle { a, ab: b - a, ac: c - a, color: m.colors()[i] }
                })
            })
            .collect();
        let mut nodes = Vec::new();
        if !triangles.is_empty() {
            let n = triangles.len();
            build(&mut triangles, 0, n, &mut nodes);
        }
        ModelSet { triangles, nodes }
    }

    /// Whether there is no triangle at all.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The nearest point at a distance in `(0, t_max)` where the ray from `origin` along
    /// the unit `dir` meets a triangle.
    pub fn intersect(&self, origin: DVec3, dir: DVec3, t_max: f64) -> Option<ModelHit> {
        let mut best: Option<(f64, usize)> = None;
        self.walk(origin, dir, t_max, |t, i| {
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, i));
            }
            false
        });
        best.map(|(t, i)| {
            let tri = &self.triangles[i];
            let n = tri.ab.cross(tri.ac).normalize();
            ModelHit { t, point: origin + t * dir, color: tri.color, normal: if n.dot(dir) > 0.0 { -n } else { n } }
        })
    }

    /// Whether any triangle lies on the ray from `origin` along the unit `dir` at a
    /// distance in `(0, t_max)` (a shadow ray's question).
    pub fn occluded(&self, origin: DVec3, dir: DVec3, t_max: f64) -> bool {
        let mut any = false;
        self.walk(origin, dir, t_max, |_, _| {
            any = true;
            true
        });
        any
    }

    /// Visits the triangles the ray meets within `(0, t_max)`, nearest boxes first as
    /// far as the order of the stack gives; `found(t, triangle)` returns whether to stop.
    /// Boxes beyond the nearest hit so far are skipped.
    fn walk(&self, origin: DVec3, dir: DVec3, t_max: f64, mut found: impl FnMut(f64, usize) -> bool) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = dir.recip();
        let mut limit = t_max;
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n];
            if !slab(node.lo, node.hi, origin, inv, limit) {
                continue;
            }
            if node.count > 0 {
                for i in node.first as usize..(node.first + node.count) as usize {
                    if let Some(t) = hit_triangle(&self.triangles[i], origin, dir) {
                        if t < limit {
                            if found(t, i) {
                                return;
                            }
                            limit = t;
                        }
                    }
                }
            } else {
                stack.push(node.first as usize);
                stack.push(n + 1);
            }
        }
    }
}

/// Builds the hierarchy over `triangles[start..end]`, splitting at the median along the
/// longest axis of their centroids; returns the node's index.
fn build(triangles: &mut [Triangle], start: usize, end: usize, nodes: &mut Vec<Node>) -> usize {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for t in &triangles[start..end] {
        for p in [t.a, t.a + t.ab, t.a + t.ac] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let c = t.a + (t.ab + t.ac) / 3.0;
        clo = clo.min(c);
        chi = chi.max(c);
    }
    let index = nodes.len();
    nodes.push(Node { lo, hi, first: start as u32, count: (end - start) as u32 });
    if end - start <= LEAF_TRIANGLES {
        return index;
    }
    let extent = chi - clo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    let key = |t: &Triangle| (t.a + (t.ab + t.ac) / 3.0)[axis];
    triangles[start..end].select_nth_unstable_by(mid - start, |a, b| key(a).total_cmp(&key(b)));
    build(triangles, start, mid, nodes);
    let second = build(triangles, mid, end, nodes);
    nodes[index] = Node { lo, hi, first: second as u32, count: 0 };
    index
}

/// Whether the ray meets the box within `(0, t_max)` (closed box, so a flat one counts).
fn slab(lo: DVec3, hi: DVec3, origin: DVec3, inv: DVec3, t_max: f64) -> bool {
    let t1 = (lo - origin) * inv;
    let t2 = (hi - origin) * inv;
    // NaN (0 * inf, a ray in a face's plane) falls back to "inside" on that axis.
    let near = t1.min(t2);
    let far = t1.max(t2);
    let enter = [near.x, near.y, near.z].into_iter().filter(|v| !v.is_nan()).fold(0.0_f64, f64::max);
    let leave = [far.x, far.y, far.z].into_iter().filter(|v| !v.is_nan()).fold(t_max, f64::min);
    enter <= leave
}

/// The distance at which the ray meets the (two-sided) triangle, if it does at `t > 0`
/// (Möller and Trumbore's test, in `f64`; edges count as inside).
fn hit_triangle(tri: &Triangle, origin: DVec3, dir: DVec3) -> Option<f64> {
    let p = dir.cross(tri.ac);
    let det = tri.ab.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri.a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(tri.ab);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = tri.ac.dot(q) * inv;
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// `n` unit squares (two triangles each) standing across +x at x = 1, 2, ..., n.
    fn walls(n: usize) -> Model {
        let mut positions = Vec::new();
        let mut colors = Vec::new();
        for k in 1..=n {
            let x = k as f32;
            let (a, b, c, d) =
                (Vec3::new(x, -0.5, 0.0), Vec3::new(x, 0.5, 0.0), Vec3::new(x, 0.5, 1.0), Vec3::new(x, -0.5, 1.0));
            positions.extend([a, b, c, a, c, d]);
            colors.extend([[k as u8, 0, 0, 255]; 2]);
        }
        Model::new("walls.glb", positions, colors).unwrap()
    }

    #[test]
    fn the_nearest_triangle_wins_and_brute_force_agrees() {
        let set = ModelSet::new(&[walls(40)]);
        let hit = set.intersect(DVec3::new(0.0, 0.1, 0.5), DVec3::X, f64::INFINITY).unwrap();
        assert_eq!((hit.t, hit.color[0], hit.normal), (1.0, 1, -DVec3::X));
        // Beyond t_max nothing; from between walls, the next one.
        assert!(set.intersect(DVec3::new(0.0, 0.1, 0.5), DVec3::X, 0.9).is_none());
        let hit = set.intersect(DVec3::new(7.5, 0.0, 0.5), -DVec3::X, f64::INFINITY).unwrap();
        assert_eq!((hit.t, hit.color[0], hit.normal), (0.5, 7, DVec3::X));
        // Random rays against every triangle, one by one.
        let model = walls(40);
        let mut state = 12345u64;
        let mut rnd = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let origin = DVec3::new(rnd() * 50.0 - 5.0, rnd() * 4.0 - 2.0, rnd() * 2.0 - 0.5);
            let dir = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            let brute = (0..model.triangle_count())
                .filter_map(|i| {
                    let [a, b, c] = model.triangle(i).map(|p| p.as_dvec3());
                    hit_triangle(&Triangle { a, ab: b - a, ac: c - a, color: [0; 4] }, origin, dir)
                })
                .fold(f64::INFINITY, f64::min);
            let got = set.intersect(origin, dir, f64::INFINITY).map_or(f64::INFINITY, |h| h.t);
            assert_eq!(got, brute, "ray from {origin} along {dir}");
            assert_eq!(set.occluded(origin, dir, f64::INFINITY), brute.is_finite());
        }
    }

    #[test]
    fn an_empty_set_meets_nothing() {
        let set = ModelSet::new(&[]);
        assert!(set.is_empty());
        assert!(set.intersect(DVec3::ZERO, DVec3::X, f64::INFINITY).is_none());
    }
}
