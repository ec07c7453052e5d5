//! What a tileset holds (`protrude tiles info`): levels, tiles, extent, heights and the
//! bytes of each layer, read from the archive's directories and tile headers.

use crate::TilesError;
use protrude::region::height_value;
use protrude::tileset::tile::{section, sections, TileHeader};
use protrude::tileset::{tile_coord, Archive, TilesetMeta};
use serde::Serialize;
use std::path::Path;

/// One level's tiles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LevelInfo {
    /// The level (0: full resolution).
    pub level: u8,
    /// Texels along x and y.
    pub texels: [u32; 2],
    /// Tiles along x and y.
    pub grid: [u32; 2],
    /// Tiles stored (identical tiles count once each place they appear).
    pub tiles: u64,
    /// World units a texel covers at this level.
    pub texel_size: f64,
}

/// Bytes of each kind of section, over the whole archive (a tile stored once counts once).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LayerBytes {
    /// Maximum heights.
    pub heights: u64,
    /// Mean heights.
    pub mean_heights: u64,
    /// Colour (JPEG or lossless).
    pub colour: u64,
    /// Facade map.
    pub facade: u64,
    /// Tile headers and section headers.
    pub headers: u64,
}

/// What `tiles info` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TilesetInfo {
    /// The archive's path as given.
    pub path: String,
    /// The file's size.
    pub file_bytes: u64,
    /// The metadata as stored.
    pub meta: TilesetMeta,
    /// Level-0 texels.
    pub level0_texels: u64,
    /// The area's extent in world units (metres where georeferenced).
    pub extent: [f64; 2],
    /// The lowest and tallest height, world units.
    pub height_range: [f64; 2],
    /// Each level, 0 first.
    pub levels: Vec<LevelInfo>,
    /// Tile entries, and distinct tile contents stored.
    pub tiles: u64,
    /// Distinct contents (identical tiles are stored once).
    pub distinct_tiles: u64,
    /// Bytes per layer.
    pub layer_bytes: LayerBytes,
}

/// Reads what `path` holds; every tile's header is checked on the way.
pub fn info(path: &Path) -> Result<TilesetInfo, TilesError> {
    let archive = Archive::open(path)?;
    let meta = archive.meta().clone();
    let mut levels: Vec<LevelInfo> = (0..meta.levels)
        .map(|l| {
            let (w, h) = meta.level_size(l);
            let (tx, ty) = meta.level_tiles(l);
            LevelInfo {
                level: l,
                texels: [w, h],
                grid: [tx, ty],
                tiles: 0,
                texel_size: meta.texel_size[0] * (1u64 << l) as f64,
            }
        })
        .collect();
    let mut layers = LayerBytes::default();
    let mut tiles = 0u64;
    let mut distinct = std::collections::HashSet::new();
    for entry in archive.entries()? {
        let (z, x, y) = tile_coord(entry.tile_id);
        if z >= meta.levels {
            return Err(TilesError::Invalid(format!(
                "{}: tile at zoom {z}, beyond the {} levels",
                path.display(),
                meta.levels
            )));
        }
        let level = meta.levels - 1 - z;
        levels[level as usize].tiles += entry.run_length;
        tiles += entry.run_length;
        if !distinct.insert(entry.offset) {
            continue;
        }
        let bytes = archive.entry_bytes(&entry)?;
        let fail =
            |reason: String| protrude::tileset::TilesetError::Tile { path: path.to_owned(), level, x, y, reason };
        TileHeader::read(&bytes).map_err(fail)?;
        let parts = sections(&bytes).map_err(fail)?;
        layers.headers += protrude::tileset::tile::HEADER_BYTES as u64 + 8 * parts.len() as u64;
        for (kind, body) in parts {
            let n = body.len() as u64;
            match kind {
                section::HEIGHTS => layers.heights += n,
                section::MEAN_HEIGHTS => layers.mean_heights += n,
                section::COLOUR_JPEG | section::COLOUR_RAW => layers.colour += n,
                section::FACADE => layers.facade += n,
                _ => {}
            }
        }
    }
    let base = meta.base().map_err(|e| TilesError::Invalid(format!("{}: {e}", path.display())))?;
    let scale = meta.height_scale as f64;
    Ok(TilesetInfo {
        path: path.display().to_string(),
        file_bytes: archive.file_len(),
        level0_texels: meta.width as u64 * meta.height as u64,
        extent: [base.size().x as f64, base.size().y as f64],
        height_range: meta.height_range.map(|q| height_value(q) as f64 * scale),
        levels,
        tiles,
        distinct_tiles: distinct.len() as u64,
        layer_bytes: layers,
        meta,
    })
}

impl std::fmt::Display for TilesetInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let m = &self.meta;
        writeln!(f, "{}: tileset '{}', {} bytes", self.path, m.name, self.file_bytes)?;
        writeln!(
            f,
            "  level 0: {}x{} texels ({:.3} Gtexels) of {:.3} x {:.3} units; extent {:.1} x {:.1}",
            m.width,
            m.height,
            self.level0_texels as f64 / 1e9,
            m.texel_size[0],
            m.texel_size[1],
            self.extent[0],
            self.extent[1]
        )?;
        writeln!(
            f,
            "  tiles of {} texels, {} levels, {} tiles ({} stored once), colour {} per texel as {}{}",
            m.tile_side,
            m.levels,
            self.tiles,
            self.distinct_tiles,
            m.colour_ratio,
            m.colour_codec,
            m.colour_quality.map(|q| format!(" at quality {q}")).unwrap_or_default()
        )?;
        for l in &self.levels {
            writeln!(
                f,
                "    level {:>2}: {:>6}x{:<6} texels of {:>9.3}, {:>4}x{:<4} grid, {:>7} tiles",
                l.level, l.texels[0], l.texels[1], l.texel_size, l.grid[0], l.grid[1], l.tiles
            )?;
        }
        writeln!(
            f,
            "  height scale {} (65535 steps); heights {:.2} to {:.2}",
            m.height_scale, self.height_range[0], self.height_range[1]
        )?;
        let b = &self.layer_bytes;
        writeln!(
            f,
            "  bytes: heights {}, mean heights {}, colour {}, facade {}, headers {}",
            b.heights, b.mean_heights, b.colour, b.facade, b.headers
        )?;
        match &m.geo {
            Some(g) => writeln!(f, "  georeference: world (0, 0) at {:.6} N {:.6} E", g.lat, g.lon)?,
            None => writeln!(f, "  georeference: none")?,
        }
        if let Some(c) = &m.crs {
            writeln!(f, "  CRS: {}, world (0, 0) at east {:.3}, north {:.3}", c.name, c.origin[0], c.origin[1])?;
        }
        if let Some(a) = &m.attribution {
            writeln!(f, "  attribution: {a}")?;
        }
        if let Some(s) = m.shard {
            writeln!(f, "  shard {}/{} of a build (blocks at level {})", s.index + 1, s.count, s.block_level)?;
        }
        write!(f, "  sources: {}", m.sources.join("; "))
    }
}
