//! One raised square on a 64x64 heightfield, checked against answers worked out by hand.
//!
//! The square is texels `[24, 40)` on both axes of the unit quad `[-1, 1]^2`, so in world
//! space it is exactly `[-0.25, 0.25] x [-0.25, 0.25]`, raised to `S = 0.5`. One texel is
//! `1/32` wide: grid line `k` is at `x = -1 + k/32` and at `y = 1 - k/32`.

use glam::{DVec2, DVec3, Vec3, Vec4Swizzles};
use protrude::{BaseQuad, Camera, ColorTexture, Heightfield, ImageSize, PixelClass, Scene};
use protrude_truth::{trace, trace_ray, Hit};

const S: f64 = 0.5;

fn scene() -> Scene {
    let inside = |i: u32, j: u32| (24..40).contains(&i) && (24..40).contains(&j);
    let heightfield = Heightfield::from_fn(64, 64, |i, j| if inside(i, j) { 1.0 } else { 0.0 }).unwrap();
    let texture = ColorTexture::from_fn(8, 8, |i, j| [(i * 30) as u8, (j * 30) as u8, 128, 255]).unwrap();
    Scene::new("single box", BaseQuad::UNIT, heightfield, texture, S as f32).unwrap()
}

fn hit(origin: [f64; 3], dir: [f64; 3]) -> Option<Hit> {
    trace_ray(&scene(), DVec3::from(origin), DVec3::from(dir))
}

/// Asserts a hit at distance `t`, at `point`, of `class`, with the uv of `point`.
#[track_caller]
fn assert_hit(h: Option<Hit>, t: f64, point: [f64; 3], class: PixelClass) {
    let h = h.unwrap_or_else(|| panic!("expected a {class:?} hit at {point:?}, got none"));
    let point = DVec3::from(point);
    assert_eq!(h.class, class, "{h:?}");
    assert!((h.t - t).abs() < 1e-12, "t {} vs {t}: {h:?}", h.t);
    assert!(h.point.distance(point) < 1e-12, "point {} vs {point}: {h:?}", h.point);
    let uv = DVec2::new((point.x + 1.0) / 2.0, (1.0 - point.y) / 2.0);
    assert!(h.uv.distance(uv) < 1e-12, "uv {} vs {uv}: {h:?}", h.uv);
}

#[test]
fn horizontal_rays_hit_the_walls_exactly() {
    // At z = S/2 along +x: the square starts at x = -0.25.
    let h = hit([-2.0, 0.1, 0.25], [1.0, 0.0, 0.0]);
    assert_hit(h, 1.75, [-0.25, 0.1, 0.25], PixelClass::Wall);
    assert_eq!(h.unwrap().point.x, -0.25, "the wall's x is exact");
    // Along -x, from the other side.
    assert_hit(hit([2.0, -0.1, 0.25], [-1.0, 0.0, 0.0]), 1.75, [0.25, -0.1, 0.25], PixelClass::Wall);
    // Along +y (no x motion at all), hitting the wall at y = -0.25.
    assert_hit(hit([0.05, -3.0, 0.1], [0.0, 1.0, 0.0]), 2.75, [0.05, -0.25, 0.1], PixelClass::Wall);
    // Along -y with a direction that is not of unit length: t is still a distance.
    assert_hit(hit([-0.2, 1.5, 0.4], [0.0, -3.0, 0.0]), 1.25, [-0.2, 0.25, 0.4], PixelClass::Wall);
    // Just above the box: nothing at all (the ground is never reached horizontally).
    assert_eq!(hit([-2.0, 0.0, 0.5 + 1e-9], [1.0, 0.0, 0.0]), None);
}

#[test]
fn descending_rays_land_on_the_top_or_the_ground() {
    // Onto the top face: z = S after 1.5 units of (0.1, 0.05, -1).
    let d = DVec3::new(0.1, 0.05, -1.0);
    let h = hit([0.0, 0.05, 2.0], d.to_array());
    assert_hit(h, 1.5 * d.length(), [0.15, 0.125, 0.5], PixelClass::Protrusion);
    assert_eq!(h.unwrap().point.z, S, "the top's height is exact");

    // Slope -1 along x at y = 0.1; at x = 0.25 (the top's far edge) the ray is 1e-6 above
    // the top, so it clears the box and lands on the ground at x = 0.750001.
    let z0 = 2.750001;
    assert_hit(hit([-2.0, 0.1, z0], [1.0, 0.0, -1.0]), z0 * 2f64.sqrt(), [-2.0 + z0, 0.1, 0.0], PixelClass::Ground);
    // 1e-6 lower, it lands on the top just before that edge.
    let z0 = 2.749999;
    assert_hit(
        hit([-2.0, 0.1, z0], [1.0, 0.0, -1.0]),
        (z0 - 0.5) * 2f64.sqrt(),
        [-2.0 + z0 - 0.5, 0.1, 0.5],
        PixelClass::Protrusion,
    );
}

