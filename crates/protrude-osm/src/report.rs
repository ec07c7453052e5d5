//! What an import read, drew and skipped. The parts every importer's report has (the
//! time of each step, the warnings) print with the core's helpers
//! ([`protrude::import::report`]).

use crate::model::LatLon;
use protrude::import::report::{write_warnings, Timings};
use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

/// Why a building was not drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SkipReason {
    /// A way tagged `building` that does not end where it starts.
    NotClosed,
    /// Node references that are not in the data.
    MissingNodes,
    /// Fewer than three distinct nodes, or no area.
    Degenerate,
    /// A multipolygon whose outer ways do not join into a closed ring.
    UnclosedRing,
    /// A multipolygon whose member ways are missing from the data.
    MissingMembers,
    /// A closed way that is also an outer ring of a building relation (drawn once, as
    /// the relation).
    DuplicateOfRelation,
}

impl fmt::Display for SkipReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SkipReason::NotClosed => "not closed",
            SkipReason::MissingNodes => "nodes missing from the extract",
            SkipReason::Degenerate => "degenerate (fewer than 3 distinct nodes, or no area)",
            SkipReason::UnclosedRing => "multipolygon rings that do not close",
            SkipReason::MissingMembers => "multipolygon members missing from the extract",
            SkipReason::DuplicateOfRelation => "also mapped as a multipolygon",
        })
    }
}

/// The counts, warnings and figures of one import. `Display` prints a short summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// The data source (a file name).
    pub source: String,
    /// Buildings drawn (outlines; `building:part`s are counted in `parts`).
    pub buildings: usize,
    /// ... of which from closed ways.
    pub from_ways: usize,
    /// ... of which from multipolygon relations.
    pub from_relations: usize,
    /// Buildings and parts with a height from `height` / `building:height`.
    pub measured: usize,
    /// ... with a height estimated from `building:levels`.
    pub estimated: usize,
    /// ... with the default height.
    pub defaulted: usize,
    /// ... with a `min_height` or `building:min_level` (drawn from the ground all the same).
    pub with_min_height: usize,
    /// ... whose footprint crosses or touches itself (drawn even-odd).
    pub self_intersecting: usize,
    /// Buildings not drawn, by reason.
    pub skipped: BTreeMap<SkipReason, usize>,
    /// `building:part` ways and multipolygons drawn (heights counted with the buildings').
    pub parts: usize,
    /// Street ways drawn.
    pub streets: usize,
    /// Green areas drawn (parks, grass, woods).
    pub green_areas: usize,
    /// Water areas drawn.
    pub water_areas: usize,
    /// Paved pedestrian areas drawn.
    pub paved_areas: usize,
    /// Green or water areas that could not be drawn (open, or cut by the extract).
    pub areas_skipped: usize,
    /// One line per problem, naming the OSM element.
    pub warnings: Vec<String>,
    /// The tallest building, metres: the scene's height scale.
    pub max_height_m: f64,
    /// The scene's extent east-west and north-south, metres.
    pub extent_m: [f64; 2],
    /// Metres per texel.
    pub resolution_m: f64,
    /// Heightmap (and texture, and facade map) size in texels.
    pub heightmap_size: [u32; 2],
    /// Where the scene's origin lies.
    pub origin: Option<LatLon>,
    /// Time spent reading the input, projecting and rasterising (build), and writing the
    /// files.
    pub time: Timings,
    /// The files written, the scene file first.
    pub files: Vec<PathBuf>,
}

impl ImportReport {
    /// An empty report about `source`.
    pub fn new(source: impl Into<String>) -> Self {
        ImportReport { source: source.into(), ..Default::default() }
    }

    /// Adds a warning.
    pub fn warn(&mut self, message: impl Into<String>) {
        self.warnings.push(message.into());
    }

    /// Counts a skipped building and warns about it.
    pub fn skip(&mut self, reason: SkipReason, message: impl Into<String>) {
        *self.skipped.entry(reason).or_default() += 1;
        self.warn(message);
    }

    /// Buildings skipped, all reasons together.
    pub fn skipped_total(&self) -> usize {
        self.skipped.values().sum()
    }
}

impl fmt::Display for ImportReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} buildings ({} ways, {} multipolygons) and {} building parts; heights measured {}, \
             estimated from levels {}, defaulted {}",
            self.source,
            self.buildings,
            self.from_ways,
            self.from_relations,
            self.parts,
            self.measured,
            self.estimated,
            self.defaulted
        )?;
        if !self.skipped.is_empty() {
            let list: Vec<String> = self.skipped.iter().map(|(r, n)| format!("{n} {r}")).collect();
            writeln!(f, "  skipped {}: {}", self.skipped_total(), list.join(", "))?;
        }
        if self.self_intersecting + self.with_min_height > 0 {
            writeln!(
                f,
                "  {} self-intersecting footprints (drawn even-odd), {} with min_height (drawn from the ground)",
                self.self_intersecting, self.with_min_height
            )?;
        }
        writeln!(
            f,
            "  {} streets, {} green areas, {} water areas, {} paved areas ({} areas not drawn)",
            self.streets, self.green_areas, self.water_areas, self.paved_areas, self.areas_skipped
        )?;
        let origin = self.origin.map(|o| format!(", origin {:.6}°N {:.6}°E", o.lat, o.lon)).unwrap_or_default();
        writeln!(
            f,
            "  extent {:.0} x {:.0} m at {} m per texel: {}x{} texels; tallest {:.1} m{origin}",
            self.extent_m[0],
            self.extent_m[1],
            self.resolution_m,
            self.heightmap_size[0],
            self.heightmap_size[1],
            self.max_height_m
        )?;
        writeln!(f, "  {}", self.time)?;
        write_warnings(f, &self.warnings)
    }
}
