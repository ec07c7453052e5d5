//! T-junctions welded: each face split at every corner on its edges, then triangulated.

use super::{face_code, Corner, MeshChunk, MeshVertex, Quad};

/// A corner as three sortable words, in some order of its x, y and height bits.
type Key = (u32, u32, u32);

/// A set of corners indexed by the axis-parallel lines they lie on, so the corners
/// strictly inside an edge are a range search. Heights are non-negative, so their
/// bits sort as their values do.
pub(super) struct Corners {
    /// `(y, z, x)`: the lines along x.
    along_x: Vec<Key>,
    /// `(x, z, y)`: the lines along y.
    along_y: Vec<Key>,
    /// `(x, y, z)`: the vertical lines.
    along_z: Vec<Key>,
}

impl Corners {
    pub fn new(corners: Vec<Corner>) -> Self {
        // Most corners are shared by several faces: sorted and deduplicated once, the
        // other two orders are sorts of the distinct ones.
        let mut along_z: Vec<Key> = corners.iter().map(|c| (c.x, c.y, c.z.to_bits())).collect();
        along_z.sort_unstable();
        along_z.dedup();
        let index = |key: fn(&Key) -> Key| {
            let mut v: Vec<_> = along_z.iter().map(key).collect();
            v.sort_unstable();
            v
        };
        let along_x = index(|&(x, y, z)| (y, z, x));
        let along_y = index(|&(x, y, z)| (x, z, y));
        Corners { along_x, along_y, along_z }
    }

    /// Calls `out` with each corner strictly between `a` and `b` (which differ in one
    /// coordinate), in order from `a` to `b`.
    fn between(&self, a: Corner, b: Corner, out: &mut impl FnMut(Corner)) {
        // Corners lie on the integer grid in x and y: a unit edge across them holds none.
        if a.x.abs_diff(b.x) == 1 || a.y.abs_diff(b.y) == 1 {
            return;
        }
        let (list, key, from, to, make): (_, _, _, _, &dyn Fn(u32) -> Corner) = if a.x != b.x {
            (&self.along_x, (a.y, a.z.to_bits()), a.x, b.x, &|x| Corner { x, ..a })
        } else if a.y != b.y {
            (&self.along_y, (a.x, a.z.to_bits()), a.y, b.y, &|y| Corner { y, ..a })
        } else {
            (&self.along_z, (a.x, a.y), a.z.to_bits(), b.z.to_bits(), &|z| Corner { z: f32::from_bits(z), ..a })
        };
        let (lo, hi) = (from.min(to), from.max(to));
        let start = list.partition_point(|&(p, q, r)| (p, q, r) <= (key.0, key.1, lo));
        let end = list.partition_point(|&(p, q, r)| (p, q, r) < (key.0, key.1, hi));
        let inside = list[start..end.max(start)].iter().map(|&(_, _, r)| make(r));
        if from < to {
            inside.for_each(out);
        } else {
            inside.rev().for_each(out);
        }
    }
}

/// The triangles of a tile's faces, each split at the `corners` on its edges.
pub(super) fn triangulate(quads: &[Quad], corners: Corners) -> MeshChunk {
    let mut chunk = MeshChunk { quads: quads.len() as u32, ..Default::default() };
    for quad in quads {
        let face = face_code(quad.class, quad.facing);
        let vertex = |c: Corner| MeshVertex { grid: [c.x as f32, c.y as f32, c.z], face };
        let base = chunk.vertices.len();
        let c = quad.corners();
        // The boundary, counter-clockwise: each corner, then the corners inside the
        // edge that starts there. `at[e]` is where corner e lies in it.
        let mut at = [0usize; 4];
        let mut split = [false; 4];
        for e in 0..4 {
            at[e] = chunk.vertices.len() - base;
            chunk.vertices.push(vertex(c[e]));
            corners.between(c[e], c[(e + 1) % 4], &mut |p| chunk.vertices.push(vertex(p)));
            split[e] = chunk.vertices.len() - base > at[e] + 1;
        }
        let k = chunk.vertices.len() - base;
        let index = |i: usize| (base + i % k) as u32;
        // A fan from a corner neither of whose edges is split covers the face with
        // k - 2 triangles, none degenerate (no other vertex lies on a line through it).
        if let Some(e) = (0..4).find(|&e| !split[e] && !split[(e + 3) % 4]) {
            for m in 1..k - 1 {
                chunk.indices.extend([index(at[e]), index(at[e] + m), index(at[e] + m + 1)]);
            }
        } else {
            // A fan from the centre: k triangles. The centre lies on the half grid.
            let centre = MeshVertex {
                grid: [
                    (c[0].x as f32 + c[2].x as f32) * 0.5,
                    (c[0].y as f32 + c[2].y as f32) * 0.5,
                    (c[0].z + c[2].z) * 0.5,
                ],
                face,
            };
            chunk.vertices.push(centre);
            let centre = (base + k) as u32;
            for m in 0..k {
                chunk.indices.extend([centre, index(m), index(m + 1)]);
            }
        }
    }
    chunk
}
