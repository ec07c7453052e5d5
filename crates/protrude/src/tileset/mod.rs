//! Tilesets: a region as one PMTiles v3 archive of tiles at every level, readable a
//! tile at a time (`docs/tileset.md` describes the format for other readers).
//!
//! - [`tile`]: one tile's bytes and what they decode to ([`TileData`]);
//! - [`meta`]: the archive's metadata ([`TilesetMeta`]);
//! - [`archive`]: a checked reader of the archive ([`Archive`]);
//! - [`lod`]: which tiles a frame draws, at which level ([`lod::select`]);
//! - [`cache`]: a fixed-size tile cache's slots, by least-recent use ([`cache::SlotCache`]);
//! - [`loader`]: tiles read and decoded on background threads, most needed first ([`loader::TileLoader`]);
//! - [`table`]: per level-0 tile, the slot and level a frame draws it from ([`table::TileTable`]);
//! - [`open_tileset`]: a tileset small enough for one upload, as a [`Scene`] (level 0).
//!
//! Building tilesets is `protrude-tiles`'s work; this module is what every reader needs,
//! so that `--scene FILE.pmtiles` works wherever a scene is opened ([`crate::open_scene`]).

pub mod archive;
pub mod cache;
pub mod loader;
pub mod lod;
pub mod meta;
pub mod table;
pub mod tile;

pub use archive::{tile_coord, tile_id, Archive};
pub use meta::{TilesetMeta, FORMAT_NAME};
pub use tile::{ColourCodec, TileData, TileHeader, TILE_VERSION};

pub use crate::error::TilesetError;
use crate::region::height_value;
use crate::scene::{ColorTexture, Heightfield, Scene, MAX_IMAGE_SIDE};
use std::path::Path;

/// The largest side, in height texels, of the overview a streamed tileset's views are
/// chosen from ([`open_overview`]).
pub const OVERVIEW_SIDE: u32 = 4096;

/// The side, in level-0 texels, of the window at a streamed tileset's centre its
/// street-level views are found in ([`open_centre`]).
pub const CENTRE_SIDE: u32 = 2048;

/// The camera of the view named `view` (any name [`crate::views::by_name`] takes) on the
/// tileset at `path`, whose overview ([`open_overview`]) is `overview`: street-level
/// views are found in the level-0 window at its centre (no coarser level keeps every
/// street), the others framed on the overview. What `render --stream`, `bench` and
/// `protrude web` open a streamed tileset with.
pub fn streamed_view(path: &Path, overview: &Scene, view: &str) -> crate::Result<crate::Camera> {
    if matches!(view, "street" | "courtyard") {
        let centre = open_centre(path, CENTRE_SIDE)?;
        let mut camera = crate::views::by_name(&centre, view)?;
        let (min, max) = overview.bounds();
        camera.fit_near_plane(min, max);
        return Ok(camera);
    }
    crate::views::by_name(overview, view)
}

/// Whether a path names a tileset (by its `.pmtiles` extension).
pub fn is_tileset_path(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("pmtiles"))
}

/// Opens a tileset as one [`Scene`] from its level 0, where that fits one upload
/// ([`MAX_IMAGE_SIDE`] texels a side, colour included). A larger tileset is refused with
/// an error saying so: drawing it needs streaming (`--stream`).
pub fn open_tileset(path: &Path) -> crate::Result<Scene> {
    let archive = Archive::open(path)?;
    let meta = archive.meta().clone();
    refuse_shard(path, &meta)?;
    let r = meta.colour_ratio;
    let (w, h) = (meta.width, meta.height);
    if w.max(h) as u64 * r as u64 > MAX_IMAGE_SIDE as u64 {
        return Err(TilesetError::Archive {
            path: path.to_owned(),
            reason: format!(
                "{w}x{h} texels at level 0 (colour {}x{}) is more than one upload holds ({MAX_IMAGE_SIDE} a side); \
                 draw it streamed with `--stream` (protruded-exact, from a tile cache of --cache-mib)",
                w as u64 * r as u64,
                h as u64 * r as u64
            ),
        }
        .into());
    }
    level_scene(&archive, 0, true)
}

/// The finest level of a tileset whose whole area is at most `max_side` height texels a
/// side, as one [`Scene`] of its heights alone (a 1x1 grey colour texture, no facade
/// map) on the tileset's base polygon with its height scale: what a streamed tileset's
/// views are chosen from and the ground under a viewer's camera is read from (a
/// level's heights are the maxima of those below, so open ground there is open at
/// level 0 too). Also its level.
pub fn open_overview(path: &Path, max_side: u32) -> crate::Result<(Scene, u8)> {
    let archive = Archive::open(path)?;
    let meta = archive.meta().clone();
    refuse_shard(path, &meta)?;
    let fits = |level: u8| {
        let (w, h) = meta.level_size(level);
        w.max(h) <= max_side.min(MAX_IMAGE_SIDE)
    };
    let level = (0..meta.levels).find(|&l| fits(l)).unwrap_or(meta.levels - 1);
    Ok((level_scene(&archive, level, false)?, level))
}

