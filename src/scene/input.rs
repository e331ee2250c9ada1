//! Reading the files a scene names: regular files only (a FIFO or `/dev/zero` would
//! block or read until memory runs out), each with a size limit checked before it is
//! read.

use std::io::Read;
use std::path::Path;

/// The largest scene file read, in bytes.
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;
/// The largest OBJ file or MTL library read, in bytes.
pub const MAX_MESH_FILE_BYTES: u64 = 1 << 30;
/// The largest image file read, in bytes (what it decodes to has limits of its own).
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 30;

/// Checks that `path` is a regular file of at most `limit` bytes.
pub fn check_regular_file(path: &Path, limit: u64) -> std::io::Result<()> {
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() {
        return Err(std::io::Error::other(
            "not a regular file (a folder, a pipe or a device); shadelab reads files",
        ));
    }
    if metadata.len() > limit {
        return Err(std::io::Error::other(format!(
            "{} bytes, more than the {} such a file may have",
            metadata.len(),
            crate::memory::human(limit)
        )));
    }
    Ok(())
}

/// The bytes of the regular file `path`, refused beyond `limit` bytes (also when it
/// grows while it is read).
pub fn read_file(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    check_regular_file(path, limit)?;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::other(
            "the file grew past its limit while it was read",
        ));
    }
    Ok(bytes)
}

/// Reads a file an OBJ file names (an MTL library, a texture), refusing one of more
/// than the given number of bytes: [`read_file`] for files on disk, the fuzzer's
/// input in memory.
pub type ReadFile<'a> = &'a dyn Fn(&Path, u64) -> std::io::Result<Vec<u8>>;
