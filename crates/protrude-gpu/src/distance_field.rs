//! The 3D distance texture of Donnelly's per-pixel displacement mapping with distance
//! functions (GPU Gems 2, ch. 8, 2005), which the `distance` method sphere-traces.
//!
//! ## The volume
//! The depth-based reading every Table 2 method shares (`shaders/relief.wgsl`): the base
//! polygon is the top of the volume, heightfield texel `(i, j)` of value `h` is a column
//! of solid from depth `1 - h` down to depth 1 (one height scale below the polygon), and
//! everything at depth 1 and below is solid (the volume's floor). The columns are the
//! same nearest-texel columns with vertical walls that every renderer uses.
//!
//! ## The grid
//! `W x H x D` voxels (Donnelly's demo used 256x256x16): `W` and `H` the heightfield's
//! own size, capped at [`MAX_SIDE`], or for a smaller heightfield the largest multiple
//! of its size up to [`MAX_SIDE`] ([`grid_side`]: a 64x64 heightfield gets 4x4 voxels
//! per texel, which represent its columns exactly and keep voxels small), and `D` =
//! [`DEPTH_SLICES`]. In `u` and `v` the voxels are the texture's cells (centres at
//! `(i + 0.5) / W`); in depth, slice `k`'s centre is at depth `k / (D - 1)`, so the
//! first slice lies on the polygon and the last on the floor, the two depths that
//! matter most (box tops and flat ground). Layout: row-major, slice by slice, slice 0 at
//! the polygon (`shaders/distance.wgsl` reads it so; keep the two in sync).
//!
//! A voxel is **solid** if any column under it reaches into it: a heightfield that is
//! larger than the grid is downsampled by taking, for each cell, the highest texel that
//! overlaps it, and a voxel counts as solid if that column's top lies above the voxel's
//! lower face. The voxelised solid therefore contains the true volume.
//!
//! ## The metric and the values
//! Distances are Euclidean in **world units**: a voxel is `size.x / W` by `size.y / H` by
//! `height_scale / (D - 1)`, so the metric is isotropic in the world whatever the height
//! scale. The exact squared Euclidean distance from every voxel centre to the nearest
//! solid voxel centre is computed with Felzenszwalb and Huttenlocher's separable
//! transform ("Distance Transforms of Sampled Functions", Theory of Computing 8, 2012):
//! one exact 1D lower-envelope pass per axis, linear in the voxel count.
//!
//! The stored value is **conservative at every voxel centre**: the centre-to-centre
//! distance minus half a voxel's diagonal `h` (the nearest solid point can lie anywhere
//! in the nearest solid voxel), clamped at 0, divided by the height scale (no point of
//! the volume's box is farther than that from the floor under it), and rounded *down*
//! to 8 bits. So every voxel holds a lower bound on the distance from its centre to the
//! true volume (a unit test checks it against the exact distance).
//!
//! Between centres the shader's trilinear filter can exceed the true distance: by at
//! most `h` (the value at a corner is at most the distance from the corner, which is at
//! most the distance from the point plus the corner's offset; the weighted offsets
//! average at most `h`), and by about `0.42 h` at worst over random solid sets on an
//! anisotropic grid like ours (measured off-line; in one dimension the worst case is a
//! quarter voxel, halfway between the last free centre and the first solid one). So a
//! sphere-tracing step can end inside the volume by at most `h`, in practice under
//! `0.42 h` (0.004 world units on the box scene, where `h` = 0.0098), and no feature
//! thicker than that is tunnelled through. Subtracting `2h` instead of `h` would remove
//! even that, at the price of stopping every ray a voxel diagonal short; Donnelly
//! subtracts nothing.

use glam::Vec2;
use protrude::Heightfield;

/// The largest grid side in `u` and `v`, in voxels.
pub const MAX_SIDE: u32 = 256;

/// The number of depth slices, from the polygon (depth 0) to the floor (depth 1).
pub const DEPTH_SLICES: u32 = 32;

/// A 3D grid of distances to the depth volume's surface, as R8Unorm texels.
#[derive(Clone, Debug)]
pub struct DistanceField {
    /// Width, height and depth in voxels.
    pub dims: [u32; 3],
    /// Row-major, slice by slice, slice 0 at the polygon (depth 0).
    pub texels: Vec<u8>,
}

