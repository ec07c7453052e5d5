//! The rendering methods and the settings of their ray search.

use crate::debug_view::DebugView;
use crate::error::{Error, Result};

/// A per-pixel displacement method. Each has its own WGSL file in `protrude-gpu`'s
/// `shaders/` folder, named after [`Method::name`] (dashes become underscores).
///
/// The depth-based methods of the paper's Table 2 (`parallax-offset`,
/// `steep-parallax`, `pom`, `relief`, `distance`) are implemented as their authors
/// publish them: the polygon is the *top* of the volume and the heightmap is read as
/// depth, `1 - height`. Fed protrusions, they carve the ground below the polygon.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// Plain texture mapping: the pixel shows the polygon point it covers (Fig. 6a).
    Texture,
    /// Parallax mapping with offset limiting (Welsh 2004): one heightmap read, the
    /// texture coordinate shifted by `height x V.xy` without the division by `V.z`.
    ParallaxOffset,
    /// Steep parallax mapping (McGuire & McGuire 2005): a linear search in depth, no
    /// refinement.
    SteepParallax,
    /// Parallax occlusion mapping (Tatarchuk 2006): a linear search whose sample count
    /// depends on the view angle, then the intersection of the ray with the linear
    /// segment between the last two samples.
    Pom,
    /// Relief mapping as Policarpo, Oliveira & Comba (I3D 2005) publish it: linear
    /// search then binary search in depth. Fed protrusions, the ground sinks below the
    /// polygon by the height scale (the paper's Fig. 3).
    Relief,
    /// Per-pixel displacement mapping with distance functions (Donnelly 2005): sphere
    /// tracing through a precomputed 3D distance texture of the depth volume.
    Distance,
    /// Protruded displacement mapping, Yoo & Han 2006 §3.1: the polygon is height 0,
    /// the search runs from where the view ray crosses the top plane down to the
    /// polygon, linear steps then binary steps.
    Protruded,
    /// `protruded` with the polygon enlarged per frame so overflowing rays land on it
    /// (§3.2.1, the alternative the authors reject: the texture's resolution over the
    /// enlarged polygon drops as the view grazes).
    ProtrudedExtended,
    /// `protruded` plus the auxiliary faces of §3.2.2: up to two faces perpendicular
    /// to the polygon along the border edges where overflow happens, so silhouettes at
    /// the border are right (Fig. 6e).
    ProtrudedAux,
    /// `protruded-aux` plus steep-wall detection (§4.2): `b - a > delta` marks a wall
    /// pixel, which gets a facade of repeated panels (Fig. 6f).
    ProtrudedSteep,
    /// Protruded displacement mapping made exact, past the paper (its §6 names the two
    /// limits this removes: thin features stepped over by the linear search, and eyes
    /// below the rooftops). The same column surface is walked through a maximum-height
    /// pyramid of the heightmap (Tevs, Ihrke & Seidel 2008) and intersected exactly at
    /// the finest level; each ground tile's bounding box is rasterised (back faces) so
    /// the eye can be anywhere, inside the volume included; walls and roofs are told
    /// apart by the face the ray entered through, not by a threshold, and walls get
    /// facades. The ray is walked once per pixel, front to back across the ground tiles
    /// it crosses, inside one box around the whole volume. The project's default
    /// method.
    ProtrudedExact,
    /// Not a displacement method: the explicit-geometry baseline. The same
    /// nearest-texel column surface built as triangles ([`crate::mesh`]): tops merged
    /// into maximal rectangles, walls into runs along their grid lines, split where
    /// faces meet so no crack shows, one chunk per ground tile, rasterised with the
    /// depth buffer. Colours, classes and facades as `protruded-exact`'s. Exact
    /// geometry, so it is also a check of the CPU truth independent of any ray walk.
    Mesh,
    /// Past the paper, after Dick, Kruger & Westermann (2010): each ground tile in view
    /// drawn either as its chunk of `mesh` or by `protruded-exact`'s walk, whichever a
    /// cost model ([`HybridCosts`]) says is cheaper this frame, from the tile's
    /// triangles, the pixels it covers and the walk's steps per pixel. The mesh is
    /// drawn first; the walk then skips the mesh's tiles and stops where the mesh was
    /// met, so each pixel pays for one of the two. Both are exact: so is the image.
    Hybrid,
}

