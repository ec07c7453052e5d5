//! Facades on steep walls (paper §4.2, Fig. 6f): which facade each building gets, and
//! what the facades look like.
//!
//! - [`map`]: the facade map's per-texel encoding, [`FacadeTexel`], defined here once
//!   and used by every writer (the generated city, the OpenStreetMap importer) and
//!   every reader (the scene-file loader, the ground truth, the GPU shader's twin
//!   [`facade_at`]).
//! - [`atlas`]: the generated atlas of [`FACADE_STYLES`] facade styles, one row of
//!   panels each, and [`facade_color`], the colour a wall point gets.
//!
//! A **panel** is one bay of a facade: one window wide and one storey high. Walls are
//! covered with repeated panels, so windows line up with floors and stay put as the
//! camera moves.

pub mod atlas;
pub mod map;

pub use atlas::{
    atlas_row, facade_atlas, facade_color, panel_origin, FacadeStyle, ATLAS_STYLE_COLUMNS, FACADE_PANEL_TEXELS,
};
pub use map::{facade_at, facade_at_texels, validate_facade_map, FacadeTexel, DEFAULT_STYLE, FACADE_STYLES, NO_FACADE};
