//! A tileset's metadata: the JSON document in the PMTiles archive's metadata section.

use crate::region::RegionInfo;
use crate::scene::{geo::GeoOrigin, BaseQuad};
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// The value of [`TilesetMeta::format`].
pub const FORMAT_NAME: &str = "protrude-tileset";

/// The metadata's version: [`TilesetMeta::version`].
pub const META_VERSION: u32 = 1;

/// The largest tile side a tileset may have, in height texels.
pub const MAX_TILE_SIDE: u32 = 4096;

/// The largest side of a tileset's area at level 0, in height texels (2^24: a country
/// at 0.1 m).
pub const MAX_AREA_SIDE: u32 = 1 << 24;

/// Where the archive lies on the Earth, as in a scene file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeoMeta {
    /// Latitude of world (0, 0), degrees.
    pub lat: f64,
    /// Longitude of world (0, 0), degrees.
    pub lon: f64,
    /// Metres per degree of longitude and of latitude there.
    pub metres_per_degree: [f64; 2],
}

/// Which part of a sharded build an archive is (`tiles build --shard I/N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardMeta {
    /// The shard, `0..count`.
    pub index: u32,
    /// How many shards the build has.
    pub count: u32,
    /// The level of the shards' blocks: a part holds whole subtrees up to this level;
    /// its tiles at this level carry lossless colour, for the merge.
    pub block_level: u8,
}

/// The metadata of a tileset (see `docs/tileset.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TilesetMeta {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// [`META_VERSION`]; readers refuse a later one.
    pub version: u32,
    /// The tile format's version ([`super::TILE_VERSION`]).
    pub tile_version: u8,
    /// A short name.
    pub name: String,
    /// Level-0 heightmap texels along x.
    pub width: u32,
    /// Level-0 heightmap texels along y (rows run north to south).
    pub height: u32,
    /// Tile side in height texels.
    pub tile_side: u32,
    /// Levels: 0 (full resolution) to `levels - 1` (one tile for the whole area).
    pub levels: u8,
    /// Colour texels per height texel.
    pub colour_ratio: u32,
    /// `"jpeg"` or `"lossless"`.
    pub colour_codec: String,
    /// JPEG quality where the codec is JPEG.
    pub colour_quality: Option<u8>,
    /// How a coarser level's heights are made from its four children: section 1 holds
    /// `"max"`, section 2 `"mean"` (see `docs/tileset.md`).
    pub coarser_heights: String,
    /// World height of a height value of 1 (65535 when quantised).
    pub height_scale: f32,
    /// Quantisation steps of a height value of 1: 65535.
    pub height_steps: u32,
    /// The lowest and the tallest quantised height at level 0.
    pub height_range: [u16; 2],
    /// The base quad's corner with the smallest x and y, world units (metres where
    /// `geo` is set).
    pub base_min: [f32; 2],
    /// The base quad's corner with the largest x and y.
    pub base_max: [f32; 2],
    /// World units per height texel along x and y.
    pub texel_size: [f64; 2],
    /// Whether tiles carry a facade map.
    pub has_facade: bool,
    /// Where the area lies on the Earth.
    pub geo: Option<GeoMeta>,
    /// The projected CRS the sources were delivered in, and world (0, 0) in it.
    #[serde(default)]
    pub crs: Option<crate::region::Crs>,
    /// Attribution that must accompany images of the tileset.
    pub attribution: Option<String>,
    /// What it was made from (file names, not paths; a generator and its seed).
    pub sources: Vec<String>,
    /// Set on one shard's part of a build, absent on a whole tileset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardMeta>,
}

impl TilesetMeta {
    /// The metadata of a tileset built from `region`, before its height range is known.
    pub fn for_region(info: &RegionInfo, tile_side: u32, colour_quality: Option<u8>) -> TilesetMeta {
        let levels = levels_for(info.width, info.height, tile_side);
        TilesetMeta {
            format: FORMAT_NAME.into(),
            version: META_VERSION,
            tile_version: super::TILE_VERSION,
            name: info.name.clone(),
            width: info.width,
            height: info.height,
            tile_side,
            levels,
            colour_ratio: info.colour_ratio,
            colour_codec: if colour_quality.is_some() { "jpeg" } else { "lossless" }.into(),
            colour_quality,
            coarser_heights: "max; mean in section 2".into(),
            height_scale: info.height_scale,
            height_steps: crate::region::HEIGHT_STEPS as u32,
            height_range: [0, 0],
            base_min: info.base.min.to_array(),
            base_max: info.base.max.to_array(),
            texel_size: info.texel_size(),
            has_facade: info.has_facade,
            geo: info.geo.map(|g| GeoMeta { lat: g.lat, lon: g.lon, metres_per_degree: g.metres_per_degree }),
            crs: info.crs.clone(),
            attribution: info.attribution.clone(),
            sources: info.sources.clone(),
            shard: None,
        }
    }

