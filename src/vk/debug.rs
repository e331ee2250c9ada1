//! VK_EXT_debug_utils: the messenger through which the validation layer reports, and
//! the log that counts what it said so tests can fail on any message.

use std::ffi::c_void;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use ash::vk;

use super::VkResultExt;
use super::error::Result;

/// Validation messages collected from one Vulkan instance.
#[derive(Debug, Default)]
pub struct ValidationLog {
    errors: AtomicU32,
    warnings: AtomicU32,
    messages: Mutex<Vec<String>>,
}

/// A snapshot of a [`ValidationLog`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ValidationReport {
    /// Validation errors reported.
    pub errors: u32,
    /// Validation warnings reported.
    pub warnings: u32,
    /// Every counted message, in order.
    pub messages: Vec<String>,
}

impl ValidationReport {
    /// True when the layer reported neither errors nor warnings.
    pub fn is_clean(&self) -> bool {
        self.errors == 0 && self.warnings == 0
    }
}

impl ValidationLog {
    /// What has been reported so far.
    pub fn report(&self) -> ValidationReport {
        ValidationReport {
            errors: self.errors.load(Ordering::SeqCst),
            warnings: self.warnings.load(Ordering::SeqCst),
            messages: self.messages.lock().map(|m| m.clone()).unwrap_or_default(),
        }
    }

    fn record(
        &self,
        severity: vk::DebugUtilsMessageSeverityFlagsEXT,
        kind: vk::DebugUtilsMessageTypeFlagsEXT,
        message: &str,
    ) {
        let counted = kind.intersects(
            vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        );
        if !counted {
            // General messages come from the loader ("found no drivers"); the library
            // reports those conditions itself, so they are detail for `-v`.
            log::info!("vulkan: {message}");
            return;
        }
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            log::error!("vulkan: {message}");
            self.errors.fetch_add(1, Ordering::SeqCst);
        } else {
            log::warn!("vulkan: {message}");
            self.warnings.fetch_add(1, Ordering::SeqCst);
        }
        if let Ok(mut messages) = self.messages.lock() {
            messages.push(message.to_owned());
        }
    }
}

/// The messenger's create info. Also chained into `VkInstanceCreateInfo`, so that
/// instance creation and destruction are validated too; `log` must outlive both.
pub(crate) fn messenger_info(
    log: &Arc<ValidationLog>,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    if data.is_null() || user_data.is_null() {
        return vk::FALSE;
    }
    // SAFETY: `user_data` is the `ValidationLog` of `messenger_info`, which the
    // instance and messenger keep alive for as long as they exist; `data` is valid for
    // the duration of the callback, as the Vulkan spec guarantees.
    let (log, message) = unsafe {
        let log = &*(user_data as *const ValidationLog);
        let message = (*data)
            .message_as_c_str()
            .map(|m| m.to_string_lossy().into_owned())
            .unwrap_or_default();
        (log, message)
    };
    log.record(severity, kind, &message);
    // Returning FALSE is required: TRUE would abort the call that triggered the message.
    vk::FALSE
}

/// A debug-utils messenger; destroyed on drop, before its instance.
pub(crate) struct DebugMessenger {
    loader: ash::ext::debug_utils::Instance,
    messenger: vk::DebugUtilsMessengerEXT,
    _log: Arc<ValidationLog>,
}

impl DebugMessenger {
    pub(crate) fn new(
        entry: &ash::Entry,
        instance: &ash::Instance,
        log: Arc<ValidationLog>,
    ) -> Result<Self> {
        let loader = ash::ext::debug_utils::Instance::new(entry, instance);
        let info = messenger_info(&log);
        // SAFETY: the instance is valid and `info` points at a log kept alive by `_log`.
        let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
            .call("vkCreateDebugUtilsMessengerEXT")?;
        Ok(DebugMessenger {
            loader,
            messenger,
            _log: log,
        })
    }
}

impl Drop for DebugMessenger {
    fn drop(&mut self) {
        // SAFETY: the messenger was created by this loader and is destroyed once.
        unsafe {
            self.loader
                .destroy_debug_utils_messenger(self.messenger, None)
        };
    }
}
