use super::error::GpuError;

/// Which adapters qualify.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdapterChoice {
    /// A hardware GPU (discrete, integrated or virtual); `--backend auto`.
    Hardware,
    /// Any adapter, software ones such as lavapipe included; `--backend gpu`.
    Any,
}

/// An open device with its queue and the adapter's description.
pub struct Gpu {
    /// The device, opened with no optional features and the adapter's own limits.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, type and backend, as reported when it was opened.
    pub info: wgpu::AdapterInfo,
}

impl Gpu {
    /// `gpu:<adapter name> (<type>)`, as the report's `backend` says it.
    pub fn label(&self) -> String {
        super::backend::adapter_label(&self.info)
    }
}

fn rank(t: wgpu::DeviceType) -> Option<u8> {
    use wgpu::DeviceType::*;
    match t {
        DiscreteGpu => Some(0),
        IntegratedGpu => Some(1),
        VirtualGpu => Some(2),
        Other => Some(3),
        Cpu => None,
    }
}

/// Opens the best adapter that qualifies: discrete before integrated before virtual, and for
/// [`AdapterChoice::Any`] a software adapter when there is no hardware one.
/// `WGPU_BACKEND` and the other wgpu environment variables are honoured.
pub fn acquire(choice: AdapterChoice) -> Result<Gpu, GpuError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let best = adapters
        .into_iter()
        .filter_map(|a| {
            let info = a.get_info();
            let r = match (rank(info.device_type), choice) {
                (Some(r), _) => r,
                (None, AdapterChoice::Any) => 4,
                (None, AdapterChoice::Hardware) => return None,
            };
            Some((r, a))
        })
        .min_by_key(|(r, _)| *r)
        .map(|(_, a)| a);
    let adapter = best.ok_or(GpuError::NoAdapter(match choice {
        AdapterChoice::Hardware => " that is a hardware GPU",
        AdapterChoice::Any => "",
    }))?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("comply"),
        required_features: wgpu::Features::empty(),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| GpuError::Device(e.to_string()))?;
    Ok(Gpu {
        device,
        queue,
        info,
    })
}
