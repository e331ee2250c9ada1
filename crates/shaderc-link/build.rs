//! Makes the `shaderc` crate link against Debian's system shaderc wherever shadelab is
//! built: in its own repository and as a dependency of another crate, with no
//! configuration.
//!
//! Debian 12's `libshaderc-dev` ships a `libshaderc.so.1` that leaves glslang and
//! SPIRV-Tools symbols undefined (linking it fails), and a `libshaderc_combined.a` that,
//! despite its name, holds only shaderc's own objects. shadelab turns on the shaderc
//! crate's `prefer-static-linking` feature, so shaderc-sys links `libshaderc_combined.a`;
//! this script adds the static libraries that archive needs, from `glslang-dev` and
//! `spirv-tools`. rustc, not we, decides where a crate's libraries land on the link line
//! (GNU ld, unlike lld, resolves an archive only against what precedes it), so they are
//! linked whole-archive: every object is in, wherever it lands. The linker's
//! `--gc-sections` still drops what nothing uses.
//!
//! Where `libshaderc_combined.a` defines glslang itself (a really combined archive: the
//! Vulkan SDK's, one built from source) this links nothing, and shaderc-sys's choice
//! stands. The directory is the one shaderc-sys searches first: `SHADERC_LIB_DIR`, then
//! `$VULKAN_SDK/lib`, then Debian's `/usr/lib/<multiarch>`.

use std::env;
use std::fs;
use std::path::PathBuf;

/// What `libshaderc_combined.a` needs, each library before the ones it depends on.
const LIBRARIES: [&str; 8] = [
    "glslang",
    "MachineIndependent",
    "OSDependent",
    "OGLCompiler",
    "GenericCodeGen",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

/// A glslang function shaderc calls: defined in a really combined archive, not Debian's.
const GLSLANG_SYMBOL: &[u8] = b"_ZN7glslang17InitializeProcessEv";

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    println!("cargo:rerun-if-env-changed=VULKAN_SDK");
    let Some(dir) = library_dir() else {
        return; // not Debian's layout: shaderc-sys finds and links shaderc on its own
    };
    let combined = dir.join("libshaderc_combined.a");
    println!("cargo:rerun-if-changed={}", combined.display());
    let Ok(archive) = fs::read(&combined) else {
        fail(&format!(
            "{} is missing: install libshaderc-dev (apt-get install libshaderc-dev glslang-dev spirv-tools)",
            combined.display()
        ));
    };
    if archive_defines(&archive, GLSLANG_SYMBOL) != Some(false) {
        return; // a really combined archive (or one we cannot read): it links on its own
    }
    let missing: Vec<String> = LIBRARIES
        .iter()
        .map(|name| dir.join(format!("lib{name}.a")))
        .filter(|path| !path.is_file())
        .map(|path| path.display().to_string())
        .collect();
    if !missing.is_empty() {
        fail(&format!(
            "{} needs glslang's and SPIRV-Tools' static libraries, and {} missing: \
             install glslang-dev and spirv-tools (apt-get install glslang-dev spirv-tools)",
            combined.display(),
            missing.join(", ")
        ));
    }
    println!("cargo:rustc-link-search=native={}", dir.display());
    for name in LIBRARIES {
        println!("cargo:rustc-link-lib=static:+whole-archive,-bundle={name}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}

/// The directory shaderc-sys links shaderc from, when it is one this script knows.
fn library_dir() -> Option<PathBuf> {
    if let Some(dir) = env::var_os("SHADERC_LIB_DIR") {
        return Some(dir.into());
    }
    if let Some(sdk) = env::var_os("VULKAN_SDK") {
        return Some(PathBuf::from(sdk).join("lib"));
    }
    if env::var("CARGO_CFG_TARGET_OS").ok()? != "linux" {
        return None;
    }
    let arch = match env::var("CARGO_CFG_TARGET_ARCH").ok()?.as_str() {
        "x86" => "i386".to_owned(),
        arch => arch.to_owned(),
    };
    let dir = PathBuf::from(format!("/usr/lib/{arch}-linux-gnu"));
    dir.is_dir().then_some(dir)
}

/// Whether the symbol index of a System V (GNU) `ar` archive lists `symbol` as defined
/// by one of its members; `None` where the archive has no such index.
fn archive_defines(archive: &[u8], symbol: &[u8]) -> Option<bool> {
    let rest = archive.strip_prefix(b"!<arch>\n")?;
    let header = rest.get(..60)?;
    let width = match &header[..16] {
        name if name.starts_with(b"/SYM64/") => 8,
        name if name.starts_with(b"/ ") => 4,
        _ => return None,
    };
    let size: usize = std::str::from_utf8(&header[48..58])
        .ok()?
        .trim()
        .parse()
        .ok()?;
    let index = rest.get(60..60 + size)?;
    let count = index
        .get(..width)?
        .iter()
        .fold(0usize, |n, &byte| n << 8 | usize::from(byte));
    let names = index.get(width * (count + 1)..)?;
    Some(names.split(|&byte| byte == 0).any(|name| name == symbol))
}

fn fail(message: &str) -> ! {
    eprintln!("shadelab-shaderc-link: {message}");
    std::process::exit(1);
}
