//! A procedural city, `--scene city`: the paper's §5 application (Fig. 16) at its
//! 1024x1024 scale, generated from a seed.
//!
//! World units are metres. The base quad is `[-512, 512] x [-512, 512]`, the heightmap
//! has one texel per metre ([`HEIGHT_SIDE`]) and the colour texture two per metre
//! ([`COLOR_SIDE`]), so lane markings, kerbs and roof outlines stay crisp at street level
//! while every colour edge still falls on a heightmap texel edge.
//!
//! What it holds:
//! - **Streets**: a slightly irregular grid, block sizes jittered by the seed; every third
//!   or fourth street is an avenue (20 m, double yellow centre line, dashed lane lines,
//!   zebra crossings), the others side streets (10 m, dashed centre line). A few side
//!   street segments are left out, merging two blocks into one.
//! - **Blocks**: a pavement round every block; most blocks are split into lots, some are
//!   perimeter blocks (a ring of buildings round a courtyard); one plaza with a fountain,
//!   two parks (paths, trees, one with a pond).
//! - **Buildings**: rectangles, L-shapes, courtyard buildings and buildings of two parts;
//!   mostly 3-8 storeys of 3-4 m (taller downtown), and a few towers of 60-150 m near the
//!   centre, square with stepped setbacks or round. Roofs are flat with a little
//!   roughness and a 1 m parapet, some with a plant room or solar panels; a few are
//!   pitched (gable) or ramped (shed).
//! - **Facade map** ([`Scene::facade_map`], encoded as [`crate::facade::map`] says):
//!   per building a style `1..=FACADE_STYLES` (towers concrete with ribbon windows or
//!   glass), its storey height and, per texel, the storeys its column spans.
//!
//! Heights are stored as metres over [`DEFAULT_HEIGHT_SCALE`] (150 m, the tallest a tower
//! may reach), so at the default height scale the scene is in true metres and facade
//! storeys line up with the buildings' real heights. Everything comes from the seed
//! through the splitmix64 generator and hashes of [`crate::random`]: the same seed
//! gives a bit-identical scene on every run.
//!
//! The generator's private modules, in the order they run: `layout` (streets, blocks and
//! what stands on them, with `shapes`: rectangles and footprints), `building`
//! (buildings, roofs and towers), `raster` (the height pass and the facade map) and
//! `paint` (the colour texture).
//!
//! The same machinery builds the city at any size, `--city-km N` ([`CityRegion`], in
//! `region`): N x N districts of a square kilometre each, every one laid out alone
//! (`district`: its kind, the global avenues, its own side streets) and read a block
//! at a time as a [`crate::region::Region`].

mod building;
mod district;
mod layout;
mod paint;
mod raster;
mod region;
#[cfg(test)]
mod region_tests;
mod shapes;
#[cfg(test)]
mod tests;

pub use district::DistrictKind;
pub use region::{CityRegion, District, DISTRICT_SIDE, MAX_CITY_KM};

use crate::error::Result;
use crate::scene::{BaseQuad, Heightfield, Scene};
use glam::Vec2;
use layout::City;
use paint::color_texture;
use raster::{facade_map, Maps};

/// The seed `--scene city` uses.
pub const DEFAULT_SEED: u64 = 2006;

/// The height scale used when none is given: a heightmap value of 1 is 150 m, the
/// tallest a tower may reach, so the default scene is in true metres.
pub const DEFAULT_HEIGHT_SCALE: f32 = 150.0;

/// The heightmap's side in texels (and the city's side in metres).
pub const HEIGHT_SIDE: u32 = 1024;

/// The colour texture's side in texels: two per metre.
pub const COLOR_SIDE: u32 = 2048;

/// The heightmap's side, signed, for layout arithmetic.
const SIDE: i32 = HEIGHT_SIDE as i32;
/// Colour texels per heightmap texel along each axis.
const COLOR_RATIO: u32 = COLOR_SIDE / HEIGHT_SIDE;

/// Builds the city of `seed`. `height_scale` defaults to [`DEFAULT_HEIGHT_SCALE`]; any
/// other value stretches the heights (the facade map keeps the storeys in metres).
/// Fails only on an invalid height scale.
pub fn city_scene(seed: u64, height_scale: Option<f32>) -> Result<Scene> {
    let city = City::generate(seed);
    let maps = Maps::rasterise(&city);
    let salt = (seed ^ (seed >> 32)) as u32;
    let heightfield = Heightfield::new(
        HEIGHT_SIDE,
        HEIGHT_SIDE,
        maps.heights.iter().map(|h| h / DEFAULT_HEIGHT_SCALE).map(|v| v.clamp(0.0, 1.0)).collect(),
    )?;
    let texture = color_texture(&city, &maps, salt, Vec::new())?;
    let facade_map = facade_map(&city, &maps, Vec::new())?;
    let base = BaseQuad::new(Vec2::splat(-(SIDE as f32) / 2.0), Vec2::splat(SIDE as f32 / 2.0))?;
    let mut scene = Scene::new("city", base, heightfield, texture, height_scale.unwrap_or(DEFAULT_HEIGHT_SCALE))?;
    scene.set_facade_map(Some(facade_map))?;
    scene.attribution = None;
    Ok(scene)
}

/// The city `--scene city` builds: [`DEFAULT_SEED`] at the default height scale.
pub fn default_city() -> Result<Scene> {
    city_scene(DEFAULT_SEED, None)
}
