//! The GPU context: instance, adapter, device and queue, and which backend they use.
//!
//! One helper builds the device for the CLI, the tests and the benchmarks alike. It
//! can prefer a CPU (software) adapter, which is what the test suite asks for, so
//! results on a developer's machine match CI's lavapipe or llvmpipe.

use crate::error::GpuError;
use std::sync::{Arc, Mutex};

/// Which graphics API to run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// Whatever `WGPU_BACKEND` says, else every backend wgpu has.
    Auto,
    /// Vulkan (lavapipe on machines without a GPU).
    Vulkan,
    /// OpenGL / GLES through EGL (llvmpipe on machines without a GPU).
    Gl,
    /// Metal.
    Metal,
    /// Direct3D 12.
    Dx12,
}

impl Backend {
    /// Parses `vulkan`, `gl`, `metal`, `dx12` or `auto` (case-insensitive; `gles`
    /// and `opengl` mean `gl`, `vk` means `vulkan`).
    pub fn parse(name: &str) -> Result<Self, GpuError> {
        Ok(match name.to_ascii_lowercase().as_str() {
            "auto" => Backend::Auto,
            "vulkan" | "vk" => Backend::Vulkan,
            "gl" | "gles" | "opengl" => Backend::Gl,
            "metal" | "mtl" => Backend::Metal,
            "dx12" | "d3d12" => Backend::Dx12,
            _ => return Err(GpuError::UnknownBackend(name.to_owned())),
        })
    }

    /// The wgpu backend set this choice stands for.
    pub fn backends(self) -> wgpu::Backends {
        match self {
            Backend::Auto => wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()),
            Backend::Vulkan => wgpu::Backends::VULKAN,
            Backend::Gl => wgpu::Backends::GL,
            Backend::Metal => wgpu::Backends::METAL,
            Backend::Dx12 => wgpu::Backends::DX12,
        }
    }
}

/// Which kind of adapter to prefer when several are present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterPreference {
    /// A real GPU first (discrete, then integrated), software last.
    HighPerformance,
    /// A software (CPU) adapter first: what the tests use, for repeatable results.
    Software,
}

/// An open device with its queue and what we learnt about the adapter.
pub struct GpuContext {
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, driver and backend, for reports.
    pub adapter_label: String,
    /// Whether render passes can be timed with timestamp queries.
    pub timestamps: bool,
    /// The first fault the device reported outside an error scope: its loss, or an
    /// uncaptured error (an allocation that failed, say). See [`GpuContext::fault`].
    fault: Arc<Mutex<Faults>>,
}

/// What [`GpuContext::fault`] reports: the device's loss, and the first uncaptured error
/// not yet reported.
#[derive(Default)]
struct Faults {
    lost: Option<GpuError>,
    error: Option<GpuError>,
}

impl GpuContext {
    /// Opens a device on `backend`, picking the adapter by `preference`.
    pub fn new(backend: Backend, preference: AdapterPreference) -> Result<Self, GpuError> {
        pollster::block_on(Self::new_async(backend, preference))
    }

    /// Opens a device whose limits are the adapter's, lowered by `lower`: how to
    /// reproduce a smaller device (a WebGL2 browser's 4096-texel textures, say) on a
    /// large one. Raising a limit above the adapter's fails to open the device.
    pub fn with_limits(
        backend: Backend,
        preference: AdapterPreference,
        lower: impl FnOnce(&mut wgpu::Limits),
    ) -> Result<Self, GpuError> {
        pollster::block_on(async {
            let instance = Self::instance(backend);
            Self::open(&instance, backend, preference, None, lower).await
        })
    }

    async fn new_async(backend: Backend, preference: AdapterPreference) -> Result<Self, GpuError> {
        let instance = Self::instance(backend);
        Self::for_instance(&instance, backend, preference, None).await
    }

    fn instance(backend: Backend) -> wgpu::Instance {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backend.backends();
        wgpu::Instance::new(desc)
    }

