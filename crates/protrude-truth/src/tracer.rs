//! The exact ray–heightfield intersection: the ground truth every method is judged by.
//!
//! ## The surface
//! Exactly the one [`protrude::scene`] documents: heightfield texel `(i, j)` covers the
//! uv cell `[i/w, (i+1)/w] x [j/h, (j+1)/h]` (`u` with `+x`, `v` with `-y`) and raises a
//! flat-topped column with vertical walls from `z = 0` to `z = value * height_scale`.
//! Outside the base quad there is nothing. A cell of value 0 is the flat ground, the
//! base polygon itself.
//!
//! The columns are **closed** sets: a ray that touches a column exactly (along a grid
//! line, through a cell corner, on a top edge) hits it. Where such a boundary is shared
//! by several columns, the tallest one counts. These are measure-zero cases; the rule
//! only makes the answer well defined.
//!
//! ## The algorithm
//! Everything is computed in `f64`. The ray is clipped against the volume's bounding box
//! ([`Scene::bounds`]: the quad, `z` from 0 to the tallest column), then the cells its
//! `xy` projection crosses are visited in order with a 2D DDA (Amanatides & Woo 1987).
//! Within one cell the ray's height is linear in `t`, so the first point at or below the
//! column's top is found in closed form: at the cell's entry point (a wall, when the ray
//! came through a cell boundary below the top) or where the ray descends to the top.
//! Crossing times are computed directly from the boundary's grid coordinate, never
//! accumulated, so a long ray keeps full precision.
//!
//! ## Special cases
//! - An eye below the base plane (`z < 0`) sees the base polygon's **underside** where a
//!   ray crosses `z = 0` inside the quad: class [`PixelClass::Ground`], whatever column
//!   stands on top (the GPU renderer draws the underside as plain texture). A ray that
//!   crosses `z = 0` outside the quad and then meets the outside wall of a column from
//!   below hits that wall.
//! - An eye inside a column hits it at `t = 0`, class [`PixelClass::Protrusion`], with
//!   the eye itself as the point.
//! - A heightfield of zeros is a flat bounding box; rays then hit the base polygon.

use glam::{DVec2, DVec3, DVec4, Vec4Swizzles};
use protrude::facade::{facade_at, facade_color};
use protrude::{Camera, Frame, ImageSize, PixelClass, Scene};
use rayon::prelude::*;

/// The first intersection of a ray with the heightfield volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance from the ray's origin along its (unit) direction.
    pub t: f64,
    /// The world-space point hit. On a top face its `z` is exactly the column's height;
    /// on a wall the coordinate across the wall is exactly the wall's position.
    pub point: DVec3,
    /// The texture coordinates of the point's `x, y` (see [`protrude::BaseQuad::uv`]).
    pub uv: DVec2,
    /// What was hit: [`PixelClass::Ground`], [`PixelClass::Protrusion`] (a column's
    /// top) or [`PixelClass::Wall`]; never [`PixelClass::Background`].
    pub class: PixelClass,
}

/// How the ray came to the start of the current cell's interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Entry {
    /// The ray starts here (the eye is inside the bounding box).
    Eye,
    /// Through the bounding box's top face.
    Top,
    /// Through the base plane, from below.
    Bottom,
    /// Through a cell boundary (or a side face of the bounding box) across `x`, `y` or
    /// both (a cell corner).
    Side {
        /// A boundary of constant grid `x` was crossed.
        x: bool,
        /// A boundary of constant grid `y` was crossed.
        y: bool,
    },
}

/// One ray's constants: world origin and unit direction, grid direction, `1 / dir.z`.
#[derive(Clone, Copy)]
struct Ray {
    origin: DVec3,
    dir: DVec3,
    gd: DVec2,
    inv_z: f64,
}

/// The smallest height step, in heightmap units, whose vertical face the truth calls
/// a [`PixelClass::Wall`]: [`protrude::MIN_WALL_STEP`], defined in the core so the
/// exact GPU method classes walls by the same rule.
pub use protrude::MIN_WALL_STEP;

