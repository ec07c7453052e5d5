//! `protrude web`'s exporter: a scene and the renderer's own shaders as a static site.
//!
//! The site holds `index.html` and the page's ES modules (embedded in this crate), the
//! method shaders resolved once by the renderer's `#import` resolver
//! ([`protrude_gpu::shaders::resolve`], nothing hand-copied), `scene.json` (the scene's
//! size, tiling, height scale, attribution, views, methods and the [`Layout`]), and
//! the textures exactly as the renderer uploads them, from the renderer's own upload
//! plan ([`UploadPlan`], computed for WebGPU's default limits without opening a
//! device), one PNG per array layer:
//!
//! | texture | PNG | texels |
//! |---|---|---|
//! | heightmap with its pyramid (`r32float`) | RGBA 8-bit | each texel's f32, little-endian, in r, g, b, a |
//! | colour, facade map, facade atlas (`rgba8unorm`) | RGBA 8-bit | as stored |
//! | distance field (`r8unorm`, 3D) | grey 8-bit | slices stacked downward |
//!
//! The `mesh` method's chunks go as little-endian vertex and index buffers, zlib
//! compressed (`mesh/N.vertices.zlib`, `mesh/N.indices.zlib`), fetched only when the
//! page first draws that method. The page decodes the PNGs itself (no colour
//! management, no premultiplication), so the bytes it uploads are Rust's.

use crate::error::WebError;
use crate::layout::{geometry_name, texture_format, Layout};
use glam::Vec3;
use protrude::mesh::{ColumnMesh, MeshLimits};
use protrude::{views, Camera, ImageSize, Method, RenderSettings, Scene};
use protrude_gpu::beams;
use protrude_gpu::distance_field::DistanceField;
use protrude_gpu::shaders;
use protrude_gpu::tiles::TileGrid;
use protrude_gpu::uniforms::{filter_code, light_bits, FrameUniforms};
use protrude_gpu::upload_plan::{facade_map_of, TexturePlan, DISTANCE_FORMAT};
use protrude_gpu::{pyramid, AdapterPreference, Backend, GpuContext, TileLimits, Tiling, UploadPlan};
use serde::Serialize;

pub mod tileset;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The page's files, embedded in the binary.
pub const PAGE_FILES: &[(&str, &str)] = &[
    ("index.html", include_str!("../../web/index.html")),
    ("app.js", include_str!("../../web/app.js")),
    ("camera.js", include_str!("../../web/camera.js")),
    ("uniforms.js", include_str!("../../web/uniforms.js")),
    ("png.js", include_str!("../../web/png.js")),
    ("lod.js", include_str!("../../web/lod.js")),
    ("stream.js", include_str!("../../web/stream.js")),
    ("pmtiles.js", include_str!("../../web/pmtiles.js")),
    ("tile.js", include_str!("../../web/tile.js")),
    ("inflate.js", include_str!("../../web/inflate.js")),
];

/// The size the defaults in `scene.json` are packed for (the page repacks every
/// frame for its own size).
const DEFAULT_SIZE: [u32; 2] = [640, 480];

/// How to export.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExportOptions {
    /// Replace an earlier export in the output folder.
    pub force: bool,
    /// The ground's tiling (the page uses the same grids).
    pub tiling: Tiling,
}

/// What an export wrote.
#[derive(Clone, Debug)]
pub struct ExportSummary {
    /// Files written.
    pub files: usize,
    /// Their bytes.
    pub bytes: u64,
    /// The ground's tiles across and down.
    pub ground_tiles: [u32; 2],
}

/// The methods the page draws: all but `hybrid`, whose frame is two passes with a copy
/// of the hit target between them (`protrude_gpu::hybrid`); the page draws one pass a
/// frame.
pub fn page_methods() -> Vec<Method> {
    Method::ALL.iter().copied().filter(|&m| m != Method::Hybrid).collect()
}

/// The texture limits the page plans for: WebGPU's defaults, what every browser gives,
/// so the tiles planned here are tiles the page can create.
pub fn web_limits() -> TileLimits {
    TileLimits::of(&wgpu::Limits::default())
}

