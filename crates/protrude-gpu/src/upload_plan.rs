//! The upload plan: how a [`Scene`]'s textures go to the GPU, computed without a
//! device from the device's limits as plain numbers ([`TileLimits`]). The tile grids
//! of the heightmap (the ground's), the colour texture and the facade map, each
//! texture's format, layers and mip levels, the [`SceneTiles`] block the shaders read,
//! the 1x1 "none" facade map of a scene without one, and the ground's tile table
//! (each tile's layer, texels and tallest column).
//!
//! [`crate::GpuScene`] uploads from it; the web page's export (`protrude-web`) writes
//! the same layers from it, so the page's textures are the renderer's by construction.
//! It is plain data: the tile table is where a later tile cache's entries come from.

use crate::error::GpuError;
use crate::mips::{level_size, COLOR_APRON, COLOR_MIP_LEVELS, FACADE_MIP_LEVELS};
use crate::pyramid;
use crate::tiles::{TileGrid, TileLimits, Tiling};
use crate::uniforms::{SceneTiles, UniformScene};
use protrude::{ColorTexture, Heightfield, Scene};
use std::borrow::Cow;

/// The heightmap's format: heights in heightmap units, and beside them each tile's
/// maximum pyramid ([`pyramid::PyramidCell::encode`]), read with `textureLoad`.
pub const HEIGHTMAP_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The colour texture's, the facade map's and the facade atlas's format: the stored
/// 8-bit values, unconverted (see [`crate::mips`]).
pub const RGBA8_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The `distance` method's 3D distance field's format.
pub const DISTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

/// One texture as it is uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexturePlan {
    /// Its label.
    pub label: &'static str,
    /// Its format.
    pub format: wgpu::TextureFormat,
    /// One layer's size in texels (level 0).
    pub layer_size: [u32; 2],
    /// Its array layers, one per tile (1 for a texture that is not tiled).
    pub layers: u32,
    /// Its mip levels, level 0 included.
    pub mip_levels: u32,
    /// Bytes per texel.
    pub texel_bytes: u32,
}

impl TexturePlan {
    /// The bytes its layers hold, every mip level included.
    pub fn bytes(&self) -> u64 {
        let [w, h] = self.layer_size;
        let per_layer: u64 =
            (0..self.mip_levels).map(|l| level_size(w, h, l)).map(|[w, h]| u64::from(w) * u64::from(h)).sum();
        u64::from(self.layers) * per_layer * u64::from(self.texel_bytes)
    }
}

/// One ground tile in the plan's tile table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundTilePlan {
    /// Its array layer (the heightmap's, with its pyramid).
    pub layer: u32,
    /// The first whole-heightmap texel it holds.
    pub start: [u32; 2],
    /// One past its last texel.
    pub end: [u32; 2],
    /// Its tallest column, heightmap units: its box's height.
    pub top: f32,
}

/// How a scene's textures are split and uploaded; see the module's notes.
#[derive(Clone, Debug, PartialEq)]
pub struct UploadPlan {
    /// The heightmap's grid, which is also the ground's: one base polygon per tile.
    pub height: TileGrid,
    /// The colour texture's grid.
    pub color: TileGrid,
    /// The facade map's grid (one 1x1 tile where the scene has no map).
    pub facade: TileGrid,
    /// The facade atlas's size (one texture, not tiled).
    pub facade_atlas: [u32; 2],
    /// The block the shaders read the grids from (binding 7).
    pub tiles: SceneTiles,
    /// The ground's tiles, by layer.
    pub ground: Vec<GroundTilePlan>,
    /// For a streamed tileset ([`UploadPlan::streamed`]): the array layers of each
    /// ground texture, the tile cache's slots; `None` for a scene uploaded whole, one
    /// layer per tile.
    pub slots: Option<u32>,
}

