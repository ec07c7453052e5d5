//! # protrude
//!
//! The CPU half of protrude: everything a renderer needs to know about *what* to draw,
//! and nothing about *how*. It holds
//!
//! - the [`Scene`]: a flat base polygon at `z = 0`, a [`Heightfield`] whose values
//!   (`0..=1`) raise a volume **on top of** that polygon (height 0 is the polygon,
//!   as in Yoo & Han 2006, §3.1), a height scale in world units, and a colour
//!   [`ColorTexture`] laid over the polygon;
//! - the built-in scenes ([`builtin`]), the scene file ([`scene::file`]), and the one
//!   way to open a scene by name or path ([`open_scene`]);
//! - the facade map's encoding and the facade atlas of steep walls ([`facade`]);
//! - the [`Camera`], and the views of a scene every tool shares ([`views`]);
//! - the rendering [`Method`]s and their [`MarchSettings`];
//! - sunlight: the sun, lit or unlit frames and the one shading rule ([`light`]);
//! - the column surface as triangles, the `mesh` method's geometry ([`mesh`]);
//! - the [`Frame`]: what every renderer returns, GPU or exact CPU tracer alike
//!   (colour, the class of what each pixel shows, and where it hit);
//! - regions, areas read a block at a time, that tilesets are built from ([`region`]);
//! - tilesets: a region as one PMTiles archive, read a tile at a time ([`tileset`]);
//! - the seeded generator and hashes every repeatable choice comes from ([`random`]).
//!
//! Data flows one way: inputs → a validated [`Scene`] → (a GPU scene, in
//! `protrude-gpu`) → a [`Frame`] → PNG, metrics or a viewer. Every constructor here
//! validates its input and reports a [`Error`] naming the input and the problem, so
//! a renderer never sees a NaN height scale or an eye sitting on its target.

pub mod builtin;
pub mod camera;
pub mod debug_view;
pub mod error;
pub mod facade;
pub mod filter;
pub mod frame;
pub mod import;
pub mod light;
pub mod mesh;
pub mod method;
pub mod model;
pub mod open;
pub mod overflow;
pub mod random;
pub mod region;
pub mod scene;
pub mod tileset;
pub mod views;

pub use camera::Camera;
pub use debug_view::DebugView;
pub use error::{Error, Result};
pub use filter::TextureFilter;
pub use frame::{Frame, ImageSize, PixelClass};
pub use light::{Lighting, Sun};
pub use method::{HybridCosts, MarchSettings, Method, RenderSettings, SteepSettings};
pub use model::{Model, ModelPlacement};
pub use open::open_scene;
pub use scene::{BaseQuad, ColorTexture, Heightfield, Scene, MIN_WALL_STEP};
