//! One module per command.

pub mod bench;
pub mod compare;
pub mod figures;
pub mod import_dsm;
pub mod import_osm;
pub mod render;
pub mod tiles;
pub mod tiles_bench;
pub mod view;
pub mod web;
