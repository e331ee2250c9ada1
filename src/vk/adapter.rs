//! Physical devices: what each one is, whether the renderer can use it, and which one
//! to pick (discrete > integrated > virtual > CPU unless the user names one).

use std::fmt;
use std::str::FromStr;

use ash::vk;

use super::VkResultExt;
use super::error::{Error, Result};
use super::instance::Instance;

/// The kind of a physical device, in the order of preference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum DeviceKind {
    /// A discrete GPU.
    Discrete,
    /// A GPU sharing memory with the CPU.
    Integrated,
    /// A GPU in a virtual machine.
    Virtual,
    /// A software rasterizer such as llvmpipe (lavapipe).
    Cpu,
    /// Anything else.
    Other,
}

impl DeviceKind {
    fn from_vk(t: vk::PhysicalDeviceType) -> Self {
        match t {
            vk::PhysicalDeviceType::DISCRETE_GPU => DeviceKind::Discrete,
            vk::PhysicalDeviceType::INTEGRATED_GPU => DeviceKind::Integrated,
            vk::PhysicalDeviceType::VIRTUAL_GPU => DeviceKind::Virtual,
            vk::PhysicalDeviceType::CPU => DeviceKind::Cpu,
            _ => DeviceKind::Other,
        }
    }
}

impl fmt::Display for DeviceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DeviceKind::Discrete => "discrete GPU",
            DeviceKind::Integrated => "integrated GPU",
            DeviceKind::Virtual => "virtual GPU",
            DeviceKind::Cpu => "CPU (software rasterizer)",
            DeviceKind::Other => "other",
        })
    }
}

/// The limits of a device that the renderer consults.
#[derive(Debug, Clone, Copy)]
pub struct AdapterLimits {
    /// Largest width or height of a 2D image.
    pub max_image_dimension_2d: u32,
    /// Sample counts usable for colour attachments.
    pub color_sample_counts: vk::SampleCountFlags,
    /// Sample counts usable for depth attachments.
    pub depth_sample_counts: vk::SampleCountFlags,
    /// Preferred alignment of a row in image-to-buffer copies, in bytes.
    pub optimal_row_pitch_alignment: u64,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    /// Meaningful low bits of a timestamp on the graphics queue (0: no timestamps).
    pub timestamp_valid_bits: u32,
    /// Largest sampler anisotropy.
    pub max_sampler_anisotropy: f32,
    /// Most workgroups of one dispatch along x, y and z.
    pub max_compute_work_group_count: [u32; 3],
    /// Largest range of a storage buffer a descriptor can show, in bytes.
    pub max_storage_buffer_range: u32,
}

/// Optional features the renderer uses when the device has them.
#[derive(Debug, Clone, Copy, Default)]
pub struct AdapterFeatures {
    /// Anisotropic texture filtering.
    pub sampler_anisotropy: bool,
    /// Polygons drawn as lines (`--wireframe` without the barycentric fallback).
    pub fill_mode_non_solid: bool,
    /// Pipeline statistics queries (shader invocation counts in benchmarks).
    pub pipeline_statistics_query: bool,
}

/// One physical device as the loader reports it.
#[derive(Debug, Clone)]
pub struct AdapterInfo {
    /// Position in the loader's enumeration; what `--device INDEX` matches.
    pub index: usize,
    /// The device name, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub kind: DeviceKind,
    /// The driver's name, e.g. `llvmpipe`.
    pub driver_name: String,
    /// The driver's own version string, e.g. `Mesa 22.3.6 (LLVM 15.0.6)`.
    pub driver_info: String,
    /// The Vulkan version the device supports.
    pub api_version: u32,
    /// PCI vendor id.
    pub vendor_id: u32,
    /// Vendor-specific device id.
    pub device_id: u32,
    /// The device UUID; what `--device UUID` matches.
    pub uuid: [u8; 16],
    /// Identifies the driver's pipeline cache format; cache data from elsewhere is
    /// not reused.
    pub pipeline_cache_uuid: [u8; 16],
    /// The driver's version number, in its vendor's encoding.
    pub driver_version: u32,
    /// Limits the renderer consults.
    pub limits: AdapterLimits,
    /// Why the renderer cannot use this device, if it cannot.
    pub unsuitable: Option<String>,
    /// Optional features it has.
    pub features: AdapterFeatures,
    pub(crate) handle: vk::PhysicalDevice,
    pub(crate) graphics_queue_family: Option<u32>,
}