#[test]
fn rays_along_grid_lines() {
    let d = DVec3::new(1.0, 0.0, -0.5);
    // y = 0 is grid line 32, inside the square on both sides: the wall at x = -0.25, where
    // the ray is at z = 1 - 0.5 * 1.25.
    for y in [0.0, 0.25, -0.25] {
        // y = +-0.25 are the square's own edges (grid lines 24 and 40): the closed column
        // is touched along its edge, so the wall is hit there too.
        assert_hit(hit([-1.5, y, 1.0], d.to_array()), 1.25 * d.length(), [-0.25, y, 0.375], PixelClass::Wall);
    }
    // One texel line further out there is no box: the ray reaches the ground at x = 0.5.
    let y = 0.25 + 1.0 / 32.0;
    assert_hit(hit([-1.5, y, 1.0], d.to_array()), 2.0 * d.length(), [0.5, y, 0.0], PixelClass::Ground);
    // x = 0.5 is grid line 48, over ground on both sides; the ray runs along -y.
    let d = DVec3::new(0.0, -1.0, -0.4);
    assert_hit(hit([0.5, 1.5, 0.8], d.to_array()), 2.0 * d.length(), [0.5, -0.5, 0.0], PixelClass::Ground);
    // The quad's own border line x = 1: still on the quad.
    assert_hit(hit([1.0, 1.5, 0.8], d.to_array()), 2.0 * d.length(), [1.0, -0.5, 0.0], PixelClass::Ground);
}

#[test]
fn rays_through_cell_corners() {
    // Along x = y every grid crossing is a cell corner. Horizontally at z = 0.3 the ray
    // meets the square's corner edge (-0.25, -0.25).
    let d = DVec3::new(1.0, 1.0, 0.0);
    assert_hit(hit([-1.5, -1.5, 0.3], d.to_array()), 1.25 * d.length(), [-0.25, -0.25, 0.3], PixelClass::Wall);
    // Descending, it enters the volume through the quad's corner and lands on the ground
    // exactly on the grid vertex (-0.5, -0.5).
    let d = DVec3::new(1.0, 1.0, -0.5);
    assert_hit(hit([-1.5, -1.5, 0.5], d.to_array()), 1.5, [-0.5, -0.5, 0.0], PixelClass::Ground);
    // Along the other diagonal, x = -y, through the square's corner (0.25, -0.25) from
    // outside: the corners of the DDA never let it slip between two cells.
    let d = DVec3::new(-1.0, 1.0, 0.0);
    assert_hit(hit([1.5, -1.5, 0.2], d.to_array()), 1.25 * d.length(), [0.25, -0.25, 0.2], PixelClass::Wall);
    // Grazing the square's corner edge from outside along a diagonal that only touches it:
    // x + y = 0.5 touches the square only at the corner (0.25, 0.25). The closed column is
    // touched there.
    let d = DVec3::new(1.0, -1.0, 0.0);
    assert_hit(hit([-0.5, 1.0, 0.1], d.to_array()), 0.75 * d.length(), [0.25, 0.25, 0.1], PixelClass::Wall);
}

#[test]
fn vertical_rays() {
    let down = [0.0, 0.0, -1.0];
    assert_hit(hit([0.1, 0.1, 2.0], down), 1.5, [0.1, 0.1, 0.5], PixelClass::Protrusion);
    assert_hit(hit([0.7, -0.6, 2.0], down), 2.0, [0.7, -0.6, 0.0], PixelClass::Ground);
    // Exactly on the square's corner (a grid vertex): the closed column is hit on its top.
    assert_hit(hit([0.25, 0.25, 2.0], down), 1.5, [0.25, 0.25, 0.5], PixelClass::Protrusion);
    // On a grid vertex over ground.
    assert_hit(hit([0.5, 0.5, 2.0], down), 2.0, [0.5, 0.5, 0.0], PixelClass::Ground);
    // Outside the quad there is nothing.
    assert_eq!(hit([1.5, 0.0, 2.0], down), None);
    assert_eq!(hit([0.1, 0.1, 2.0], [0.0, 0.0, 1.0]), None);
}

