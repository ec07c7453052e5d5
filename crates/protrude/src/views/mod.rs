//! The views of a scene, defined once for the CLI, the viewer, the figures, the
//! benchmarks and the tests:
//!
//! - [`default_view`]: where `render`, `compare` and `view` look from when no camera
//!   is given, and [`close_view`], half as far over a quarter of the scene;
//! - [`OrbitView`]: a named orbit about the scene's centre, and [`STANDARD_VIEWS`], the
//!   five views of the measured Table 2;
//! - [`street_view`] and [`courtyard_view`]: an eye at street level, in the longest
//!   street near the centre or in an enclosed courtyard, found in the heightmap.
//!
//! - [`NAMES`] and [`by_name`]: the one table of the names `--view` accepts, for the
//!   CLI, the web page's export, the figures, the benchmarks and the tests, and
//!   [`measured`], the standard views with the street and the courtyard.
//!
//! Every function here returns a camera for any valid scene, deterministically, with
//! near plane fitted to the scene's bounds.

mod search;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::scene::Scene;
use glam::{Vec2, Vec3};

/// The vertical field of view of the orbit views, degrees.
pub const ORBIT_FOV_DEG: f32 = 40.0;
/// The vertical field of view of the street-level views, degrees: wide, as a person's.
pub const STREET_FOV_DEG: f32 = 60.0;
/// The street-level eye's height as a fraction of the height scale (see
/// [`street_eye_height`]).
pub const STREET_EYE_FRACTION: f32 = 0.03;
/// How far above the horizontal the courtyard view looks, degrees.
pub const COURTYARD_PITCH_DEG: f32 = 12.0;

/// The view a scene opens with: from the south-south-east, about 50 degrees above the
/// base plane, looking a quarter of the way up the volume at its centre. High enough
/// that the box scene does not overflow the base polygon's border (paper §3.2), which
/// `protruded` alone cannot draw.
pub fn default_view(scene: &Scene) -> Camera {
    let (min, max) = scene.bounds();
    let centre = (min + max) * 0.5;
    let extent = (max - min).truncate().length();
    let target = Vec3::new(centre.x, centre.y, 0.25 * (max.z - min.z));
    let eye = target + extent * Vec3::new(0.42, -0.7, 0.95);
    fitted(scene, Camera { eye, target, up: Vec3::Z, fov_y_deg: ORBIT_FOV_DEG, near: 0.01 })
}

/// The default view's direction, half as far, aimed at the centre of the scene's
/// north-east quarter: about a quarter of the scene fills the image. What culling and
/// the search bounds are measured on (the view sees a part of the scene, closer).
pub fn close_view(scene: &Scene) -> Camera {
    let whole = default_view(scene);
    let (min, max) = scene.bounds();
    let quarter = Vec3::new(0.25 * min.x + 0.75 * max.x, 0.25 * min.y + 0.75 * max.y, whole.target.z);
    let eye = quarter + 0.5 * (whole.eye - whole.target);
    fitted(scene, Camera { eye, target: quarter, ..whole })
}

/// The default view slid sideways toward the scene's north-east corner, at the same
/// distance and in the same direction, until a quarter of the base polygon is in view (at
/// a 4:3 aspect): a quarter of the scene at the scale the whole is seen at. What "a view
/// that sees a quarter of the scene" costs against the whole view is measured on
/// (`protrude bench --views default,corner`).
pub fn corner_view(scene: &Scene) -> Camera {
    let whole = default_view(scene);
    let (_, max) = scene.bounds();
    let towards = Vec3::new(max.x - whole.target.x, max.y - whole.target.y, 0.0);
    let slid =
        |s: f32| fitted(scene, Camera { eye: whole.eye + s * towards, target: whole.target + s * towards, ..whole });
    // The fraction in view falls as the view slides off the scene: bisect for a quarter.
    let (mut lo, mut hi) = (0.0_f32, 4.0_f32);
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if ground_fraction_in_view(scene, &slid(mid), 4.0 / 3.0) > 0.25 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    slid(0.5 * (lo + hi))
}

/// The fraction of the base polygon, sampled at height 0 on a 64 x 64 grid, that projects
/// inside the image of `camera` at the aspect ratio `aspect` (width over height).
pub fn ground_fraction_in_view(scene: &Scene, camera: &Camera, aspect: f32) -> f64 {
    let view_proj = camera.proj(aspect) * camera.view();
    let (min, max) = scene.bounds();
    const N: usize = 64;
    let mut inside = 0;
    for j in 0..N {
        for i in 0..N {
            let t = (Vec2::new(i as f32, j as f32) + 0.5) / N as f32;
            let p = min.truncate() + t * (max - min).truncate();
            let clip = view_proj * p.extend(0.0).extend(1.0);
            let ndc = clip.truncate() / clip.w;
            inside += usize::from(clip.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0);
        }
    }
    inside as f64 / (N * N) as f64
}