impl AdapterInfo {
    /// The UUID in the usual 8-4-4-4-12 form.
    pub fn uuid_string(&self) -> String {
        format_uuid(&self.uuid)
    }

    /// The API version as `major.minor.patch`.
    pub fn api_version_string(&self) -> String {
        let v = self.api_version;
        format!(
            "{}.{}.{}",
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v)
        )
    }

    /// True for CPU rasterizers such as llvmpipe: correct, but not a GPU to benchmark.
    pub fn is_software(&self) -> bool {
        self.kind == DeviceKind::Cpu
    }
}

/// Whether the device offers the device extension `name`.
pub(crate) fn has_device_extension(
    instance: &Instance,
    adapter: &AdapterInfo,
    name: &std::ffi::CStr,
) -> bool {
    // SAFETY: an enumeration on a physical device of this instance.
    unsafe {
        instance
            .raw()
            .enumerate_device_extension_properties(adapter.handle)
    }
    .unwrap_or_default()
    .iter()
    .any(|e| e.extension_name_as_c_str() == Ok(name))
}

/// Formats 16 bytes as a UUID string.
pub fn format_uuid(uuid: &[u8; 16]) -> String {
    let hex: String = uuid.iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// How the user names a device: `--device INDEX|NAME|UUID`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum DeviceSelector {
    /// The best suitable device.
    #[default]
    Auto,
    /// By position in the enumeration.
    Index(usize),
    /// By UUID.
    Uuid([u8; 16]),
    /// By a case-insensitive part of the name.
    Name(String),
}

impl FromStr for DeviceSelector {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let s = s.trim();
        if s.is_empty() {
            return Err("a device index, name or UUID is expected".into());
        }
        if s.eq_ignore_ascii_case("auto") {
            return Ok(DeviceSelector::Auto);
        }
        if let Ok(index) = s.parse::<usize>() {
            return Ok(DeviceSelector::Index(index));
        }
        let hex: String = s.chars().filter(|c| *c != '-').collect();
        if hex.len() == 32 && hex.chars().all(|c| c.is_ascii_hexdigit()) {
            let mut uuid = [0u8; 16];
            for (i, byte) in uuid.iter_mut().enumerate() {
                *byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
                    .map_err(|e| format!("bad UUID `{s}`: {e}"))?;
            }
            return Ok(DeviceSelector::Uuid(uuid));
        }
        Ok(DeviceSelector::Name(s.to_owned()))
    }
}

impl fmt::Display for DeviceSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeviceSelector::Auto => f.write_str("auto"),
            DeviceSelector::Index(i) => write!(f, "{i}"),
            DeviceSelector::Uuid(u) => f.write_str(&format_uuid(u)),
            DeviceSelector::Name(n) => f.write_str(n),
        }
    }
}

