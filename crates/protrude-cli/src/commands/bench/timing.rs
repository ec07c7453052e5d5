//! Timing a contender's frames on the GPU, into a [`Timing`] (the one median, from
//! [`protrude_truth::measure`]).

use super::contenders::Contender;
use anyhow::{bail, Result};
use protrude::{Camera, Frame, Method, RenderSettings};
use protrude_gpu::{FrameTargets, GpuScene, Renderer};
use protrude_truth::Timing;
use std::time::Instant;

/// Renders `contender` into `targets` once and reads that frame back (for its fetch
/// and iteration counts and its classes), draws `warmup` more frames untimed, then
/// times `frames` frames one at a time: each the render pass's GPU time where the
/// adapter has timestamp queries, else the wall-clock time from submitting the frame
/// to the GPU being idle.
pub fn time_contender(
    renderer: &Renderer,
    targets: &FrameTargets,
    gpu_scene: &GpuScene,
    camera: &Camera,
    contender: &Contender,
    warmup: u32,
    frames: u32,
) -> Result<(Frame, Timing)> {
    let (method, settings) = (contender.method, &contender.settings);
    renderer.draw(targets, gpu_scene, camera, method, settings)?;
    let frame = renderer.read_back(targets)?;
    let timing = time_frames(renderer, targets, gpu_scene, camera, method, settings, warmup, frames)?;
    Ok((frame, timing))
}

/// Times `frames` frames of `method` after `warmup` untimed ones: the GPU time of each
/// where the adapter has timestamps, else its wall-clock time.
#[allow(clippy::too_many_arguments)]
pub fn time_frames(
    renderer: &Renderer,
    targets: &FrameTargets,
    gpu_scene: &GpuScene,
    camera: &Camera,
    method: Method,
    settings: &RenderSettings,
    warmup: u32,
    frames: u32,
) -> Result<Timing> {
    let ctx = renderer.context();
    for _ in 0..warmup {
        renderer.draw(targets, gpu_scene, camera, method, settings)?;
        ctx.wait_idle()?;
    }
    let mut samples = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        let start = Instant::now();
        renderer.draw(targets, gpu_scene, camera, method, settings)?;
        let gpu = targets.gpu_ms(ctx)?;
        ctx.wait_idle()?;
        samples.push(gpu.unwrap_or_else(|| start.elapsed().as_secs_f64() * 1e3));
    }
    match Timing::of(&samples) {
        Some(t) => Ok(t),
        None => bail!("no frames were timed (--frames must be at least 1)"),
    }
}
