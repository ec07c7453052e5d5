//! A tileset's page: `protrude web --scene FILE.pmtiles` writes the page, the
//! `protruded-exact` shader specialised for streaming (`STREAMED`), the facade atlas and
//! a `scene.json` whose `tileset` section says where the archive is and how the page
//! streams it; no tile is written. The page reads the archive with HTTP range requests
//! (a directory and a tile at a time) and draws it as the native streaming renderer does
//! (`protrude_gpu::stream`): the same selection rule, the same slot layers, the same tile
//! table, in a cache of a fixed number of slots.
//!
//! The archive is either placed beside the page (hard-linked where the file system
//! allows, else copied), or left where it is and named by its URL ([`ArchiveAt::Url`]):
//! any host that answers range requests serves it, and the page's `?tiles=URL` opens
//! another one with the same page.

use super::{prepare_folder, view_json, LightJson, SceneJson, TextureJson, TexturesJson, ViewJson, Writer};
use crate::error::WebError;
use crate::layout::{texture_format, Layout};
use protrude::region::height_value;
use protrude::tileset::{open_overview, streamed_view, Archive, TilesetMeta, OVERVIEW_SIDE};
use protrude::{views, ImageSize, Method, RenderSettings};
use protrude_gpu::mips::COLOR_APRON;
use protrude_gpu::stream::{StreamPlan, DEFAULT_MAX_ERROR_PX, PINNED_LEVELS};
use protrude_gpu::uniforms::{filter_code, FrameUniforms, UniformScene};
use protrude_gpu::upload_plan::UploadPlan;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The page's tile cache when the URL names none (`&cache-mib=`), MiB: half the native
/// default, as a browser tab shares the GPU with the rest of the page's work.
pub const PAGE_CACHE_MIB: u64 = 256;

/// Where the page finds the archive.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArchiveAt {
    /// Beside the page, under its own file name: hard-linked, or copied where the
    /// output folder is on another file system.
    Beside,
    /// At this URL (absolute, or relative to the page); nothing is copied.
    Url(String),
}

/// How a tileset's page is written.
#[derive(Clone, Debug)]
pub struct TilesetExportOptions {
    /// Replace an earlier export in the output folder.
    pub force: bool,
    /// Where the page finds the archive.
    pub archive: ArchiveAt,
}

/// What a tileset's export wrote.
#[derive(Clone, Debug)]
pub struct TilesetExportSummary {
    /// Files written (the archive's link or copy included).
    pub files: usize,
    /// Their bytes, the archive's not counted.
    pub bytes: u64,
    /// The URL the page reads the archive from.
    pub archive_url: String,
    /// Whether the archive was copied (not linked) beside the page.
    pub copied: bool,
    /// The tileset's tiles at level 0, across and down, and its levels.
    pub tiles: (u32, u32, u8),
}

/// `scene.json`'s `tileset`: what the page streams and how (keep in sync with the
/// page's `stream.js`).
#[derive(Serialize)]
pub(super) struct TilesetJson {
    /// The archive's URL, relative to the page or absolute.
    archive: String,
    /// The archive's bytes when exported (the page checks the server's length against it
    /// only to word its errors).
    archive_bytes: u64,
    /// The archive's metadata as exported; the page reads the archive's own and refuses
    /// one whose shape differs (another tileset under the same URL).
    meta: TilesetMeta,
    /// The GPU bytes of one cache slot (every ground texture's layer).
    slot_bytes: u64,
    /// The cache's size when the URL names none, MiB.
    cache_mib: u64,
    /// The most pixels a drawn texel may cover when the URL names none (`&max-error=`).
    max_error_px: f32,
    /// The levels pinned from the top: every tile always has a resident ancestor.
    pinned_levels: u8,
    /// Every tile of every level.
    tile_count: u64,
    /// The colour layers' apron, texels at mip level 0.
    colour_apron: u32,
}

