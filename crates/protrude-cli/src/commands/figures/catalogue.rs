//! The paper's figures: [`catalogue`] lists every figure, which scene, view, method
//! and settings reproduce it; the command ([`super`]) renders them.

use protrude::overflow::Edge;
use protrude::views::OrbitView;
use protrude::{Method, RenderSettings, SteepSettings};

/// One figure panel to render.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem, e.g. `fig3a`.
    pub id: String,
    /// What the panel shows, for the report.
    pub caption: &'static str,
    /// Built-in scene name, or `helsinki` (imported from the shipped extract).
    pub scene: &'static str,
    /// Height scale as a multiple of the scene's default.
    pub height_factor: f32,
    /// The camera.
    pub view: OrbitView,
    /// The method.
    pub method: Method,
    /// Its settings.
    pub settings: RenderSettings,
    /// From the street ([`protrude::views::street_view`]) instead of `view`.
    pub street: bool,
    /// Lit by the sun (`figures --sun`, with shadows) instead of unlit.
    pub lit: bool,
    /// Cars standing along the street ([`protrude::model::props::street_cars`], up to
    /// this many): meshes composited with the method by depth.
    pub cars: usize,
}

/// A view for the box's Fig. 3: oblique and fairly high, like the paper's.
const FIG3_VIEW: OrbitView = OrbitView { name: "fig3", distance: 2.3, azimuth: -62.0, elevation: 40.0 };
/// Fig. 6's view: low across a corner, so the box overflows two borders at twice
/// its default height.
const FIG6_VIEW: OrbitView = OrbitView { name: "fig6", distance: 2.3, azimuth: -58.0, elevation: 24.0 };
/// Fig. 14's views: two looks at the block's roofs.
const FIG14_VIEW_A: OrbitView = OrbitView { name: "fig14-a", distance: 1.6, azimuth: -70.0, elevation: 40.0 };
const FIG14_VIEW_B: OrbitView = OrbitView { name: "fig14-b", distance: 1.9, azimuth: 20.0, elevation: 30.0 };
/// Fig. 15's view, and its closer twin for 15f.
const FIG15_VIEW: OrbitView = OrbitView { name: "fig15", distance: 2.2, azimuth: -80.0, elevation: 22.0 };
const FIG15_CLOSE: OrbitView = OrbitView { name: "fig15-close", distance: 1.1, azimuth: -80.0, elevation: 22.0 };

/// The delta of Fig. 14a/c: far too small for the block's rough roofs.
pub const TINY_DELTA: f32 = 0.0005;

/// The captions of the paper's panels (Fig. 3, 6, 14 and 15), by file stem.
const PAPER_CAPTIONS: [(&str, &str); 20] = [
    ("fig3a", "Fig. 3a: texture mapping"),
    ("fig3b", "Fig. 3b: relief mapping fed a protruding heightmap: the ground sinks"),
    ("fig3c", "Fig. 3c: relief mapping at twice the height: the ground sinks further"),
    ("fig3d", "Fig. 3d: relief mapping with the surroundings tiled"),
    ("fig6a", "Fig. 6a: texture mapping"),
    ("fig6b", "Fig. 6b: protruded displacement mapping"),
    ("fig6c", "Fig. 6c: twice the height; the ground stays; the top overflows the border"),
    ("fig6d", "Fig. 6d: one auxiliary face"),
    ("fig6e", "Fig. 6e: both auxiliary faces: the full silhouette"),
    ("fig6f", "Fig. 6f: steep faces with a facade texture"),
    ("fig14a", "Fig. 14a: delta too small: roof pixels taken for walls"),
    ("fig14b", "Fig. 14b: delta right"),
    ("fig14c", "Fig. 14c: delta too small, another view"),
    ("fig14d", "Fig. 14d: delta right, another view"),
    ("fig15a", "Fig. 15a: a city block, texture mapping"),
    ("fig15b", "Fig. 15b: relief mapping"),
    ("fig15c", "Fig. 15c: protruded displacement mapping: the tower overflows"),
    ("fig15d", "Fig. 15d: overflow solved by the auxiliary faces"),
    ("fig15e", "Fig. 15e: facade texture on the steep walls"),
    ("fig15f", "Fig. 15f: the same, closer"),
];

