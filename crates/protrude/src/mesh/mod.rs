//! The column surface as triangles: the explicit geometry of the `mesh` method, the
//! baseline every per-pixel method can be held against (issue 10).
//!
//! ## The surface
//! The one every renderer shares ([`crate::scene`]): heightfield texel `(i, j)` is a
//! column over the grid square `[i, i+1] x [j, j+1]`, from height 0 to its value. It
//! is built here in **grid space**, the exact tracer's: x and y count texels (y runs
//! with the texture's v, so with *minus* world y), z is in heightmap units (the
//! height scale is applied by whoever draws it, so the mesh does not depend on it).
//! Every vertex lies on the integer grid (the centre of a fan, below, on the half
//! grid), so a renderer that maps each vertex to the world by one expression puts
//! shared corners at bit-identical points.
//!
//! ## The faces ([`Quad`]), per ground tile
//! - **Tops**: texels of one height merged into maximal rectangles by the classic
//!   greedy sweep (grow along the row, then down while the whole row agrees).
//!   [`PixelClass::Ground`] at height 0, else [`PixelClass::Protrusion`].
//! - **Walls**: on each grid line, the unit faces between two texels of different
//!   heights (the scene's outside counting as height 0, as in the truth), facing the
//!   lower side, merged along the line where lower height, upper height and facing
//!   agree. A face is a [`PixelClass::Wall`] where the step is at least
//!   [`MIN_WALL_STEP`], else roof roughness, classed with the top it belongs to
//!   ([`PixelClass::Protrusion`]): the truth's rule.
//! - **The underside**: the tile's whole base polygon, facing down, class
//!   [`PixelClass::Ground`], which an eye below the base plane sees (the truth shows
//!   the polygon from below whatever stands on it).
//!
//! Every face looks outward (counter-clockwise seen from outside, in world axes), so
//! the surface may be drawn with back faces culled.
//!
//! ## No cracks
//! Greedy rectangles meet in T-junctions: a corner of one face lying inside an edge of
//! another. Rasterised, the two sides of such an edge are not the same line (each
//! end is rounded to the rasteriser's sub-pixel grid on its own), and a pixel centre
//! can fall between them and see what is behind. So every face is split, before it
//! is triangulated, at every corner of any face (its own tile's and its neighbours')
//! that lies on one of its edges: after that, two faces that share an edge share all
//! of its vertices, which a rasteriser fills without gaps or overlaps. A face with no
//! such corner is two triangles; one whose extra corners spare a corner's two edges is
//! a fan from that corner; any other a fan from its centre.
//!
//! ## Chunks and limits
//! One [`MeshChunk`] per ground tile (row-major, the order in which `protrude-gpu`
//! numbers its ground tiles), built in parallel, so a very large scene stays within a
//! device's buffer size per chunk. [`MeshLimits`] caps the total and each chunk's buffers; a scene
//! over them is an [`Error::MeshTooLarge`], found before the memory is spent.

mod greedy;
mod weld;

#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::frame::PixelClass;
use crate::scene::{Heightfield, MIN_WALL_STEP};
use bytemuck::{Pod, Zeroable};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Which way a face looks, in grid axes: up, down, or across a grid line toward
/// smaller or larger grid x or y. Grid y runs with minus world y, so `MinusY` looks
/// toward world `+y`. The values, 0 to 5 in this order, are what [`face_code`] stores
/// (keep in sync with `FACING_*` in `protrude-gpu`'s `shaders/mesh.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Facing {
    /// A column's top (or the ground), seen from above.
    Up,
    /// The base polygon's underside, seen from below.
    Down,
    /// A wall on a line of constant grid x, looking toward smaller x.
    MinusX,
    /// A wall on a line of constant grid x, looking toward larger x.
    PlusX,
    /// A wall on a line of constant grid y, looking toward smaller grid y (world `+y`).
    MinusY,
    /// A wall on a line of constant grid y, looking toward larger grid y (world `-y`).
    PlusY,
}

impl Facing {
    /// Every facing.
    pub const ALL: [Facing; 6] =
        [Facing::Up, Facing::Down, Facing::MinusX, Facing::PlusX, Facing::MinusY, Facing::PlusY];

