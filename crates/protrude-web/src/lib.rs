//! # protrude-web
//!
//! protrude in the browser, with the shaders the native renderer compiles, not a port.
//! [`export()`] writes a static site (plain HTML and ES modules, no build step, no
//! network beyond its own folder): the method shaders resolved by the renderer's own
//! `#import` resolver, the scene's textures as the renderer uploads them, and a
//! `scene.json` holding the uniform and bind group [`layout`] read from the renderer,
//! so the page's packing cannot drift from Rust's. [`serve::Server`] serves it on
//! 127.0.0.1.
//!
//! The page draws with WebGPU; with `?method=..&eye=..&target=..&fov=..&size=WxH&test=1`
//! it renders one frame into a texture, reads it back and shows it in a plain 2D
//! canvas (headless Chromium presents no WebGPU canvas), and with `&report=1` posts
//! the pixels and the uniform bytes it packed to the server, where the browser test
//! holds them against the native renderer.

pub mod error;
pub mod export;
pub mod layout;
pub mod serve;

pub use error::WebError;
pub use export::tileset::{export_tileset, ArchiveAt, TilesetExportOptions, TilesetExportSummary};
pub use export::{export, export_into, web_context, web_limits, ExportOptions, ExportSummary};
pub use serve::{Link, Server};
