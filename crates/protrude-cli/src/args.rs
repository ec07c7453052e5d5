//! Options shared by the commands, and how they become a scene, a camera and a GPU.

use anyhow::{bail, Context, Result};
use clap::Args;
use glam::Vec3;
use protrude::{Camera, DebugView, ImageSize, Lighting, MarchSettings, RenderSettings, Scene, SteepSettings, Sun};
use protrude_gpu::stream::{DEFAULT_CACHE_MIB, DEFAULT_MAX_ERROR_PX};
use protrude_gpu::{
    AdapterPreference, Backend, GpuContext, GpuScene, Renderer, StreamFrame, StreamOptions, TileStream,
};
use protrude_gpu::{Tiling, Uploads};
use std::path::{Path, PathBuf};

/// Which scene, at which height scale.
#[derive(Args, Clone, Debug, Default)]
pub struct SceneArgs {
    /// A built-in scene (box, block, city), a TOML scene file, a tileset (.pmtiles, small
    /// enough to draw whole), or a greyscale heightmap PNG (default: city for render and
    /// view, box for compare).
    #[arg(long)]
    pub scene: Option<String>,
    /// With `--scene city`: the generated city of N x N km (each square kilometre a
    /// district of its own), where it fits one upload (N up to 16); larger ones are
    /// built as tilesets with `protrude tiles build city --city-km N`.
    #[arg(long, value_name = "N")]
    pub city_km: Option<u32>,
    /// World height of a heightmap value of 1 (default: the scene's own).
    #[arg(long, allow_negative_numbers = true)]
    pub height_scale: Option<f32>,
    /// A glTF 2.0 model (.glb or .gltf) to stand in the scene, FILE[@X,Y,Z[,SCALE]]:
    /// its origin at world X,Y,Z (default: the centre of the base polygon, on the
    /// ground), scaled from metres by SCALE. Repeatable. `--mesh` is its old name,
    /// kept as an alias for one release.
    #[arg(long = "model", visible_alias = "mesh", value_name = "FILE[@X,Y,Z[,SCALE]]", allow_hyphen_values = true)]
    pub models: Vec<String>,
    /// Up to N cars (models built in code) standing along the street of the street
    /// view, where their footprint is open ground, the scene's units taken as metres
    /// (as in the city and imported scenes).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub street_cars: usize,
}

impl SceneArgs {
    /// Loads and validates the scene, `default` (a built-in's name) unless one was
    /// named, with the `--model` models standing in it.
    pub fn load(&self, default: &str) -> Result<Scene> {
        let mut scene = self.load_surface(default)?;
        add_models(&mut scene, &self.models)?;
        if self.street_cars > protrude::model::props::MAX_STREET_CARS {
            bail!("--street-cars {}: at most {} cars", self.street_cars, protrude::model::props::MAX_STREET_CARS);
        }
        for car in protrude::model::props::street_cars(&scene, self.street_cars, 1.0) {
            scene.add_model(car)?;
        }
        Ok(scene)
    }

    /// The scene without models.
    fn load_surface(&self, default: &str) -> Result<Scene> {
        if let Some(km) = self.city_km {
            let name = self.scene.as_deref().unwrap_or(default);
            if name != "city" {
                bail!("--city-km goes with --scene city, not '{name}'");
            }
            let city =
                protrude::builtin::city::CityRegion::new(protrude::builtin::city::DEFAULT_SEED, km, self.height_scale)?;
            return Ok(city.scene()?);
        }
        Ok(protrude::open_scene(self.scene.as_deref().unwrap_or(default), self.height_scale)?)
    }
}

/// The name `figures` and `bench` give the scene imported from the shipped
/// OpenStreetMap extract (`protrude_osm::shipped`).
pub const HELSINKI: &str = "helsinki";

/// A scene by name or path ([`protrude::open_scene`], at its own height scale), or
/// [`HELSINKI`]: the shipped extract, imported at the default options.
pub fn open_named_scene(name: &str) -> Result<Scene> {
    if name == HELSINKI {
        return protrude_osm::shipped::helsinki_scene().context("importing Helsinki");
    }
    Ok(protrude::open_scene(name, None)?)
}

