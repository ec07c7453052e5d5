//! Regions: areas too large to hold whole, read a block at a time.
//!
//! A [`Region`] is what a tileset is built from (`protrude tiles build`): the generated
//! city of any size, a mosaic of GeoTIFFs, or a whole [`Scene`] that does fit in memory
//! ([`SceneRegion`]). It says once what the whole area is ([`RegionInfo`]) and hands out
//! any rectangle of it on demand ([`Region::block`]), so a builder's memory is bounded
//! by the blocks it holds at a time, never by the area.
//!
//! ## The block contract
//! - Coordinates are heightmap texels of the whole region: `x` to the east (the scene's
//!   `u`), `y` to the south (its `v`, row 0 at the region's north edge), as in a scene.
//! - Heights are the scene files' 16-bit quantisation: `round(value * 65535)` of the
//!   `0..=1` heightfield value, against the region's one [`RegionInfo::height_scale`].
//! - Colour has [`RegionInfo::colour_ratio`] texels per heightmap texel along each axis:
//!   a block of `w x h` heights comes with `w·r x h·r` colour texels, row-major.
//! - The facade map, where the region has one, is heightmap-sized, encoded as
//!   [`crate::facade::map`] says.
//! - A block is a pure function of the region and the rectangle: asking for the same
//!   texels twice, or for them as parts of two different blocks, gives the same values.
//!   A region whose colour or filling depends on neighbours (a hillshade, nodata
//!   filling) reads the halo it needs itself, so blocks have no seams. Builders rely on
//!   this to give byte-identical tilesets however the work is split.

use crate::error::{Error, Result};
use crate::scene::{geo::GeoOrigin, BaseQuad, Scene};

/// The quantisation of heights in blocks and in tilesets: `value * HEIGHT_STEPS`, rounded.
pub const HEIGHT_STEPS: f32 = 65535.0;

/// Quantises a `0..=1` heightfield value (clamped) as blocks and tilesets store it.
pub fn quantise_height(value: f32) -> u16 {
    (value.clamp(0.0, 1.0) * HEIGHT_STEPS).round() as u16
}

/// The heightfield value of a quantised height.
pub fn height_value(q: u16) -> f32 {
    q as f32 / HEIGHT_STEPS
}

/// What a region is, as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionInfo {
    /// A short name for reports and for the scene a tileset opens as.
    pub name: String,
    /// Heightmap texels along x (east).
    pub width: u32,
    /// Heightmap texels along y (north to south).
    pub height: u32,
    /// Colour texels per heightmap texel along each axis (1 or more).
    pub colour_ratio: u32,
    /// The base quad in world units (metres for imported and generated regions).
    pub base: BaseQuad,
    /// World height of a heightfield value of 1.
    pub height_scale: f32,
    /// Whether blocks carry a facade map.
    pub has_facade: bool,
    /// Attribution that must accompany images of the region.
    pub attribution: Option<String>,
    /// Where the region lies on the Earth.
    pub geo: Option<GeoOrigin>,
    /// The projected CRS its source was delivered in, where it had one.
    pub crs: Option<Crs>,
    /// What the region was made from (files, a generator and its seed), for `tiles info`.
    pub sources: Vec<String>,
}

impl RegionInfo {
    /// Fails unless `rect` is non-empty and lies inside the region.
    pub fn check_block(&self, rect: BlockRect) -> Result<()> {
        if rect.fits(self.width, self.height) {
            return Ok(());
        }
        Err(Error::invalid(
            "block",
            format!("{rect:?}"),
            format!("must lie inside the {}x{} region", self.width, self.height),
        ))
    }

    /// World units per heightmap texel along x and y.
    pub fn texel_size(&self) -> [f64; 2] {
        let s = self.base.size();
        [s.x as f64 / self.width as f64, s.y as f64 / self.height as f64]
    }
}

/// A projected coordinate reference system, and where the region's world lies in it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Crs {
    /// The CRS, e.g. `EPSG:25832 (projected, metre)`.
    pub name: String,
    /// The CRS coordinates (east, north) of world (0, 0).
    pub origin: [f64; 2],
    /// CRS units per world unit along x and y (1 for metre CRSs).
    pub units_per_world: [f64; 2],
}

/// A rectangle of a region's heightmap texels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BlockRect {
    /// First column.
    pub x: u32,
    /// First row (rows run north to south).
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl BlockRect {
    /// Whether the rectangle is non-empty and lies inside a `width x height` region.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.width > 0
            && self.height > 0
            && self.x.checked_add(self.width).is_some_and(|e| e <= width)
            && self.y.checked_add(self.height).is_some_and(|e| e <= height)
    }

    /// Heightmap texels in the rectangle.
    pub fn texels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// One block of a region (see the module's contract).
#[derive(Clone, Debug, PartialEq)]
pub struct RegionBlock {
    /// The rectangle it covers.
    pub rect: BlockRect,
    /// Quantised heights, row-major, `rect.width * rect.height`.
    pub heights: Vec<u16>,
    /// Colour, row-major, `(rect.width·r) x (rect.height·r)` for the region's ratio `r`.
    pub colour: Vec<[u8; 4]>,
    /// The facade map, heightmap-sized, where the region has one.
    pub facade: Option<Vec<[u8; 4]>>,
}

