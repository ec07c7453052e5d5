//! The exact image: the primary rays of a camera ([`PixelRays`]), and [`trace_with`]
//! colouring what each meets (the colour texture or the facades, the models, the
//! light), rows in parallel.

use super::surface::{Heights, Surface};
use super::Grid;
use glam::{DVec2, DVec3, DVec4, Vec4Swizzles};
use protrude::facade::{facade_at_texels, facade_color, NO_FACADE};
use protrude::scene::sample_bilinear_texels;
use protrude::{Camera, Frame, ImageSize, PixelClass, Scene};
use rayon::prelude::*;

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
/// intersected with [`trace_ray`](super::trace_ray)'s algorithm, rows in parallel.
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
    trace_surface(scene, camera, size, options)
}

/// [`trace_with`] of any [`Surface`]: a scene, or a tileset's level 0 read a tile at a
/// time ([`super::TilesetSurface`]), the same image of the same data.
pub fn trace_surface<S: Surface>(scene: &S, camera: &Camera, size: ImageSize, options: &TraceOptions) -> Frame {
    let grid = Grid::over(scene, scene.base(), scene.height_scale());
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
fn shade_ray<S: Surface>(
    scene: &S,
    grid: &Grid<'_, S>,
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
    let gx = (h.uv.x * Heights::width(scene) as f64).fract();
    let across_x = !(1e-6..=1.0 - 1e-6).contains(&gx);
    let c = match (&options.facades, h.class) {
        (Some((atlas, panel)), PixelClass::Wall) => {
            // The wall belongs to the column the ray moves into.
            let inside = h.uv + DVec2::new(dir.x, -dir.y).normalize_or_zero() * 1e-7;
            let size = (Heights::width(scene), Heights::height(scene));
            let texel = |i, j| scene.facade_texel(i, j).unwrap_or(NO_FACADE);
            let (style, panel) = facade_at_texels(size, inside.as_vec2(), *panel, texel);
            facade_color(atlas, h.point.as_vec3(), !across_x, style, panel)
        }
        _ => sample_bilinear_texels(scene.colour_size(), h.uv.as_vec2(), |i, j| scene.colour_texel(i, j)),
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