/// Every physical device of `instance`, in the loader's order.
pub fn enumerate(instance: &Instance) -> Result<Vec<AdapterInfo>> {
    let raw = instance.raw();
    // SAFETY: the instance is valid for the whole call.
    let devices = unsafe { raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    if devices.is_empty() {
        return Err(super::manifest::blame_manifests(Error::NoVulkanDevice));
    }
    Ok(devices
        .into_iter()
        .enumerate()
        .map(|(index, handle)| describe(raw, index, handle))
        .collect())
}

fn describe(instance: &ash::Instance, index: usize, handle: vk::PhysicalDevice) -> AdapterInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut id = vk::PhysicalDeviceIDProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default()
        .push_next(&mut driver)
        .push_next(&mut id);
    // SAFETY: `handle` came from this instance; the chained structs outlive the call.
    unsafe { instance.get_physical_device_properties2(handle, &mut props2) };
    let props = props2.properties;

    let mut features13 = vk::PhysicalDeviceVulkan13Features::default();
    let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut features13);
    // SAFETY: as above.
    unsafe { instance.get_physical_device_features2(handle, &mut features2) };
    let core_features = features2.features;

    // SAFETY: as above.
    let families = unsafe { instance.get_physical_device_queue_family_properties(handle) };
    // One queue does everything: drawing, copies, and `shadelab brdf`'s compute work.
    // Vulkan guarantees a family with both graphics and compute wherever it offers
    // graphics.
    let graphics_queue_family = families
        .iter()
        .position(|f| {
            f.queue_flags
                .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
        })
        .map(|i| i as u32);

    let unsuitable = if props.api_version < vk::API_VERSION_1_3 {
        Some(format!(
            "supports Vulkan {}.{} only; 1.3 is needed",
            vk::api_version_major(props.api_version),
            vk::api_version_minor(props.api_version)
        ))
    } else if graphics_queue_family.is_none() {
        Some("has no graphics queue".to_owned())
    } else if features13.dynamic_rendering == vk::FALSE {
        Some("lacks dynamicRendering".to_owned())
    } else if features13.synchronization2 == vk::FALSE {
        Some("lacks synchronization2".to_owned())
    } else {
        None
    };

    let text = |c: std::result::Result<&std::ffi::CStr, _>| {
        c.map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default()
    };

    AdapterInfo {
        index,
        name: text(props.device_name_as_c_str()),
        kind: DeviceKind::from_vk(props.device_type),
        driver_name: text(driver.driver_name_as_c_str()),
        driver_info: text(driver.driver_info_as_c_str()),
        api_version: props.api_version,
        vendor_id: props.vendor_id,
        device_id: props.device_id,
        uuid: id.device_uuid,
        pipeline_cache_uuid: props.pipeline_cache_uuid,
        driver_version: props.driver_version,
        limits: AdapterLimits {
            max_image_dimension_2d: props.limits.max_image_dimension2_d,
            color_sample_counts: props.limits.framebuffer_color_sample_counts,
            depth_sample_counts: props.limits.framebuffer_depth_sample_counts,
            optimal_row_pitch_alignment: props.limits.optimal_buffer_copy_row_pitch_alignment,
            timestamp_period: props.limits.timestamp_period,
            timestamp_valid_bits: graphics_queue_family
                .map_or(0, |i| families[i as usize].timestamp_valid_bits),
            max_sampler_anisotropy: props.limits.max_sampler_anisotropy,
            max_compute_work_group_count: props.limits.max_compute_work_group_count,
            max_storage_buffer_range: props.limits.max_storage_buffer_range,
        },
        unsuitable,
        features: AdapterFeatures {
            sampler_anisotropy: core_features.sampler_anisotropy == vk::TRUE,
            fill_mode_non_solid: core_features.fill_mode_non_solid == vk::TRUE,
            pipeline_statistics_query: core_features.pipeline_statistics_query == vk::TRUE,
        },
        handle,
        graphics_queue_family,
    }
}

