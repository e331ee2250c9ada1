//! The driver manifests a user points the Vulkan loader at (`VK_DRIVER_FILES`,
//! `VK_ICD_FILENAMES`, `VK_ADD_DRIVER_FILES`). The loader answers a broken one with
//! an error about something else (a garbage file makes
//! `vkEnumerateInstanceExtensionProperties` report a failed host memory allocation),
//! so when Vulkan cannot start, the manifests named are read here and the first
//! problem found is what the user is told.

use std::path::Path;

use super::error::Error;

/// The variables the loader reads driver manifests from, `:`-separated lists.
const VARIABLES: [&str; 3] = ["VK_DRIVER_FILES", "VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES"];

/// A manifest is a small JSON file; a larger one is not read.
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// `error`, or what is wrong with a driver manifest the environment names when one is:
/// the likelier cause of a loader that cannot start or finds no device.
pub fn blame_manifests(error: Error) -> Error {
    match error {
        Error::NoVulkanDevice | Error::Call { .. } => match first_problem() {
            Some(problem) => Error::DriverManifest(problem),
            None => error,
        },
        other => other,
    }
}

/// The first problem of the manifests named in the environment.
fn first_problem() -> Option<String> {
    VARIABLES.iter().find_map(|variable| {
        let value = std::env::var_os(variable)?;
        std::env::split_paths(&value)
            .filter(|p| !p.as_os_str().is_empty())
            .find_map(|file| {
                problem(&file).map(|p| format!("{variable} names {}, {p}", file.display()))
            })
    })
}

/// What is wrong with the manifest at `file`, if anything. (A folder is one the
/// loader searches for manifests, which is not checked.)
fn problem(file: &Path) -> Option<String> {
    let metadata = match std::fs::metadata(file) {
        Ok(m) if m.is_dir() => return None,
        Ok(m) => m,
        Err(e) => return Some(format!("which cannot be read: {e}")),
    };
    if !metadata.is_file() || metadata.len() > MAX_MANIFEST_BYTES {
        return Some("which is not a driver manifest (a small JSON file)".into());
    }
    let text = match std::fs::read(file) {
        Ok(t) => t,
        Err(e) => return Some(format!("which cannot be read: {e}")),
    };
    let json: serde_json::Value = match serde_json::from_slice(&text) {
        Ok(j) => j,
        Err(e) => return Some(format!("which is not a driver manifest: not JSON ({e})")),
    };
    let Some(library) = json.pointer("/ICD/library_path").and_then(|l| l.as_str()) else {
        return Some("which is not a driver manifest: it has no ICD.library_path".into());
    };
    // A bare name is found by the dynamic linker's search, a relative path from the
    // manifest's folder: only an absolute path can be checked here.
    let library = Path::new(library);
    if library.is_absolute() && !library.exists() {
        return Some(format!(
            "whose driver library {} does not exist",
            library.display()
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_of_broken_manifest_is_named() {
        let dir = std::env::temp_dir().join(format!("shadelab-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let write = |name: &str, text: &str| {
            let path = dir.join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        let garbage = write("garbage.json", "garbage{");
        assert!(problem(&garbage).unwrap().contains("not JSON"));
        let no_library = write("empty.json", r#"{"file_format_version": "1.0.0"}"#);
        assert!(
            problem(&no_library)
                .unwrap()
                .contains("no ICD.library_path")
        );
        let missing = write(
            "missing.json",
            r#"{"ICD": {"library_path": "/nonexistent/libvulkan_x.so"}}"#,
        );
        assert!(
            problem(&missing)
                .unwrap()
                .contains("/nonexistent/libvulkan_x.so does not exist")
        );
        let bare = write(
            "bare.json",
            r#"{"ICD": {"library_path": "libvulkan_lvp.so"}}"#,
        );
        assert_eq!(problem(&bare), None);
        assert!(
            problem(&dir.join("absent.json"))
                .unwrap()
                .contains("cannot be read")
        );
        assert_eq!(problem(&dir), None, "a folder is searched by the loader");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