/// Reads each `FILE[@X,Y,Z[,SCALE]]` of `specs` and stands it in `scene`.
pub fn add_models(scene: &mut Scene, specs: &[String]) -> Result<()> {
    let centre = ((scene.base.min + scene.base.max) * 0.5).extend(0.0);
    for spec in specs {
        let placement = protrude::ModelPlacement::parse(spec)?;
        let model = protrude_gltf::load_placed(&placement, centre)?;
        scene.add_model(model)?;
    }
    Ok(())
}

/// Where the camera is and how large the image.
#[derive(Args, Clone, Debug, Default)]
pub struct CameraArgs {
    /// A named view of the scene: default (from above, south-south-east), close (half as
    /// far, over the north-east quarter), corner (the default view slid toward the
    /// north-east corner until a quarter of the scene is in view), street (an
    /// eye 1.5 storeys above the longest street, looking along it), courtyard (standing
    /// in an enclosed yard, looking up at a wall), or one of the standard views
    /// head-on, oblique, grazing, across-border, diagonal, or far (the whole scene from
    /// far away, low and oblique: where textures alias). --eye, --target and --fov
    /// replace its parts.
    #[arg(long, default_value = "default")]
    pub view: String,
    /// Eye position X,Y,Z (default: the named view's).
    #[arg(long, allow_hyphen_values = true)]
    pub eye: Option<String>,
    /// Point looked at X,Y,Z.
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<String>,
    /// Vertical field of view in degrees.
    #[arg(long, allow_negative_numbers = true)]
    pub fov: Option<f32>,
    /// Image size WxH.
    #[arg(long, default_value = "640x480")]
    pub size: String,
}

impl CameraArgs {
    /// The image size.
    pub fn size(&self) -> Result<ImageSize> {
        Ok(ImageSize::parse(&self.size)?)
    }

    /// The camera: the named view of the scene, with any option given replacing its part.
    pub fn camera(&self, scene: &Scene) -> Result<Camera> {
        self.camera_from(scene, protrude::views::by_name(scene, &self.view)?)
    }

    /// The camera of a streamed tileset (`path`, its overview `scene`): the named view
    /// as [`streamed_view`] finds it, with the options given.
    pub fn streamed_camera(&self, path: &Path, scene: &Scene) -> Result<Camera> {
        self.camera_from(scene, streamed_view(path, scene, &self.view)?)
    }

    /// `default` with the eye, target and field of view given, its near plane fitted to
    /// `scene`.
    fn camera_from(&self, scene: &Scene, default: Camera) -> Result<Camera> {
        let eye = self.eye.as_deref().map(|t| parse_vec3("--eye", t)).transpose()?.unwrap_or(default.eye);
        let target = self.target.as_deref().map(|t| parse_vec3("--target", t)).transpose()?.unwrap_or(default.target);
        let fov = self.fov.unwrap_or(default.fov_y_deg);
        let mut camera = Camera::new(eye, target, fov)?;
        let (min, max) = scene.bounds();
        camera.fit_near_plane(min, max);
        Ok(camera)
    }
}

fn parse_vec3(option: &str, text: &str) -> Result<Vec3> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != 3 {
        bail!("{option} '{text}': expected three numbers X,Y,Z");
    }
    let mut v = [0.0f32; 3];
    for (slot, part) in v.iter_mut().zip(&parts) {
        *slot = part.trim().parse().with_context(|| format!("{option} '{text}': '{part}' is not a number"))?;
        if !slot.is_finite() {
            bail!("{option} '{text}': '{part}' is not a finite number");
        }
    }
    Ok(Vec3::from(v))
}

