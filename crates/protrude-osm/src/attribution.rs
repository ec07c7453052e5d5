//! The attribution OpenStreetMap's licence asks for: written into every scene file
//! and carried by every scene the importer makes.

/// The attribution OpenStreetMap's licence (ODbL 1.0) asks for, shown wherever images
/// made from its data appear.
pub const ATTRIBUTION: &str = "© OpenStreetMap contributors, ODbL 1.0";