impl DistanceField {
    /// Builds the field of a heightfield laid over a base quad of `base_size` world
    /// units, raised by `height_scale` (see the module documentation). With
    /// `periodic`, the heightfield repeats beyond the quad in `u` and `v` (the
    /// textures' repeat setting, the paper's Fig. 3d): distances are then measured on
    /// the torus, so a ray near one border sees the columns across the other.
    pub fn build(hf: &Heightfield, base_size: Vec2, height_scale: f32, periodic: bool) -> Self {
        let (w, h, d) = (grid_side(hf.width()), grid_side(hf.height()), DEPTH_SLICES);
        let (wu, hu, du) = (w as usize, h as usize, d as usize);
        let columns = downsample_max(hf.values(), hf.width() as usize, hf.height() as usize, wu, hu);

        // Slice k spans depths (k - 1/2) / (D - 1) .. (k + 1/2) / (D - 1); a column of
        // height c (solid from depth 1 - c down) reaches into it if 1 - c lies at or
        // above its lower face. The last slice is solid everywhere (the floor).
        let slice_step = 1.0 / (d - 1) as f64;
        let mut solid = vec![false; wu * hu * du];
        for k in 0..du {
            let lower_face = (k as f64 + 0.5) * slice_step;
            let slice = &mut solid[k * wu * hu..(k + 1) * wu * hu];
            for (s, &c) in slice.iter_mut().zip(&columns) {
                *s = 1.0 - c as f64 <= lower_face;
            }
        }

        let size = base_size;
        let scale = height_scale as f64;
        let spacing = [size.x as f64 / w as f64, size.y as f64 / h as f64, scale * slice_step];
        let half_diagonal = 0.5 * spacing.iter().map(|s| s * s).sum::<f64>().sqrt();
        let squared = squared_distance_transform([wu, hu, du], spacing, [periodic, periodic, false], &solid);
        let texels = squared.iter().map(|&sq| quantize(((sq as f64).sqrt() - half_diagonal) / scale)).collect();
        DistanceField { dims: [w, h, d], texels }
    }

    /// The stored value of voxel `(i, j, k)`, in units of the height scale.
    pub fn value(&self, i: u32, j: u32, k: u32) -> f32 {
        let [w, h, _] = self.dims;
        self.texels[((k * h + j) * w + i) as usize] as f32 / 255.0
    }
}

/// The grid's side for a heightfield side: the largest multiple of it up to
/// [`MAX_SIDE`], or [`MAX_SIDE`] for larger heightfields. A whole number of voxels per
/// texel represents the nearest-texel columns exactly, and a small heightfield gets
/// small voxels (the conservative margin is half a voxel diagonal).
pub fn grid_side(side: u32) -> u32 {
    if side >= MAX_SIDE {
        MAX_SIDE
    } else {
        side * (MAX_SIDE / side)
    }
}

/// A distance in units of the height scale as an R8Unorm value, rounded down so the
/// stored distance never exceeds it; negative values are 0, values past 1 are 1.
fn quantize(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).floor() as u8
}

/// For each cell of a `w x h` grid laid over a `src_w x src_h` grid (both covering the
/// unit square), the largest source value among the source texels that overlap the cell
/// with positive area: a conservative downsampling (no column is lowered). When the two
/// grids are the same size this is the identity; when `w` is a multiple of `src_w` (and
/// `h` of `src_h`) it is an exact upsampling.
fn downsample_max(src: &[f32], src_w: usize, src_h: usize, w: usize, h: usize) -> Vec<f32> {
    // Source texels t with t / src < (c + 1) / dst and (t + 1) / src > c / dst.
    let span = |c: usize, dst: usize, src: usize| (c * src / dst, ((c + 1) * src).div_ceil(dst));
    let mut out = vec![0.0f32; w * h];
    for j in 0..h {
        let (j0, j1) = span(j, h, src_h);
        for i in 0..w {
            let (i0, i1) = span(i, w, src_w);
            let mut m = 0.0f32;
            for row in src[j0 * src_w..j1 * src_w].chunks_exact(src_w) {
                m = row[i0..i1].iter().copied().fold(m, f32::max);
            }
            out[j * w + i] = m;
        }
    }
    out
}

