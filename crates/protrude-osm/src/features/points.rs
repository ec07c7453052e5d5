//! The points a projection is laid around, kept in a scratch file: every node of every
//! building's outer rings, too many to hold for a large extract, and read twice by
//! [`Projection::around`](protrude::scene::geo::Projection::around).

use crate::error::{Error, Result};
use crate::model::LatLon;
use crate::scratch::{scratch_error, Scratch};
use std::cell::RefCell;
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::PathBuf;
use std::rc::Rc;

/// Gathers points into a scratch file.
pub struct PointsWriter {
    path: PathBuf,
    out: BufWriter<File>,
}

/// The points written, as an iterator that can be cloned (each clone reads the file
/// from its start). A read error ends the iteration and is kept for
/// [`Points::failed`].
pub struct Points {
    path: Rc<PathBuf>,
    input: Option<BufReader<File>>,
    failed: Rc<RefCell<Option<Error>>>,
}

impl Points {
    /// A writer of a new points file in `scratch`.
    pub fn create(scratch: &Scratch) -> Result<PointsWriter> {
        let path = scratch.file("points");
        let out = BufWriter::new(File::create(&path).map_err(|e| scratch_error(&path, e))?);
        Ok(PointsWriter { path, out })
    }

    /// Where a read error, if one happens, is kept.
    pub fn failed(&self) -> Rc<RefCell<Option<Error>>> {
        self.failed.clone()
    }

    fn fail(&mut self, e: std::io::Error) {
        self.input = None;
        self.failed.borrow_mut().get_or_insert(scratch_error(&self.path, e));
    }
}

impl PointsWriter {
    /// Adds a point.
    pub fn push(&mut self, p: LatLon) -> Result<()> {
        let mut bytes = [0u8; 16];
        bytes[..8].copy_from_slice(&p.lat.to_le_bytes());
        bytes[8..].copy_from_slice(&p.lon.to_le_bytes());
        self.out.write_all(&bytes).map_err(|e| scratch_error(&self.path, e))
    }

    /// Closes the file, to be read.
    pub fn finish(self) -> Result<Points> {
        let PointsWriter { path, out } = self;
        out.into_inner().map_err(|e| scratch_error(&path, e.into_error()))?;
        let input = BufReader::new(File::open(&path).map_err(|e| scratch_error(&path, e))?);
        Ok(Points { path: Rc::new(path), input: Some(input), failed: Rc::new(RefCell::new(None)) })
    }
}

impl Clone for Points {
    fn clone(&self) -> Points {
        let mut points = Points { path: self.path.clone(), input: None, failed: self.failed.clone() };
        match File::open(&*self.path) {
            Ok(f) => points.input = Some(BufReader::new(f)),
            Err(e) => points.fail(e),
        }
        points
    }
}

impl Iterator for Points {
    type Item = LatLon;

    fn next(&mut self) -> Option<LatLon> {
        let input = self.input.as_mut()?;
        let mut bytes = [0u8; 16];
        let mut got = 0;
        while got < 16 {
            match input.read(&mut bytes[got..]) {
                Ok(0) if got == 0 => {
                    self.input = None;
                    return None;
                }
                Ok(0) => {
                    self.fail(std::io::Error::new(std::io::ErrorKind::UnexpectedEof, "a point cut short"));
                    return None;
                }
                Ok(n) => got += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    self.fail(e);
                    return None;
                }
            }
        }
        let f = |k: usize| f64::from_le_bytes(bytes[k..k + 8].try_into().expect("8 bytes"));
        Some(LatLon { lat: f(0), lon: f(8) })
    }
}
