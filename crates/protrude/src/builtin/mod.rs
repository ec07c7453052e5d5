//! The built-in scenes, shared by the CLI, the tests and the benchmarks.

mod block;
mod box_scene;
pub mod city;
mod upsampled;

pub use block::block_scene;
pub use box_scene::{box_scene, BOX_SQUARE_TEXELS};
pub use city::{city_scene, default_city};
pub use city::{CityRegion, District, DistrictKind};
pub use upsampled::{upsampled, UPSAMPLED_COARSE_SIDE};

use crate::error::{Error, Result};
use crate::scene::Scene;

/// The names of the built-in scenes, in the order they are listed to users.
pub const NAMES: &[&str] = &["box", "block", "city"];

/// The default height scale of each built-in scene, in world units.
pub fn default_height_scale(name: &str) -> Option<f32> {
    match name {
        "box" => Some(box_scene::DEFAULT_HEIGHT_SCALE),
        "block" => Some(block::DEFAULT_HEIGHT_SCALE),
        "city" => Some(city::DEFAULT_HEIGHT_SCALE),
        _ => None,
    }
}

/// Builds a built-in scene by name with the given height scale (or its default).
pub fn by_name(name: &str, height_scale: Option<f32>) -> Result<Scene> {
    let scale = height_scale.or_else(|| default_height_scale(name));
    match (name, scale) {
        ("box", Some(s)) => box_scene(s),
        ("block", Some(s)) => block_scene(s),
        ("city", Some(s)) => city_scene(city::DEFAULT_SEED, Some(s)),
        _ => Err(Error::UnknownName { kind: "scene", name: name.into(), expected: NAMES.join(", ") }),
    }
}