/// Opens a device whose texture limits are WebGPU's defaults ([`web_limits`]): a
/// native renderer on it tiles a scene as the page does, so the two draw the same
/// tiles (the browser test's native twin).
pub fn web_context(backend: Backend) -> Result<GpuContext, WebError> {
    let web = wgpu::Limits::default();
    Ok(GpuContext::with_limits(backend, AdapterPreference::Software, |l| {
        l.max_texture_dimension_2d = l.max_texture_dimension_2d.min(web.max_texture_dimension_2d);
        l.max_texture_dimension_3d = l.max_texture_dimension_3d.min(web.max_texture_dimension_3d);
        l.max_texture_array_layers = l.max_texture_array_layers.min(web.max_texture_array_layers);
        l.max_buffer_size = l.max_buffer_size.min(web.max_buffer_size);
    })?)
}

/// Writes the site of `scene` into `out` (which must not exist, unless
/// `options.force` and it holds an earlier export).
pub fn export(scene: &Scene, out: &Path, options: ExportOptions) -> Result<ExportSummary, WebError> {
    prepare_folder(out, options.force)?;
    export_into(scene, out, options.tiling)
}

/// [`export`] into a folder that may exist.
pub fn export_into(scene: &Scene, out: &Path, tiling: Tiling) -> Result<ExportSummary, WebError> {
    let plan = UploadPlan::new(scene, tiling, web_limits())?;
    let mut w = Writer { root: out.to_owned(), files: 0, bytes: 0 };
    w.page()?;
    let textures = write_textures(&mut w, scene, &plan)?;
    let mesh = write_mesh(&mut w, scene, &plan)?;
    let methods = w.methods(&page_methods(), &[])?;
    let models = write_models(&mut w, scene)?;
    let light = w.light()?;
    let camera = views::default_view(scene);
    let size = ImageSize::new(DEFAULT_SIZE[0], DEFAULT_SIZE[1])?;
    let frame =
        FrameUniforms::new(plan.uniform_scene(scene), &camera, size, Method::DEFAULT, &RenderSettings::default());
    let layout = Layout::new(bytemuck::bytes_of(&frame), bytemuck::bytes_of(&plan.tiles))?;
    let (min, max) = scene.bounds();
    let settings = RenderSettings::default();
    let json = SceneJson {
        format: 1,
        name: scene.name.clone(),
        attribution: scene.attribution.clone(),
        base_min: scene.base.min.to_array(),
        base_max: scene.base.max.to_array(),
        height_scale: scene.height_scale(),
        max_value: scene.heightfield.max_value(),
        heightmap_size: [scene.heightfield.width(), scene.heightfield.height()],
        bounds_min: min.to_array(),
        bounds_max: max.to_array(),
        ground_tiles: plan.height.counts(),
        ground_tile_count: plan.height.tile_count(),
        tile_texels: plan.height.tile,
        linear_steps: settings.march.linear_steps,
        binary_steps: settings.march.binary_steps,
        default_method: Method::DEFAULT.name(),
        max_extension: protrude::overflow::MAX_EXTENSION,
        methods,
        models,
        light,
        filters: protrude::TextureFilter::ALL.iter().map(|&f| (f.name(), filter_code(f))).collect(),
        views: named_views(scene),
        layout,
        textures,
        mesh,
        tileset: None,
    };
    w.scene_json(&json)?;
    Ok(ExportSummary { files: w.files, bytes: w.bytes, ground_tiles: plan.height.counts() })
}

/// Checks the output folder: absent, or (with `force`) an earlier export, removed.
fn prepare_folder(out: &Path, force: bool) -> Result<(), WebError> {
    if !out.exists() {
        return Ok(());
    }
    if !force {
        return Err(WebError::OutputExists(out.to_owned()));
    }
    let is_export = out.join("scene.json").is_file() && out.join("index.html").is_file();
    let is_empty = std::fs::read_dir(out).map(|mut d| d.next().is_none()).unwrap_or(false);
    if !(is_export || is_empty) {
        return Err(WebError::Io {
            doing: "refusing to replace",
            path: out.to_owned(),
            source: std::io::Error::other("it exists and is not an earlier export"),
        });
    }
    std::fs::remove_dir_all(out).map_err(|source| WebError::Io { doing: "removing", path: out.to_owned(), source })
}