    /// The outward normal in world axes.
    pub fn world_normal(self) -> glam::Vec3 {
        match self {
            Facing::Up => glam::Vec3::Z,
            Facing::Down => -glam::Vec3::Z,
            Facing::MinusX => -glam::Vec3::X,
            Facing::PlusX => glam::Vec3::X,
            Facing::MinusY => glam::Vec3::Y,
            Facing::PlusY => -glam::Vec3::Y,
        }
    }

    /// Whether the face is a wall (stands on a grid line).
    pub fn is_wall(self) -> bool {
        !matches!(self, Facing::Up | Facing::Down)
    }
}

/// One face of the column surface: an axis-aligned rectangle in grid space. Tops and
/// the underside have `z[0] == z[1]`; a wall across x has `x[0] == x[1]` (the line it
/// stands on), one across y `y[0] == y[1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quad {
    /// Which way it looks.
    pub facing: Facing,
    /// What it shows: ground, protrusion (a top, or a step too low to be a wall) or wall.
    pub class: PixelClass,
    /// Grid x, from and to.
    pub x: [u32; 2],
    /// Grid y, from and to.
    pub y: [u32; 2],
    /// Height in heightmap units, from and to.
    pub z: [f32; 2],
}

/// A point of the grid: integer x and y, a height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Corner {
    pub x: u32,
    pub y: u32,
    pub z: f32,
}

impl Quad {
    /// Its four corners, counter-clockwise seen from outside in world axes (grid y
    /// being minus world y, that is clockwise in grid axes).
    pub(crate) fn corners(&self) -> [Corner; 4] {
        let ([x0, x1], [y0, y1], [lo, hi]) = (self.x, self.y, self.z);
        let c = |x, y, z| Corner { x, y, z };
        match self.facing {
            Facing::Up => [c(x0, y1, lo), c(x1, y1, lo), c(x1, y0, lo), c(x0, y0, lo)],
            Facing::Down => [c(x0, y0, lo), c(x1, y0, lo), c(x1, y1, lo), c(x0, y1, lo)],
            Facing::MinusX => [c(x0, y0, lo), c(x0, y1, lo), c(x0, y1, hi), c(x0, y0, hi)],
            Facing::PlusX => [c(x0, y1, lo), c(x0, y0, lo), c(x0, y0, hi), c(x0, y1, hi)],
            Facing::MinusY => [c(x1, y0, lo), c(x0, y0, lo), c(x0, y0, hi), c(x1, y0, hi)],
            Facing::PlusY => [c(x0, y0, lo), c(x1, y0, lo), c(x1, y0, hi), c(x0, y0, hi)],
        }
    }

    /// Its area in grid units: texels squared for tops, texels times heightmap units
    /// for walls.
    pub fn area(&self) -> f64 {
        let span = |r: [u32; 2]| f64::from(r[1] - r[0]);
        let rise = f64::from(self.z[1]) - f64::from(self.z[0]);
        match self.facing {
            Facing::Up | Facing::Down => span(self.x) * span(self.y),
            Facing::MinusX | Facing::PlusX => span(self.y) * rise,
            Facing::MinusY | Facing::PlusY => span(self.x) * rise,
        }
    }
}

/// The bits of a [`face_code`] that hold the class.
pub const FACE_CLASS_BITS: u32 = 2;

/// What a vertex says about its face: the [`PixelClass`] in the low
/// [`FACE_CLASS_BITS`] bits, the [`Facing`] above them (keep in sync with
/// `shaders/mesh.wgsl`).
pub fn face_code(class: PixelClass, facing: Facing) -> u32 {
    class as u32 | (facing as u32) << FACE_CLASS_BITS
}

/// One vertex as the GPU reads it: 16 bytes (keep in sync with `MeshVertex` in
/// `protrude-gpu`'s `shaders/mesh.wgsl` and its vertex layout).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    /// Grid x, grid y and height in heightmap units.
    pub grid: [f32; 3],
    /// The face's [`face_code`]; every vertex of a face carries it, so it does not
    /// matter which vertex of a triangle a rasteriser takes flat attributes from.
    pub face: u32,
}

/// The memory a mesh may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshLimits {
    /// Vertex and index bytes of the whole mesh.
    pub max_bytes: u64,
    /// Bytes of one chunk's vertex buffer, and of its index buffer (a device's
    /// largest buffer).
    pub max_buffer_bytes: u64,
}