/// The methods' settings.
#[derive(Args, Clone, Debug, Default)]
pub struct MarchArgs {
    /// Linear search steps (default 32).
    #[arg(long)]
    pub linear_steps: Option<u32>,
    /// Binary search steps (default 8).
    #[arg(long)]
    pub binary_steps: Option<u32>,
    /// Steep-wall threshold on b - a, in heightmap units (default 0.05; protruded-steep).
    #[arg(long, allow_negative_numbers = true)]
    pub delta: Option<f32>,
    /// A debug view instead of the scene: none, iterations (each pixel's search
    /// iterations as a heat map, with a legend under the image), or method (each pixel
    /// tinted by the way it was drawn: orange by a tile's mesh, blue by the exact walk;
    /// `hybrid`'s per-tile choice).
    #[arg(long, default_value = "none")]
    pub debug: String,
    /// The iteration count the heat map paints red (default 64).
    #[arg(long)]
    pub debug_scale: Option<f32>,
    /// Start the protruded methods' search at the top plane, as published, instead of
    /// where the ray first comes down to the tallest column of the block of the maximum
    /// pyramid under it (same image, more steps: to measure the difference).
    #[arg(long)]
    pub no_tile_bounds: bool,
    /// Draw every ground tile, also those outside the view (same image).
    #[arg(long)]
    pub no_culling: bool,
    /// Walk every protruded-exact pixel from the eye or the volume's box, without the
    /// pass that first walks each 8x8 block of pixels' rays together to where any of
    /// them may meet a column (same image, more steps: to measure the difference).
    #[arg(long)]
    pub no_beams: bool,
    /// How the found point's colour is read: mip (mip-mapped at the pixel's footprint
    /// on the found face, from ray differentials, so distant roofs and facades do not
    /// alias) or nearest (level 0 only, unfiltered, as before filtering); default mip.
    #[arg(long)]
    pub filter: Option<String>,
    /// `hybrid`'s cost model: a TOML file of its three costs, as `protrude bench`
    /// writes them for the device it ran on (`hybrid-costs.toml` in its --out);
    /// default: the costs measured on lavapipe.
    #[arg(long, value_name = "FILE")]
    pub hybrid_costs: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub light: LightArgs,
}

/// Sunlight: `--light`, `--sun`, `--no-shadows`.
#[derive(Args, Clone, Debug, Default)]
pub struct LightArgs {
    /// lit (sun, shadows where the method casts them, ambient light, a sky) or unlit
    /// (the texture's colour on black, the image of the geometry measurements;
    /// default for render, compare and bench; the viewer starts lit).
    #[arg(long)]
    pub light: Option<String>,
    /// The sun's azimuth (degrees clockwise from north, +y) and elevation (degrees
    /// above the horizon, more than 0), AZIMUTH,ELEVATION (default 225,35: a
    /// mid-afternoon sun in the south-west).
    #[arg(long, allow_hyphen_values = true)]
    pub sun: Option<String>,
    /// Lit, but cast no shadows.
    #[arg(long)]
    pub no_shadows: bool,
}

impl LightArgs {
    /// The lighting asked for; lit unless `--light unlit` where `lit_by_default`,
    /// else unlit unless `--light lit`.
    pub fn lighting(&self, lit_by_default: bool) -> Result<Lighting> {
        let lit = match self.light.as_deref() {
            None => lit_by_default,
            Some("lit") => true,
            Some("unlit") => false,
            Some(other) => bail!("--light '{other}': expected lit or unlit"),
        };
        let sun = match self.sun.as_deref() {
            None => Sun::AFTERNOON,
            Some(text) => Sun::parse(text).context("--sun")?,
        };
        Ok(Lighting { lit, sun, shadows: !self.no_shadows })
    }
}

impl MarchArgs {
    /// The validated settings.
    pub fn settings(&self) -> Result<RenderSettings> {
        let d = MarchSettings::default();
        let march = MarchSettings::new(
            self.linear_steps.unwrap_or(d.linear_steps),
            self.binary_steps.unwrap_or(d.binary_steps),
        )?;
        let mut steep = SteepSettings::default();
        if let Some(delta) = self.delta {
            steep.delta = delta;
        }
        let mut settings = RenderSettings {
            march,
            steep,
            tile_bounds: !self.no_tile_bounds,
            cull_tiles: !self.no_culling,
            beams: !self.no_beams,
            ..Default::default()
        };
        settings.debug = DebugView::parse(&self.debug)?;
        if let Some(scale) = self.debug_scale {
            settings.debug_scale = scale;
        }
        settings.light = self.light.lighting(false)?;
        if let Some(path) = &self.hybrid_costs {
            settings.hybrid = protrude::HybridCosts::read(path)?;
        }
        settings.filter = match &self.filter {
            None => protrude::TextureFilter::Mip,
            Some(name) => protrude::TextureFilter::parse(name)
                .map_err(|_| anyhow::anyhow!("--filter '{name}': expected nearest or mip"))?,
        };
        settings.validate()?;
        Ok(settings)
    }
}