impl Method {
    /// Every method, in the order they are reported: texture mapping, the depth-based
    /// methods of Table 2 in the paper's order, then the paper's own, then the
    /// explicit-geometry baseline.
    pub const ALL: &'static [Method] = &[
        Method::Texture,
        Method::ParallaxOffset,
        Method::SteepParallax,
        Method::Pom,
        Method::Relief,
        Method::Distance,
        Method::Protruded,
        Method::ProtrudedExtended,
        Method::ProtrudedAux,
        Method::ProtrudedSteep,
        Method::ProtrudedExact,
        Method::Mesh,
        Method::Hybrid,
    ];

    /// The method used where none is named: the exact one.
    pub const DEFAULT: Method = Method::ProtrudedExact;

    /// The method's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Texture => "texture",
            Method::ParallaxOffset => "parallax-offset",
            Method::SteepParallax => "steep-parallax",
            Method::Pom => "pom",
            Method::Relief => "relief",
            Method::Distance => "distance",
            Method::Protruded => "protruded",
            Method::ProtrudedExtended => "protruded-extended",
            Method::ProtrudedAux => "protruded-aux",
            Method::ProtrudedSteep => "protruded-steep",
            Method::ProtrudedExact => "protruded-exact",
            Method::Mesh => "mesh",
            Method::Hybrid => "hybrid",
        }
    }

    /// Whether the method reads the heightmap as depth below the polygon (the
    /// methods the paper compares itself with), rather than height above it.
    pub fn is_depth_based(self) -> bool {
        matches!(self, Method::ParallaxOffset | Method::SteepParallax | Method::Pom | Method::Relief | Method::Distance)
    }

    /// Whether the method draws the auxiliary faces of §3.2.2.
    pub fn uses_aux_faces(self) -> bool {
        matches!(self, Method::ProtrudedAux | Method::ProtrudedSteep)
    }

    /// Whether the method tells walls from tops (and so can output
    /// [`crate::PixelClass::Wall`]) and paints walls with facades.
    pub fn detects_walls(self) -> bool {
        matches!(self, Method::ProtrudedSteep | Method::ProtrudedExact | Method::Mesh | Method::Hybrid)
    }

    /// Looks a method up by name.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|m| m.name() == name).ok_or_else(|| Error::UnknownName {
            kind: "method",
            name: name.into(),
            expected: Self::ALL.iter().map(|m| m.name()).collect::<Vec<_>>().join(", "),
        })
    }

    /// Parses a comma-separated list of names, or `all`.
    pub fn parse_list(list: &str) -> Result<Vec<Self>> {
        if list.trim() == "all" {
            return Ok(Self::ALL.to_vec());
        }
        list.split(',').map(|n| Self::from_name(n.trim())).collect()
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The step counts of the linear-then-binary ray search (paper §3.1, Fig. 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MarchSettings {
    /// Linear steps from where the ray enters the volume to where it meets the polygon.
    pub linear_steps: u32,
    /// Bisections of the last linear interval.
    pub binary_steps: u32,
}

impl MarchSettings {
    /// The most linear steps accepted.
    pub const MAX_LINEAR: u32 = 4096;
    /// The most binary steps accepted (beyond ~24 an f32 interval stops shrinking).
    pub const MAX_BINARY: u32 = 32;

    /// Settings with both counts checked: `1..=MAX_LINEAR` linear, `0..=MAX_BINARY` binary.
    pub fn new(linear_steps: u32, binary_steps: u32) -> Result<Self> {
        if !(1..=Self::MAX_LINEAR).contains(&linear_steps) {
            return Err(Error::invalid("linear steps", linear_steps, format!("must be 1..={}", Self::MAX_LINEAR)));
        }
        if binary_steps > Self::MAX_BINARY {
            return Err(Error::invalid("binary steps", binary_steps, format!("must be 0..={}", Self::MAX_BINARY)));
        }
        Ok(MarchSettings { linear_steps, binary_steps })
    }
}

impl Default for MarchSettings {
    /// 32 linear and 8 binary steps: enough that the box scene's 96-texel-wide box is
    /// never stepped over, even at grazing angles, at 640x480.
    fn default() -> Self {
        MarchSettings { linear_steps: 32, binary_steps: 8 }
    }
}

/// Steep-wall detection and facade texturing (paper §4.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteepSettings {
    /// The threshold on `b - a`, in heightmap units (0..1): the found height minus the
    /// heightmap value at the last linear step before the hit. Larger means fewer
    /// pixels taken for walls; too small and roof pixels are (Fig. 14a, 14c).
    pub delta: f32,
    /// The world size of one facade panel (one bay wide, one storey high) where the
    /// scene's facade map has no entry: along the wall, and up it.
    pub facade_panel: glam::Vec2,
}

impl SteepSettings {
    /// Checks `delta` in `[0, 1]` and a finite, positive panel size.
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.delta) {
            return Err(Error::invalid("delta", self.delta, "must lie in 0..=1 (heightmap units)"));
        }
        if !(self.facade_panel.is_finite() && self.facade_panel.min_element() > 0.0) {
            return Err(Error::invalid("facade panel size", self.facade_panel, "must be finite and greater than 0"));
        }
        Ok(())
    }
}

