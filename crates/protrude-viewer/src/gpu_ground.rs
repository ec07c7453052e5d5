//! What the viewer draws on the GPU: a scene uploaded whole, or a tileset streamed
//! (issue 23). A streamed tileset opens as soon as its root levels are resident; each
//! frame then asks for the tiles its view needs, nearest first, and writes at most
//! [`UPLOADS_PER_FRAME`] of those that have arrived ([`STILL_UPLOADS_PER_FRAME`] while
//! the camera rests), so a frame never waits on the disk and shows what is not resident
//! yet from its nearest resident ancestor.

use crate::error::ViewerError;
use protrude::{Camera, ImageSize, Scene};
use protrude_gpu::{GpuError, GpuScene, Renderer, StreamFrame, StreamOptions, TileStream, Tiling, Uploads};
use std::path::PathBuf;

/// Tiles written into the cache per frame while the camera moves: enough to refine
/// within a second, few enough that the writes stay a small part of a frame.
pub const UPLOADS_PER_FRAME: usize = 6;

/// Tiles written per frame while the camera is still: a still view has no motion to
/// keep smooth, so it takes what has arrived in bigger steps and is complete as soon as
/// the loaders are done (the street view of the 32 km city, 34 tiles: in three or four
/// frames instead of seven).
pub const STILL_UPLOADS_PER_FRAME: usize = 32;

/// How far ahead a moving camera's tiles are asked for: where its last frame's motion
/// takes it in this many frames.
pub const PREFETCH_FRAMES: f32 = 10.0;

/// Where a camera that moved from `before` to `now` in one frame will be in
/// [`PREFETCH_FRAMES`] frames, going on as it went: `None` where it did not move.
pub(crate) fn ahead_of(before: &Camera, now: &Camera) -> Option<Camera> {
    let step = now.eye - before.eye;
    let turn = now.target - before.target;
    if step.length_squared() == 0.0 && turn.length_squared() == 0.0 {
        return None;
    }
    let ahead = Camera { eye: now.eye + step * PREFETCH_FRAMES, target: now.target + turn * PREFETCH_FRAMES, ..*now };
    ahead.validate().is_ok().then_some(ahead)
}

/// A tileset to stream, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamSource {
    /// The tileset (.pmtiles).
    pub path: PathBuf,
    /// The cache's budget, the level-of-detail error, the loader's threads.
    pub options: StreamOptions,
}

/// The ground as the GPU holds it.
pub(crate) enum GpuGround {
    /// A scene uploaded whole.
    Whole(Box<GpuScene>),
    /// A tileset streamed: the stream, how many times tiles were written (each write
    /// changes the image, so the refinement starts again), and the last frame's report.
    Streamed { stream: Box<TileStream>, generation: u64, last: Option<StreamFrame> },
}

impl GpuGround {
    /// `scene` uploaded in tiles of `tiling`, or the tileset of `source` opened for
    /// streaming (then `scene` is its overview, for the views and the ground under the
    /// camera).
    pub(crate) fn open(
        renderer: &Renderer,
        scene: &Scene,
        tiling: Tiling,
        source: Option<&StreamSource>,
    ) -> Result<GpuGround, ViewerError> {
        Ok(match source {
            None => GpuGround::Whole(Box::new(renderer.upload_tiled(scene, tiling)?)),
            Some(s) => GpuGround::Streamed {
                stream: Box::new(renderer.open_stream(&s.path, s.options)?),
                generation: 0,
                last: None,
            },
        })
    }

    /// The scene the renderer draws.
    pub(crate) fn scene(&self) -> &GpuScene {
        match self {
            GpuGround::Whole(scene) => scene,
            GpuGround::Streamed { stream, .. } => stream.scene(),
        }
    }

    /// Whether the ground is a streamed tileset.
    pub(crate) fn is_streamed(&self) -> bool {
        matches!(self, GpuGround::Streamed { .. })
    }