/// The scene's heightfield as the tracer walks it, in grid coordinates:
/// `gx = (x - min.x) * w / size.x`, `gy = (max.y - y) * h / size.y`, so texel `(i, j)`
/// is the unit square `[i, i+1] x [j, j+1]`.
struct Grid<'a> {
    values: &'a [f32],
    w: i64,
    h: i64,
    scale: f64,
    top: f64,
    x0: f64,
    y1: f64,
    size: DVec2,
    /// Grid units per world unit on each axis.
    k: DVec2,
    /// The smallest step, in world height, whose vertical face is a wall.
    min_wall: f64,
}

impl<'a> Grid<'a> {
    fn new(scene: &'a Scene) -> Self {
        let hf = &scene.heightfield;
        let (w, h) = (hf.width() as i64, hf.height() as i64);
        let size = scene.base.size().as_dvec2();
        let scale = scene.height_scale() as f64;
        Grid {
            values: hf.values(),
            w,
            h,
            scale,
            top: hf.max_value() as f64 * scale,
            x0: scene.base.min.x as f64,
            y1: scene.base.max.y as f64,
            size,
            k: DVec2::new(w as f64, h as f64) / size,
            min_wall: MIN_WALL_STEP as f64 * scale,
        }
    }

    /// World height of cell `(i, j)`, or `-inf` outside the grid (no volume there).
    #[inline]
    fn height(&self, i: i64, j: i64) -> f64 {
        if i < 0 || j < 0 || i >= self.w || j >= self.h {
            return f64::NEG_INFINITY;
        }
        self.values[(j * self.w + i) as usize] as f64 * self.scale
    }

    /// The class of a column's top.
    #[inline]
    fn top_class(height: f64) -> PixelClass {
        if height > 0.0 {
            PixelClass::Protrusion
        } else {
            PixelClass::Ground
        }
    }

    fn uv(&self, p: DVec3) -> DVec2 {
        DVec2::new((p.x - self.x0) / self.size.x, (self.y1 - p.y) / self.size.y)
    }

    fn hit(&self, t: f64, point: DVec3, class: PixelClass) -> Hit {
        Hit { t, point, uv: self.uv(point), class }
    }