impl Default for SteepSettings {
    /// `delta` 0.05, facade panels of 0.125 x 0.0625 world units (the box scene's grid
    /// cell wide, eight storeys up its default height).
    fn default() -> Self {
        SteepSettings { delta: 0.05, facade_panel: glam::Vec2::new(0.125, 0.0625) }
    }
}

/// Everything a method's shader can be tuned by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// The linear-then-binary search (every searching method; `pom` and
    /// `steep-parallax` use only the linear part, `distance` uses the linear count as
    /// its number of sphere-tracing steps).
    pub march: MarchSettings,
    /// Steep detection and facades (`protruded-steep`).
    pub steep: SteepSettings,
    /// Read the heightmap and texture as repeating beyond the base quad, as relief
    /// mapping is usually deployed to hide its holes at the border (the paper's
    /// Fig. 3d). Affects the depth-based methods only.
    pub repeat_textures: bool,
    /// Force the set of auxiliary faces (a mask of `overflow::Edge::bit`) instead of
    /// choosing them from the view, e.g. one face only for the paper's Fig. 6d.
    pub aux_edges: Option<u32>,
    /// What the colour target shows: the scene, or a debug view of the cost.
    pub debug: DebugView,
    /// The iteration count the iteration view paints hottest ([`DebugView::Iterations`]).
    pub debug_scale: f32,
    /// Past the paper: start the protruded methods' search where the ray first comes
    /// down to the tallest column of the block under it (a cell of the maximum
    /// pyramid about an eighth of the ray's search segment across), rather than at the
    /// top plane (§3.1's B). Only samples that cannot be inside the volume are skipped,
    /// so what is found is the same; off, the search runs as published (to measure the
    /// difference).
    pub tile_bounds: bool,
    /// Skip the ground tiles whose volume lies outside the view frustum (nothing they
    /// could draw is visible); off, every tile is drawn.
    pub cull_tiles: bool,
    /// Past the paper: `protruded-exact` first walks each 8x8 block of pixels' rays
    /// together, conservatively, to where any of them may first meet a column, and
    /// starts each pixel's walk there (a pass before the pixels', where the device has
    /// compute shaders). Only empty space is skipped, so the image is the same; off,
    /// every pixel walks from the eye or the volume's box (to measure the difference).
    pub beams: bool,
    /// Lit by the sun (with shadows where the method casts them) or unlit; unlit by
    /// default, the image every geometry measurement was made on.
    pub light: crate::Lighting,
    /// How the found point's colour is read from the colour texture and the facade
    /// atlas: mip-mapped at the pixel's footprint, or unfiltered. The library's default
    /// is [`crate::TextureFilter::Nearest`], the image every measurement against the
    /// one-ray truth was calibrated on (bit for bit as before filtering); the command
    /// line's `--filter` defaults to mip.
    pub filter: crate::TextureFilter,
    /// What drawing a tile each way costs on the device, for `hybrid`'s choice.
    pub hybrid: HybridCosts,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            march: MarchSettings::default(),
            steep: SteepSettings::default(),
            repeat_textures: false,
            aux_edges: None,
            debug: DebugView::Shaded,
            debug_scale: crate::debug_view::DEFAULT_SCALE,
            tile_bounds: true,
            cull_tiles: true,
            beams: true,
            light: crate::Lighting::UNLIT,
            filter: crate::TextureFilter::Nearest,
            hybrid: HybridCosts::default(),
        }
    }
}