/// A named camera on a sphere about the scene's centre, looking at a point a fifth of
/// the way up the volume there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitView {
    /// Its name in reports.
    pub name: &'static str,
    /// Distance from the target, in multiples of the base quad's half diagonal.
    pub distance: f32,
    /// Azimuth from +x toward +y, degrees.
    pub azimuth: f32,
    /// Elevation above the base plane, degrees.
    pub elevation: f32,
}

impl OrbitView {
    /// The camera of this view for a scene (field of view [`ORBIT_FOV_DEG`]); fails for
    /// a view that cannot form an image (a zero distance, an elevation of ±90°).
    pub fn camera(&self, scene: &Scene) -> Result<Camera> {
        let cam = self.camera_unchecked(scene);
        cam.validate()?;
        Ok(cam)
    }

    fn camera_unchecked(&self, scene: &Scene) -> Camera {
        let (min, max) = scene.bounds();
        let centre = (min + max) * 0.5;
        let target = Vec3::new(centre.x, centre.y, 0.2 * (max.z - min.z));
        let radius = (max - min).truncate().length() * 0.5;
        let cam = Camera::orbit_unchecked(target, self.distance * radius, self.azimuth, self.elevation, ORBIT_FOV_DEG);
        fitted(scene, cam)
    }
}

/// Table 2's views: head-on (from high above one side), oblique, grazing, across the
/// border (low, so protrusions near the far border overflow it), and along a diagonal.
pub const STANDARD_VIEWS: [OrbitView; 5] = [
    OrbitView { name: "head-on", distance: 2.4, azimuth: -90.0, elevation: 65.0 },
    OrbitView { name: "oblique", distance: 2.4, azimuth: -60.0, elevation: 45.0 },
    OrbitView { name: "grazing", distance: 2.6, azimuth: -75.0, elevation: 12.0 },
    OrbitView { name: "across-border", distance: 2.0, azimuth: -100.0, elevation: 26.0 },
    OrbitView { name: "diagonal", distance: 2.4, azimuth: -45.0, elevation: 30.0 },
];

/// A far, low, oblique view (`--view far`): the whole scene from twice the standard
/// views' distance, 20 degrees above the base plane, so roofs and facades toward the
/// back cover many texels a pixel. What the filtered texture lookups are measured on
/// (issue 11: `compare --filter nearest|mip --truth-samples 4`).
pub const FAR_OBLIQUE: OrbitView = OrbitView { name: "far", distance: 4.8, azimuth: -60.0, elevation: 20.0 };

/// What [`street_view`] and [`courtyard_view`] fall back to where the scene has no
/// street or courtyard: low and oblique, inside the scene's half diagonal.
pub const LOW_OBLIQUE: OrbitView = OrbitView { name: "low-oblique", distance: 0.9, azimuth: -60.0, elevation: 15.0 };

/// The height of a street-level eye above the ground: [`STREET_EYE_FRACTION`] (3 %) of
/// the height scale. That is 4.5 m, a storey and a half, in the generated city
/// (height scale 150 m, in metres) and 2.1 m in an imported OpenStreetMap scene whose
/// tallest building is 70 m (the importer's height scale is its tallest building); in
/// scenes of other units it stays in proportion to the heights.
pub fn street_eye_height(scene: &Scene) -> f32 {
    STREET_EYE_FRACTION * scene.height_scale()
}

/// An eye in a street, [`street_eye_height`] above the ground, looking along it.
///
/// A street is a straight stretch of zero-height texels along x or y with buildings on
/// both sides within a forty-eighth of the heightmap's larger side (at least 4 and at
/// most 64 texels), broken by a building or by more than twice that of ground without
/// buildings on both sides (a square, a park; a crossing street is shorter). The stretch
/// with the most such flanked texels is taken, weighted by how near its line is to the
/// centre (1 on the centre line, falling linearly to 0 at the border). The eye stands at
/// its flanked texel nearest the centre, moved across to the middle of the street there,
/// and looks horizontally toward the stretch's farther end. Where no stretch of at
/// least eight flanked texels exists, the view is [`LOW_OBLIQUE`].
pub fn street_view(scene: &Scene) -> Camera {
    let grid = search::Grid::new(&scene.heightfield);
    let Some(street) = grid.street() else { return LOW_OBLIQUE.camera_unchecked(scene) };
    let eye = ground_point(scene, street.at).extend(street_eye_height(scene));
    let ahead = world_dir(scene, street.dir) * street.ahead.max(1.0);
    let cam = Camera { eye, target: eye + ahead.extend(0.0), up: Vec3::Z, fov_y_deg: STREET_FOV_DEG, near: 0.01 };
    fitted(scene, cam)
}