#[test]
fn eye_below_or_inside() {
    // From below, the base polygon's underside, even under the box.
    assert_hit(hit([0.1, 0.1, -1.0], [0.0, 0.0, 1.0]), 1.0, [0.1, 0.1, 0.0], PixelClass::Ground);
    assert_hit(hit([0.7, 0.2, -1.0], [-0.3, 0.0, 1.0]), 1.09f64.sqrt(), [0.4, 0.2, 0.0], PixelClass::Ground);
    assert_eq!(hit([0.1, 0.1, -1.0], [0.0, 0.0, -1.0]), None);
    // From below and outside, crossing the base plane beyond the quad: nothing to hit here.
    assert_eq!(hit([1.5, 0.0, -0.1], [0.0, 0.0, 1.0]), None);
    // Inside the column: t = 0, whatever the direction.
    for dir in [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.3, -0.4, -0.5]] {
        assert_hit(hit([0.0, 0.1, 0.2], dir), 0.0, [0.0, 0.1, 0.2], PixelClass::Protrusion);
    }
    // Degenerate input.
    assert_eq!(hit([0.0, 0.0, 2.0], [0.0, 0.0, 0.0]), None);
    assert_eq!(hit([f64::NAN, 0.0, 2.0], [0.0, 0.0, -1.0]), None);
}

/// The pixel-space bounding rectangle `(min, max)` of world points, projected.
fn project(cam: &Camera, size: ImageSize, points: &[Vec3]) -> ([f32; 2], [f32; 2]) {
    let vp = cam.view_proj(size);
    let mut lo = [f32::MAX; 2];
    let mut hi = [f32::MIN; 2];
    for p in points {
        let clip = vp * p.extend(1.0);
        let ndc = clip.xyz() / clip.w;
        let px = [(ndc.x + 1.0) * 0.5 * size.width as f32, (1.0 - ndc.y) * 0.5 * size.height as f32];
        for k in 0..2 {
            lo[k] = lo[k].min(px[k]);
            hi[k] = hi[k].max(px[k]);
        }
    }
    (lo, hi)
}

fn corners(z: f32) -> [Vec3; 4] {
    [Vec3::new(-0.25, -0.25, z), Vec3::new(0.25, -0.25, z), Vec3::new(-0.25, 0.25, z), Vec3::new(0.25, 0.25, z)]
}

/// Whether a pixel centre lies more than `margin` pixels inside the rectangle (a
/// negative margin: more than `-margin` outside it).
fn inside(rect: ([f32; 2], [f32; 2]), c: [f32; 2], margin: f32) -> bool {
    (0..2).all(|k| c[k] > rect.0[k] + margin && c[k] < rect.1[k] - margin)
}

fn down_camera(x: f32, y: f32, z: f32, fov_y_deg: f32) -> Camera {
    let (eye, target) = (Vec3::new(x, y, z), Vec3::new(x, y, 0.0));
    let cam = Camera { eye, target, up: Vec3::Y, fov_y_deg, near: 0.01 };
    cam.validate().unwrap();
    cam
}

#[test]
fn silhouette_from_straight_above() {
    let scene = scene();
    // Centred high above, and offset low down with a wide lens (so the walls facing the
    // eye cover a band several pixels wide).
    for (x, y, z, fov, side) in [(0.0, 0.0, 3.0, 40.0, 96), (0.55, 0.5, 1.2, 100.0, 128)] {
        let size = ImageSize::new(side, side).unwrap();
        let cam = down_camera(x, y, z, fov);
        let frame = trace(&scene, &cam, size);
        let top = project(&cam, size, &corners(0.5));
        let foot = project(&cam, size, &corners(0.0));
        let hull =
            ([top.0[0].min(foot.0[0]), top.0[1].min(foot.0[1])], [top.1[0].max(foot.1[0]), top.1[1].max(foot.1[1])]);
        let (mut tops, mut walls, mut walls_required) = (0, 0, 0);
        for py in 0..size.height {
            for px in 0..size.width {
                let class = frame.class[(py * size.width + px) as usize];
                let c = [px as f32 + 0.5, py as f32 + 0.5];
                let at = format!("eye above ({x}, {y}), pixel ({px}, {py})");
                if inside(top, c, 1.0) {
                    assert_eq!(class, PixelClass::Protrusion, "{at}");
                    tops += 1;
                } else if !inside(hull, c, -1.0) {
                    assert!(matches!(class, PixelClass::Ground | PixelClass::Background), "{at}: {class:?}");
                }
                // A ray aimed at the ground inside the footprint that misses the top must
                // have gone through a wall.
                if inside(foot, c, 1.0) && !inside(top, c, -1.0) {
                    assert_eq!(class, PixelClass::Wall, "{at}");
                    walls_required += 1;
                }
                if class == PixelClass::Wall {
                    assert!(inside(hull, c, -1.0) && !inside(top, c, 1.0), "{at}: a wall outside the band");
                    walls += 1;
                }
            }
        }
        assert!(tops > 400, "eye above ({x}, {y}): only {tops} top pixels");
        if (x, y) == (0.0, 0.0) {
            // Centred, every wall faces away from the eye.
            assert_eq!(walls, 0, "walls seen from straight above the box's centre");
        } else {
            assert!(walls_required > 150, "the offset view should see the walls facing the eye: {walls_required}");
        }
    }
}