    /// Makes a streamed ground ready for the view of `camera` on an image of `size`
    /// (the window's: the level of detail is chosen for the pixels shown): asks for the
    /// tiles it lacks and writes those that have arrived, within the frame's budget.
    /// Returns the tiles that failed this frame, each once, to report.
    /// `ahead` is where the camera is going (see [`TileStream::prepare_ahead`]); `still`
    /// whether it rests this frame (then more tiles are written at once).
    pub(crate) fn prepare(
        &mut self,
        renderer: &Renderer,
        camera: &Camera,
        ahead: Option<&Camera>,
        still: bool,
        size: ImageSize,
    ) -> Result<Vec<String>, GpuError> {
        let GpuGround::Streamed { stream, generation, last } = self else { return Ok(Vec::new()) };
        let uploads = Uploads::AtMost(if still { STILL_UPLOADS_PER_FRAME } else { UPLOADS_PER_FRAME });
        let frame = stream.prepare_ahead(renderer.context(), camera, ahead, size, uploads)?;
        if frame.tiles_loaded > 0 {
            *generation += 1;
        }
        let failures = frame
            .failures
            .iter()
            .map(|(k, why)| format!("tile {}/{} of level {} drawn from its ancestor: {why}", k.x, k.y, k.level))
            .collect();
        *last = Some(frame);
        Ok(failures)
    }

    /// Changes each time the image of a still view would change: a streamed ground's
    /// tile writes.
    pub(crate) fn generation(&self) -> u64 {
        match self {
            GpuGround::Whole(_) => 0,
            GpuGround::Streamed { generation, .. } => *generation,
        }
    }

    /// Whether tiles the last frame wanted are still on their way (the viewer keeps
    /// drawing until they are in).
    pub(crate) fn refining(&self) -> bool {
        match self {
            GpuGround::Whole(_) => false,
            GpuGround::Streamed { last, .. } => last.as_ref().is_some_and(|f| f.pending > 0 || f.from_ancestor > 0),
        }
    }

    /// The panel's line on the ground: its tiles, or the stream's cache and what is
    /// still loading.
    pub(crate) fn status(&self) -> String {
        match self {
            GpuGround::Whole(scene) => {
                let grid = scene.ground_tiles();
                let [across, down] = grid.counts();
                format!("ground: {across}x{down} tiles of {}x{} texels", grid.tile[0], grid.tile[1])
            }
            GpuGround::Streamed { stream, last, .. } => {
                let Some(f) = last else { return format!("streaming {}", stream.path().display()) };
                let levels: Vec<String> = f
                    .tiles_drawn
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .map(|(l, n)| format!("{n}@{l}"))
                    .collect();
                format!(
                    "streamed: {} of {} tiles resident ({:.0} of {} MiB), {} pending, {} from an ancestor; drawn \
                     (tiles@level) {}",
                    f.resident,
                    stream.slots(),
                    (f.resident as u64 * stream.slot_bytes()) as f64 / f64::from(1 << 20),
                    stream.options().cache_bytes >> 20,
                    f.pending,
                    f.from_ancestor,
                    levels.join(" ")
                )
            }
        }
    }

    /// The last streamed frame's report.
    pub(crate) fn last_frame(&self) -> Option<&StreamFrame> {
        match self {
            GpuGround::Whole(_) => None,
            GpuGround::Streamed { last, .. } => last.as_ref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn a_moving_camera_is_fetched_for_where_its_motion_leads_and_a_still_one_not() {
        let before = Camera::new(Vec3::new(0.0, 0.0, 10.0), Vec3::new(0.0, 50.0, 0.0), 50.0).unwrap();
        let now = Camera { eye: before.eye + Vec3::Y * 2.0, target: before.target + Vec3::Y * 2.0, ..before };
        let ahead = ahead_of(&before, &now).expect("it moves");
        assert!((ahead.eye - (now.eye + Vec3::Y * 2.0 * PREFETCH_FRAMES)).length() < 1e-4);
        assert!((ahead.target - ahead.eye - (now.target - now.eye)).length() < 1e-4, "looking the same way");
        assert!(ahead_of(&now, &now).is_none());
    }
}