/// The exact squared Euclidean distance from every voxel centre of a `dims` grid to the
/// nearest `solid` voxel centre, with voxels `spacing` apart on each axis (so the
/// metric may be anisotropic in voxels and isotropic in the world). Solid voxels get 0;
/// with no solid voxel at all every value is `f32::INFINITY`. `solid` is indexed like
/// the field's texels: `(k * dims[1] + j) * dims[0] + i`. An axis marked `periodic`
/// wraps around: voxel `n - 1` neighbours voxel 0 on it.
///
/// Felzenszwalb & Huttenlocher's separable algorithm: the squared distance is a sum of
/// per-axis squares, so the 3D minimum is three nested 1D minima, each the lower
/// envelope of parabolas computed exactly in linear time. A periodic line is
/// transformed as three copies of itself end to end, keeping the middle one: no
/// distance along one axis exceeds the line's length, so the copies hold every
/// nearest solid voxel.
pub fn squared_distance_transform(
    dims: [usize; 3],
    spacing: [f64; 3],
    periodic: [bool; 3],
    solid: &[bool],
) -> Vec<f32> {
    let [w, h, d] = dims;
    assert_eq!(solid.len(), w * h * d, "the solid mask matches the grid");
    let mut field: Vec<f32> = solid.iter().map(|&s| if s { 0.0 } else { f32::INFINITY }).collect();
    let strides = [1, w, w * h];
    let mut line = Vec::new();
    let mut scratch = Scratch::default();
    for axis in 0..3 {
        let n = dims[axis];
        let stride = strides[axis];
        // Every line along `axis`: its first voxel has coordinate 0 on that axis.
        for start in 0..w * h * d {
            let coordinate = (start / stride) % n;
            if coordinate != 0 {
                continue;
            }
            let copies = if periodic[axis] { 3 } else { 1 };
            line.clear();
            line.extend((0..copies * n).map(|q| field[start + (q % n) * stride]));
            scratch.transform(&line, spacing[axis]);
            let middle = (copies / 2) * n;
            for (q, &v) in scratch.out[middle..middle + n].iter().enumerate() {
                field[start + q * stride] = v;
            }
        }
    }
    field
}

/// Buffers of the 1D transform, reused from line to line.
#[derive(Default)]
struct Scratch {
    /// Positions of the parabolas in the lower envelope.
    v: Vec<usize>,
    /// Boundaries between them: parabola `v[k]` is lowest on `z[k]..z[k + 1]`.
    z: Vec<f64>,
    /// The transformed line.
    out: Vec<f32>,
}

