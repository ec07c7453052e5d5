use super::*;
use crate::random::Rng;
use glam::DVec3;
use std::collections::HashMap;

#[test]
fn the_facings_are_the_numbers_the_shader_reads() {
    use Facing::*;
    assert_eq!([Up, Down, MinusX, PlusX, MinusY, PlusY].map(|f| f as u32), [0, 1, 2, 3, 4, 5]);
}

fn field(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Heightfield {
    Heightfield::from_fn(w, h, f).unwrap()
}

fn mesh(hf: &Heightfield, tile: u32) -> ColumnMesh {
    ColumnMesh::build(hf, [tile; 2], MeshLimits::default()).unwrap()
}

/// The faces of every tile, as the build finds them.
fn faces(hf: &Heightfield, tile: u32) -> Vec<Quad> {
    let budget = Budget::new(u64::MAX);
    let mut all = Vec::new();
    for y0 in (0..hf.height()).step_by(tile as usize) {
        for x0 in (0..hf.width()).step_by(tile as usize) {
            let rect = greedy::TileRect { x: [x0, (x0 + tile).min(hf.width())], y: [y0, (y0 + tile).min(hf.height())] };
            all.extend(greedy::tile_faces(hf, rect, &budget).unwrap().quads);
        }
    }
    all
}

fn count(quads: &[Quad], facing: impl Fn(Facing) -> bool, class: PixelClass) -> usize {
    quads.iter().filter(|q| facing(q.facing) && q.class == class).count()
}

#[test]
fn simple_fields_merge_into_few_faces() {
    // Flat ground: one top and the underside, no walls (the outside is height 0 too).
    let flat = faces(&field(8, 8, |_, _| 0.0), 8);
    assert_eq!(flat.len(), 2, "{flat:?}");
    assert_eq!(mesh(&field(8, 8, |_, _| 0.0), 8).triangles(), 4);
    // A raised plateau: its top, four walls on the scene's border, the underside; a
    // closed box with no T-junction: twelve triangles.
    let plateau = faces(&field(8, 8, |_, _| 0.5), 8);
    assert_eq!(plateau.len(), 6);
    assert_eq!(count(&plateau, Facing::is_wall, PixelClass::Wall), 4);
    assert_eq!(mesh(&field(8, 8, |_, _| 0.5), 8).triangles(), 12);
    // A 2x2 box in the middle: the greedy sweep leaves four ground rectangles around
    // it, the box's top, its four walls, the underside.
    let boxed = field(8, 8, |i, j| if (3..5).contains(&i) && (3..5).contains(&j) { 0.5 } else { 0.0 });
    let quads = faces(&boxed, 8);
    assert_eq!(count(&quads, |f| f == Facing::Up, PixelClass::Ground), 4);
    assert_eq!(count(&quads, |f| f == Facing::Up, PixelClass::Protrusion), 1);
    assert_eq!(count(&quads, Facing::is_wall, PixelClass::Wall), 4);
    assert_eq!(quads.len(), 10);
    // A step lower than MIN_WALL_STEP is roof roughness: its faces are protrusion.
    let rough = faces(&field(4, 1, |i, _| if i < 2 { 0.5 } else { 0.51 }), 4);
    assert_eq!(count(&rough, Facing::is_wall, PixelClass::Protrusion), 1);
    assert_eq!(count(&rough, Facing::is_wall, PixelClass::Wall), 6, "the border walls, two runs on each long side");
    // Walls merge along their line only while both heights and the facing agree: a
    // 6-texel row of 0.5 with one texel of 0.7 in it has its long sides in three runs.
    let row = field(6, 3, |i, j| match (i, j) {
        (3, 1) => 0.7,
        (_, 1) => 0.5,
        _ => 0.0,
    });
    let quads = faces(&row, 8);
    let along_x = |f: Facing| matches!(f, Facing::MinusY | Facing::PlusY);
    assert_eq!(count(&quads, along_x, PixelClass::Wall), 6, "{quads:?}");
    // In tiles: every tile its own top and underside.
    let tiled = mesh(&field(8, 8, |_, _| 0.0), 4);
    assert_eq!(tiled.chunks.len(), 4);
    assert!(tiled.chunks.iter().all(|c| c.quads == 2));
}

/// A random field of blocks, poles, rough roofs and low steps.
fn random_field(rng: &mut Rng, w: u32, h: u32) -> Heightfield {
    let mut v = vec![0.0f32; (w * h) as usize];
    for _ in 0..(w * h / 24).max(4) {
        let (x, y) = (rng.int(0, w as i32 - 1) as u32, rng.int(0, h as i32 - 1) as u32);
        let (bw, bh) = (rng.int(1, 6) as u32, rng.int(1, 6) as u32);
        let height = [0.0, 0.3, 0.6, rng.range(0.0, 1.0)][rng.int(0, 3) as usize];
        for j in y..(y + bh).min(h) {
            for i in x..(x + bw).min(w) {
                v[(j * w + i) as usize] = height;
            }
        }
    }
    for value in v.iter_mut().filter(|v| **v > 0.0) {
        if rng.chance(0.2) {
            *value = (*value + rng.range(0.0, 0.03)).min(1.0);
        }
    }
    Heightfield::new(w, h, v).unwrap()
}

/// Random fields of odd and even sizes in random tilings.
fn random_cases() -> Vec<(Heightfield, u32)> {
    let mut rng = Rng::new(0x3e5b);
    let mut cases = vec![(field(1, 1, |_, _| 0.4), 1), (field(3, 1, |i, _| i as f32 * 0.3), 2)];
    for _ in 0..12 {
        let (w, h) = (rng.int(2, 40) as u32, rng.int(2, 40) as u32);
        let tile = [4, 7, 16, 64][rng.int(0, 3) as usize];
        cases.push((random_field(&mut rng, w, h), tile));
    }
    cases
}

/// The faces between two texels of different heights on each unit of every grid
/// line: `(across_x, line, k)` -> `(lo, hi, facing)`.
fn unit_walls(hf: &Heightfield) -> HashMap<(bool, u32, u32), (f32, f32, Facing)> {
    let (w, h) = (hf.width() as i64, hf.height() as i64);
    let at = |i: i64, j: i64| if i < 0 || j < 0 || i >= w || j >= h { 0.0 } else { hf.at(i as u32, j as u32) };
    let mut out = HashMap::new();
    for (across_x, lines, along) in [(true, w, h), (false, h, w)] {
        for line in 0..=lines {
            for k in 0..along {
                let (before, after) =
                    if across_x { (at(line - 1, k), at(line, k)) } else { (at(k, line - 1), at(k, line)) };
                if before != after {
                    let facing = match (across_x, after > before) {
                        (true, true) => Facing::MinusX,
                        (true, false) => Facing::PlusX,
                        (false, true) => Facing::MinusY,
                        (false, false) => Facing::PlusY,
                    };
                    out.insert((across_x, line as u32, k as u32), (before.min(after), before.max(after), facing));
                }
            }
        }
    }
    out
}

#[test]
fn the_faces_cover_the_column_surface_exactly_once() {
    for (hf, tile) in random_cases() {
        let quads = faces(&hf, tile);
        let (w, h) = (hf.width(), hf.height());
        // Every texel's top once, at its height, of its class; the underside once.
        let mut tops = vec![0u32; (w * h) as usize];
        let mut under = vec![0u32; (w * h) as usize];
        let mut walls: HashMap<(bool, u32, u32), u32> = HashMap::new();
        for q in &quads {
            match q.facing {
                Facing::Up | Facing::Down => {
                    assert_eq!(q.z[0], q.z[1]);
                    for j in q.y[0]..q.y[1] {
                        for i in q.x[0]..q.x[1] {
                            let cell = (j * w + i) as usize;
                            if q.facing == Facing::Up {
                                tops[cell] += 1;
                                assert_eq!(q.z[0], hf.at(i, j), "{q:?}");
                                assert_eq!(q.class, top_class(hf.at(i, j)));
                            } else {
                                under[cell] += 1;
                                assert_eq!((q.z[0], q.class), (0.0, PixelClass::Ground));
                            }
                        }
                    }
                }
                _ => {
                    let across_x = matches!(q.facing, Facing::MinusX | Facing::PlusX);
                    let (line, along) = if across_x { (q.x[0], q.y) } else { (q.y[0], q.x) };
                    assert!(if across_x { q.x[0] == q.x[1] } else { q.y[0] == q.y[1] });
                    for k in along[0]..along[1] {
                        *walls.entry((across_x, line, k)).or_default() += 1;
                    }
                }
            }
        }
        assert!(tops.iter().all(|&n| n == 1), "{w}x{h} tiles {tile}: tops {tops:?}");
        assert!(under.iter().all(|&n| n == 1), "{w}x{h} tiles {tile}: underside {under:?}");
        let expected = unit_walls(&hf);
        assert_eq!(walls.len(), expected.len(), "{w}x{h} tiles {tile}");
        assert!(walls.values().all(|&n| n == 1));
        for q in quads.iter().filter(|q| q.facing.is_wall()) {
            let across_x = matches!(q.facing, Facing::MinusX | Facing::PlusX);
            let (line, along) = if across_x { (q.x[0], q.y) } else { (q.y[0], q.x) };
            for k in along[0]..along[1] {
                let (lo, hi, facing) = expected[&(across_x, line, k)];
                assert_eq!((q.z, q.facing, q.class), ([lo, hi], facing, wall_class(lo, hi)), "{q:?}");
            }
        }
    }
}

/// A vertex in world orientation (grid y flipped), in f64.
fn world(v: &MeshVertex) -> DVec3 {
    DVec3::new(v.grid[0] as f64, -(v.grid[1] as f64), v.grid[2] as f64)
}

#[test]
fn the_triangles_are_watertight_face_outward_and_keep_every_area() {
    for (hf, tile) in random_cases() {
        let built = mesh(&hf, tile);
        let label = format!("{}x{} tiles {tile}", hf.width(), hf.height());
        assert_eq!(built.quads(), faces(&hf, tile).len() as u64);
        // Area per class and facing: the faces', and the triangles'.
        let mut want: HashMap<u32, f64> = HashMap::new();
        for q in faces(&hf, tile) {
            *want.entry(face_code(q.class, q.facing)).or_default() += q.area();
        }
        let mut got: HashMap<u32, f64> = HashMap::new();
        // Directed edges by their end points' bits: a closed surface (the ground a
        // sheet of zero thickness) has each edge once each way. A T-junction left
        // unsplit would leave a long edge on one side and two short ones on the other.
        let mut edges: HashMap<([u32; 3], [u32; 3]), i32> = HashMap::new();
        for chunk in &built.chunks {
            assert_eq!(chunk.indices.len() % 3, 0);
            for t in chunk.indices.chunks(3) {
                let v = [0, 1, 2].map(|k| chunk.vertices[t[k] as usize]);
                assert!(v.iter().all(|u| u.face == v[0].face), "{label}: one face per triangle");
                let facing = Facing::ALL[(v[0].face >> FACE_CLASS_BITS) as usize];
                let p = v.map(|u| world(&u));
                let n = (p[1] - p[0]).cross(p[2] - p[1]);
                let area = 0.5 * n.length();
                assert!(area > 0.0, "{label}: a degenerate triangle {v:?}");
                let normal = facing.world_normal().as_dvec3();
                assert!((n.normalize() - normal).length() < 1e-9, "{label}: {facing:?} triangle looks along {n}");
                // Walls' areas are texels times heightmap units, as Quad::area's.
                *got.entry(v[0].face).or_default() += area;
                for k in 0..3 {
                    let (a, b) = (v[k].grid.map(f32::to_bits), v[(k + 1) % 3].grid.map(f32::to_bits));
                    *edges.entry((a, b)).or_default() += 1;
                }
            }
        }
        for (code, area) in &want {
            let g = got.get(code).copied().unwrap_or(0.0);
            assert!((g - area).abs() <= 1e-9 * area.max(1.0), "{label}: face code {code}: {g} != {area}");
        }
        assert_eq!(want.len(), got.len(), "{label}");
        for (&(a, b), &n) in &edges {
            let back = edges.get(&(b, a)).copied().unwrap_or(0);
            assert_eq!(n, back, "{label}: edge {:?} -> {:?}", a.map(f32::from_bits), b.map(f32::from_bits));
        }
    }
}

#[test]
fn t_junctions_are_split_not_left() {
    // An L-shaped roof: the greedy sweep makes it two rectangles, one corner of the
    // second inside an edge of the first; a lower block beside it.
    let hf = field(6, 6, |i, j| match (i, j) {
        (0..=3, 0..=1) | (0..=1, 2..=3) => 0.5,
        (4..=5, 0..=3) => 0.25,
        _ => 0.0,
    });
    let built = mesh(&hf, 8);
    let quads = built.quads();
    // Without splitting, every face would be two triangles.
    assert!(built.triangles() > 2 * quads, "{} triangles for {quads} faces", built.triangles());
}

#[test]
fn meshes_over_their_limits_are_errors() {
    let mut rng = Rng::new(9);
    let hf = random_field(&mut rng, 48, 48);
    let small = MeshLimits { max_bytes: 20_000, max_buffer_bytes: u64::MAX };
    let message = ColumnMesh::build(&hf, [16; 2], small).unwrap_err().to_string();
    assert!(message.contains("column mesh of the scene") && message.contains("20000 bytes"), "{message}");
    let narrow = MeshLimits { max_bytes: u64::MAX, max_buffer_bytes: 4096 };
    let message = ColumnMesh::build(&hf, [16; 2], narrow).unwrap_err().to_string();
    assert!(message.contains("of ground tile") && message.contains("smaller tiles"), "{message}");
    assert!(ColumnMesh::build(&hf, [0, 16], MeshLimits::default()).is_err());
    // Within the limits, the same field meshes.
    assert!(ColumnMesh::build(&hf, [16; 2], MeshLimits::default()).is_ok());
}