/// The named views the page offers: every name `--view` accepts
/// ([`views::NAMES`]) that forms an image of this scene, the default first.
fn named_views(scene: &Scene) -> Vec<ViewJson> {
    views::NAMES.iter().filter_map(|&name| views::by_name(scene, name).ok().map(|c| view_json(name, c))).collect()
}

fn view_json(name: &str, c: Camera) -> ViewJson {
    ViewJson { name: name.to_owned(), eye: c.eye.to_array(), target: c.target.to_array(), fov: c.fov_y_deg }
}

/// Writes every texture's layers, as `plan` uploads them; says where they went.
fn write_textures(w: &mut Writer, scene: &Scene, plan: &UploadPlan) -> Result<TexturesJson, WebError> {
    let hf = &scene.heightfield;
    let ground = plan.height;
    // Each layer: the tile's heights with its maximum pyramid beside them (pyramid.rs).
    let heightmap = w.layers("heightmap", &plan.heightmap(), "f32-rgba8", &ground, |layer| {
        let texels = pyramid::tile_layer(&ground, hf.values(), layer);
        let [lw, lh] = plan.heightmap().layer_size;
        let bytes: Vec<u8> = texels.iter().flat_map(|v| v.to_le_bytes()).collect();
        Png::Rgba8 { width: lw, height: lh, bytes }
    })?;
    let color_grid = plan.color;
    let color = w.layers("color", &plan.color_texture(), "rgba8", &color_grid, |layer| {
        let [lw, lh] = color_grid.layer_size();
        let bytes = color_grid.layer_texels(scene.texture.texels(), layer).into_iter().flatten().collect();
        Png::Rgba8 { width: lw, height: lh, bytes }
    })?;
    let map = facade_map_of(scene);
    let facade_grid = plan.facade;
    let facade_map = w.layers("facade-map", &plan.facade_map(), "rgba8", &facade_grid, |layer| {
        let [lw, lh] = facade_grid.layer_size();
        let bytes = facade_grid.layer_texels(map.texels(), layer).into_iter().flatten().collect();
        Png::Rgba8 { width: lw, height: lh, bytes }
    })?;
    let facade_atlas = w.facade_atlas(plan)?;
    // The distance method's field, for the scene's own height scale (the native
    // renderer rebuilds it when the scale changes; the page keeps this one).
    let field = DistanceField::build(hf, scene.base.size(), scene.height_scale(), false);
    let [dw, dh, dd] = field.dims;
    let distance = TextureJson {
        format: texture_format(DISTANCE_FORMAT)?,
        encoding: "grey8-slices",
        size: field.dims,
        files: vec![w.png("textures/distance.png", Png::Grey8 { width: dw, height: dh * dd, bytes: field.texels })?],
        mip_levels: 1,
    };
    Ok(TexturesJson { heightmap, color, facade_map, facade_atlas, distance, tile_table: None })
}

/// Writes the scene's models (their shader and vertices), if it has any.
fn write_models(w: &mut Writer, scene: &Scene) -> Result<Option<ModelsJson>, WebError> {
    let vertices = protrude_gpu::models::vertices(scene.models());
    if vertices.is_empty() {
        return Ok(None);
    }
    let text = shaders::resolve(MODELS_SHADER)?;
    w.write(&format!("shaders/{MODELS_SHADER}"), text.as_bytes())?;
    let file = "models/vertices.zlib".to_string();
    w.write(&file, &zlib(&file, bytemuck::cast_slice(&vertices))?)?;
    Ok(Some(ModelsJson {
        shader: format!("shaders/{MODELS_SHADER}"),
        vertex: "vs_model",
        fragment: "fs_model",
        vertices: file,
        vertex_count: vertices.len() as u32,
    }))
}

