//! The paper's figures and its Table 2, as renders and measurements.
//!
//! [`catalogue`] lists every figure: which scene, view, method and settings
//! reproduce it; `commands::figures` renders them and writes the report.

pub mod report;
pub mod views;

use protrude::overflow::Edge;
use protrude::{Method, RenderSettings, SteepSettings};
use views::View;

/// One figure panel to render.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem, e.g. `fig3a`.
    pub id: &'static str,
    /// What the panel shows, for the report.
    pub caption: &'static str,
    /// Built-in scene name.
    pub scene: &'static str,
    /// Height scale as a multiple of the scene's default.
    pub height_factor: f32,
    /// The camera.
    pub view: View,
    /// The method.
    pub method: Method,
    /// Its settings.
    pub settings: RenderSettings,
}

/// A view for the box's Fig. 3: oblique and fairly high, like the paper's.
const FIG3_VIEW: View = View { name: "fig3", distance: 2.3, azimuth: -62.0, elevation: 40.0 };
/// Fig. 6's view: low across a corner, so the box overflows two borders at twice
/// its default height.
const FIG6_VIEW: View = View { name: "fig6", distance: 2.3, azimuth: -58.0, elevation: 24.0 };
/// Fig. 14's views: two looks at the block's roofs.
const FIG14_VIEW_A: View = View { name: "fig14-a", distance: 1.6, azimuth: -70.0, elevation: 40.0 };
const FIG14_VIEW_B: View = View { name: "fig14-b", distance: 1.9, azimuth: 20.0, elevation: 30.0 };
/// Fig. 15's view, and its closer twin for 15f.
const FIG15_VIEW: View = View { name: "fig15", distance: 2.2, azimuth: -80.0, elevation: 22.0 };
const FIG15_CLOSE: View = View { name: "fig15-close", distance: 1.1, azimuth: -80.0, elevation: 22.0 };

/// The delta of Fig. 14a/c: far too small for the block's rough roofs.
pub const TINY_DELTA: f32 = 0.0005;

/// Every figure panel.
pub fn catalogue() -> Vec<Figure> {
    let d = RenderSettings::default;
    let tiny = RenderSettings { steep: SteepSettings { delta: TINY_DELTA, ..SteepSettings::default() }, ..d() };
    let tiled = RenderSettings { tiled: true, ..d() };
    // Fig. 6d: one auxiliary face, the +y one (the far side from this view).
    let one_face = RenderSettings { aux_edges: Some(Edge::MaxY.bit()), ..d() };
    let f = |id, caption, scene, height_factor, view, method, settings| Figure {
        id,
        caption,
        scene,
        height_factor,
        view,
        method,
        settings,
    };
    use Method::*;
    vec![
        f("fig3a", "Fig. 3a: texture mapping", "box", 1.0, FIG3_VIEW, Texture, d()),
        f(
            "fig3b",
            "Fig. 3b: relief mapping fed a protruding heightmap: the ground sinks",
            "box",
            1.0,
            FIG3_VIEW,
            Relief,
            d(),
        ),
        f(
            "fig3c",
            "Fig. 3c: relief mapping at twice the height: the ground sinks further",
            "box",
            2.0,
            FIG3_VIEW,
            Relief,
            d(),
        ),
        f("fig3d", "Fig. 3d: relief mapping with the surroundings tiled", "box", 1.0, FIG3_VIEW, Relief, tiled),
        f("fig6a", "Fig. 6a: texture mapping", "box", 2.0, FIG6_VIEW, Texture, d()),
        f("fig6b", "Fig. 6b: protruded displacement mapping", "box", 1.0, FIG6_VIEW, Protruded, d()),
        f(
            "fig6c",
            "Fig. 6c: twice the height; the ground stays; the top overflows the border",
            "box",
            2.0,
            FIG6_VIEW,
            Protruded,
            d(),
        ),
        f("fig6d", "Fig. 6d: one auxiliary face", "box", 2.0, FIG6_VIEW, ProtrudedAux, one_face),
        f("fig6e", "Fig. 6e: both auxiliary faces: the full silhouette", "box", 2.0, FIG6_VIEW, ProtrudedAux, d()),
        f("fig6f", "Fig. 6f: steep faces with a facade texture", "box", 2.0, FIG6_VIEW, ProtrudedSteep, d()),
        f(
            "fig14a",
            "Fig. 14a: delta too small: roof pixels taken for walls",
            "block",
            1.0,
            FIG14_VIEW_A,
            ProtrudedSteep,
            tiny,
        ),
        f("fig14b", "Fig. 14b: delta right", "block", 1.0, FIG14_VIEW_A, ProtrudedSteep, d()),
        f("fig14c", "Fig. 14c: delta too small, another view", "block", 1.0, FIG14_VIEW_B, ProtrudedSteep, tiny),
        f("fig14d", "Fig. 14d: delta right, another view", "block", 1.0, FIG14_VIEW_B, ProtrudedSteep, d()),
        f("fig15a", "Fig. 15a: a city block, texture mapping", "block", 1.0, FIG15_VIEW, Texture, d()),
        f("fig15b", "Fig. 15b: relief mapping", "block", 1.0, FIG15_VIEW, Relief, d()),
        f(
            "fig15c",
            "Fig. 15c: protruded displacement mapping: the tower overflows",
            "block",
            1.0,
            FIG15_VIEW,
            Protruded,
            d(),
        ),
        f("fig15d", "Fig. 15d: overflow solved by the auxiliary faces", "block", 1.0, FIG15_VIEW, ProtrudedAux, d()),
        f("fig15e", "Fig. 15e: facade texture on the steep walls", "block", 1.0, FIG15_VIEW, ProtrudedSteep, d()),
        f("fig15f", "Fig. 15f: the same, closer", "block", 1.0, FIG15_CLOSE, ProtrudedSteep, d()),
    ]
}