    /// The first hit of the ray `origin + t * dir`, `t >= 0`, `dir` of unit length.
    fn trace(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        let (w, h) = (self.w as f64, self.h as f64);
        // A component so small that its reciprocal overflows is taken as exactly 0, so no
        // crossing time below is ever NaN.
        let flush = |d: f64| if (1.0 / d).is_finite() { d } else { 0.0 };
        let dir = DVec3::new(flush(dir.x), flush(dir.y), flush(dir.z));
        let g0 = DVec2::new((origin.x - self.x0) * self.k.x, (self.y1 - origin.y) * self.k.y);
        let gd = DVec2::new(flush(dir.x * self.k.x), flush(-dir.y * self.k.y));
        let inv = |d: f64| if d == 0.0 { f64::INFINITY } else { 1.0 / d };
        let (inv_x, inv_y, inv_z) = (inv(gd.x), inv(gd.y), inv(dir.z));

        // Clip against the bounding box, remembering the face the ray enters through.
        // Ties between faces go to the base plane / top (tested first).
        let (mut t_in, mut t_out) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut entry = Entry::Eye;
        if dir.z == 0.0 {
            if !(0.0..=self.top).contains(&origin.z) {
                return None;
            }
        } else {
            let t_base = (0.0 - origin.z) * inv_z;
            let t_top = (self.top - origin.z) * inv_z;
            if dir.z < 0.0 {
                (t_in, t_out, entry) = (t_top, t_base, Entry::Top);
            } else {
                (t_in, t_out, entry) = (t_base, t_top, Entry::Bottom);
            }
        }
        for (axis_x, g, d, inv_d, n) in [(true, g0.x, gd.x, inv_x, w), (false, g0.y, gd.y, inv_y, h)] {
            if d == 0.0 {
                if !(0.0..=n).contains(&g) {
                    return None;
                }
                continue;
            }
            let (a, b) = ((0.0 - g) * inv_d, (n - g) * inv_d);
            let (near, far) = if d > 0.0 { (a, b) } else { (b, a) };
            if near > t_in {
                t_in = near;
                entry = Entry::Side { x: axis_x, y: !axis_x };
            }
            t_out = t_out.min(far);
        }
        if t_in < 0.0 {
            t_in = 0.0;
            entry = Entry::Eye;
        }
        if t_in > t_out {
            return None;
        }

        // The starting cell. A point exactly on a boundary belongs to the cell the ray
        // moves into; a ray running exactly along a grid line touches the cells on both
        // sides of it all the way, so both count (the taller wins).
        let start = g0 + gd * t_in;
        let first_cell = |p: f64, d: f64, n: i64| -> i64 {
            let f = p.floor();
            let i = if d < 0.0 && f == p { f as i64 - 1 } else { f as i64 };
            i.clamp(0, n - 1)
        };
        let (mut ix, mut iy) = (first_cell(start.x, gd.x, self.w), first_cell(start.y, gd.y, self.h));
        let on_line = |g: f64, d: f64, n: f64| d == 0.0 && g > 0.0 && g < n && g.fract() == 0.0;
        let (line_x, line_y) = (on_line(g0.x, gd.x, w), on_line(g0.y, gd.y, h));
        let cell_height = |ix: i64, iy: i64| -> f64 {
            let mut hc = self.height(ix, iy);
            if line_x {
                hc = hc.max(self.height(ix - 1, iy));
            }
            if line_y {
                hc = hc.max(self.height(ix, iy - 1));
            }
            if line_x && line_y {
                hc = hc.max(self.height(ix - 1, iy - 1));
            }
            hc
        };

        // The DDA. `t_next_*` is when the ray crosses the next boundary on that axis.
        let (step_x, step_y) = (if gd.x > 0.0 { 1 } else { -1 }, if gd.y > 0.0 { 1 } else { -1 });
        let next_x =
            |ix: i64| if gd.x == 0.0 { f64::INFINITY } else { ((ix + (step_x > 0) as i64) as f64 - g0.x) * inv_x };
        let next_y =
            |iy: i64| if gd.y == 0.0 { f64::INFINITY } else { ((iy + (step_y > 0) as i64) as f64 - g0.y) * inv_y };
        let (mut t_next_x, mut t_next_y) = (next_x(ix), next_y(iy));
        let mut ta = t_in;
        // The height of the cell the ray comes from: outside the quad, nothing.
        let mut prev_h = 0.0;
        loop {
            let tb = t_next_x.min(t_next_y).min(t_out);
            let hc = cell_height(ix, iy);
            if let Some(mut hit) = self.in_cell(Ray { origin, dir, gd, inv_z }, ta, tb, hc, entry, ix, iy) {
                if hit.class == PixelClass::Wall && hc - prev_h < self.min_wall {
                    // A step too small to be a wall (roof roughness, a parapet's lip) is
                    // part of the top it belongs to.
                    hit.class = Self::top_class(hc);
                }
                return Some(hit);
            }
            prev_h = hc;
            if tb >= t_out {
                return None;
            }
            if t_next_x < t_next_y {
                ix += step_x;
                ta = t_next_x;
                entry = Entry::Side { x: true, y: false };
                t_next_x = next_x(ix);
            } else if t_next_y < t_next_x {
                iy += step_y;
                ta = t_next_y;
                entry = Entry::Side { x: false, y: true };
                t_next_y = next_y(iy);
            } else {
                // Exactly through a cell corner: the two cells beside the diagonal are
                // touched at the corner only; then the ray enters the diagonal cell.
                ta = t_next_x;
                let beside = cell_height(ix + step_x, iy).max(cell_height(ix, iy + step_y));
                let z = origin.z + ta * dir.z;
                ix += step_x;
                iy += step_y;
                entry = Entry::Side { x: true, y: true };
                if z <= beside {
                    let is_wall = z < beside && beside - prev_h >= self.min_wall;
                    let class = if is_wall { PixelClass::Wall } else { Self::top_class(beside) };
                    let point = self.snap_side(origin + dir * ta, ix, iy, gd, entry);
                    return Some(self.hit(ta, point, class));
                }
                t_next_x = next_x(ix);
                t_next_y = next_y(iy);
            }
            if ix < 0 || iy < 0 || ix >= self.w || iy >= self.h {
                return None;
            }
        }
    }