    /// Checks every field a reader relies on; the reason names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.format != FORMAT_NAME {
            return Err(format!("metadata format is '{}', not '{FORMAT_NAME}'", self.format));
        }
        if self.version > META_VERSION || self.version == 0 {
            return Err(format!("metadata version {} (this reader knows 1..={META_VERSION})", self.version));
        }
        if self.tile_version != super::TILE_VERSION {
            return Err(format!("tile version {} (this reader knows {})", self.tile_version, super::TILE_VERSION));
        }
        if !(16..=MAX_TILE_SIDE).contains(&self.tile_side) || !self.tile_side.is_power_of_two() {
            return Err(format!("tile side {} (a power of two in 16..={MAX_TILE_SIDE})", self.tile_side));
        }
        if self.width == 0 || self.height == 0 || self.width > MAX_AREA_SIDE || self.height > MAX_AREA_SIDE {
            return Err(format!("area {}x{} texels (each side 1..={MAX_AREA_SIDE})", self.width, self.height));
        }
        if self.levels != levels_for(self.width, self.height, self.tile_side) {
            return Err(format!(
                "{} levels for {}x{} texels in tiles of {} (expected {})",
                self.levels,
                self.width,
                self.height,
                self.tile_side,
                levels_for(self.width, self.height, self.tile_side)
            ));
        }
        if !(1..=8).contains(&self.colour_ratio) || self.tile_side * self.colour_ratio > 8192 {
            return Err(format!("colour ratio {} (1..=8, and tiles of at most 8192 colour texels)", self.colour_ratio));
        }
        if self.height_steps != crate::region::HEIGHT_STEPS as u32 {
            return Err(format!("height steps {} (expected 65535)", self.height_steps));
        }
        if self.height_range[0] > self.height_range[1] {
            return Err(format!("height range {:?} runs backwards", self.height_range));
        }
        let base = self.base().map_err(|e| format!("base quad: {e}"))?;
        crate::scene::check_height_scale(&base, self.height_scale).map_err(|e| e.to_string())?;
        if let Some(g) = self.geo {
            GeoOrigin::new(g.lat, g.lon, g.metres_per_degree).map_err(|e| e.to_string())?;
        }
        if let Some(s) = self.shard {
            if s.count == 0 || s.index >= s.count || s.block_level >= self.levels {
                return Err(format!(
                    "shard {}/{} at block level {} of {} levels",
                    s.index, s.count, s.block_level, self.levels
                ));
            }
        }
        Ok(())
    }

    /// The base quad.
    pub fn base(&self) -> crate::Result<BaseQuad> {
        BaseQuad::new(Vec2::from_array(self.base_min), Vec2::from_array(self.base_max))
    }

    /// The geographic origin.
    pub fn geo_origin(&self) -> Option<GeoOrigin> {
        self.geo.and_then(|g| GeoOrigin::new(g.lat, g.lon, g.metres_per_degree).ok())
    }

    /// Texels along x and y at `level` (each level halves, rounding up).
    pub fn level_size(&self, level: u8) -> (u32, u32) {
        level_size(self.width, self.height, level)
    }

    /// Tiles along x and y at `level`.
    pub fn level_tiles(&self, level: u8) -> (u32, u32) {
        let (w, h) = self.level_size(level);
        (w.div_ceil(self.tile_side), h.div_ceil(self.tile_side))
    }

    /// Whether tile `(level, x, y)` holds any of the area (a level past the top holds
    /// none).
    pub fn has_tile(&self, level: u8, x: u32, y: u32) -> bool {
        let (tx, ty) = self.level_tiles(level);
        level < self.levels && x < tx && y < ty
    }

    /// The PMTiles zoom of `level`: the coarsest level is zoom 0.
    pub fn zoom(&self, level: u8) -> u8 {
        self.levels - 1 - level
    }
}

/// Texels of a `width x height` area at `level`.
pub fn level_size(width: u32, height: u32, level: u8) -> (u32, u32) {
    let d = 1u64 << level;
    ((width as u64).div_ceil(d) as u32, (height as u64).div_ceil(d) as u32)
}

/// Levels of a `width x height` area in tiles of `side`: enough that the last is one tile.
pub fn levels_for(width: u32, height: u32, side: u32) -> u8 {
    let mut levels = 1u8;
    while {
        let (w, h) = level_size(width, height, levels - 1);
        w > side || h > side
    } {
        levels += 1;
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_end_at_one_tile() {
        assert_eq!(levels_for(512, 512, 512), 1);
        assert_eq!(levels_for(513, 10, 512), 2);
        assert_eq!(levels_for(32768, 32768, 512), 7);
        assert_eq!(levels_for(32769, 1, 512), 8);
        assert_eq!(level_size(1025, 3, 1), (513, 2));
    }
}