/// An area read a block at a time (see the module's contract). Blocks may be asked for
/// from several threads at once.
pub trait Region: Sync {
    /// The region as a whole.
    fn info(&self) -> &RegionInfo;

    /// The texels of `rect`, which lies inside the region (callers check with
    /// [`BlockRect::fits`]). Fails only on a source that cannot be read, naming it.
    fn block(&self, rect: BlockRect) -> Result<RegionBlock>;
}

/// A whole [`Scene`] as a region, for sources that fit in memory (a built-in scene, a
/// scene file, an OpenStreetMap import). Its colour texture must be a whole multiple of
/// the heightmap's size, which every importer and generator produces; any other is
/// refused by [`SceneRegion::new`] (resample it first).
pub struct SceneRegion {
    info: RegionInfo,
    scene: Scene,
}

impl SceneRegion {
    /// Wraps a scene; `sources` says what it was made from.
    pub fn new(scene: Scene, sources: Vec<String>) -> Result<Self> {
        let (w, h) = (scene.heightfield.width(), scene.heightfield.height());
        let (cw, ch) = (scene.texture.width(), scene.texture.height());
        let ratio = cw / w;
        if ratio == 0 || cw != ratio * w || ch != ratio * h {
            return Err(Error::invalid(
                "scene colour texture size",
                format!("{cw}x{ch}"),
                format!("a tileset needs it to be a whole multiple of the {w}x{h} heightmap"),
            ));
        }
        let info = RegionInfo {
            name: scene.name.clone(),
            width: w,
            height: h,
            colour_ratio: ratio,
            base: scene.base,
            height_scale: scene.height_scale(),
            has_facade: scene.facade_map.is_some(),
            attribution: scene.attribution.clone(),
            geo: scene.geo,
            crs: None,
            sources,
        };
        Ok(SceneRegion { info, scene })
    }
}

impl Region for SceneRegion {
    fn info(&self) -> &RegionInfo {
        &self.info
    }

    fn block(&self, rect: BlockRect) -> Result<RegionBlock> {
        let info = &self.info;
        info.check_block(rect)?;
        let values = self.scene.heightfield.values();
        let w = info.width as usize;
        let mut heights = Vec::with_capacity(rect.texels());
        let mut facade = self.scene.facade_map.as_ref().map(|_| Vec::with_capacity(rect.texels()));
        for y in rect.y..rect.y + rect.height {
            let row = y as usize * w;
            let cols = row + rect.x as usize..row + (rect.x + rect.width) as usize;
            heights.extend(values[cols.clone()].iter().map(|&v| quantise_height(v)));
            if let (Some(out), Some(map)) = (facade.as_mut(), self.scene.facade_map.as_ref()) {
                out.extend_from_slice(&map.texels()[cols]);
            }
        }
        let r = info.colour_ratio;
        let cw = (info.width * r) as usize;
        let mut colour = Vec::with_capacity(rect.texels() * (r * r) as usize);
        let texels = self.scene.texture.texels();
        for y in rect.y * r..(rect.y + rect.height) * r {
            let row = y as usize * cw;
            colour.extend_from_slice(&texels[row + (rect.x * r) as usize..row + ((rect.x + rect.width) * r) as usize]);
        }
        Ok(RegionBlock { rect, heights, colour, facade })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_round_trips_sixteen_bit_values() {
        for q in [0u16, 1, 2, 1000, 32767, 65534, 65535] {
            assert_eq!(quantise_height(height_value(q)), q);
        }
        assert_eq!(quantise_height(-1.0), 0);
        assert_eq!(quantise_height(2.0), 65535);
    }

    #[test]
    fn a_scene_region_cuts_a_scene_into_matching_blocks() {
        use crate::scene::{ColorTexture, Heightfield};
        let hf = Heightfield::from_fn(96, 64, |i, j| ((i * 31 + j * 17) % 97) as f32 / 96.0).unwrap();
        let tex = ColorTexture::from_fn(192, 128, |i, j| [i as u8, j as u8, (i ^ j) as u8, 255]).unwrap();
        let scene = Scene::new("s", BaseQuad::UNIT, hf, tex, 1.0).unwrap();
        let region = SceneRegion::new(scene, vec!["s".into()]).unwrap();
        assert_eq!(region.info().colour_ratio, 2);
        let whole = region.block(BlockRect { x: 0, y: 0, width: 96, height: 64 }).unwrap();
        let part = region.block(BlockRect { x: 50, y: 40, width: 31, height: 17 }).unwrap();
        for j in 0..17 {
            for i in 0..31 {
                assert_eq!(part.heights[j * 31 + i], whole.heights[(40 + j) * 96 + 50 + i]);
            }
        }
        for j in 0..34 {
            for i in 0..62 {
                assert_eq!(part.colour[j * 62 + i], whole.colour[(80 + j) * 192 + 100 + i]);
            }
        }
        assert!(region.block(BlockRect { x: 90, y: 0, width: 25, height: 1 }).is_err());
    }
}