    /// The first hit inside cell `(ix, iy)` of height `hc`, for the ray interval `[ta, tb]`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn in_cell(&self, ray: Ray, ta: f64, tb: f64, hc: f64, entry: Entry, ix: i64, iy: i64) -> Option<Hit> {
        let Ray { origin, dir, gd, inv_z } = ray;
        if entry == Entry::Bottom {
            // From below, the base polygon's underside is hit wherever the ray meets it.
            let mut point = origin + dir * ta;
            point.z = 0.0;
            return Some(self.hit(ta, point, PixelClass::Ground));
        }
        let za = origin.z + ta * dir.z;
        if za <= hc {
            return Some(match entry {
                Entry::Eye => self.hit(ta, origin, Self::top_class(hc)),
                Entry::Side { .. } if za < hc => {
                    let point = self.snap_side(origin + dir * ta, ix, iy, gd, entry);
                    self.hit(ta, point, PixelClass::Wall)
                }
                _ => {
                    let mut point = origin + dir * ta;
                    point.z = hc;
                    self.hit(ta, point, Self::top_class(hc))
                }
            });
        }
        if dir.z < 0.0 {
            let th = ((hc - origin.z) * inv_z).max(ta);
            if th <= tb {
                let mut point = origin + dir * th;
                point.z = hc;
                return Some(self.hit(th, point, Self::top_class(hc)));
            }
        }
        None
    }

    /// Puts a point the ray reached by crossing into cell `(ix, iy)` exactly on the
    /// boundary (or corner) it crossed.
    fn snap_side(&self, mut point: DVec3, ix: i64, iy: i64, gd: DVec2, entry: Entry) -> DVec3 {
        if let Entry::Side { x, y } = entry {
            if x {
                let bx = if gd.x > 0.0 { ix } else { ix + 1 };
                point.x = self.x0 + bx as f64 / self.k.x;
            }
            if y {
                let by = if gd.y > 0.0 { iy } else { iy + 1 };
                point.y = self.y1 - by as f64 / self.k.y;
            }
        }
        point
    }
}

/// The first intersection of a ray with the scene's heightfield volume.
///
/// `dir` need not be of unit length (it is normalised; `t` is always a distance). Returns
/// `None` when the ray misses the volume, or when `origin` or `dir` is not finite or
/// `dir` is zero.
pub fn trace_ray(scene: &Scene, origin: DVec3, dir: DVec3) -> Option<Hit> {
    let len = dir.length();
    if !(origin.is_finite() && dir.is_finite() && len > 0.0) {
        return None;
    }
    let dir = if len == 1.0 { dir } else { dir / len };
    Grid::new(scene).trace(origin, dir)
}

/// The primary rays of an image: one through each pixel centre.
///
/// Computed in `f64` from [`Camera::view_proj`] (the `f32` matrix the GPU rasteriser
/// uses, inverted in `f64`), so a pixel maps to the same ray as on the GPU and in
/// [`Camera::ray`], only more precisely.
#[derive(Clone, Copy, Debug)]
pub struct PixelRays {
    inv_view_proj: glam::DMat4,
    eye: DVec3,
    size: ImageSize,
}

impl PixelRays {
    /// The rays of `camera` for an image of `size`.
    pub fn new(camera: &Camera, size: ImageSize) -> Self {
        PixelRays { inv_view_proj: camera.view_proj(size).as_dmat4().inverse(), eye: camera.eye.as_dvec3(), size }
    }

    /// The eye and the unit direction through the centre `(x + 0.5, y + 0.5)` of pixel
    /// `(x, y)`, counted from the top-left corner.
    pub fn ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        self.ray_through(x as f64 + 0.5, y as f64 + 0.5)
    }

    /// The ray through the centre of sub-pixel `(sx, sy)` of pixel `(x, y)` split into
    /// `n x n` equal strata: the point `(x + (sx + 0.5) / n, y + (sy + 0.5) / n)`. With
    /// `n = 1` it is [`PixelRays::ray`]; an odd `n`'s middle stratum is the centre too.
    pub fn sub_ray(&self, x: u32, y: u32, sx: u32, sy: u32, n: u32) -> (DVec3, DVec3) {
        let n = f64::from(n.max(1));
        self.ray_through(x as f64 + (f64::from(sx) + 0.5) / n, y as f64 + (f64::from(sy) + 0.5) / n)
    }

    /// The ray through the image point `(px, py)`, in pixels from the top-left corner.
    fn ray_through(&self, px: f64, py: f64) -> (DVec3, DVec3) {
        let ndc_x = px / self.size.width as f64 * 2.0 - 1.0;
        let ndc_y = 1.0 - py / self.size.height as f64 * 2.0;
        // The point at infinity of the pixel's line: normalised device depth 0 in the
        // reverse, infinite projection (see `Camera::ray`).
        let at_infinity = self.inv_view_proj * DVec4::new(ndc_x, ndc_y, 0.0, 1.0);
        (self.eye, at_infinity.xyz().normalize())
    }
}