/// Which GPU backend.
#[derive(Args, Clone, Debug, Default)]
pub struct GpuArgs {
    /// vulkan, gl, metal, dx12, cpu or auto (default: auto, which honours WGPU_BACKEND,
    /// and renders with the exact CPU tracer when there is no GPU adapter at all). cpu:
    /// the exact CPU tracer, no GPU (render, compare: the truth only, figures).
    #[arg(long)]
    pub backend: Option<String>,
    /// Side of a ground tile, in heightmap texels: the scene is drawn as one base
    /// polygon per tile, its textures one layer per tile (default 512; textures larger
    /// than the device allows are tiled whatever this says).
    #[arg(long)]
    pub tile_texels: Option<u32>,
}

impl GpuArgs {
    /// The tiling asked for.
    pub fn tiling(&self) -> Result<Tiling> {
        tiling(self.tile_texels)
    }

    /// Opens the renderer and says which adapter it uses (on stderr, so `--json`
    /// output stays clean).
    pub fn renderer(&self) -> Result<Renderer> {
        if self.is_cpu() {
            bail!("this command needs a GPU: --backend cpu is for render, compare and figures");
        }
        let backend = Backend::parse(self.backend.as_deref().unwrap_or("auto"))?;
        let ctx = GpuContext::new(backend, AdapterPreference::HighPerformance)?;
        eprintln!("adapter: {}", ctx.adapter_label);
        Ok(Renderer::new(ctx)?)
    }

    /// The GPU renderer, or `None` for the exact CPU tracer: when `--backend cpu` asks
    /// for it, or when `auto` finds no GPU adapter at all (said in one line on stderr).
    pub fn renderer_or_cpu(&self) -> Result<Option<Renderer>> {
        if self.is_cpu() {
            eprintln!("backend: the exact CPU tracer");
            return Ok(None);
        }
        match self.renderer() {
            Err(e) if self.backend.as_deref().is_none_or(|b| b.eq_ignore_ascii_case("auto")) && no_adapter(&e) => {
                eprintln!("no GPU adapter found: rendering with the exact CPU tracer instead");
                Ok(None)
            }
            other => other.map(Some),
        }
    }

    fn is_cpu(&self) -> bool {
        self.backend.as_deref().is_some_and(|b| b.eq_ignore_ascii_case("cpu"))
    }
}

fn no_adapter(e: &anyhow::Error) -> bool {
    matches!(e.downcast_ref::<protrude_gpu::error::GpuError>(), Some(protrude_gpu::error::GpuError::NoAdapter { .. }))
}

/// The tiling of `--tile-texels`, checked.
pub fn tiling(tile_texels: Option<u32>) -> Result<Tiling> {
    match tile_texels {
        None => Ok(Tiling::default()),
        Some(0) => bail!("--tile-texels must be at least 1"),
        Some(tile_texels) => Ok(Tiling { tile_texels }),
    }
}

/// Drawing a tileset streamed (issue 23): any size, from a tile cache of fixed size.
#[derive(Args, Clone, Debug)]
pub struct StreamArgs {
    /// Draw the tileset (--scene FILE.pmtiles) streamed: each tile at the coarsest level
    /// whose texels cover at most --max-error pixels, from a GPU tile cache of
    /// --cache-mib, with protruded-exact. Any size of tileset; without it a tileset is
    /// read whole, which only small ones allow.
    #[arg(long)]
    pub stream: bool,
    /// The GPU memory of the tile cache with --stream, MiB.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULT_CACHE_MIB)]
    pub cache_mib: u64,
    /// With --stream: the most pixels one texel of a drawn tile may cover (0: every tile
    /// in view at level 0, full resolution).
    #[arg(long, value_name = "PX", default_value_t = DEFAULT_MAX_ERROR_PX, allow_negative_numbers = true)]
    pub max_error: f32,
}

