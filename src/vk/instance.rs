//! The Vulkan loader and instance, with the validation layer and its messenger when
//! asked for.

use std::ffi::{CStr, c_char};
use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::debug::{self, DebugMessenger, ValidationLog};
use super::error::{Error, Result};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Whether to run under `VK_LAYER_KHRONOS_validation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Validation {
    /// No layer: the fastest, for production renders and benchmarks.
    #[default]
    Off,
    /// The layer when it is installed, nothing otherwise.
    Auto,
    /// The layer, or an error when it is not installed.
    Required,
}

/// The loaded Vulkan library and an instance of API version 1.3.
pub struct Instance {
    // Field order is not drop order here: `Drop` destroys the messenger first, then
    // the instance, and only then do the fields (the log, the entry) go.
    debug: Option<DebugMessenger>,
    raw: ash::Instance,
    entry: ash::Entry,
    log: Arc<ValidationLog>,
    validation_enabled: bool,
}

impl Instance {
    /// Loads `libvulkan` and creates an instance; where it fails, a broken driver
    /// manifest the environment names is blamed rather than the loader's words.
    /// `surface_extensions` are what presenting to a window needs (`VK_KHR_surface`
    /// and the window system's); empty for offscreen work.
    pub fn new(validation: Validation, surface_extensions: &[&'static CStr]) -> Result<Self> {
        Self::create(validation, surface_extensions).map_err(super::manifest::blame_manifests)
    }

    fn create(validation: Validation, surface_extensions: &[&'static CStr]) -> Result<Self> {
        // SAFETY: loading the system Vulkan loader runs its initialisers; it is the
        // library this program is meant to call.
        let entry =
            unsafe { ash::Entry::load() }.map_err(|e| Error::NoVulkanLoader(e.to_string()))?;

        // SAFETY: enumeration calls on a loaded entry take no handles.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }
            .call("vkEnumerateInstanceLayerProperties")?;
        let layer_installed = layers
            .iter()
            .any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
        let validation_enabled = match validation {
            Validation::Off => false,
            Validation::Auto => layer_installed,
            Validation::Required if layer_installed => true,
            Validation::Required => return Err(Error::ValidationLayerMissing),
        };

        // SAFETY: as above.
        let extensions = unsafe { entry.enumerate_instance_extension_properties(None) }
            .call("vkEnumerateInstanceExtensionProperties")?;
        let has_extension = |name: &CStr| {
            extensions
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(name))
        };
        let debug_utils = validation_enabled && has_extension(ash::ext::debug_utils::NAME);
        // The layer's own extension, through which its synchronization validation
        // (hazards between commands and between submissions) is switched on.
        let validation_features = validation_enabled && {
            // SAFETY: as above, for the layer's extensions.
            unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                .unwrap_or_default()
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::validation_features::NAME))
        };
        // Lets the loader list portability drivers (MoltenVK) instead of hiding them.
        let portability = has_extension(ash::khr::portability_enumeration::NAME);

        let mut extension_names: Vec<*const c_char> = Vec::new();
        for &name in surface_extensions {
            if !has_extension(name) {
                return Err(Error::NoPresentation(format!(
                    "the Vulkan drivers installed lack {}",
                    name.to_string_lossy()
                )));
            }
            extension_names.push(name.as_ptr());
        }
        if debug_utils {
            extension_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        if portability {
            extension_names.push(ash::khr::portability_enumeration::NAME.as_ptr());
        }
        if validation_features {
            extension_names.push(ash::ext::validation_features::NAME.as_ptr());
        }
        let layer_names: Vec<*const c_char> = if validation_enabled {
            vec![VALIDATION_LAYER.as_ptr()]
        } else {
            Vec::new()
        };

        let log = Arc::new(ValidationLog::default());
        let app_info = vk::ApplicationInfo::default()
            .application_name(c"shadelab")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"shadelab")
            .api_version(vk::API_VERSION_1_3);
        let flags = if portability {
            vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR
        } else {
            vk::InstanceCreateFlags::empty()
        };
        let mut messenger_info = debug::messenger_info(&log);
        let mut create_info = vk::InstanceCreateInfo::default()
            .flags(flags)
            .application_info(&app_info)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&extension_names);
        if debug_utils {
            create_info = create_info.push_next(&mut messenger_info);
        }
        let enabled_checks = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_checks);
        if validation_features {
            create_info = create_info.push_next(&mut features);
        }

        // SAFETY: every pointer in `create_info` refers to locals alive for the call.
        let raw = unsafe { entry.create_instance(&create_info, None) }.map_err(|result| {
            match result {
                // The loader found no driver at all (none installed, or VK_DRIVER_FILES
                // pointing at nothing).
                vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoVulkanDevice,
                result => Error::Call {
                    call: "vkCreateInstance",
                    result,
                },
            }
        })?;
        let mut instance = Instance {
            debug: None,
            raw,
            entry,
            log,
            validation_enabled,
        };
        if debug_utils {
            instance.debug = Some(DebugMessenger::new(
                &instance.entry,
                &instance.raw,
                Arc::clone(&instance.log),
            )?);
        }
        Ok(instance)
    }

    /// The ash instance: function pointers and handle.
    pub(crate) fn raw(&self) -> &ash::Instance {
        &self.raw
    }

    /// The loaded library's entry points (what surfaces are created through).
    #[cfg_attr(not(feature = "window"), allow(dead_code))]
    pub(crate) fn entry(&self) -> &ash::Entry {
        &self.entry
    }

    /// Whether the validation layer is active on this instance.
    pub fn validation_enabled(&self) -> bool {
        self.validation_enabled
    }

    /// The messages the validation layer has reported on this instance.
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        Arc::clone(&self.log)
    }

    /// The highest Vulkan version the loader supports.
    pub fn loader_version(&self) -> u32 {
        // SAFETY: a query on a loaded entry.
        unsafe { self.entry.try_enumerate_instance_version() }
            .ok()
            .flatten()
            .unwrap_or(vk::API_VERSION_1_0)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.debug = None;
        // SAFETY: every child object (device, messenger) has been destroyed: the device
        // lives in a `Context` that owns this instance and drops it last.
        unsafe { self.raw.destroy_instance(None) };
    }
}