impl RenderSettings {
    /// Checks every part.
    pub fn validate(&self) -> Result<()> {
        MarchSettings::new(self.march.linear_steps, self.march.binary_steps)?;
        if !(self.debug_scale.is_finite() && self.debug_scale >= 1.0) {
            return Err(Error::invalid("debug scale", self.debug_scale, "must be a finite number of at least 1"));
        }
        self.hybrid.validate()?;
        self.steep.validate()
    }
}

/// `hybrid`'s cost model: what drawing one ground tile each way costs on a device, in
/// nanoseconds of GPU time. A tile with `n` triangles in its mesh chunk, `c` of them
/// facing the eye on screen and `r` reaching a pixel, whose faces make `f` fragments
/// from the eye (overdraw included), costs `n * per_triangle + c * per_facing_triangle
/// + r * per_drawn_triangle + f * per_mesh_fragment` as mesh; a tile whose box covers
/// `p` pixels costs `p * (walk_steps * per_walk_step + per_walk_pixel)` walked, where
/// `walk_steps` is the walk's expected steps per pixel in the tile (two, and two more
/// per level of its pyramid, down and on, weighted by the share of the level's cells
/// that are not flat: a flat cell is met where it is). A frame adds `mesh_frame` for
/// its mesh pass and `walk_frame` for its walk (a mixed frame both); the cheapest
/// frame is drawn, each tile of a mixed one its cheaper way (`protrude_gpu`'s
/// `hybrid` and `tile_shapes` compute the counts).
///
/// The defaults were fitted here by `protrude bench` on lavapipe (2 cores) to `mesh`
/// and `protruded-exact` on the city (3.45 M triangles) and Helsinki (143 k) from six
/// views at 640x480 and 1000x1000 (two sizes, so that what a frame costs whatever it
/// draws and what its pixels cost are told apart). `protrude bench` fits them on the device in use and writes them
/// beside its report (`hybrid-costs.toml`), which `--hybrid-costs` reads.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HybridCosts {
    /// A triangle of the mesh, drawn (vertex work, set-up, the fragments it loses).
    pub per_triangle: f64,
    /// A fragment the mesh shades (overdraw included: see
    /// `protrude_gpu::tile_shapes`). A file written before it was counted in
    /// fragments names it `per_mesh_pixel`, read as this.
    #[serde(alias = "per_mesh_pixel")]
    pub per_mesh_fragment: f64,
    /// A triangle of the mesh on screen that faces the eye: set up by the rasteriser
    /// (the rest are culled before). 0 where a file does not name it.
    #[serde(default)]
    pub per_facing_triangle: f64,
    /// A triangle of the mesh that reaches a pixel, besides its fragments: the block of
    /// pixels the rasteriser shades for it however small it is. 0 where a file written
    /// before it was counted does not name it.
    #[serde(default)]
    pub per_drawn_triangle: f64,
    /// One step of the walk for one pixel.
    pub per_walk_step: f64,
    /// A pixel of the walk, besides its steps: its fragment, ray and shading. 0 where a
    /// file does not name it.
    #[serde(default)]
    pub per_walk_pixel: f64,
    /// What a frame of the mesh costs whatever it draws (its pass, the targets it
    /// clears); a mixed frame pays it and `walk_frame` both. 0 where a file does not
    /// name it.
    #[serde(default)]
    pub mesh_frame: f64,
    /// What a frame of the walk costs whatever it draws. 0 where a file does not name it.
    #[serde(default)]
    pub walk_frame: f64,
    /// The share of the cheaper one-way frame (every tile in view as mesh, or every
    /// one walked) a mixed frame must be predicted to save before it is drawn, its two
    /// passes' frame costs counted: a margin for the copy between its passes and for
    /// the model's error. 0.15 unless the file says otherwise.
    #[serde(default = "default_mixed_saving")]
    pub mixed_saving: f64,
}