impl MeshLimits {
    /// The default byte budget of a whole mesh: 2 GiB, far above a city's (the
    /// built-in city's is tens of megabytes), far below what would take a machine down.
    pub const DEFAULT_MAX_BYTES: u64 = 2 << 30;
}

impl Default for MeshLimits {
    fn default() -> Self {
        MeshLimits { max_bytes: Self::DEFAULT_MAX_BYTES, max_buffer_bytes: u64::MAX }
    }
}

/// The triangles of one ground tile.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshChunk {
    /// Its vertices; no vertex is shared between faces.
    pub vertices: Vec<MeshVertex>,
    /// Three per triangle, into `vertices`; every triangle counter-clockwise seen
    /// from outside.
    pub indices: Vec<u32>,
    /// The faces it was built from (merged rectangles, before splitting).
    pub quads: u32,
}

impl MeshChunk {
    /// Its triangle count.
    pub fn triangles(&self) -> u64 {
        self.indices.len() as u64 / 3
    }

    /// The bytes of its vertex buffer.
    pub fn vertex_bytes(&self) -> u64 {
        (self.vertices.len() * std::mem::size_of::<MeshVertex>()) as u64
    }

    /// The bytes of its index buffer (u32 indices).
    pub fn index_bytes(&self) -> u64 {
        (self.indices.len() * std::mem::size_of::<u32>()) as u64
    }
}

/// The whole column surface of a heightfield, one chunk per ground tile.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnMesh {
    /// Tile `(i, j)`'s chunk is number `j * columns + i`.
    pub chunks: Vec<MeshChunk>,
}

/// The fewest bytes a face can cost once triangulated (four vertices, two triangles):
/// what the budget is charged while faces are still being found.
const MIN_QUAD_BYTES: u64 = 4 * std::mem::size_of::<MeshVertex>() as u64 + 6 * 4;

impl ColumnMesh {
    /// Meshes `hf` in tiles of `tile` texels (the last column and row may be short),
    /// within `limits`. Fails on a zero tile side, or with [`Error::MeshTooLarge`] as
    /// soon as the mesh is known to exceed a limit.
    pub fn build(hf: &Heightfield, tile: [u32; 2], limits: MeshLimits) -> Result<Self> {
        if tile.contains(&0) {
            return Err(Error::invalid("mesh tile", format!("{}x{}", tile[0], tile[1]), "sides must be at least 1"));
        }
        let counts = [hf.width().div_ceil(tile[0]), hf.height().div_ceil(tile[1])];
        let n = counts[0] as usize * counts[1] as usize;
        let rect = |t: usize| {
            let (i, j) = (t as u32 % counts[0], t as u32 / counts[0]);
            greedy::TileRect {
                x: [i * tile[0], ((i + 1) * tile[0]).min(hf.width())],
                y: [j * tile[1], ((j + 1) * tile[1]).min(hf.height())],
            }
        };
        let too_large = |needed: u64| Error::MeshTooLarge {
            part: "of the scene".into(),
            needed,
            limit: limits.max_bytes,
            hint: "a heightfield this rough needs a coarser resolution",
        };

        // The faces of every tile, and each tile's corners on its border (what its
        // neighbours' edges may need to be split at).
        let budget = Budget::new(limits.max_bytes);
        let faces = par_map(n, |t| greedy::tile_faces(hf, rect(t), &budget));
        let faces: Vec<greedy::TileFaces> = match faces.into_iter().collect::<Option<Vec<_>>>() {
            Some(f) if !budget.over() => f,
            _ => return Err(too_large(budget.used())),
        };

        // Split and triangulate, tile by tile, with the neighbours' border corners.
        let exact = Budget::new(limits.max_bytes);
        let chunks = par_map(n, |t| {
            if exact.over() {
                return None;
            }
            let r = rect(t);
            let (ti, tj) = ((t as u32 % counts[0]) as i64, (t as u32 / counts[0]) as i64);
            let mut corners: Vec<Corner> = faces[t].quads.iter().flat_map(|q| q.corners()).collect();
            for (di, dj) in (-1..=1).flat_map(|dj| (-1..=1).map(move |di| (di, dj))) {
                let (ni, nj) = (ti + di, tj + dj);
                if (di, dj) == (0, 0) || ni < 0 || nj < 0 || ni >= counts[0] as i64 || nj >= counts[1] as i64 {
                    continue;
                }
                let neighbour = &faces[(nj * counts[0] as i64 + ni) as usize];
                corners.extend(neighbour.border.iter().filter(|c| r.holds(c)));
            }
            let chunk = weld::triangulate(&faces[t].quads, weld::Corners::new(corners));
            exact.charge(chunk.vertex_bytes() + chunk.index_bytes()).then_some(chunk)
        });
        let chunks = match chunks.into_iter().collect::<Option<Vec<_>>>() {
            Some(c) if !exact.over() => c,
            _ => return Err(too_large(exact.used())),
        };
        for (t, chunk) in chunks.iter().enumerate() {
            for (which, bytes) in [("vertex", chunk.vertex_bytes()), ("index", chunk.index_bytes())] {
                if bytes > limits.max_buffer_bytes {
                    return Err(Error::MeshTooLarge {
                        part: format!("of ground tile {t} ({which} buffer)"),
                        needed: bytes,
                        limit: limits.max_buffer_bytes,
                        hint: "the device's largest buffer; upload the scene in smaller tiles",
                    });
                }
            }
            if chunk.vertices.len() > u32::MAX as usize {
                return Err(Error::MeshTooLarge {
                    part: format!("of ground tile {t}"),
                    needed: chunk.vertex_bytes(),
                    limit: u64::from(u32::MAX) * std::mem::size_of::<MeshVertex>() as u64,
                    hint: "32-bit indices; upload the scene in smaller tiles",
                });
            }
        }
        Ok(ColumnMesh { chunks })
    }

