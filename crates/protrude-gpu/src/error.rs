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