/// What the GPU holds of a streamed tileset's ground ([`crate::stream`]): its level-0
/// area, cut into square tiles, and a fixed number of cache slots, each holding one
/// tile of any level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamShape {
    /// The level-0 area in height texels.
    pub size: [u32; 2],
    /// A tile's side in height texels, a power of two.
    pub side: u32,
    /// Colour texels per height texel.
    pub colour_ratio: u32,
    /// Whether the tileset has a facade map.
    pub has_facade: bool,
    /// The cache's slots: the layers of every ground texture.
    pub slots: u32,
    /// The tallest column anywhere, heightmap units.
    pub top: f32,
}

/// The facade map a scene's textures are uploaded with: its own, or a 1x1 "none"
/// where it has none (the shaders then use the settings' panel size and style 0).
pub fn facade_map_of(scene: &Scene) -> Cow<'_, ColorTexture> {
    match &scene.facade_map {
        Some(map) => Cow::Borrowed(map),
        None => Cow::Owned(ColorTexture::new(1, 1, vec![[0, 0, 0, 0]]).expect("a 1x1 texture")),
    }
}

impl UploadPlan {
    /// Plans `scene`'s upload in tiles of about `tiling.tile_texels` a side, within
    /// `limits` (textures larger than they allow are always tiled). A texture no tiling
    /// fits is an error saying so.
    pub fn new(scene: &Scene, tiling: Tiling, limits: TileLimits) -> Result<Self, GpuError> {
        let hf = &scene.heightfield;
        let tex = &scene.texture;
        let map = facade_map_of(scene);
        let t = tiling.tile_texels;
        let color_tile = (t / COLOR_APRON).max(1) * COLOR_APRON;
        // A heightmap layer is its tile and, beside it, half a tile of pyramid.
        let height_limits = TileLimits { max_side: limits.max_side / 3 * 2, ..limits };
        let height = TileGrid::plan_pow2("heightmap", [hf.width(), hf.height()], t, height_limits)?;
        // Colour tiles a multiple of the apron wide, so the mip levels of every layer
        // line up with those of one big texture (crate::mips).
        let color = TileGrid::plan("colour texture", [tex.width(), tex.height()], color_tile, COLOR_APRON, limits)?;
        let facade = TileGrid::plan("facade map", [map.width(), map.height()], t, 0, limits)?;
        let atlas = protrude::facade::facade_atlas();
        let atlas = [atlas.width(), atlas.height()];
        let tiles = SceneTiles {
            height: height.layout(),
            color: color.layout(),
            facade: facade.layout(),
            height_levels: pyramid::level_count(height.tile[0]),
            _pad: [0; 3],
        };
        let ground = ground_tiles(&height, hf);
        Ok(UploadPlan { height, color, facade, facade_atlas: atlas, tiles, ground, slots: None })
    }

    /// The plan of a streamed tileset's ground (`shape`): the same grids a whole upload
    /// of its level 0 in tiles of `shape.side` would have (the shaders address the ground
    /// in level-0 terms whatever level a tile is drawn at), the colour in tiles of the
    /// ground's (its side times the colour's ratio) and the facade map in the ground's,
    /// but `shape.slots` layers for each, filled as tiles arrive. Every tile's box is
    /// planned as high as the tallest column, until its own is known.
    pub fn streamed(shape: &StreamShape) -> UploadPlan {
        let [w, h] = shape.size;
        let (side, r) = (shape.side, shape.colour_ratio);
        let height = TileGrid { size: [w, h], tile: [side, side], apron: 0 };
        let color = TileGrid { size: [w * r, h * r], tile: [side * r, side * r], apron: COLOR_APRON };
        let facade = match shape.has_facade {
            true => TileGrid { size: [w, h], tile: [side, side], apron: 0 },
            false => TileGrid { size: [1, 1], tile: [1, 1], apron: 0 },
        };
        let atlas = protrude::facade::facade_atlas();
        let tiles = SceneTiles {
            height: height.layout(),
            color: color.layout(),
            facade: facade.layout(),
            height_levels: pyramid::level_count(side),
            _pad: [0; 3],
        };
        let ground = (0..height.tile_count())
            .map(|layer| {
                let (start, end) = height.texel_range(layer);
                GroundTilePlan { layer, start, end, top: shape.top }
            })
            .collect();
        UploadPlan {
            height,
            color,
            facade,
            facade_atlas: [atlas.width(), atlas.height()],
            tiles,
            ground,
            slots: Some(shape.slots),
        }
    }