/// Renders the exact image: one primary ray per pixel centre (see [`PixelRays`]),
/// intersected with [`trace_ray`]'s algorithm, rows in parallel.
///
/// Each pixel that hits gets the texture's bilinear sample at the hit's uv, rounded to
/// 8 bits, alpha 255, **unlit** (see [`TraceOptions::light`] for lit frames); its class;
/// and `[x, y, z, distance from the eye]`. Pixels that miss keep
/// [`Frame::background`]'s values. `gpu_ms` is `None`.
///
/// The camera's near plane is not applied: every ray runs from the eye to
/// infinity (a rasteriser would clip geometry nearer than `near` or beyond `far`).
pub fn trace(scene: &Scene, camera: &Camera, size: ImageSize) -> Frame {
    trace_with(scene, camera, size, &TraceOptions::default())
}

/// How [`trace_with`] colours what it hits.
#[derive(Clone, Debug, Default)]
pub struct TraceOptions {
    /// Paint walls with this facade atlas and default panel size (world units, along
    /// and up; where the scene's facade map has no entry)
    /// instead of the colour texture, exactly as `protruded-steep` does (§4.2), so its
    /// colour can be compared with the truth's. `None`: walls show the colour texture.
    pub facades: Option<(protrude::ColorTexture, glam::Vec2)>,
    /// Lit or unlit ([`protrude::light`]). Lit: each hit is shaded from its face
    /// normal, with a shadow ray toward the sun through the same exact tracer where
    /// shadows are on, the frame's `shadow` says which pixels are out of the sun, and
    /// the pixels that miss show the sky.
    pub light: protrude::Lighting,
    /// Rays per pixel along each axis: the colour of a pixel is the mean of `samples x
    /// samples` rays through the centres of equal sub-pixel strata
    /// ([`PixelRays::sub_ray`]), a box-filtered, supersampled image against which
    /// filtered texture lookups are measured. 0 and 1 both mean one ray through the
    /// pixel's centre (the frame of [`trace`], bit for bit). The class, hit point and
    /// shadow of a pixel are always those of its centre ray, so the geometry metrics
    /// do not depend on this.
    ///
    /// The colours are averaged as stored, in 8-bit sRGB-encoded values (before
    /// rounding), not in linear light: the colour texture is uploaded as `Rgba8Unorm`,
    /// so the GPU's bilinear filter and its mip chain ([`protrude`]'s textures, box
    /// filtered the same way) blend encoded values too, and the reference must blend
    /// in the space the renderer does for its FLIP to measure aliasing, not a colour
    /// space difference.
    pub samples: u32,
}

/// [`trace`] with options.
pub fn trace_with(scene: &Scene, camera: &Camera, size: ImageSize, options: &TraceOptions) -> Frame {
    let grid = Grid::new(scene);
    let models = crate::models::ModelSet::new(scene.models());
    let rays = PixelRays::new(camera, size);
    let light = options.light;
    let mut frame = Frame::background(size);
    if light.lit {
        frame.shadow = vec![false; size.pixels()];
    }
    let w = size.width as usize;
    // An empty shadow buffer (unlit) is chunked as one empty chunk per row.
    let shadow_chunk = if light.lit { w } else { 1 };
    let mut no_shadow = vec![false; size.height as usize];
    let shadow_rows = if light.lit { &mut frame.shadow } else { &mut no_shadow };
    let n = options.samples.max(1);
    frame
        .color
        .par_chunks_mut(w)
        .zip(frame.class.par_chunks_mut(w))
        .zip(frame.hit.par_chunks_mut(w))
        .zip(shadow_rows.par_chunks_mut(shadow_chunk))
        .enumerate()
        .for_each(|(y, (((color, class), hit), shadow))| {
            for x in 0..w {
                let (origin, dir) = rays.ray(x as u32, y as u32);
                let centre = shade_ray(scene, &grid, &models, options, origin, dir);
                if let Some(s) = centre.shadow {
                    shadow[x] = s;
                }
                if let Some((c, h)) = centre.surface {
                    class[x] = c;
                    hit[x] = h;
                }
                let to_u8 = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
                color[x] = match centre.color {
                    RayColor::Bytes(b) if n == 1 => b,
                    RayColor::Unit(c) if n == 1 => [to_u8(c.x), to_u8(c.y), to_u8(c.z), 255],
                    _ => {
                        let mut sum = glam::Vec4::ZERO;
                        for sy in 0..n {
                            for sx in 0..n {
                                let (origin, dir) = rays.sub_ray(x as u32, y as u32, sx, sy, n);
                                sum += shade_ray(scene, &grid, &models, options, origin, dir).color.to_vec4();
                            }
                        }
                        let mean = sum / (n * n) as f32;
                        [to_u8(mean.x), to_u8(mean.y), to_u8(mean.z), to_u8(mean.w)]
                    }
                };
            }
        });
    frame
}