/// Writes the `mesh` method's chunks, one per ground tile.
fn write_mesh(w: &mut Writer, scene: &Scene, plan: &UploadPlan) -> Result<Vec<MeshChunkJson>, WebError> {
    let limits = MeshLimits {
        max_bytes: protrude_gpu::mesh::MESH_BYTE_BUDGET,
        max_buffer_bytes: wgpu::Limits::default().max_buffer_size,
    };
    let mesh = ColumnMesh::build(&scene.heightfield, plan.height.tile, limits)?;
    mesh.chunks
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let vertices = format!("mesh/{i}.vertices.zlib");
            let indices = format!("mesh/{i}.indices.zlib");
            w.write(&vertices, &zlib(&vertices, bytemuck::cast_slice(&c.vertices))?)?;
            let index_bytes: Vec<u8> = c.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
            w.write(&indices, &zlib(&indices, &index_bytes)?)?;
            Ok(MeshChunkJson { vertices, indices, index_count: c.indices.len() as u32 })
        })
        .collect()
}

/// `bytes` zlib-compressed, fast (the city's 122 MB of mesh become 32 MB in a second
/// or two; the best level saves a fifth more at five times the time).
fn zlib(name: &str, bytes: &[u8]) -> Result<Vec<u8>, WebError> {
    use std::io::Write;
    let mut enc = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(bytes).and_then(|_| enc.finish()).map_err(|source| WebError::Io {
        doing: "compressing",
        path: PathBuf::from(name),
        source,
    })
}

/// An image to write as PNG.
enum Png {
    Rgba8 { width: u32, height: u32, bytes: Vec<u8> },
    Grey8 { width: u32, height: u32, bytes: Vec<u8> },
}

/// Writes files under the site's root and counts them.
struct Writer {
    root: PathBuf,
    files: usize,
    bytes: u64,
}

impl Writer {
    /// Writes the page's own files.
    fn page(&mut self) -> Result<(), WebError> {
        for (name, text) in PAGE_FILES {
            self.write(name, text.as_bytes())?;
        }
        Ok(())
    }