/// An eye in a courtyard, [`street_eye_height`] above the ground, looking at a wall,
/// [`COURTYARD_PITCH_DEG`] upward.
///
/// A courtyard is ground enclosed by buildings: preferably a region of zero-height
/// texels that buildings close off from the rest of the ground (the heightmap's edge
/// included); else a mostly enclosed place, a zero-height texel at least six of whose
/// eight compass rays (along the axes and the diagonals) meet a building within a
/// thirty-second of the heightmap's larger side (at least 8 and at most 128 texels).
/// Of the candidates, the one farthest from the nearest wall its rays meet is taken
/// (the middle of the largest courtyard), then the one nearest the centre. The eye
/// looks along the axis whose ray runs farthest before meeting its wall, so that wall
/// is seen whole. Where there is no such place, the view is [`LOW_OBLIQUE`].
pub fn courtyard_view(scene: &Scene) -> Camera {
    let grid = search::Grid::new(&scene.heightfield);
    let Some(yard) = grid.courtyard(world_step(scene)) else { return LOW_OBLIQUE.camera_unchecked(scene) };
    let eye = ground_point(scene, yard.at).extend(street_eye_height(scene));
    let d = world_dir(scene, yard.dir) * yard.wall;
    let rise = d.length() * COURTYARD_PITCH_DEG.to_radians().tan();
    let cam = Camera { eye, target: eye + d.extend(rise), up: Vec3::Z, fov_y_deg: STREET_FOV_DEG, near: 0.01 };
    fitted(scene, cam)
}

/// The camera with its near plane fitted to the scene's bounds.
fn fitted(scene: &Scene, mut cam: Camera) -> Camera {
    let (min, max) = scene.bounds();
    cam.fit_near_plane(min, max);
    cam
}

/// The world x, y of a point given in heightmap grid units (texel `(i, j)` is the unit
/// square `[i, i+1] x [j, j+1]`).
fn ground_point(scene: &Scene, grid: Vec2) -> Vec2 {
    let hf = &scene.heightfield;
    scene.base.world(grid / Vec2::new(hf.width() as f32, hf.height() as f32))
}

/// The world size of one texel step along x and along y.
fn world_step(scene: &Scene) -> Vec2 {
    let hf = &scene.heightfield;
    scene.base.size() / Vec2::new(hf.width() as f32, hf.height() as f32)
}

/// A step of `texels` (grid units, y running south) as a world displacement.
fn world_dir(scene: &Scene, texels: Vec2) -> Vec2 {
    texels * world_step(scene) * Vec2::new(1.0, -1.0)
}

/// The names [`by_name`] accepts, in the order the CLI's help and the web page list
/// them.
pub const NAMES: &[&str] = &[
    "default",
    "close",
    "corner",
    "street",
    "courtyard",
    "head-on",
    "oblique",
    "grazing",
    "across-border",
    "diagonal",
    "far",
];

/// The camera of the view named `name` (one of [`NAMES`]) of `scene`.
pub fn by_name(scene: &Scene, name: &str) -> Result<Camera> {
    Ok(match name {
        "default" => default_view(scene),
        "close" => close_view(scene),
        "corner" => corner_view(scene),
        "street" => street_view(scene),
        "courtyard" => courtyard_view(scene),
        "far" => FAR_OBLIQUE.camera(scene)?,
        _ => match STANDARD_VIEWS.iter().find(|v| v.name == name) {
            Some(v) => v.camera(scene)?,
            None => return Err(Error::UnknownName { kind: "view", name: name.into(), expected: NAMES.join(", ") }),
        },
    })
}

/// The views measurements are taken from where the eye anywhere matters: the
/// [`STANDARD_VIEWS`] in their order, then `street` and `courtyard`, with their names
/// (the figures' precision table, the `mesh` method's tests).
pub fn measured(scene: &Scene) -> Result<Vec<(&'static str, Camera)>> {
    let mut views = Vec::with_capacity(STANDARD_VIEWS.len() + 2);
    for view in &STANDARD_VIEWS {
        views.push((view.name, view.camera(scene)?));
    }
    views.push(("street", street_view(scene)));
    views.push(("courtyard", courtyard_view(scene)));
    Ok(views)
}

#[cfg(test)]
mod tests;