/// The colour one ray found: already 8-bit (a model's colour, the sky, the background)
/// or a surface's colour in `0..=1` (rounded to 8 bits for a one-ray pixel).
#[derive(Clone, Copy)]
enum RayColor {
    Bytes([u8; 4]),
    /// Channels in `0..=1` of the 8-bit image, before rounding (not linear light).
    Unit(glam::Vec3),
}

impl RayColor {
    /// The colour in `0..=1`, alpha included (for averaging sub-pixel rays).
    fn to_vec4(self) -> glam::Vec4 {
        match self {
            RayColor::Bytes(b) => glam::Vec4::new(b[0] as f32, b[1] as f32, b[2] as f32, b[3] as f32) / 255.0,
            RayColor::Unit(c) => c.extend(1.0),
        }
    }
}

/// What one ray shows: its colour, and where it meets something its class and hit
/// (`[x, y, z, distance]`), and in a lit frame whether the point is out of the sun.
struct RaySample {
    color: RayColor,
    surface: Option<(PixelClass, [f32; 4])>,
    shadow: Option<bool>,
}

/// Traces one ray through the volume and the models and colours what it meets, the
/// way [`trace_with`] colours a pixel.
fn shade_ray(
    scene: &Scene,
    grid: &Grid,
    models: &crate::models::ModelSet,
    options: &TraceOptions,
    origin: DVec3,
    dir: DVec3,
) -> RaySample {
    let light = options.light;
    let sun = light.sun.direction();
    let volume = grid.trace(origin, dir);
    // A model triangle nearer than the volume's point hides it.
    let t_max = volume.as_ref().map_or(f64::INFINITY, |h| h.t);
    if let Some(m) = models.intersect(origin, dir, t_max) {
        let hit = [m.point.x as f32, m.point.y as f32, m.point.z as f32, m.t as f32];
        let (mut color, mut shadow) = (m.color, None);
        if light.lit {
            // Shaded like the volume; the buildings shadow a model, models cast no
            // shadows (as on the GPU: see shaders/models.wgsl).
            let normal = m.normal.as_vec3();
            let in_sun = protrude::light::faces_sun(normal, sun)
                && !(light.shadows && grid.shadowed_from(m.point, sun.as_dvec3()));
            shadow = Some(!in_sun);
            let albedo = glam::Vec3::from_array([m.color[0], m.color[1], m.color[2]].map(|c| c as f32 / 255.0));
            color = protrude::light::to_rgba8(protrude::light::shade(albedo, normal, in_sun, sun));
        }
        return RaySample { color: RayColor::Bytes(color), surface: Some((PixelClass::Mesh, hit)), shadow };
    }
    let Some(h) = volume else {
        let color = if light.lit {
            protrude::light::to_rgba8(protrude::light::sky(dir.as_vec3(), sun))
        } else {
            Frame::BACKGROUND
        };
        return RaySample { color: RayColor::Bytes(color), surface: None, shadow: None };
    };
    // A wall hit lies exactly on a texel boundary; a boundary across x means
    // the wall runs along y.
    let gx = (h.uv.x * scene.heightfield.width() as f64).fract();
    let across_x = !(1e-6..=1.0 - 1e-6).contains(&gx);
    let c = match (&options.facades, h.class) {
        (Some((atlas, panel)), PixelClass::Wall) => {
            // The wall belongs to the column the ray moves into.
            let inside = h.uv + DVec2::new(dir.x, -dir.y).normalize_or_zero() * 1e-7;
            let (style, panel) = facade_at(scene.facade_map.as_ref(), inside.as_vec2(), *panel);
            facade_color(atlas, h.point.as_vec3(), !across_x, style, panel)
        }
        _ => scene.texture.sample_bilinear(h.uv.as_vec2()),
    };
    let mut c = c.truncate();
    let mut shadow = None;
    if light.lit {
        let normal = grid.normal(&h, dir, across_x);
        let in_sun = protrude::light::faces_sun(normal.as_vec3(), sun)
            && !(light.shadows && grid.shadowed(&h, dir, normal, sun.as_dvec3()));
        shadow = Some(!in_sun);
        c = protrude::light::shade(c, normal.as_vec3(), in_sun, sun);
    }
    let hit = [h.point.x as f32, h.point.y as f32, h.point.z as f32, h.t as f32];
    RaySample { color: RayColor::Unit(c), surface: Some((h.class, hit)), shadow }
}