/// The device `selector` names, or the best suitable one for [`DeviceSelector::Auto`].
pub fn choose<'a>(
    adapters: &'a [AdapterInfo],
    selector: &DeviceSelector,
) -> Result<&'a AdapterInfo> {
    let chosen = match selector {
        DeviceSelector::Auto => {
            return adapters
                .iter()
                .filter(|a| a.unsuitable.is_none())
                .min_by_key(|a| (a.kind, a.index))
                .ok_or_else(|| {
                    Error::NoSuitableDevice(
                        adapters
                            .iter()
                            .map(|a| {
                                format!("{}: {}", a.name, a.unsuitable.as_deref().unwrap_or("?"))
                            })
                            .collect::<Vec<_>>()
                            .join("; "),
                    )
                });
        }
        DeviceSelector::Index(i) => adapters.get(*i),
        DeviceSelector::Uuid(uuid) => adapters.iter().find(|a| &a.uuid == uuid),
        DeviceSelector::Name(name) => {
            let wanted = name.to_lowercase();
            adapters
                .iter()
                .find(|a| a.name.to_lowercase().contains(&wanted))
        }
    };
    let adapter = chosen.ok_or_else(|| Error::DeviceNotFound(selector.to_string()))?;
    match &adapter.unsuitable {
        Some(reason) => Err(Error::DeviceUnsuitable {
            name: adapter.name.clone(),
            reason: reason.clone(),
        }),
        None => Ok(adapter),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A device as `enumerate` would describe it, for tests.
    pub(crate) fn adapter(
        index: usize,
        name: &str,
        kind: DeviceKind,
        unsuitable: Option<&str>,
    ) -> AdapterInfo {
        AdapterInfo {
            index,
            name: name.into(),
            kind,
            driver_name: String::new(),
            driver_info: String::new(),
            api_version: vk::API_VERSION_1_3,
            vendor_id: 0,
            device_id: 0,
            uuid: [index as u8; 16],
            pipeline_cache_uuid: [0; 16],
            driver_version: 0,
            limits: AdapterLimits {
                max_image_dimension_2d: 4096,
                color_sample_counts: vk::SampleCountFlags::TYPE_1,
                depth_sample_counts: vk::SampleCountFlags::TYPE_1,
                optimal_row_pitch_alignment: 1,
                timestamp_period: 1.0,
                timestamp_valid_bits: 64,
                max_sampler_anisotropy: 1.0,
                max_compute_work_group_count: [65535; 3],
                max_storage_buffer_range: 1 << 27,
            },
            unsuitable: unsuitable.map(str::to_owned),
            features: AdapterFeatures::default(),
            handle: vk::PhysicalDevice::null(),
            graphics_queue_family: Some(0),
        }
    }

    #[test]
    fn auto_prefers_discrete_then_integrated_then_virtual_then_cpu() {
        let all = [
            adapter(0, "llvmpipe", DeviceKind::Cpu, None),
            adapter(1, "virgl", DeviceKind::Virtual, None),
            adapter(2, "Intel UHD", DeviceKind::Integrated, None),
            adapter(
                3,
                "NVIDIA H100",
                DeviceKind::Discrete,
                Some("lacks dynamicRendering"),
            ),
            adapter(4, "AMD Radeon", DeviceKind::Discrete, None),
        ];
        let pick = |n: usize| {
            choose(&all[..n], &DeviceSelector::Auto)
                .map(|a| a.index)
                .ok()
        };
        assert_eq!(pick(5), Some(4));
        assert_eq!(
            pick(4),
            Some(2),
            "an unsuitable discrete GPU is passed over"
        );
        assert_eq!(pick(2), Some(1));
        assert_eq!(pick(1), Some(0));
    }

    #[test]
    fn selectors_match_index_name_and_uuid() {
        let all = [
            adapter(0, "llvmpipe (LLVM 15)", DeviceKind::Cpu, None),
            adapter(
                1,
                "NVIDIA H100",
                DeviceKind::Discrete,
                Some("supports Vulkan 1.2 only"),
            ),
        ];
        let select = |s: &str| choose(&all, &s.parse().unwrap()).map(|a| a.index);
        assert_eq!(select("0").ok(), Some(0));
        assert_eq!(select("LLVMpipe").ok(), Some(0));
        assert_eq!(select(&format_uuid(&[0; 16])).ok(), Some(0));
        assert_eq!(select("00000000000000000000000000000000").ok(), Some(0));
        assert!(matches!(
            select("h100"),
            Err(Error::DeviceUnsuitable { .. })
        ));
        assert!(matches!(select("2"), Err(Error::DeviceNotFound(_))));
        assert!(matches!(select("radeon"), Err(Error::DeviceNotFound(_))));
        assert!(matches!(
            choose(&all[1..], &DeviceSelector::Auto),
            Err(Error::NoSuitableDevice(_))
        ));
    }
}
