//! The perspective camera, and the one definition of the pixel-to-ray mapping.

use crate::error::{Error, Result};
use crate::frame::ImageSize;
use glam::{DVec2, Mat4, Vec2, Vec3, Vec4Swizzles};

/// A perspective camera: eye, target, up and vertical field of view.
///
/// The projection is `glam`'s right-handed perspective with **reverse, infinite**
/// depth: depth is `near / distance` along the view axis, 1 at the near plane and
/// falling toward 0 at infinity, so depths are as precise (relative to distance) far
/// away as close by, and nothing is clipped beyond. A depth test therefore keeps the
/// *greater* depth. Two hits a ten-thousandth of a metre apart half a kilometre away
/// still order correctly, which a conventional `[near, far]` depth cannot do with a
/// near plane close enough for an eye in a street. The GPU rasteriser and the CPU
/// tracer both go through [`Camera::view_proj`], so a pixel centre maps to the same ray
/// in both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the eye is.
    pub eye: Vec3,
    /// The point the eye looks at.
    pub target: Vec3,
    /// Which way is up on screen (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
    /// Distance of the near clip plane (there is no far one).
    pub near: f32,
}

impl Camera {
    /// A camera with `+z` up and the near plane at 0.01; see [`Camera::validate`].
    pub fn new(eye: Vec3, target: Vec3, fov_y_deg: f32) -> Result<Self> {
        let cam = Camera { eye, target, up: Vec3::Z, fov_y_deg, near: 0.01 };
        cam.validate()?;
        Ok(cam)
    }

    /// Sets the near plane for a box seen from this eye: a ten-thousandth of the way to
    /// its farthest point (so an eye inside the box still sees what is close by).
    pub fn fit_near_plane(&mut self, min: Vec3, max: Vec3) {
        let centre = (min + max) * 0.5;
        let radius = (max - min).length() * 0.5;
        let farthest = self.eye.distance(centre) + radius;
        self.near = (farthest * 1e-4).max(1e-5);
    }

    /// Checks that the camera can form an image: finite values, eye not on the
    /// target, up not along the view direction, field of view in `(0, 180)` degrees,
    /// a finite `near > 0`.
    pub fn validate(&self) -> Result<()> {
        if !(self.eye.is_finite() && self.target.is_finite() && self.up.is_finite()) {
            return Err(Error::InvalidCamera(format!(
                "eye {}, target {} and up {} must be finite",
                self.eye, self.target, self.up
            )));
        }
        let dir = self.target - self.eye;
        if dir.length() <= 1e-6 {
            return Err(Error::InvalidCamera(format!("the eye {} is on the target {}", self.eye, self.target)));
        }
        if self.up.length() <= 1e-6 || dir.normalize().cross(self.up.normalize()).length() < 1e-4 {
            return Err(Error::InvalidCamera(format!(
                "the up vector {} is zero or along the view direction {}",
                self.up,
                dir.normalize()
            )));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return Err(Error::InvalidCamera(format!(
                "the field of view {} must lie strictly between 0 and 180 degrees",
                self.fov_y_deg
            )));
        }
        if !(self.near > 0.0 && self.near.is_finite()) {
            return Err(Error::InvalidCamera(format!(
                "the near plane {} must be finite and greater than 0",
                self.near
            )));
        }
        Ok(())
    }

    /// The world-to-view matrix.
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// The view-to-clip matrix for an aspect ratio (width / height).
    pub fn proj(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_infinite_reverse_rh(self.fov_y_deg.to_radians(), aspect, self.near)
    }

    /// The world-to-clip matrix for an image size.
    pub fn view_proj(&self, size: ImageSize) -> Mat4 {
        self.proj(size.aspect()) * self.view()
    }

    /// The world-space ray through a point of the image, given in pixels from the top
    /// left corner (pixel `(x, y)`'s centre is `(x + 0.5, y + 0.5)`). Returns the eye
    /// and a unit direction.
    ///
    /// The direction is the point at infinity of the pixel's line (normalised device
    /// depth 0 in a reverse, infinite projection) through the inverse of
    /// [`Camera::view_proj`] taken in f64: the line the rasteriser's `f32` matrix
    /// really projects to that pixel, whatever the near plane. (Aiming from the eye at
    /// a point of the near plane instead would magnify the matrix's rounding by the
    /// eye's distance over the near plane's.)
    pub fn ray(&self, size: ImageSize, pixel: Vec2) -> (Vec3, Vec3) {
        let inv = self.view_proj(size).as_dmat4().inverse();
        let ndc =
            DVec2::new(pixel.x as f64 / size.width as f64 * 2.0 - 1.0, 1.0 - pixel.y as f64 / size.height as f64 * 2.0);
        let at_infinity = inv * ndc.extend(0.0).extend(1.0);
        (self.eye, at_infinity.xyz().normalize().as_vec3())
    }

    /// Moves the eye about the target on a sphere: `azimuth` from `+x` toward `+y`,
    /// `elevation` above the base plane, both in degrees.
    pub fn orbit(target: Vec3, distance: f32, azimuth_deg: f32, elevation_deg: f32, fov_y_deg: f32) -> Result<Self> {
        let cam = Self::orbit_unchecked(target, distance, azimuth_deg, elevation_deg, fov_y_deg);
        cam.validate()?;
        Ok(cam)
    }

    /// [`Camera::orbit`] without the check, for views that are valid by construction.
    pub(crate) fn orbit_unchecked(
        target: Vec3,
        distance: f32,
        azimuth_deg: f32,
        elevation_deg: f32,
        fov_y_deg: f32,
    ) -> Self {
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        let eye = target + distance * Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        Camera { eye, target, up: Vec3::Z, fov_y_deg, near: 0.01 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_ray_points_at_the_target() {
        let cam = Camera::new(Vec3::new(3.0, -2.0, 2.5), Vec3::new(0.2, 0.1, 0.0), 50.0).unwrap();
        let size = ImageSize::new(640, 480).unwrap();
        let (eye, dir) = cam.ray(size, Vec2::new(320.0, 240.0));
        assert_eq!(eye, cam.eye);
        assert!(dir.dot((cam.target - cam.eye).normalize()) > 1.0 - 1e-6);
    }

    #[test]
    fn rays_project_back_to_their_pixel() {
        let cam = Camera::orbit(Vec3::ZERO, 4.0, 30.0, 40.0, 45.0).unwrap();
        let size = ImageSize::new(200, 100).unwrap();
        for (x, y) in [(0.5, 0.5), (199.5, 10.5), (37.25, 88.0)] {
            let (eye, dir) = cam.ray(size, Vec2::new(x, y));
            let clip = cam.view_proj(size) * (eye + 2.0 * dir).extend(1.0);
            let ndc = clip.xyz() / clip.w;
            let px = (ndc.x + 1.0) * 0.5 * 200.0;
            let py = (1.0 - ndc.y) * 0.5 * 100.0;
            assert!((px - x).abs() < 1e-3 && (py - y).abs() < 1e-3, "({x},{y}) -> ({px},{py})");
        }
    }

    #[test]
    fn degenerate_cameras_are_refused() {
        assert!(Camera::new(Vec3::ONE, Vec3::ONE, 45.0).is_err());
        assert!(Camera::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 45.0).is_err(), "up along the view");
        assert!(Camera::new(Vec3::X, Vec3::ZERO, 0.0).is_err());
        assert!(Camera::new(Vec3::X, Vec3::ZERO, 180.0).is_err());
        assert!(Camera::new(Vec3::new(f32::NAN, 0.0, 1.0), Vec3::ZERO, 45.0).is_err());
    }
}
