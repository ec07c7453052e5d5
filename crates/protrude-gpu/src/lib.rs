//! # protrude-gpu
//!
//! The wgpu renderer of protrude. It draws a [`protrude::Scene`]'s base polygon
//! offscreen and runs a per-pixel displacement [`protrude::Method`] in the fragment
//! shader, then reads back a [`protrude::Frame`]: colour, the class of what each
//! pixel shows, and the world point it shows, the same frame the exact CPU tracer in
//! `protrude-truth` returns, so the two compare in one call.
//!
//! The WGSL lives in `src/shaders/`, one file per method (named after the method)
//! plus shared files in `src/shaders/shared/`, joined by a small `// #import`
//! resolver ([`shaders`]). `protruded-exact` draws each ground tile's bounding box
//! instead of the base polygon and walks the heightmap's maximum pyramid
//! ([`pyramid`]), stored in the heightmap's mip levels. Each
//! method writes the depth of the point it shows, not of the polygon, so
//! protrusions occlude and are occluded correctly by other geometry. `mesh`, the
//! explicit-geometry baseline, rasterises the same surface as triangles instead
//! ([`mesh`]), built once per scene.
//!
//! The ground is tiled ([`tiles`]): each texture is split into array layers and the
//! base polygon into one quad per heightmap tile, with lookups in the whole scene's uv
//! space so buildings across tile borders are drawn whole; textures larger than the
//! device allows are tiled rather than refused.
//!
//! Runs on Vulkan, Metal, DX12 and GL; on machines without a GPU, on Mesa's lavapipe
//! (Vulkan) or llvmpipe (GL).
//!
//! ## Where each concept lives
//! - [`targets`]: the frame contract, the render targets (order, formats, bytes per
//!   pixel, clear values), [`FrameTargets`] and the frame's readback;
//! - [`bindings`]: group 0, the bind group layout every shader reads;
//! - [`pipelines`]: every render pipeline, from one descriptor builder;
//! - [`upload_plan`]: how a scene's textures are tiled and uploaded, computed without a
//!   device ([`UploadPlan`]), which [`GpuScene`] uploads and the web export writes;
//! - [`uniforms`]: the uniform blocks; [`renderer`]: one frame's draw;
//! - [`hybrid`]: `hybrid`'s per-tile choice between the mesh and the walk;
//! - [`stream`]: a tileset streamed from a fixed-size tile cache, each tile at its
//!   level of detail ([`TileStream`]).
//!
//! Data flows one way: `Scene` -> [`UploadPlan`] -> [`GpuScene`] -> [`Renderer`]
//! (pipelines, uniforms) -> [`FrameTargets`] -> `Frame`.

pub mod beams;
pub mod bindings;
pub mod context;
pub mod culling;
pub mod distance_field;
pub mod error;
mod gpu_scene;
pub mod hybrid;
pub mod mesh;
pub mod mips;
pub mod models;
pub mod pipelines;
pub mod pyramid;
pub mod readback;
pub mod renderer;
pub mod shaders;
pub mod slot;
pub mod stream;
pub mod targets;
mod textures;
pub mod tile_shapes;
pub mod tiles;
mod timer;
pub mod uniforms;
pub mod upload_plan;
mod visible_tiles;

pub use context::{AdapterPreference, Backend, GpuContext};
pub use error::GpuError;
pub use gpu_scene::GpuScene;
pub use mesh::MeshStats;
pub use renderer::Renderer;
pub use stream::{StreamFrame, StreamOptions, TileStream, Uploads};
pub use targets::FrameTargets;
pub use tiles::{TileGrid, TileLimits, Tiling};
pub use upload_plan::UploadPlan;