impl Grid<'_> {
    /// The unit world face normal at a hit of the ray along `dir`: a wall's faces back
    /// along the axis it was crossed in (`across_x`: a boundary of constant x), the
    /// base polygon's underside (seen from below) down, every top up.
    fn normal(&self, h: &Hit, dir: DVec3, across_x: bool) -> DVec3 {
        match h.class {
            PixelClass::Wall if across_x => DVec3::new(-dir.x.signum(), 0.0, 0.0),
            PixelClass::Wall => DVec3::new(0.0, -dir.y.signum(), 0.0),
            _ if h.point.z == 0.0 && dir.z > 0.0 => DVec3::NEG_Z,
            _ => DVec3::Z,
        }
    }

    /// Whether the shadow ray of hit `h` of the ray along `dir` (face normal `normal`)
    /// toward the unit sun direction `sun` meets a column. It starts a small offset off
    /// the surface, as the GPU's does ([`protrude::light::SHADOW_OFFSET_TEXELS`] across,
    /// [`protrude::light::SHADOW_OFFSET_HEIGHT`] up): out of a wall and up; from a top,
    /// up, inside the column hit (the texel the ray moves into), from the column's top
    /// where the point is on the side of a step too low to be a wall (roof roughness
    /// counts as the roof). One that leaves the volume reaches the sun.
    fn shadowed(&self, h: &Hit, dir: DVec3, normal: DVec3, sun: DVec3) -> bool {
        let across = protrude::light::SHADOW_OFFSET_TEXELS as f64 / self.k;
        let up = protrude::light::SHADOW_OFFSET_HEIGHT as f64 * self.scale;
        let mut start = h.point + DVec3::new(normal.x * across.x, normal.y * across.y, up);
        if h.class != PixelClass::Wall && normal.z > 0.0 {
            // The texel the point belongs to, in grid coordinates, and its column.
            let g = DVec2::new((h.point.x - self.x0) * self.k.x, (self.y1 - h.point.y) * self.k.y);
            let inside = g + DVec2::new(dir.x * self.k.x, -dir.y * self.k.y).normalize_or_zero() * 1e-7;
            let (i, j) = (inside.x.floor() as i64, inside.y.floor() as i64);
            let hc = self.height(i, j);
            if hc.is_finite() {
                let off = protrude::light::SHADOW_OFFSET_TEXELS as f64;
                let gx = g.x.clamp(i as f64 + off, (i + 1) as f64 - off);
                let gy = g.y.clamp(j as f64 + off, (j + 1) as f64 - off);
                start = DVec3::new(self.x0 + gx / self.k.x, self.y1 - gy / self.k.y, h.point.z.max(hc) + up);
            }
        }
        self.trace(start, sun).is_some()
    }

    /// Whether the ray from `point` (anywhere: on a model, beyond the base polygon)
    /// toward the unit sun direction `sun` meets a column, starting
    /// [`protrude::light::SHADOW_OFFSET_HEIGHT`] up, as the GPU's model shadows do.
    fn shadowed_from(&self, point: DVec3, sun: DVec3) -> bool {
        let up = protrude::light::SHADOW_OFFSET_HEIGHT as f64 * self.scale;
        self.trace(point + DVec3::new(0.0, 0.0, up), sun).is_some()
    }
}