impl Scratch {
    /// `out[p] = min_q (spacing^2 (p - q)^2 + f[q])`, over the finite `f[q]` only
    /// (infinite ones are no parabola at all; a line without any stays infinite).
    fn transform(&mut self, f: &[f32], spacing: f64) {
        let n = f.len();
        let s2 = spacing * spacing;
        self.out.clear();
        self.v.clear();
        self.z.clear();
        // In units of `spacing`: parabola q is (p - q)^2 + g(q), g = f / spacing^2.
        let g = |q: usize| f[q] as f64 / s2;
        for q in (0..n).filter(|&q| f[q].is_finite()) {
            let qf = q as f64;
            loop {
                let Some(&top) = self.v.last() else {
                    self.v.push(q);
                    self.z.push(f64::NEG_INFINITY);
                    break;
                };
                let tf = top as f64;
                // Where parabola q starts to lie below parabola `top`.
                let s = ((g(q) + qf * qf) - (g(top) + tf * tf)) / (2.0 * (qf - tf));
                if s <= *self.z.last().expect("one boundary per parabola") {
                    // `top` is nowhere lowest: drop it and compare with the one before.
                    self.v.pop();
                    self.z.pop();
                    continue;
                }
                self.v.push(q);
                self.z.push(s);
                break;
            }
        }
        if self.v.is_empty() {
            self.out.resize(n, f32::INFINITY);
            return;
        }
        let mut k = 0;
        for p in 0..n {
            let pf = p as f64;
            while k + 1 < self.v.len() && self.z[k + 1] < pf {
                k += 1;
            }
            let q = self.v[k] as f64;
            self.out.push((s2 * ((pf - q) * (pf - q) + g(self.v[k]))) as f32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protrude::{builtin, Heightfield, Scene};

    fn field_of(scene: &Scene) -> DistanceField {
        DistanceField::build(&scene.heightfield, scene.base.size(), scene.height_scale(), false)
    }

    #[test]
    fn a_periodic_field_sees_columns_across_the_opposite_border() {
        // One raised column at the left border: with the heightfield repeating, the
        // voxels at the right border lie one voxel from it; without, most of the width.
        let hf = Heightfield::from_fn(16, 16, |i, j| if i == 0 && j == 8 { 1.0 } else { 0.0 }).unwrap();
        let size = Vec2::splat(2.0);
        let open = DistanceField::build(&hf, size, 0.5, false);
        let torus = DistanceField::build(&hf, size, 0.5, true);
        let right = open.dims[0] - 1;
        let row = 8 * (open.dims[1] / 16) + 2;
        assert!(torus.value(right, row, 0) < 0.1, "{}", torus.value(right, row, 0));
        assert!(open.value(right, row, 0) > 0.9, "{}", open.value(right, row, 0));
        // Away from the borders the two agree.
        assert_eq!(open.value(40, row, 0), torus.value(40, row, 0));
    }

    /// Brute force: the squared distance from each voxel centre to the nearest solid one.
    fn brute_force(dims: [usize; 3], spacing: [f64; 3], solid: &[bool]) -> Vec<f64> {
        let [w, h, d] = dims;
        let centre = |idx: usize| {
            let (i, j, k) = (idx % w, (idx / w) % h, idx / (w * h));
            [i as f64 * spacing[0], j as f64 * spacing[1], k as f64 * spacing[2]]
        };
        (0..w * h * d)
            .map(|a| {
                let pa = centre(a);
                (0..w * h * d)
                    .filter(|&b| solid[b])
                    .map(|b| {
                        let pb = centre(b);
                        (0..3).map(|x| (pa[x] - pb[x]).powi(2)).sum::<f64>()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn an_empty_volume_is_infinitely_far_everywhere() {
        let dims = [5, 4, 3];
        let out = squared_distance_transform(dims, [1.0, 1.0, 1.0], [false; 3], &[false; 60]);
        assert!(out.iter().all(|v| v.is_infinite()));
    }

    #[test]
    fn one_solid_voxel_gives_euclidean_distances() {
        let dims = [7, 6, 5];
        let mut solid = vec![false; 7 * 6 * 5];
        let at = (2 * 6 + 4) * 7 + 3; // voxel (3, 4, 2)
        solid[at] = true;
        let out = squared_distance_transform(dims, [1.0, 1.0, 1.0], [false; 3], &solid);
        for k in 0..5 {
            for j in 0..6 {
                for i in 0..7 {
                    let expected =
                        ((i as f64 - 3.0).powi(2) + (j as f64 - 4.0).powi(2) + (k as f64 - 2.0).powi(2)) as f32;
                    let got = out[(k * 6 + j) * 7 + i];
                    assert!((got - expected).abs() < 1e-4, "({i},{j},{k}): {got} vs {expected}");
                }
            }
        }
    }

    #[test]
    fn anisotropic_spacing_scales_each_axis() {
        // Distances along z count 4x, along y 0.5x: the nearest of two solid voxels
        // changes with the metric, which a per-voxel metric would get wrong.
        let dims = [6, 5, 4];
        let spacing = [1.0, 0.5, 4.0];
        let index = |i: usize, j: usize, k: usize| (k * 5 + j) * 6 + i;
        let mut solid = vec![false; 6 * 5 * 4];
        solid[index(1, 2, 3)] = true;
        solid[index(5, 4, 0)] = true;
        let out = squared_distance_transform(dims, spacing, [false; 3], &solid);
        let truth = brute_force(dims, spacing, &solid);
        for (a, (&got, &expected)) in out.iter().zip(&truth).enumerate() {
            assert!((got as f64 - expected).abs() < 1e-4, "voxel {a}: {got} vs {expected}");
        }
        // Voxel (3, 2, 1): 2^2 + 0 + (2*4)^2 = 68 to (1, 2, 3); 2^2 + (2*0.5)^2 + 4^2 = 21 to (5, 4, 0).
        assert!((out[index(3, 2, 1)] - 21.0).abs() < 1e-4);
    }

    #[test]
    fn random_masks_match_brute_force() {
        // A fixed linear congruential sequence: no dependency, the same masks every run.
        let mut state = 0x2545_f491_u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) as u32
        };
        for _ in 0..20 {
            let dims = [1 + next() as usize % 9, 1 + next() as usize % 7, 1 + next() as usize % 6];
            let spacing = [
                0.5 + (next() % 100) as f64 / 40.0,
                0.5 + (next() % 100) as f64 / 40.0,
                0.1 + (next() % 100) as f64 / 20.0,
            ];
            let n = dims.iter().product();
            let solid: Vec<bool> = (0..n).map(|_| next() % 11 == 0).collect();
            let out = squared_distance_transform(dims, spacing, [false; 3], &solid);
            for (a, (&got, expected)) in out.iter().zip(brute_force(dims, spacing, &solid)).enumerate() {
                if expected.is_infinite() {
                    assert!(got.is_infinite(), "{dims:?} voxel {a}");
                } else {
                    assert!(
                        (got as f64 - expected).abs() <= 1e-4 * expected.max(1.0),
                        "{dims:?} voxel {a}: {got} vs {expected}"
                    );
                }
            }
        }
    }

    /// The exact distance from a point (u, v, depth in world units) to the depth volume
    /// of a scene: its nearest-texel columns (the raised ones are listed), and the floor.
    fn true_distance(scene: &Scene, raised: &[(u32, u32, f64)], p: [f64; 3]) -> f64 {
        let hf = &scene.heightfield;
        let size = scene.base.size().as_dvec2();
        let scale = scene.height_scale() as f64;
        let (x, y, z) = (p[0] * size.x, p[1] * size.y, p[2]);
        // Distance from t to the cell [lo, lo + 1] of an n-cell axis of length len.
        let cell = |t: f64, n: u32, len: f64, lo: u32| {
            let (a, b) = (lo as f64 / n as f64 * len, (lo + 1) as f64 / n as f64 * len);
            (a - t).max(t - b).max(0.0)
        };
        let mut best = (scale - z).max(0.0);
        for &(i, j, c) in raised {
            let dx = cell(x, hf.width(), size.x, i);
            let dy = cell(y, hf.height(), size.y, j);
            let dz = ((1.0 - c) * scale - z).max(0.0);
            best = best.min((dx * dx + dy * dy + dz * dz).sqrt());
        }
        best
    }

    /// Checks every `stride`-th voxel (in u and v; every slice) of a scene's field
    /// against the exact distance: never above it (conservative), and below it by at
    /// most the half diagonal taken off, a voxel diagonal of dilation (the voxelised
    /// solid lies within one voxel of the true one) and one 8-bit quantum (tight).
    /// Returns the worst slack and the half diagonal.
    fn check_against_exact(scene: &Scene, stride: usize) -> (f64, f64) {
        let hf = &scene.heightfield;
        let raised: Vec<(u32, u32, f64)> = (0..hf.height())
            .flat_map(|j| (0..hf.width()).map(move |i| (i, j)))
            .filter(|&(i, j)| hf.at(i, j) > 0.0)
            .map(|(i, j)| (i, j, hf.at(i, j) as f64))
            .collect();
        let field = field_of(scene);
        let [w, h, d] = field.dims;
        let scale = scene.height_scale() as f64;
        let size = scene.base.size().as_dvec2();
        let spacing = [size.x / w as f64, size.y / h as f64, scale / (d - 1) as f64];
        let half_diagonal = 0.5 * spacing.iter().map(|s| s * s).sum::<f64>().sqrt();
        let quantum = scale / 255.0;
        let mut worst_slack: f64 = 0.0;
        for k in 0..d {
            for j in (0..h).step_by(stride) {
                for i in (0..w).step_by(stride) {
                    let p = [(i as f64 + 0.5) / w as f64, (j as f64 + 0.5) / h as f64, k as f64 * spacing[2]];
                    let truth = true_distance(scene, &raised, p);
                    let stored = field.value(i, j, k) as f64 * scale;
                    assert!(stored <= truth + 1e-6, "({i},{j},{k}): stored {stored} > true {truth}");
                    let slack = truth - stored;
                    assert!(slack <= 3.0 * half_diagonal + quantum, "({i},{j},{k}): slack {slack}");
                    worst_slack = worst_slack.max(slack);
                }
            }
        }
        (worst_slack, half_diagonal)
    }

    #[test]
    fn stored_distances_are_conservative_and_tight() {
        // A 3x2 block of height 1 and one texel of height 0.4 on a 16x12 heightfield:
        // upsampled exactly to 16 x 21 voxels per texel, anisotropic in the world.
        let mut scene = builtin::box_scene(0.3).unwrap();
        scene.heightfield = Heightfield::from_fn(16, 12, |i, j| match (i, j) {
            (5..=7, 4..=5) => 1.0,
            (11, 8) => 0.4,
            _ => 0.0,
        })
        .unwrap();
        let field = field_of(&scene);
        assert_eq!(field.dims, [256, 252, DEPTH_SLICES], "16 x 21 voxels per texel");
        // Inside the block every voxel is 0, and the floor slice is 0.
        assert_eq!(field.value(6 * 16 + 8, 4 * 21 + 10, 10), 0.0);
        assert!((0..256).all(|i| field.value(i, 0, DEPTH_SLICES - 1) == 0.0));
        let (slack, half_diagonal) = check_against_exact(&scene, 3);
        eprintln!("upsampled: worst slack {slack:.4} (half diagonal {half_diagonal:.4})");

        // A 300x270 heightfield with a few columns of several heights: downsampled to
        // 256x256 with cells that straddle texels.
        scene.heightfield = Heightfield::from_fn(300, 270, |i, j| match (i, j) {
            (100..=104, 50..=52) => 1.0,
            (201, 133) => 0.7,
            (250..=251, 200) => 0.25,
            (17, 260) => 0.05,
            _ => 0.0,
        })
        .unwrap();
        assert_eq!(field_of(&scene).dims, [256, 256, DEPTH_SLICES]);
        let (slack, half_diagonal) = check_against_exact(&scene, 3);
        eprintln!("downsampled: worst slack {slack:.4} (half diagonal {half_diagonal:.4})");
    }

    #[test]
    fn large_heightfields_are_downsampled_conservatively() {
        // One raised texel of a 512-wide heightfield raises the 256-grid cell over it.
        let mut scene = builtin::box_scene(0.5).unwrap();
        scene.heightfield =
            Heightfield::from_fn(512, 300, |i, j| if (i, j) == (301, 151) { 1.0 } else { 0.0 }).unwrap();
        let field = field_of(&scene);
        assert_eq!(field.dims, [256, 256, DEPTH_SLICES]);
        // Column 301 of 512 is cell 150 of 256; row 151 of 300 overlaps rows 128 and 129.
        assert_eq!(field.value(150, 128, 0), 0.0);
        assert_eq!(field.value(150, 129, 0), 0.0);
        assert!(field.value(152, 129, 0) > 0.0);
        assert!(field.value(150, 131, 0) > 0.0);
    }

    #[test]
    fn the_box_field_holds_the_expected_distances() {
        let scene = builtin::box_scene(0.5).unwrap();
        let start = std::time::Instant::now();
        let field = field_of(&scene);
        eprintln!("256x256x{DEPTH_SLICES} field in {:?}", start.elapsed());
        assert_eq!(field.texels.len(), 256 * 256 * DEPTH_SLICES as usize);
        // On the box's top (depth 0) the distance is 0; at the ground's surface near a
        // corner of the quad it is the depth to the floor less the half diagonal.
        assert_eq!(field.value(128, 128, 0), 0.0);
        let v = field.value(2, 2, 0) * 0.5;
        assert!((v - (0.5 - 0.0098)).abs() < 0.004, "{v}");
    }
}