impl Default for StreamArgs {
    fn default() -> Self {
        StreamArgs { stream: false, cache_mib: DEFAULT_CACHE_MIB, max_error: DEFAULT_MAX_ERROR_PX }
    }
}

impl StreamArgs {
    /// The tileset to stream, if --stream was given: `scene` must name one.
    pub fn tileset(&self, scene: Option<&str>) -> Result<Option<PathBuf>> {
        if !self.stream {
            return Ok(None);
        }
        match scene {
            Some(s) if protrude::tileset::is_tileset_path(Path::new(s)) => Ok(Some(PathBuf::from(s))),
            Some(s) => bail!("--stream draws a tileset (.pmtiles), not '{s}'; build one with `protrude tiles build`"),
            None => bail!("--stream needs --scene FILE.pmtiles"),
        }
    }

    /// Refuses methods other than protruded-exact with --stream, before a GPU is opened.
    pub fn check_methods(&self, methods: &[protrude::Method]) -> Result<()> {
        if let Some(m) = methods.iter().find(|m| self.stream && **m != protrude::Method::ProtrudedExact) {
            bail!("--stream draws with protruded-exact, not {m}: the other methods read a scene uploaded whole");
        }
        Ok(())
    }

    /// The stream's options, checked.
    pub fn options(&self) -> Result<StreamOptions> {
        if !(self.max_error >= 0.0 && self.max_error.is_finite()) {
            bail!("--max-error {}: expected a number of pixels, 0 or more", self.max_error);
        }
        if self.cache_mib == 0 {
            bail!("--cache-mib must be at least 1");
        }
        Ok(StreamOptions { cache_bytes: self.cache_mib << 20, max_error_px: self.max_error, ..Default::default() })
    }
}

pub use protrude::tileset::OVERVIEW_SIDE;

/// [`protrude::tileset::streamed_view`].
pub fn streamed_view(path: &Path, overview: &Scene, view: &str) -> Result<Camera> {
    Ok(protrude::tileset::streamed_view(path, overview, view)?)
}

/// What `render` and `compare` draw: the scene, the camera, the methods' settings and
/// the GPU.
#[derive(Args, Clone, Debug, Default)]
pub struct DrawArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[command(flatten)]
    pub march: MarchArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub stream: StreamArgs,
}

/// The ground on the GPU: a scene uploaded whole, or a tileset streamed.
pub enum Ground {
    /// Uploaded whole.
    Whole(Box<GpuScene>),
    /// Streamed, with the report of the last frame it was made ready for.
    Streamed(Box<TileStream>, Option<StreamFrame>),
}

impl Ground {
    /// The scene to draw `camera` on an image of `size` with: a streamed tileset's tiles
    /// for that view loaded first (all of them: a complete frame).
    pub fn ready(&mut self, renderer: &Renderer, camera: &Camera, size: ImageSize) -> Result<&GpuScene> {
        match self {
            Ground::Whole(scene) => Ok(scene),
            Ground::Streamed(stream, report) => {
                let frame = stream.prepare(renderer.context(), camera, size, Uploads::Complete)?;
                for (key, why) in &frame.failures {
                    eprintln!(
                        "warning: tileset {}: tile {}/{} of level {} drawn from its ancestor: {why}",
                        stream.path().display(),
                        key.x,
                        key.y,
                        key.level
                    );
                }
                *report = Some(frame);
                Ok(stream.scene())
            }
        }
    }

    /// The stream and its last frame's report, where the ground is streamed.
    pub fn streamed(&self) -> Option<(&TileStream, Option<&StreamFrame>)> {
        match self {
            Ground::Whole(_) => None,
            Ground::Streamed(stream, report) => Some((stream, report.as_ref())),
        }
    }
}