    /// Writes the shaders of `methods` (each file once, resolved by the renderer's
    /// `#import` resolver) and says how the page draws each; `constants` are added to
    /// every method's pipeline constants.
    fn methods(&mut self, methods: &[Method], constants: &[(&'static str, f64)]) -> Result<Vec<MethodJson>, WebError> {
        let mut files = BTreeMap::new();
        for &m in methods {
            let shader = shaders::method_shader(m);
            if !files.contains_key(shader.file) {
                let text = shaders::resolve(shader.file)?;
                self.write(&format!("shaders/{}", shader.file), text.as_bytes())?;
                files.insert(shader.file, format!("shaders/{}", shader.file));
            }
        }
        Ok(methods
            .iter()
            .map(|&m| {
                let s = shaders::method_shader(m);
                MethodJson {
                    name: m.name(),
                    shader: files[s.file].clone(),
                    geometry: geometry_name(s.geometry),
                    vertex: s.vertex,
                    fragment: s.fragment,
                    aux: s.aux.map(|(v, f)| [v, f]),
                    aux_faces: m.uses_aux_faces(),
                    depth_based: m.is_depth_based(),
                    constants: s.constants.iter().chain(constants).map(|&(k, v)| (k, v)).collect(),
                    beams: (m == Method::ProtrudedExact).then_some(BeamsJson {
                        entry: beams::ENTRY_POINT,
                        fragment: beams::FRAGMENT,
                        block: beams::BEAM_BLOCK,
                        workgroup: beams::WORKGROUP,
                    }),
                }
            })
            .collect())
    }

    /// Writes the sky's shader and says how the page lights a frame.
    fn light(&mut self) -> Result<LightJson, WebError> {
        let sky_text = shaders::resolve(SKY_SHADER)?;
        self.write(&format!("shaders/{SKY_SHADER}"), sky_text.as_bytes())?;
        let lit = protrude::Lighting::lit(protrude::light::Sun::AFTERNOON);
        let unshadowed = light_bits(&protrude::Lighting { shadows: false, ..lit });
        Ok(LightJson {
            lit: unshadowed,
            shadows: light_bits(&lit) & !unshadowed,
            sun: [lit.sun.azimuth, lit.sun.elevation],
            sky: SkyJson { shader: format!("shaders/{SKY_SHADER}"), vertex: "vs_sky", fragment: "fs_sky" },
        })
    }

    /// Writes the facade atlas (one texture, not tiled) as `plan` uploads it.
    fn facade_atlas(&mut self, plan: &UploadPlan) -> Result<TextureJson, WebError> {
        let atlas = protrude::facade::facade_atlas();
        let png = Png::Rgba8 {
            width: atlas.width(),
            height: atlas.height(),
            bytes: atlas.texels().iter().flatten().copied().collect(),
        };
        Ok(TextureJson {
            format: texture_format(plan.facade_atlas().format)?,
            encoding: "rgba8",
            size: [atlas.width(), atlas.height(), 1],
            files: vec![self.png("textures/facade-atlas.png", png)?],
            mip_levels: plan.facade_atlas().mip_levels,
        })
    }

    /// Writes `scene.json`.
    fn scene_json(&mut self, json: &SceneJson) -> Result<(), WebError> {
        let text = serde_json::to_string_pretty(json).map_err(|e| WebError::Layout(e.to_string()))?;
        self.write("scene.json", text.as_bytes())
    }

    fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), WebError> {
        let path = self.root.join(name);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|source| WebError::Io {
                doing: "creating",
                path: dir.to_owned(),
                source,
            })?;
        }
        std::fs::write(&path, bytes).map_err(|source| WebError::Io { doing: "writing", path, source })?;
        self.files += 1;
        self.bytes += bytes.len() as u64;
        Ok(())
    }

    /// Writes a PNG; returns its name in the site.
    fn png(&mut self, name: &str, png: Png) -> Result<String, WebError> {
        let path = self.root.join(name);
        let failed = |e: image::ImageError| WebError::Image { path: path.clone(), message: e.to_string() };
        let mut buf = std::io::Cursor::new(Vec::new());
        let wrong = || WebError::Image { path: path.clone(), message: "texel count does not match the size".into() };
        match png {
            Png::Rgba8 { width, height, bytes } => image::RgbaImage::from_raw(width, height, bytes)
                .ok_or_else(wrong)?
                .write_to(&mut buf, image::ImageFormat::Png)
                .map_err(failed)?,
            Png::Grey8 { width, height, bytes } => image::GrayImage::from_raw(width, height, bytes)
                .ok_or_else(wrong)?
                .write_to(&mut buf, image::ImageFormat::Png)
                .map_err(failed)?,
        }
        self.write(name, &buf.into_inner())?;
        Ok(name.to_owned())
    }

    /// Writes one PNG per layer of a tiled texture of `plan`, one layer per tile of
    /// `grid`.
    fn layers(
        &mut self,
        stem: &str,
        plan: &TexturePlan,
        encoding: &'static str,
        grid: &TileGrid,
        png_of: impl Fn(u32) -> Png,
    ) -> Result<TextureJson, WebError> {
        let files = (0..grid.tile_count())
            .map(|layer| self.png(&format!("textures/{stem}-{layer}.png"), png_of(layer)))
            .collect::<Result<Vec<_>, _>>()?;
        let [w, h] = plan.layer_size;
        Ok(TextureJson {
            format: texture_format(plan.format)?,
            encoding,
            size: [w, h, plan.layers],
            files,
            mip_levels: plan.mip_levels,
        })
    }
}

/// The models' shader file (`protrude_gpu`'s `shaders/models.wgsl`).
const MODELS_SHADER: &str = "models.wgsl";

/// The sky's shader file (`protrude_gpu`'s `shaders/sky.wgsl`).
const SKY_SHADER: &str = "sky.wgsl";