/// Writes the page of the tileset at `archive` into `out` (absent, or with
/// `options.force` an earlier export).
pub fn export_tileset(
    archive: &Path,
    out: &Path,
    options: &TilesetExportOptions,
) -> Result<TilesetExportSummary, WebError> {
    let reader = Archive::open(archive).map_err(protrude::Error::from)?;
    let meta = reader.meta().clone();
    let archive_bytes = reader.file_len();
    drop(reader);
    // Planned as the page will plan it: WebGPU's default layers, the page's cache.
    let layers = wgpu::Limits::default().max_texture_array_layers;
    let plan = StreamPlan::new(&meta, archive, PAGE_CACHE_MIB << 20, layers)?;
    let (overview, _) = open_overview(archive, OVERVIEW_SIDE)?;
    let named: Vec<ViewJson> = views::NAMES
        .iter()
        .filter_map(|&name| streamed_view(archive, &overview, name).ok().map(|c| view_json(name, c)))
        .collect();
    let camera = streamed_view(archive, &overview, views::NAMES[0])?;
    prepare_folder(out, options.force)?;
    let mut w = Writer { root: out.to_owned(), files: 0, bytes: 0 };
    w.page()?;
    let upload = UploadPlan::streamed(&plan.shape);
    let methods = w.methods(&[Method::ProtrudedExact], &[("STREAMED", 1.0)])?;
    let light: LightJson = w.light()?;
    let textures = slot_textures(&mut w, &upload, &meta)?;
    let base = meta.base()?;
    let top = height_value(meta.height_range[1]);
    let uniform_scene = UniformScene {
        base,
        height_scale: meta.height_scale,
        top: top * meta.height_scale,
        iteration_cap: upload.iteration_cap(),
    };
    let size = ImageSize::new(super::DEFAULT_SIZE[0], super::DEFAULT_SIZE[1])?;
    let frame = FrameUniforms::new(uniform_scene, &camera, size, Method::ProtrudedExact, &RenderSettings::default());
    let layout = Layout::new(bytemuck::bytes_of(&frame), bytemuck::bytes_of(&upload.tiles))?;
    let (archive_url, copied) = match &options.archive {
        ArchiveAt::Url(url) => (url.clone(), false),
        ArchiveAt::Beside => place_beside(archive, out, &mut w)?,
    };
    let settings = RenderSettings::default();
    let (across, down) = meta.level_tiles(0);
    let json = SceneJson {
        format: 1,
        name: meta.name.clone(),
        attribution: meta.attribution.clone(),
        base_min: meta.base_min,
        base_max: meta.base_max,
        height_scale: meta.height_scale,
        max_value: top,
        heightmap_size: [meta.width, meta.height],
        bounds_min: [meta.base_min[0], meta.base_min[1], 0.0],
        bounds_max: [meta.base_max[0], meta.base_max[1], top * meta.height_scale],
        ground_tiles: [across, down],
        ground_tile_count: across * down,
        tile_texels: [meta.tile_side; 2],
        linear_steps: settings.march.linear_steps,
        binary_steps: settings.march.binary_steps,
        default_method: Method::ProtrudedExact.name(),
        max_extension: protrude::overflow::MAX_EXTENSION,
        methods,
        models: None,
        light,
        filters: protrude::TextureFilter::ALL.iter().map(|&f| (f.name(), filter_code(f))).collect(),
        views: named,
        layout,
        textures,
        mesh: Vec::new(),
        tileset: Some(TilesetJson {
            archive: archive_url.clone(),
            archive_bytes,
            meta: meta.clone(),
            slot_bytes: plan.slot_bytes,
            cache_mib: PAGE_CACHE_MIB,
            max_error_px: DEFAULT_MAX_ERROR_PX,
            pinned_levels: PINNED_LEVELS,
            tile_count: plan.tiles,
            colour_apron: COLOR_APRON,
        }),
    };
    w.scene_json(&json)?;
    Ok(TilesetExportSummary { files: w.files, bytes: w.bytes, archive_url, copied, tiles: (across, down, meta.levels) })
}

/// The ground textures of a streamed tileset: their formats and layer sizes, with the
/// layers of the page's default cache (the page makes its own count from its cache and
/// its adapter); nothing to download but the facade atlas.
fn slot_textures(w: &mut Writer, plan: &UploadPlan, meta: &TilesetMeta) -> Result<TexturesJson, WebError> {
    let slots = |t: protrude_gpu::upload_plan::TexturePlan| -> Result<TextureJson, WebError> {
        Ok(TextureJson {
            format: texture_format(t.format)?,
            encoding: "slots",
            size: [t.layer_size[0], t.layer_size[1], t.layers],
            files: Vec::new(),
            mip_levels: t.mip_levels,
        })
    };
    let (across, down) = meta.level_tiles(0);
    Ok(TexturesJson {
        heightmap: slots(plan.heightmap())?,
        color: slots(plan.color_texture())?,
        facade_map: slots(plan.facade_map())?,
        facade_atlas: w.facade_atlas(plan)?,
        distance: TextureJson {
            format: texture_format(protrude_gpu::upload_plan::DISTANCE_FORMAT)?,
            encoding: "none",
            size: [1, 1, 1],
            files: Vec::new(),
            mip_levels: 1,
        },
        tile_table: Some(TextureJson {
            format: "r32uint".into(),
            encoding: "tile-table",
            size: [across, down, 1],
            files: Vec::new(),
            mip_levels: 1,
        }),
    })
}

/// Puts the archive beside the page under its own name: a hard link, or a copy where
/// the output folder is on another file system. Returns its URL and whether it was
/// copied.
fn place_beside(archive: &Path, out: &Path, w: &mut Writer) -> Result<(String, bool), WebError> {
    let name = archive.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "tiles.pmtiles".into());
    let to: PathBuf = out.join(&name);
    let copied = match std::fs::hard_link(archive, &to) {
        Ok(()) => false,
        Err(_) => {
            std::fs::copy(archive, &to).map_err(|source| WebError::Io {
                doing: "copying",
                path: to.clone(),
                source,
            })?;
            true
        }
    };
    w.files += 1;
    Ok((name, copied))
}
