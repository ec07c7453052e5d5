//! `protruded-exact`'s beams (issue 21; `shaders/shared/beam.wgsl`): a compute pass
//! before the frame's render pass walks the rays of each [`BEAM_BLOCK`] x
//! [`BEAM_BLOCK`] block of pixels together, conservatively, to where any of them may
//! first meet a column, and writes that point (t along the rays) per block; each
//! pixel's walk then starts there. The rays of a block cross the same empty cells
//! until the first of them comes near a column (along a street, over the roofs, into
//! the sky), so the pass pays once a block for what every pixel paid. Only space the
//! whole beam passes over is skipped, so every pixel meets what it met before.
//!
//! The pass runs where the device has compute shaders and storage buffers in both
//! stages ([`supported`]), the settings ask for it
//! ([`protrude::RenderSettings::beams`]) and the eye is inside the volume's box
//! ([`pays`]); elsewhere the pixels walk from the eye or the box, as before. The web
//! page (`protrude-web`'s `web/app.js`) runs the same pass by the same rule.

use crate::context::GpuContext;
use crate::uniforms::FrameUniforms;
use protrude::ImageSize;

/// Pixels a block is across and down (keep in sync with `BEAM_BLOCK` in
/// `shaders/shared/beam.wgsl`).
pub const BEAM_BLOCK: u32 = 8;

/// The beams pass's entry point (`shaders/shared/beam.wgsl`).
pub const ENTRY_POINT: &str = "cs_beam";

/// `protruded-exact`'s fragment stage after the pass (`shaders/protruded_exact.wgsl`).
pub const FRAGMENT: &str = "fs_beam";

/// Invocations a workgroup of the pass is across and down (`cs_beam`'s
/// `@workgroup_size`).
pub const WORKGROUP: u32 = 8;

/// Whether `ctx`'s device can run the pass: compute shaders, and a storage buffer in
/// the compute and fragment stages.
pub fn supported(ctx: &GpuContext) -> bool {
    let downlevel = ctx.adapter.get_downlevel_capabilities();
    downlevel.flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        && ctx.device.limits().max_storage_buffers_per_shader_stage >= 1
}

/// Whether the pass pays for itself in the frame of `uniforms`: where the eye is inside
/// the volume's box (a street, a courtyard, among the roofs). There every pixel's walk
/// starts at the eye's own texel and climbs the pyramid cell by cell along the open
/// street or into the sky, and the beams take that once a block: on lavapipe, 15-20 %
/// fewer instructions a street frame (3.3-4.4 steps a pixel where there were 11-12).
/// From outside, rays enter through the box's top at the pyramid's top level, whose
/// cells skip the empty space above the roofs already: the beams there saved a fifth
/// of the steps but cost as many instructions as they saved, so the pass is not run.
pub fn pays(uniforms: &FrameUniforms) -> bool {
    let eye = uniforms.eye;
    let top = uniforms.volume_top * uniforms.height_scale;
    (0..2).all(|i| eye[i] >= uniforms.base_min[i] && eye[i] <= uniforms.base_max[i]) && eye[2] >= 0.0 && eye[2] <= top
}

/// The blocks across and down a frame of `size`.
pub fn blocks(size: ImageSize) -> (u32, u32) {
    (size.width.div_ceil(BEAM_BLOCK), size.height.div_ceil(BEAM_BLOCK))
}

/// The buffer of a frame of `size`'s starts: one a block, row by row (`BeamStart`: t
/// and a level, 8 bytes).
pub(crate) fn starts_buffer(device: &wgpu::Device, size: ImageSize) -> wgpu::Buffer {
    let (x, y) = blocks(size);
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("beam starts"),
        size: u64::from(x) * u64::from(y) * 8,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    })
}

/// Records the pass for a frame of `size`: `pipeline` with the scene's bind group
/// (group 0) and the starts' (group 1), timed from its start where `timestamps` are
/// given.
pub(crate) fn record(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::ComputePipeline,
    groups: [&wgpu::BindGroup; 2],
    size: ImageSize,
    timestamps: Option<wgpu::ComputePassTimestampWrites<'_>>,
) {
    let (x, y) = blocks(size);
    let mut pass =
        encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("beams"), timestamp_writes: timestamps });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, groups[0], &[]);
    pass.set_bind_group(1, groups[1], &[]);
    pass.dispatch_workgroups(x.div_ceil(WORKGROUP), y.div_ceil(WORKGROUP), 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_every_pixel() {
        assert_eq!(blocks(ImageSize { width: 800, height: 600 }), (100, 75));
        assert_eq!(blocks(ImageSize { width: 801, height: 1 }), (101, 1));
    }

    #[test]
    fn the_block_matches_the_shader() {
        let source = crate::shaders::source("shared/beam.wgsl").unwrap();
        assert!(source.contains(&format!("const BEAM_BLOCK: u32 = {BEAM_BLOCK}u;")));
        assert!(source.contains(&format!("@workgroup_size({WORKGROUP}, {WORKGROUP})")));
    }
}