    /// The faces all chunks were built from.
    pub fn quads(&self) -> u64 {
        self.chunks.iter().map(|c| u64::from(c.quads)).sum()
    }

    /// The triangles of all chunks.
    pub fn triangles(&self) -> u64 {
        self.chunks.iter().map(MeshChunk::triangles).sum()
    }

    /// The vertex bytes of all chunks.
    pub fn vertex_bytes(&self) -> u64 {
        self.chunks.iter().map(MeshChunk::vertex_bytes).sum()
    }

    /// The index bytes of all chunks.
    pub fn index_bytes(&self) -> u64 {
        self.chunks.iter().map(MeshChunk::index_bytes).sum()
    }
}

/// The class of a column's top: ground at height 0, else protrusion (the truth's).
fn top_class(value: f32) -> PixelClass {
    if value > 0.0 {
        PixelClass::Protrusion
    } else {
        PixelClass::Ground
    }
}

/// The class of the vertical face between heights `lo < hi`: a wall where the step
/// is at least [`MIN_WALL_STEP`], else part of the top above it (the truth's rule,
/// taken in f64 as the truth takes it).
fn wall_class(lo: f32, hi: f32) -> PixelClass {
    if f64::from(hi) - f64::from(lo) >= f64::from(MIN_WALL_STEP) {
        PixelClass::Wall
    } else {
        top_class(hi)
    }
}

/// Bytes charged against a limit by several threads; once over, it stays over and
/// the work stops.
struct Budget {
    used: AtomicU64,
    limit: u64,
    over: AtomicBool,
}

impl Budget {
    fn new(limit: u64) -> Self {
        Budget { used: AtomicU64::new(0), limit, over: AtomicBool::new(false) }
    }

    /// Charges `bytes`; false once the total is over the limit.
    fn charge(&self, bytes: u64) -> bool {
        let total = self.used.fetch_add(bytes, Ordering::Relaxed).saturating_add(bytes);
        if total > self.limit {
            self.over.store(true, Ordering::Relaxed);
        }
        !self.over()
    }

    fn over(&self) -> bool {
        self.over.load(Ordering::Relaxed)
    }

    fn used(&self) -> u64 {
        self.used.load(Ordering::Relaxed)
    }
}

/// `f(0..n)` on every core, in order. (A panic in `f` is passed on.)
fn par_map<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).min(n);
    if threads <= 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= n {
                return done;
            }
            done.push((i, f(i)));
        }
    };
    let mut slots: Vec<Option<T>> = (0..n).map(|_| None).collect();
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads).map(|_| s.spawn(work)).collect();
        for worker in workers {
            for (i, value) in worker.join().unwrap_or_else(|e| std::panic::resume_unwind(e)) {
                slots[i] = Some(value);
            }
        }
    });
    slots.into_iter().map(|v| v.expect("every index is mapped once")).collect()
}