/// Every figure panel.
pub fn catalogue() -> Vec<Figure> {
    let d = RenderSettings::default;
    let tiny = RenderSettings { steep: SteepSettings { delta: TINY_DELTA, ..SteepSettings::default() }, ..d() };
    let repeated = RenderSettings { repeat_textures: true, ..d() };
    // Fig. 6d: one auxiliary face, the +y one (the far side from this view).
    let one_face = RenderSettings { aux_edges: Some(Edge::MaxY.bit()), ..d() };
    let f = |id: &str, caption, scene, height_factor, view, method, settings| Figure {
        id: id.to_owned(),
        caption,
        scene,
        height_factor,
        view,
        method,
        settings,
        street: false,
        lit: false,
        cars: 0,
    };
    // The paper's panels, their captions from [`PAPER_CAPTIONS`].
    let p = |id: &str, scene, height_factor, view, method, settings| {
        let caption = PAPER_CAPTIONS.iter().find(|(i, _)| *i == id).map(|c| c.1).expect("every panel has a caption");
        f(id, caption, scene, height_factor, view, method, settings)
    };
    use Method::*;
    let mut figures = vec![
        p("fig3a", "box", 1.0, FIG3_VIEW, Texture, d()),
        p("fig3b", "box", 1.0, FIG3_VIEW, Relief, d()),
        p("fig3c", "box", 2.0, FIG3_VIEW, Relief, d()),
        p("fig3d", "box", 1.0, FIG3_VIEW, Relief, repeated),
        p("fig6a", "box", 2.0, FIG6_VIEW, Texture, d()),
        p("fig6b", "box", 1.0, FIG6_VIEW, Protruded, d()),
        p("fig6c", "box", 2.0, FIG6_VIEW, Protruded, d()),
        p("fig6d", "box", 2.0, FIG6_VIEW, ProtrudedAux, one_face),
        p("fig6e", "box", 2.0, FIG6_VIEW, ProtrudedAux, d()),
        p("fig6f", "box", 2.0, FIG6_VIEW, ProtrudedSteep, d()),
        p("fig14a", "block", 1.0, FIG14_VIEW_A, ProtrudedSteep, tiny),
        p("fig14b", "block", 1.0, FIG14_VIEW_A, ProtrudedSteep, d()),
        p("fig14c", "block", 1.0, FIG14_VIEW_B, ProtrudedSteep, tiny),
        p("fig14d", "block", 1.0, FIG14_VIEW_B, ProtrudedSteep, d()),
        p("fig15a", "block", 1.0, FIG15_VIEW, Texture, d()),
        p("fig15b", "block", 1.0, FIG15_VIEW, Relief, d()),
        p("fig15c", "block", 1.0, FIG15_VIEW, Protruded, d()),
        p("fig15d", "block", 1.0, FIG15_VIEW, ProtrudedAux, d()),
        p("fig15e", "block", 1.0, FIG15_VIEW, ProtrudedSteep, d()),
        p("fig15f", "block", 1.0, FIG15_CLOSE, ProtrudedSteep, d()),
    ];
    // Fig. 16: a whole city, for the generated city and for Helsinki, drawn by the
    // project's default method, protruded-exact; the close view also by the paper's
    // own (protruded-steep at 50 linear steps, its finer setting, as the city's walls
    // are up to 150 heightmap texels tall), where their difference shows.
    let fine = RenderSettings { march: protrude::MarchSettings { linear_steps: 50, binary_steps: 8 }, ..d() };
    for scene in ["city", "helsinki"] {
        let panels: [(&str, &'static str, OrbitView, Method); 9] = [
            ("a", "Fig. 16a: a whole city, protruded-exact", FIG16_A, ProtrudedExact),
            ("b", "Fig. 16b: the same view, texture mapping alone", FIG16_A, Texture),
            ("c", "Fig. 16c: another direction", FIG16_C, ProtrudedExact),
            ("d", "Fig. 16d: looking straight down", FIG16_D, ProtrudedExact),
            ("e", "Fig. 16e: looking straight down, texture mapping alone", FIG16_D, Texture),
            ("f", "Fig. 16f: close-up of the centre", FIG16_F, ProtrudedExact),
            ("g", "Fig. 16g: close-up from above", FIG16_G, ProtrudedExact),
            ("h", "Fig. 16h: close to roofs and walls", FIG16_H, ProtrudedExact),
            ("h-paper", "Fig. 16h by the paper's method (protruded-steep, 50+8)", FIG16_H, ProtrudedSteep),
        ];
        for (letter, caption, view, method) in panels {
            figures.push(f(&format!("fig16{letter}-{scene}"), caption, scene, 1.0, view, method, fine));
        }
    }
    // Past the paper (issue 11): the cities in sunlight, protruded-exact with its
    // shadow rays, from the air and from a street, where cars (meshes) stand.
    for scene in ["city", "helsinki"] {
        let lit = |id: &str, caption, view, street| Figure {
            lit: true,
            street,
            cars: if street { 8 } else { 0 },
            ..f(&format!("{id}-{scene}"), caption, scene, 1.0, view, ProtrudedExact, d())
        };
        figures.push(lit("lit-air", "Sunlit, from the air (protruded-exact, shadows)", FIG16_F, false));
        figures.push(lit("lit-above", "Sunlit, a whole city (protruded-exact, shadows)", FIG16_A, false));
        figures.push(lit(
            "lit-street",
            "Sunlit, from a street with cars (protruded-exact and meshes, shadows)",
            FIG16_H,
            true,
        ));
    }
    figures
}

/// Fig. 16's views, in multiples of the city's half diagonal.
const FIG16_A: OrbitView = OrbitView { name: "fig16-a", distance: 1.3, azimuth: -70.0, elevation: 32.0 };
const FIG16_C: OrbitView = OrbitView { name: "fig16-c", distance: 1.3, azimuth: 35.0, elevation: 28.0 };
const FIG16_D: OrbitView = OrbitView { name: "fig16-d", distance: 1.9, azimuth: -90.0, elevation: 89.5 };
const FIG16_F: OrbitView = OrbitView { name: "fig16-f", distance: 0.45, azimuth: -60.0, elevation: 30.0 };
const FIG16_G: OrbitView = OrbitView { name: "fig16-g", distance: 0.5, azimuth: -90.0, elevation: 89.5 };
const FIG16_H: OrbitView = OrbitView { name: "fig16-h", distance: 0.22, azimuth: -110.0, elevation: 14.0 };
