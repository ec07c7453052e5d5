//! Copying render targets back to the CPU.

use crate::context::GpuContext;
use crate::error::GpuError;

/// A buffer that a texture is copied into, with the row padding wgpu requires:
/// record the copy into an encoder, submit it, then [`Readback::read`].
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_texel: u32,
    padded_row: u32,
}

impl Readback {
    /// Records a copy of `texture` (all of mip 0, layer 0) into a new buffer.
    pub fn record(
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        bytes_per_texel: u32,
    ) -> Self {
        Self::record_level(ctx, encoder, texture, 0, 0, bytes_per_texel)
    }

    /// Records a copy of mip level `mip_level` of array layer `layer` of `texture`.
    pub fn record_level(
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        mip_level: u32,
        layer: u32,
        bytes_per_texel: u32,
    ) -> Self {
        let (width, height) = ((texture.width() >> mip_level).max(1), (texture.height() >> mip_level).max(1));
        let unpadded = width * bytes_per_texel;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = unpadded.div_ceil(align) * align;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level,
                origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        Readback { buffer, width, height, bytes_per_texel, padded_row }
    }

    /// Maps the buffer (after the copy was submitted) and returns the tightly packed
    /// texels, row-major from the top.
    pub fn read(self, ctx: &GpuContext) -> Result<Vec<u8>, GpuError> {
        let bytes = map_read(ctx, &self.buffer)?;
        let row = (self.width * self.bytes_per_texel) as usize;
        let mut out = Vec::with_capacity(row * self.height as usize);
        for r in 0..self.height as usize {
            let start = r * self.padded_row as usize;
            out.extend_from_slice(&bytes[start..start + row]);
        }
        Ok(out)
    }
}

/// Maps a whole MAP_READ buffer and copies its contents out.
pub(crate) fn map_read(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.wait_idle()?;
    match rx.try_recv() {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(GpuError::Readback(e.to_string())),
        Err(_) => return Err(GpuError::Readback("the buffer was not mapped after the GPU went idle".into())),
    }
    let data = buffer.get_mapped_range(..).map_err(|e| GpuError::Readback(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(data)
}
