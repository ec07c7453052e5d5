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
//!
//! ## The parts
//! This module walks one ray ([`trace_ray`], or [`trace_ray_over`] any [`Heights`]);
//! [`image`] makes the exact image of a camera ([`trace`], [`trace_with`],
//! [`trace_surface`], [`PixelRays`]); `light` finds a hit's normal and its shadow ray; and
//! `surface` is what the image reads ([`Surface`]: a scene, or a tileset's level 0 a tile
//! at a time, [`TilesetSurface`]).

pub mod image;
mod light;
mod surface;

pub use image::{trace, trace_surface, trace_with, PixelRays, TraceOptions};
pub use surface::{Heights, Surface, TilesetSurface};

use glam::{DVec2, DVec3};
use protrude::{BaseQuad, Heightfield, PixelClass, Scene};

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

/// The scene's heightfield (or any [`Heights`]) as the tracer walks it, in grid
/// coordinates: `gx = (x - min.x) * w / size.x`, `gy = (max.y - y) * h / size.y`, so
/// texel `(i, j)` is the unit square `[i, i+1] x [j, j+1]`.
struct Grid<'a, H: Heights + ?Sized = Heightfield> {
    heights: &'a H,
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
        Grid::over(&scene.heightfield, scene.base, scene.height_scale())
    }
}

impl<'a, H: Heights + ?Sized> Grid<'a, H> {
    /// `heights` over the base quad `base`, a value of 1 standing `height_scale` high.
    fn over(heights: &'a H, base: BaseQuad, height_scale: f32) -> Self {
        let (w, h) = (heights.width() as i64, heights.height() as i64);
        let size = base.size().as_dvec2();
        let scale = height_scale as f64;
        Grid {
            heights,
            w,
            h,
            scale,
            top: heights.max_value() as f64 * scale,
            x0: base.min.x as f64,
            y1: base.max.y as f64,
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
        self.heights.value(i as u32, j as u32) as f64 * self.scale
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

/// [`trace_ray`] through any [`Heights`] (a tileset's level 0 read on demand:
/// [`TilesetSurface`]) over the base quad `base`, a value of 1 standing `height_scale`
/// high: the same walk, so the same hits as the scene holding those heights.
pub fn trace_ray_over<H: Heights + ?Sized>(
    heights: &H,
    base: BaseQuad,
    height_scale: f32,
    origin: DVec3,
    dir: DVec3,
) -> Option<Hit> {
    let len = dir.length();
    if !(origin.is_finite() && dir.is_finite() && len > 0.0) {
        return None;
    }
    let dir = if len == 1.0 { dir } else { dir / len };
    Grid::over(heights, base, height_scale).trace(origin, dir)
}