    /// Opens a device from an existing instance, on an adapter that can present to
    /// `surface` when one is given (what a window needs).
    pub async fn for_instance(
        instance: &wgpu::Instance,
        backend: Backend,
        preference: AdapterPreference,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, GpuError> {
        Self::open(instance, backend, preference, surface, |_| {}).await
    }

    async fn open(
        instance: &wgpu::Instance,
        backend: Backend,
        preference: AdapterPreference,
        surface: Option<&wgpu::Surface<'_>>,
        lower: impl FnOnce(&mut wgpu::Limits),
    ) -> Result<Self, GpuError> {
        let backends = backend.backends();
        let mut adapters = instance.enumerate_adapters(backends).await;
        if let Some(surface) = surface {
            adapters.retain(|a| a.is_surface_supported(surface));
        }
        let rank = |a: &wgpu::Adapter| {
            use wgpu::DeviceType::*;
            let t = a.get_info().device_type;
            match (preference, t) {
                (AdapterPreference::Software, Cpu) => 0,
                (AdapterPreference::HighPerformance, DiscreteGpu) => 0,
                (AdapterPreference::HighPerformance, IntegratedGpu) => 1,
                (_, Cpu) => 3,
                (AdapterPreference::Software, _) => 1,
                _ => 2,
            }
        };
        adapters.sort_by_key(rank);
        let Some(adapter) = adapters.into_iter().next() else {
            let all = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle())
                .enumerate_adapters(wgpu::Backends::all())
                .await;
            let seen: Vec<String> = all.iter().map(|a| describe(&a.get_info())).collect();
            return Err(GpuError::NoAdapter {
                backend: format!("{backend:?}").to_lowercase(),
                seen: if seen.is_empty() { "none".into() } else { seen.join("; ") },
            });
        };
        let info = adapter.get_info();
        let adapter_label = describe(&info);
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let required_features = if timestamps { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() };
        let mut required_limits = adapter.limits();
        lower(&mut required_limits);
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("protrude"),
                required_features,
                required_limits,
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| GpuError::RequestDevice { adapter: adapter_label.clone(), reason: e.to_string() })?;
        let fault = watch_faults(&device);
        Ok(GpuContext { adapter, device, queue, adapter_label, timestamps, fault })
    }

    /// The fault the device has reported outside an error scope, if any: the device
    /// lost ([`GpuError::DeviceLost`]: destroyed, a driver reset, a GPU gone), or an
    /// error no scope caught ([`GpuError::Wgpu`], an allocation refused, say). Without
    /// this a lost device would make waits time out and an uncaptured error would abort
    /// the process; [`GpuContext::check`], [`GpuContext::wait_idle`] and so every
    /// readback return it instead.
    pub fn fault(&self) -> Option<GpuError> {
        let faults = self.faults();
        faults.lost.as_ref().or(faults.error.as_ref()).map(GpuError::copy_of)
    }

    /// `Err` with the fault ([`GpuContext::fault`]) if there is one. A lost device stays
    /// lost (open a new context); an uncaptured error is reported once and cleared.
    pub fn check(&self) -> Result<(), GpuError> {
        let mut faults = self.faults();
        if let Some(lost) = &faults.lost {
            return Err(lost.copy_of());
        }
        faults.error.take().map_or(Ok(()), Err)
    }

    /// The faults recorded so far. A destroyed device is lost only at the next poll
    /// (wgpu waits for its queue to drain), so this polls, without waiting, first.
    fn faults(&self) -> std::sync::MutexGuard<'_, Faults> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        self.fault.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The backend actually in use.
    pub fn backend(&self) -> wgpu::Backend {
        self.adapter.get_info().backend
    }

    /// Waits until the GPU has finished all submitted work. GL's wait returns a
    /// timeout after about two seconds even when nothing is wrong, so this loops
    /// on timeouts (up to a minute) instead of failing.
    ///
    /// A fault of the device ([`GpuContext::fault`]) ends the wait with that fault.
    pub fn wait_idle(&self) -> Result<(), GpuError> {
        for _ in 0..30 {
            self.check()?;
            match self
                .device
                .poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(std::time::Duration::from_secs(2)) })
            {
                Ok(_) => return self.check(),
                Err(wgpu::PollError::Timeout) => continue,
                Err(e) => return Err(self.check().err().unwrap_or_else(|| GpuError::Readback(e.to_string()))),
            }
        }
        Err(GpuError::Readback("the GPU did not finish within 60 s".into()))
    }
}

/// Records the device's faults outside error scopes (see [`GpuContext::fault`]): its
/// loss, and errors no scope caught, which wgpu's default handler would panic on (the
/// first until it is reported; later ones usually follow from it). A caller that
/// installs its own `on_uncaptured_error` handler (the viewer does) replaces the second.
fn watch_faults(device: &wgpu::Device) -> Arc<Mutex<Faults>> {
    let faults: Arc<Mutex<Faults>> = Arc::default();
    let lost = faults.clone();
    device.set_device_lost_callback(move |reason, message| {
        let reason = match reason {
            wgpu::DeviceLostReason::Destroyed => "it was destroyed".to_string(),
            other => format!("{other:?}: {message}"),
        };
        let mut faults = lost.lock().unwrap_or_else(|p| p.into_inner());
        faults.lost.get_or_insert(GpuError::DeviceLost(reason));
    });
    let uncaptured = faults.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        let doing = match e {
            wgpu::Error::OutOfMemory { .. } => "allocating GPU memory",
            _ => "working outside an error scope",
        };
        let mut faults = uncaptured.lock().unwrap_or_else(|p| p.into_inner());
        faults.error.get_or_insert(GpuError::Wgpu { doing, message: e.to_string() });
    }));
    faults
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    let driver = if info.driver_info.is_empty() { info.driver.clone() } else { info.driver_info.clone() };
    format!("{} ({:?}, {:?}, {})", info.name, info.backend, info.device_type, driver)
}