fn default_mixed_saving() -> f64 {
    0.15
}

impl Default for HybridCosts {
    fn default() -> Self {
        HybridCosts {
            per_triangle: 0.0,
            per_mesh_fragment: 7.6,
            per_facing_triangle: 89.0,
            per_drawn_triangle: 325.0,
            per_walk_step: 2.95,
            per_walk_pixel: 13.7,
            mesh_frame: 22.1e6,
            walk_frame: 17.1e6,
            mixed_saving: default_mixed_saving(),
        }
    }
}

impl HybridCosts {
    /// Checks that every cost is finite and not negative.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [
            ("hybrid cost per triangle", self.per_triangle),
            ("hybrid cost per mesh fragment", self.per_mesh_fragment),
            ("hybrid cost per facing triangle", self.per_facing_triangle),
            ("hybrid cost per drawn triangle", self.per_drawn_triangle),
            ("hybrid cost per walk step", self.per_walk_step),
            ("hybrid cost per walk pixel", self.per_walk_pixel),
            ("hybrid cost of a mesh frame", self.mesh_frame),
            ("hybrid cost of a walk frame", self.walk_frame),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(what, v, "must be a finite number of nanoseconds, 0 or more"));
            }
        }
        if !(self.mixed_saving.is_finite() && self.mixed_saving < 1.0) {
            // Negative: mixed frames even where predicted slower (tests use it).
            return Err(Error::invalid(
                "hybrid mixed-frame saving",
                self.mixed_saving,
                "must be a finite share below 1",
            ));
        }
        Ok(())
    }

    /// Reads costs from a TOML file with the three fields (what `protrude bench`
    /// writes as `hybrid-costs.toml`), checked: a file that cannot be read, is not such
    /// TOML or holds a negative or non-finite cost is an error naming it.
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
        let costs: HybridCosts = toml::from_str(&text).map_err(|e| Error::Decode {
            path: path.to_owned(),
            what: "hybrid cost file",
            reason: e.message().to_owned(),
        })?;
        costs.validate().map_err(|e| Error::Decode {
            path: path.to_owned(),
            what: "hybrid cost file",
            reason: e.to_string(),
        })?;
        Ok(costs)
    }

    /// The TOML text [`HybridCosts::read`] reads back, with a comment line `note` above.
    pub fn to_toml(&self, note: &str) -> String {
        let body = toml::to_string(self).unwrap_or_default();
        format!("# {note}\n# Nanoseconds of GPU time: see protrude::HybridCosts.\n{body}")
    }
}