/// The heights of level 0 in the `side` x `side` texels at the centre of a tileset's
/// area (all of it where it is smaller), as one [`Scene`] (a 1x1 grey colour texture,
/// no facade map) on the window's own part of the base polygon, in the tileset's world
/// coordinates: where a streamed tileset's street-level views are found (they need
/// every street at full resolution, which no coarser level keeps).
pub fn open_centre(path: &Path, side: u32) -> crate::Result<Scene> {
    let archive = Archive::open(path)?;
    let meta = archive.meta().clone();
    refuse_shard(path, &meta)?;
    let (w, h) = (side.min(meta.width).max(1), side.min(meta.height).max(1));
    let (x0, y0) = ((meta.width - w) / 2, (meta.height - h) / 2);
    let t = meta.tile_side;
    let mut heights = vec![0f32; w as usize * h as usize];
    for ty in y0 / t..(y0 + h).div_ceil(t) {
        for tx in x0 / t..(x0 + w).div_ceil(t) {
            let fail = |reason: String| TilesetError::Tile { path: path.to_owned(), level: 0, x: tx, y: ty, reason };
            let tile = archive.tile(0, tx, ty)?.ok_or_else(|| fail("missing".into()))?;
            // The overlap of the tile and the window, in level-0 texels.
            let (ax, ay) = ((tx * t).max(x0), (ty * t).max(y0));
            let (bx, by) = ((tx * t + tile.valid_width).min(x0 + w), (ty * t + tile.valid_height).min(y0 + h));
            for y in ay..by {
                for x in ax..bx {
                    let q = tile.heights[((y - ty * t) * t + (x - tx * t)) as usize];
                    heights[((y - y0) * w + (x - x0)) as usize] = height_value(q);
                }
            }
        }
    }
    let base = meta.base()?;
    let (sx, sy) = (base.size().x / meta.width as f32, base.size().y / meta.height as f32);
    let min = glam::Vec2::new(base.min.x + x0 as f32 * sx, base.max.y - (y0 + h) as f32 * sy);
    let max = glam::Vec2::new(base.min.x + (x0 + w) as f32 * sx, base.max.y - y0 as f32 * sy);
    let grey = ColorTexture::new(1, 1, vec![[128, 128, 128, 255]])?;
    let mut scene = Scene::new(
        meta.name.clone(),
        crate::scene::BaseQuad::new(min, max)?,
        Heightfield::new(w, h, heights)?,
        grey,
        meta.height_scale,
    )?;
    scene.attribution = meta.attribution.clone();
    Ok(scene)
}

/// A shard's part of a build is not a tileset to draw.
fn refuse_shard(path: &Path, meta: &TilesetMeta) -> crate::Result<()> {
    if meta.shard.is_some() {
        return Err(TilesetError::Archive {
            path: path.to_owned(),
            reason: "this is one shard's part of a build; join the parts with `protrude tiles merge` first".into(),
        }
        .into());
    }
    Ok(())
}

/// Level `level` of `archive`, read whole into one [`Scene`] on the tileset's base; with
/// `colour` false, its heights alone (a 1x1 grey texture, no facade map).
fn level_scene(archive: &Archive, level: u8, colour: bool) -> crate::Result<Scene> {
    let path = archive.path();
    let meta = archive.meta();
    let r = if colour { meta.colour_ratio } else { 0 };
    let (w, h) = meta.level_size(level);
    let side = meta.tile_side;
    let (cw, chh) = ((w * r) as usize, (h * r) as usize);
    let mut heights = vec![0f32; w as usize * h as usize];
    let mut colour_texels = vec![[0u8, 0, 0, 255]; cw * chh];
    let mut facade = (colour && meta.has_facade).then(|| vec![crate::facade::NO_FACADE; w as usize * h as usize]);
    let (tx, ty) = meta.level_tiles(level);
    for y in 0..ty {
        for x in 0..tx {
            let fail = |reason: String| TilesetError::Tile { path: path.to_owned(), level, x, y, reason };
            let tile = archive.tile(level, x, y)?.ok_or_else(|| fail("missing".into()))?;
            let (x0, y0) = (x * side, y * side);
            let (vw, vh) = ((w - x0).min(side), (h - y0).min(side));
            if (tile.valid_width, tile.valid_height) != (vw, vh) {
                return Err(
                    fail(format!("valid part {}x{}, expected {vw}x{vh}", tile.valid_width, tile.valid_height)).into()
                );
            }
            if meta.has_facade != tile.facade.is_some() {
                return Err(fail("facade map present where the metadata says otherwise, or missing".into()).into());
            }
            for j in 0..vh as usize {
                let row = (y0 as usize + j) * w as usize + x0 as usize;
                let src = j * side as usize;
                for i in 0..vw as usize {
                    heights[row + i] = height_value(tile.heights[src + i]);
                }
                if let (Some(out), Some(f)) = (facade.as_mut(), tile.facade.as_ref()) {
                    out[row..row + vw as usize].copy_from_slice(&f[src..src + vw as usize]);
                }
            }
            let cs = (side * r) as usize;
            for j in 0..(vh * r) as usize {
                let row = (y0 * r) as usize + j;
                for i in 0..(vw * r) as usize {
                    let c = tile.colour[j * cs + i];
                    colour_texels[row * cw + (x0 * r) as usize + i] = [c[0], c[1], c[2], 255];
                }
            }
        }
    }
    let heightfield = Heightfield::new(w, h, heights)?;
    let texture = match r {
        0 => ColorTexture::new(1, 1, vec![[128, 128, 128, 255]])?,
        _ => ColorTexture::new(w * r, h * r, colour_texels)?,
    };
    let mut scene = Scene::new(meta.name.clone(), meta.base()?, heightfield, texture, meta.height_scale)?;
    if let Some(map) = facade {
        scene.set_facade_map(Some(ColorTexture::new(w, h, map)?))?;
    }
    scene.attribution = meta.attribution.clone();
    scene.geo = meta.geo_origin();
    Ok(scene)
}
