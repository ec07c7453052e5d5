//! One module per command.

pub mod compare;
pub mod render;
