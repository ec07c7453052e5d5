//! One module per command.

pub mod compare;
pub mod figures;
pub mod render;
