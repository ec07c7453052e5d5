//! The GPU crate's error type.

use crate::shaders::ShaderSourceError;

/// What can go wrong on the GPU path. Every message says what failed and, where it
/// helps, what to do about it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter on the requested backends.
    #[error(
        "no GPU adapter found for backend {backend} (adapters seen: {seen}); \
         on a machine without a GPU install Mesa's software drivers \
         (Debian: mesa-vulkan-drivers libvulkan1 for Vulkan, libegl-mesa0 for GL)"
    )]
    NoAdapter {
        /// The backend asked for.
        backend: String,
        /// Adapters that were found on any backend, described.
        seen: String,
    },
    /// A backend name that is not known.
    #[error("unknown backend '{0}' (expected vulkan, gl, metal, dx12 or auto)")]
    UnknownBackend(String),
    /// The adapter refused to create a device.
    #[error("the adapter {adapter} refused to create a device: {reason}")]
    RequestDevice {
        /// The adapter.
        adapter: String,
        /// Why.
        reason: String,
    },
    /// A texture too large for the device even when split into tiles: its layers
    /// would outnumber the device's array layers at the largest tile it allows.
    #[error(
        "the {what} is {width}x{height} texels: even in tiles of {max_side}x{max_side} it needs \
         more than this device's {max_layers} texture layers; use a coarser resolution"
    )]
    TextureTooLarge {
        /// Which texture.
        what: &'static str,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The device's largest 2D texture side.
        max_side: u32,
        /// The device's most array layers.
        max_layers: u32,
    },
    /// An invalid setting or scene parameter (a height scale, say).
    #[error(transparent)]
    Invalid(#[from] protrude::Error),
    /// A shader file could not be assembled.
    #[error(transparent)]
    ShaderSource(#[from] ShaderSourceError),
    /// wgpu reported a validation or out-of-memory error.
    #[error("GPU error while {doing}: {message}")]
    Wgpu {
        /// What was being done.
        doing: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// The GPU did not finish in time or reading back failed.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// A method that needs the whole scene uploaded, asked to draw a streamed tileset.
    #[error(
        "the method {method} draws a scene uploaded whole; a streamed tileset is drawn with protruded-exact \
         (or open a tileset small enough to upload whole without --stream)"
    )]
    NotStreamable {
        /// The method.
        method: String,
    },
    /// A streamed tileset that cannot be drawn as asked: a tile that did not arrive, a
    /// root tile that failed, a tileset the stream cannot hold.
    #[error("streaming {}: {reason}", path.display())]
    Stream {
        /// The tileset.
        path: std::path::PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A tile cache too small for what a frame must hold.
    #[error(
        "the tile cache of {cache_mib:.0} MiB holds {slots} tiles of {slot_mib:.1} MiB, and this frame needs \
         {needed} (its tiles and the pinned root levels); give a larger --cache-mib (at least {:.0}) or a \
         larger --max-error",
        (f64::from(*needed) * slot_mib).ceil()
    )]
    CacheTooSmall {
        /// The cache's budget, MiB.
        cache_mib: f64,
        /// Its slots.
        slots: u32,
        /// The slots needed.
        needed: u32,
        /// One slot's size, MiB.
        slot_mib: f64,
    },
    /// The device was lost (destroyed, a driver reset, the GPU removed): nothing more
    /// can be done on it; a new context must be opened.
    #[error("the GPU device was lost ({0}); open it again to go on")]
    DeviceLost(String),
}

impl GpuError {
    /// A copy of a fault as [`crate::GpuContext::fault`] keeps them (lost devices and
    /// wgpu's errors; anything else by its message).
    pub(crate) fn copy_of(&self) -> GpuError {
        match self {
            GpuError::DeviceLost(reason) => GpuError::DeviceLost(reason.clone()),
            GpuError::Wgpu { doing, message } => GpuError::Wgpu { doing, message: message.clone() },
            other => GpuError::Readback(other.to_string()),
        }
    }
}