    /// The array layers of each ground texture: one per tile, or the cache's slots.
    pub fn ground_layers(&self) -> u32 {
        self.slots.unwrap_or_else(|| self.height.tile_count())
    }

    /// The heightmap's layers: each tile's heights and its maximum pyramid beside them
    /// ([`pyramid::LayerLayout`]).
    pub fn heightmap(&self) -> TexturePlan {
        let layer_size = pyramid::LayerLayout { side: self.height.tile[0] }.layer_size();
        TexturePlan { layer_size, ..tiled("heightmap", HEIGHTMAP_FORMAT, &self.height, self.slots, 1, 4) }
    }

    /// The colour texture's layers, with their mip levels.
    pub fn color_texture(&self) -> TexturePlan {
        tiled("colour texture", RGBA8_FORMAT, &self.color, self.slots, COLOR_MIP_LEVELS, 4)
    }

    /// The facade map's layers.
    pub fn facade_map(&self) -> TexturePlan {
        // A tileset without a facade map has one 1x1 layer of "none", streamed or not.
        let slots = self.slots.filter(|_| self.facade.size != [1, 1]);
        tiled("facade map", RGBA8_FORMAT, &self.facade, slots, 1, 4)
    }

    /// The facade atlas, with its mip levels.
    pub fn facade_atlas(&self) -> TexturePlan {
        TexturePlan {
            label: "facade atlas",
            format: RGBA8_FORMAT,
            layer_size: self.facade_atlas,
            layers: 1,
            mip_levels: FACADE_MIP_LEVELS,
            texel_bytes: 4,
        }
    }

    /// The bytes the scene's tiled textures hold on the GPU (heightmap with its
    /// pyramid, colour texture and facade map, layers padded to whole tiles, aprons
    /// included).
    pub fn tiled_texture_bytes(&self) -> u64 {
        self.heightmap().bytes() + self.color_texture().bytes() + self.facade_map().bytes()
    }

    /// The traversal cap of `protruded-exact` for this plan's ground tiles: a ray
    /// walks the whole volume, crossing at most the scene's width plus its height of
    /// texels at the finest level, and each crossing costs at most a climb and a
    /// descent per level; four times that is never reached by a correct walk (the
    /// tests require it) and still ends a runaway one. The shadow ray's walk, one tile
    /// at a time, is bounded by it too.
    pub fn iteration_cap(&self) -> u32 {
        let [w, h] = self.height.size;
        let cap = 4 * (u64::from(w) + u64::from(h) + 2) * u64::from(pyramid::level_count(self.height.tile[0]));
        cap.min(u64::from(u32::MAX)) as u32
    }

    /// What the frame uniforms need of `scene` uploaded by this plan.
    pub fn uniform_scene(&self, scene: &Scene) -> UniformScene {
        UniformScene {
            base: scene.base,
            height_scale: scene.height_scale(),
            top: scene.bounds().1.z,
            iteration_cap: self.iteration_cap(),
        }
    }
}

/// A tiled texture's plan: a layer per tile of `grid`, or `slots` layers.
fn tiled(
    label: &'static str,
    format: wgpu::TextureFormat,
    grid: &TileGrid,
    slots: Option<u32>,
    mip_levels: u32,
    texel_bytes: u32,
) -> TexturePlan {
    let layers = slots.unwrap_or_else(|| grid.tile_count());
    TexturePlan { label, format, layer_size: grid.layer_size(), layers, mip_levels, texel_bytes }
}

/// The ground's tile table: each tile's texels and its largest height.
fn ground_tiles(grid: &TileGrid, hf: &Heightfield) -> Vec<GroundTilePlan> {
    (0..grid.tile_count())
        .map(|layer| {
            let (start, end) = grid.texel_range(layer);
            let top = (start[1]..end[1])
                .flat_map(|y| (start[0]..end[0]).map(move |x| (x, y)))
                .map(|(x, y)| hf.at(x, y))
                .fold(0.0, f32::max);
            GroundTilePlan { layer, start, end, top }
        })
        .collect()
}
