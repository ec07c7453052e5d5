//! The fixed views of the measured Table 2, and the cameras of the figures.

use glam::Vec3;
use protrude::{Camera, Scene};

/// A named camera on a sphere about the scene's centre.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Its name in the report.
    pub name: &'static str,
    /// Distance from the centre, in multiples of the base quad's half diagonal.
    pub distance: f32,
    /// Azimuth from +x toward +y, degrees.
    pub azimuth: f32,
    /// Elevation above the base plane, degrees.
    pub elevation: f32,
}

impl View {
    /// The camera of this view for a scene.
    pub fn camera(&self, scene: &Scene) -> Camera {
        let (min, max) = scene.bounds();
        let centre = (min + max) * 0.5;
        let target = Vec3::new(centre.x, centre.y, 0.2 * (max.z - min.z));
        let radius = (max - min).truncate().length() * 0.5;
        let mut cam = Camera::orbit(target, self.distance * radius, self.azimuth, self.elevation, 40.0)
            .expect("the figure views are valid");
        cam.fit_clip_planes(min, max);
        cam
    }
}

/// Table 2's views: head-on (from high above one side), oblique, grazing, across the
/// border (low, so protrusions near the far border overflow it), and along a diagonal.
pub const TABLE_VIEWS: [View; 5] = [
    View { name: "head-on", distance: 2.4, azimuth: -90.0, elevation: 65.0 },
    View { name: "oblique", distance: 2.4, azimuth: -60.0, elevation: 45.0 },
    View { name: "grazing", distance: 2.6, azimuth: -75.0, elevation: 12.0 },
    View { name: "across-border", distance: 2.0, azimuth: -100.0, elevation: 26.0 },
    View { name: "diagonal", distance: 2.4, azimuth: -45.0, elevation: 30.0 },
];