/// What `render` and `compare` start from: the scene loaded and uploaded, the view
/// and the settings checked.
pub struct Prepared {
    /// The validated scene; for a streamed tileset its overview (the finest level that
    /// fits [`OVERVIEW_SIDE`]), which the views are chosen from.
    pub scene: Scene,
    /// The streamed tileset, where there is one.
    pub tileset: Option<PathBuf>,
    /// The image size.
    pub size: ImageSize,
    /// The camera.
    pub camera: Camera,
    /// The march and steep-wall settings.
    pub settings: RenderSettings,
    /// The renderer and the scene on the GPU, in the tiles asked for; `None` where the
    /// exact CPU tracer draws instead (see [`GpuArgs::renderer_or_cpu`]).
    pub gpu: Option<(Renderer, Ground)>,
}

impl Prepared {
    /// Loads (`default_scene` unless a scene was named), checks and uploads, in that
    /// order, so bad input is reported before a GPU is opened.
    pub fn new(args: &DrawArgs, default_scene: &str) -> Result<Self> {
        let tileset = args.stream.tileset(args.scene.scene.as_deref())?;
        let scene = match &tileset {
            Some(path) => {
                if !args.scene.models.is_empty() || args.scene.street_cars > 0 || args.scene.height_scale.is_some() {
                    bail!(
                        "--stream draws the tileset as built: --model, --street-cars and --height-scale do not apply"
                    );
                }
                protrude::tileset::open_overview(path, OVERVIEW_SIDE)?.0
            }
            None => args.scene.load(default_scene)?,
        };
        let size = args.camera.size()?;
        let camera = match &tileset {
            Some(path) => args.camera.streamed_camera(path, &scene)?,
            None => args.camera.camera(&scene)?,
        };
        let settings = args.march.settings()?;
        let tiling = args.gpu.tiling()?;
        let options = args.stream.options()?;
        let gpu = match (args.gpu.renderer_or_cpu()?, &tileset) {
            (Some(renderer), Some(path)) => {
                let stream = renderer.open_stream(path, options)?;
                Some((renderer, Ground::Streamed(Box::new(stream), None)))
            }
            (Some(renderer), None) => {
                let gpu_scene = renderer.upload_tiled(&scene, tiling)?;
                Some((renderer, Ground::Whole(Box::new(gpu_scene))))
            }
            (None, Some(_)) => bail!("--stream draws on a GPU; the exact CPU tracer draws a tileset whole"),
            (None, None) => None,
        };
        Ok(Prepared { scene, tileset, size, camera, settings, gpu })
    }
}

/// The most rays per pixel along each axis `--truth-samples` accepts (256 a pixel).
pub const MAX_TRUTH_SAMPLES: u32 = 16;

/// `--truth-samples`, checked: 1 to [`MAX_TRUTH_SAMPLES`].
pub fn truth_samples(n: u32) -> Result<u32> {
    if !(1..=MAX_TRUTH_SAMPLES).contains(&n) {
        bail!("--truth-samples {n}: expected 1 to {MAX_TRUTH_SAMPLES} rays per pixel along each axis");
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    /// The scene options alone, as a command parses them.
    #[derive(Parser)]
    struct SceneOnly {
        #[command(flatten)]
        scene: SceneArgs,
    }

    fn models(args: &[&str]) -> Vec<String> {
        SceneOnly::try_parse_from(std::iter::once("protrude").chain(args.iter().copied())).unwrap().scene.models
    }

    #[test]
    fn model_and_its_old_name_mesh_parse_alike() {
        let spec = "car.glb@1,-2,0,0.5";
        assert_eq!(models(&["--model", spec]), models(&["--mesh", spec]));
        assert_eq!(models(&["--model", "a.glb", "--mesh", "b.gltf"]), ["a.glb", "b.gltf"]);
        assert_eq!(models(&["--mesh=-x.glb"]), ["-x.glb"]);
    }

    #[test]
    fn the_help_names_mesh_as_an_alias_of_model() {
        let help = SceneOnly::command().render_long_help().to_string();
        assert!(help.contains("--model <FILE[@X,Y,Z[,SCALE]]>"), "{help}");
        assert!(help.contains("[alias: --mesh]") && help.contains("kept as an alias for one release"), "{help}");
    }
}