/// `scene.json`.
#[derive(Serialize)]
struct SceneJson {
    format: u32,
    name: String,
    attribution: Option<String>,
    base_min: [f32; 2],
    base_max: [f32; 2],
    height_scale: f32,
    max_value: f32,
    heightmap_size: [u32; 2],
    bounds_min: [f32; 3],
    bounds_max: [f32; 3],
    ground_tiles: [u32; 2],
    ground_tile_count: u32,
    tile_texels: [u32; 2],
    linear_steps: u32,
    binary_steps: u32,
    default_method: &'static str,
    max_extension: f32,
    methods: Vec<MethodJson>,
    /// The scene's models, drawn after the method by depth, if it has any.
    models: Option<ModelsJson>,
    light: LightJson,
    /// The `texture_filter` uniform's codes by name (`uniforms::filter_code`).
    filters: BTreeMap<&'static str, u32>,
    views: Vec<ViewJson>,
    layout: Layout,
    textures: TexturesJson,
    mesh: Vec<MeshChunkJson>,
    /// The tileset the page streams, for a tileset's page ([`tileset`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    tileset: Option<tileset::TilesetJson>,
}

/// What the page needs to light a frame as the renderer does: the `light` uniform's
/// bits (`uniforms::light_bits`), the default sun (azimuth, elevation in degrees), and
/// the sky's shader, drawn after the method where nothing was.
#[derive(Serialize)]
struct LightJson {
    lit: u32,
    shadows: u32,
    sun: [f32; 2],
    sky: SkyJson,
}

/// The models: their shader (`protrude_gpu`'s `shaders/models.wgsl`) and one
/// zlib-compressed buffer of every triangle's vertices (`layout.model_vertex`).
#[derive(Serialize)]
struct ModelsJson {
    shader: String,
    vertex: &'static str,
    fragment: &'static str,
    vertices: String,
    vertex_count: u32,
}

#[derive(Serialize)]
struct SkyJson {
    shader: String,
    vertex: &'static str,
    fragment: &'static str,
}

#[derive(Serialize)]
struct MethodJson {
    name: &'static str,
    shader: String,
    geometry: &'static str,
    vertex: &'static str,
    fragment: &'static str,
    aux: Option<[&'static str; 2]>,
    /// Draws the auxiliary faces (§3.2.2): `aux_edges` is the view's mask.
    aux_faces: bool,
    /// Reads the textures as repeating when asked (`repeat_textures`).
    depth_based: bool,
    constants: BTreeMap<&'static str, f64>,
    /// `protruded-exact`'s beams pass (protrude_gpu::beams): its compute entry point, the
    /// fragment stage that reads what it wrote, the block's side in pixels and the
    /// workgroup's side in blocks.
    #[serde(skip_serializing_if = "Option::is_none")]
    beams: Option<BeamsJson>,
}

#[derive(Serialize)]
struct BeamsJson {
    entry: &'static str,
    fragment: &'static str,
    block: u32,
    workgroup: u32,
}

#[derive(Serialize)]
struct ViewJson {
    name: String,
    eye: [f32; 3],
    target: [f32; 3],
    fov: f32,
}

#[derive(Serialize)]
struct TexturesJson {
    heightmap: TextureJson,
    color: TextureJson,
    facade_map: TextureJson,
    facade_atlas: TextureJson,
    distance: TextureJson,
    /// A streamed tileset's tile table ([`tileset`]): one `r32uint` texel per level-0
    /// tile, written by the page each frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    tile_table: Option<TextureJson>,
}

#[derive(Serialize)]
struct TextureJson {
    format: String,
    /// How its files are encoded (see the module docs); `slots` for a streamed
    /// tileset's ground, whose layers the page fills from the archive.
    encoding: &'static str,
    /// Width, height, and layers (or depth for the 3D field).
    size: [u32; 3],
    files: Vec<String>,
    /// Mip levels, level 0 included: the page builds levels 1 and below from each
    /// layer with the renderer's box filter (`protrude_gpu::mips::box_chain`), as the
    /// renderer does at upload, so they cost no download.
    mip_levels: u32,
}

#[derive(Serialize)]
struct MeshChunkJson {
    vertices: String,
    indices: String,
    index_count: u32,
}

/// A camera for the page's URL: `eye=x,y,z&target=x,y,z&fov=deg` (f32 values written
/// so that they parse back to the same bits).
pub fn camera_query(camera: &Camera) -> String {
    let v = |v: Vec3| format!("{},{},{}", v.x, v.y, v.z);
    format!("eye={}&target={}&fov={}", v(camera.eye), v(camera.target), camera.fov_y_deg)
}
