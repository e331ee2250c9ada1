//! `shadelab info`: every Vulkan device, and the one the renderer would pick.

use anyhow::Result;
use shadelab::DeviceSelector;

use super::common::{say, warn_if_software};

/// Lists the devices and says which `selector` picks (an error when none fits).
pub fn info(selector: &DeviceSelector) -> Result<()> {
    let list = shadelab::list_devices(selector)?;
    let v = list.loader_version;
    say!(
        "Vulkan loader {}.{}.{}, {} device(s):",
        ash::vk::api_version_major(v),
        ash::vk::api_version_minor(v),
        ash::vk::api_version_patch(v),
        list.adapters.len()
    );
    for a in &list.adapters {
        let mark = if list.picked.as_ref().ok() == Some(&a.index) {
            "  <- picked"
        } else {
            ""
        };
        say!("[{}] {}{mark}", a.index, a.name);
        say!("    type:    {}", a.kind);
        say!("    driver:  {} ({})", a.driver_name, a.driver_info);
        say!("    API:     Vulkan {}", a.api_version_string());
        say!("    UUID:    {}", a.uuid_string());
        say!("    PCI id:  {:04x}:{:04x}", a.vendor_id, a.device_id);
        if let Some(reason) = &a.unsuitable {
            say!("    cannot be used: {reason}");
        }
    }
    let picked = list.picked?;
    let adapter = &list.adapters[picked];
    say!("would use [{}] {}", adapter.index, adapter.name);
    warn_if_software(adapter);
    Ok(())
}
