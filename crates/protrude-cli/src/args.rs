//! Options shared by the commands, and how they become a scene, a camera and a GPU.

use anyhow::{bail, Context, Result};
use clap::Args;
use glam::Vec3;
use protrude::{scenes, Camera, ImageSize, MarchSettings, RenderSettings, Scene, SteepSettings};
use protrude_gpu::{AdapterPreference, Backend, GpuContext, GpuScene, Renderer, Tiling};
use std::path::Path;

/// Which scene, at which height scale.
#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// A built-in scene (box, block, city), a TOML scene file, or a greyscale
    /// heightmap PNG.
    #[arg(long, default_value = "box")]
    pub scene: String,
    /// World height of a heightmap value of 1 (default: the scene's own).
    #[arg(long, allow_negative_numbers = true)]
    pub height_scale: Option<f32>,
}

impl Default for SceneArgs {
    fn default() -> Self {
        SceneArgs { scene: "box".into(), height_scale: None }
    }
}

impl SceneArgs {
    /// Loads and validates the scene.
    pub fn load(&self) -> Result<Scene> {
        if scenes::BUILTIN.contains(&self.scene.as_str()) {
            return Ok(scenes::builtin(&self.scene, self.height_scale)?);
        }
        let path = Path::new(&self.scene);
        let is_toml = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if !path.exists() {
            bail!(
                "scene '{}' is neither a built-in scene ({}) nor an existing file",
                self.scene,
                scenes::BUILTIN.join(", ")
            );
        }
        let mut scene = if is_toml {
            protrude::scene::file::load(path)?
        } else {
            protrude::scene::file::load_heightmap_scene(path, self.height_scale.unwrap_or(0.5))?
        };
        if let Some(s) = self.height_scale {
            scene.set_height_scale(s)?;
        }
        Ok(scene)
    }
}

/// Where the camera is and how large the image.
#[derive(Args, Clone, Debug, Default)]
pub struct ViewArgs {
    /// Eye position X,Y,Z (default: the scene's default view).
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

impl ViewArgs {
    /// The image size.
    pub fn size(&self) -> Result<ImageSize> {
        Ok(ImageSize::parse(&self.size)?)
    }

    /// The camera: the scene's default view, with any option given replacing its part.
    pub fn camera(&self, scene: &Scene) -> Result<Camera> {
        let default = protrude::views::default_view(scene);
        let eye = self.eye.as_deref().map(|t| parse_vec3("--eye", t)).transpose()?.unwrap_or(default.eye);
        let target = self.target.as_deref().map(|t| parse_vec3("--target", t)).transpose()?.unwrap_or(default.target);
        let fov = self.fov.unwrap_or(default.fov_y_deg);
        let mut camera = Camera::new(eye, target, fov)?;
        let (min, max) = scene.bounds();
        camera.fit_clip_planes(min, max);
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
        let settings = RenderSettings { march, steep, ..Default::default() };
        settings.validate()?;
        Ok(settings)
    }
}

/// Which GPU backend.
#[derive(Args, Clone, Debug, Default)]
pub struct GpuArgs {
    /// vulkan, gl, metal, dx12 or auto (default: auto, which honours WGPU_BACKEND).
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
        let backend = Backend::parse(self.backend.as_deref().unwrap_or("auto"))?;
        let ctx = GpuContext::new(backend, AdapterPreference::HighPerformance)?;
        eprintln!("adapter: {}", ctx.adapter_label);
        Ok(Renderer::new(ctx)?)
    }
}

/// The tiling of `--tile-texels`, checked.
pub fn tiling(tile_texels: Option<u32>) -> Result<Tiling> {
    match tile_texels {
        None => Ok(Tiling::default()),
        Some(0) => bail!("--tile-texels must be at least 1"),
        Some(tile_texels) => Ok(Tiling { tile_texels }),
    }
}

/// What `render` and `compare` start from: the scene loaded and uploaded, the view
/// and the settings checked.
pub struct Prepared {
    /// The validated scene.
    pub scene: Scene,
    /// The image size.
    pub size: ImageSize,
    /// The camera.
    pub camera: Camera,
    /// The march and steep-wall settings.
    pub settings: RenderSettings,
    /// The renderer.
    pub renderer: Renderer,
    /// The scene on the GPU, in the tiles asked for.
    pub gpu_scene: GpuScene,
}

impl Prepared {
    /// Loads, checks and uploads, in that order, so bad input is reported before a GPU
    /// is opened.
    pub fn new(scene: &SceneArgs, view: &ViewArgs, march: &MarchArgs, gpu: &GpuArgs) -> Result<Self> {
        let scene = scene.load()?;
        let size = view.size()?;
        let camera = view.camera(&scene)?;
        let settings = march.settings()?;
        let tiling = gpu.tiling()?;
        let renderer = gpu.renderer()?;
        let gpu_scene = renderer.upload_tiled(&scene, tiling)?;
        Ok(Prepared { scene, size, camera, settings, renderer, gpu_scene })
    }
}
