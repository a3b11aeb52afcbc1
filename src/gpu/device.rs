//! A compute device for the GPU backend: the adapter wgpu finds (the `WGPU_BACKEND` variable
//! may restrict where it looks), with the limits the solver's shaders need.

/// A device and its queue, with the adapter behind them.
pub struct Compute {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

/// Storage buffers the solver's shaders bind at once.
pub const STORAGE_BUFFERS: u32 = 19;

impl Compute {
    /// The best adapter and a device on it with its full limits; with `hardware`, refused
    /// where that adapter is a software one (Mesa's lavapipe, WARP).
    pub fn open(hardware: bool) -> Result<Compute, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| {
            format!(
                "no GPU adapter found ({e}); install a Vulkan driver (or Mesa's lavapipe: \
                 libvulkan1 mesa-vulkan-drivers), or use --backend cpu"
            )
        })?;
        let info = adapter.get_info();
        if hardware && info.device_type == wgpu::DeviceType::Cpu {
            return Err(format!("no hardware GPU adapter (only {}, a software one)", info.name));
        }
        let limits = adapter.limits();
        if limits.max_storage_buffers_per_shader_stage < STORAGE_BUFFERS {
            return Err(format!(
                "the adapter {} allows {} storage buffers per shader stage \
                 (max_storage_buffers_per_shader_stage); the solver needs {STORAGE_BUFFERS}",
                info.name, limits.max_storage_buffers_per_shader_stage
            ));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("jetsph compute"),
            // Timestamps, where the adapter has them, split `jetsph bench`'s time by stage.
            required_features: adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| format!("the adapter {} refused a device: {e}", info.name))?;
        Ok(Compute { adapter, device, queue })
    }

    /// "name (backend)" of the adapter.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?})", i.name, i.backend)
    }
}
