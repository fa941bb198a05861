//! A wgpu device without a window: for offscreen images, the CLI and tests.
//!
//! Any adapter will do, a software one included (Mesa's lavapipe on Vulkan,
//! llvmpipe on GL through EGL, no display needed). With
//! [`AdapterPreference::Cpu`] a CPU adapter is taken when there is one, so
//! that golden images come from the same rasteriser on every machine.

use super::RenderError;

/// Which adapter to prefer when several exist.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdapterPreference {
    /// wgpu's choice (a discrete GPU over an integrated one over software).
    #[default]
    Any,
    /// A software (CPU) adapter if there is one, Vulkan before GL; else any.
    Cpu,
}

/// An instance, adapter, device and queue.
#[derive(Debug)]
pub struct GpuContext {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// A device on wgpu's preferred adapter (any kind).
    pub fn headless() -> Result<GpuContext, RenderError> {
        Self::headless_with(AdapterPreference::Any)
    }

    /// A device on the adapter this preference picks. Environment variables
    /// `WGPU_BACKEND` etc. are honoured. Fails with
    /// [`RenderError::NoAdapter`] when no adapter exists at all.
    pub fn headless_with(pref: AdapterPreference) -> Result<GpuContext, RenderError> {
        pollster::block_on(Self::create(pref))
    }

    async fn create(pref: AdapterPreference) -> Result<GpuContext, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let mut adapter = None;
        if pref == AdapterPreference::Cpu {
            let mut all = instance.enumerate_adapters(wgpu::Backends::all()).await;
            all.retain(|a| a.get_info().device_type == wgpu::DeviceType::Cpu);
            all.sort_by_key(|a| match a.get_info().backend {
                wgpu::Backend::Vulkan => 0,
                wgpu::Backend::Gl => 1,
                _ => 2,
            });
            adapter = all.into_iter().next();
        }
        let adapter = match adapter {
            Some(a) => a,
            None => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                })
                .await
                .map_err(|source| RenderError::NoAdapter { source })?,
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("modescope offscreen"),
                required_features: wgpu::Features::empty(),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|source| RenderError::RequestDevice {
                adapter: adapter.get_info().name,
                source,
            })?;
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)", for logs and reports.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}
