//! # protrude-test-support
//!
//! What the tests of every protrude crate share, in one place instead of copies:
//! scratch folders ([`scratch`]), and the writers of the files the tests make: GeoTIFF
//! rasters ([`geotiff`]), OpenStreetMap PBF extracts ([`pbf`]) and glTF models
//! ([`gltf`]), each from plain values.
//!
//! Only tests (and test-like tools such as the mutation corpus) depend on this crate;
//! it depends on no protrude crate, so any crate's tests can use it without a cycle.

pub mod geotiff;
pub mod gltf;
pub mod module_graph;
pub mod pbf;
pub mod scratch;
pub mod xvfb;

pub use scratch::scratch;
