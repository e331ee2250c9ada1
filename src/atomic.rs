//! The one way shadelab writes a file or a folder: under a temporary name beside it,
//! renamed into place once complete, so an output is either whole or absent.
//!
//! - A temporary is named `.NAME.PID@HOST.shadelab-tmp` (the name shortened and hashed
//!   where that would pass the file system's 255 bytes), so it can be told from
//!   anything of the user's.
//! - On an error it is removed. On SIGINT, SIGTERM or SIGHUP (once
//!   [`clean_up_on_signals`] is installed, as the `shadelab` binary does) every
//!   temporary still being written is removed and the process exits with 128 + the
//!   signal's number (130, 143, 129).
//! - One that a SIGKILL or a power cut left behind (its process, on this host, is
//!   gone) is removed the first time this process writes into the same folder; a
//!   temporary of another host (shards of one sequence writing into a shared folder)
//!   is never touched, since its process cannot be seen from here.

use std::collections::HashSet;
use std::ffi::OsString;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once, OnceLock};

/// The end of every temporary's name.
const SUFFIX: &str = ".shadelab-tmp";
/// The longest file name the file systems shadelab writes to take, in bytes.
const NAME_MAX: usize = 255;

/// What is being written now: removed if a signal ends the process first.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// The folders whose stale temporaries this process has already removed.
static SWEPT: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The temporary name of `path` for this process.
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let name = name.unwrap_or_default();
    let tail = format!(".{}@{}{SUFFIX}", std::process::id(), host());
    let mut temp = format!(".{name}{tail}");
    if temp.len() > NAME_MAX {
        // Long names keep their start and a hash of the whole, so the next run still
        // knows whose temporary it was.
        let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        let keep = NAME_MAX - tail.len() - 1 - 17;
        let mut end = keep.min(name.len());
        while !name.is_char_boundary(end) {
            end -= 1;
        }
        temp = format!(".{}~{hash:016x}{tail}", &name[..end]);
    }
    path.with_file_name(temp)
}

/// Runs `write` on a temporary file beside `path`, then renames it to `path`; on any
/// error the temporary is removed and `path` is left as it was. `io_error` says what
/// an I/O failure of the file itself is.
pub fn write_file<E>(
    path: &Path,
    io_error: impl Fn(std::io::Error) -> E,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), E> {
    if path.file_name().is_none() {
        return Err(io_error(std::io::Error::other("not a file name")));
    }
    let target = replaceable(path).map_err(&io_error)?;
    let path = target.as_path();
    sweep(path.parent());
    let temp = temporary_path(path);
    let mut live = Live::new(temp.clone());
    let result = (|| {
        let file = File::create(&temp).map_err(&io_error)?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| io_error(e.into_error()))?;
        file.sync_all().map_err(&io_error)?;
        // Closed before it takes its name: a file in place is never one this process
        // still holds open (a count of open files sees only those being written).
        drop(file);
        std::fs::rename(&temp, path).map_err(&io_error)
    })();
    live.placed = result.is_ok();
    result
}

/// The file a write to `path` replaces: `path`, or where it points when it is a
/// symbolic link (the link is kept, and what it names is written in place, as an
/// editor's save would). Refused, before anything is written, when what is there is
/// not a regular file (a FIFO, a device, a socket: a rename would put a file in its
/// place) or is read-only (its owner said it is not to be changed).
fn replaceable(path: &Path) -> std::io::Result<std::path::PathBuf> {
    let mut target = path.to_path_buf();
    // A chain of links is followed to its end, a few dozen at most (as the kernel does).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&target) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let points_at = std::fs::read_link(&target)?;
                target = match target.parent() {
                    Some(dir) if points_at.is_relative() => dir.join(points_at),
                    _ => points_at,
                };
            }
            Ok(meta) if !meta.is_file() => {
                return Err(std::io::Error::other(
                    "is not a regular file (a FIFO, a device or a socket); not replaced",
                ));
            }
            Ok(meta) if meta.permissions().readonly() => {
                return Err(std::io::Error::other("is read-only; not replaced"));
            }
            // There, and writable; or not there yet.
            _ => return Ok(target),
        }
    }
    Err(std::io::Error::other(
        "is a chain of too many symbolic links",
    ))
}

/// Builds a folder with `build` under a temporary name beside `dir` and puts it in
/// place of `dir` whole (what `dir` held before is removed once the new one is in
/// place); on any error the temporary folder is removed and `dir` is left as it was.
pub fn write_dir<E>(
    dir: &Path,
    io_error: impl Fn(std::io::Error) -> E,
    build: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    if dir.file_name().is_none() {
        return Err(io_error(std::io::Error::other("not a folder name")));
    }
    sweep(dir.parent());
    let temp = temporary_path(dir);
    let mut live = Live::new(temp.clone());
    let result = (|| {
        std::fs::create_dir(&temp).map_err(&io_error)?;
        build(&temp)?;
        if dir.exists() {
            // The old folder goes aside first, so that `dir` is never half of either.
            let old = temporary_path(&dir.with_file_name(format!(
                "{}.old",
                dir.file_name().unwrap_or_default().to_string_lossy()
            )));
            // Removed when this ends: the old folder once the new one is in place.
            let _old = Live::new(old.clone());
            std::fs::rename(dir, &old).map_err(&io_error)?;
            let placed = std::fs::rename(&temp, dir).map_err(&io_error);
            if placed.is_err() {
                let _ = std::fs::rename(&old, dir);
            }
            placed
        } else {
            std::fs::rename(&temp, dir).map_err(&io_error)
        }
    })();
    live.placed = result.is_ok();
    result
}

/// A temporary being written, on [`LIVE`] until it is dropped; then removed, unless
/// it was renamed into place.
struct Live {
    path: PathBuf,
    placed: bool,
}

impl Live {
    fn new(path: PathBuf) -> Live {
        lock(&LIVE).push(path.clone());
        Live {
            path,
            placed: false,
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        let mut live = lock(&LIVE);
        if !self.placed {
            remove(&self.path);
        }
        live.retain(|p| p != &self.path);
    }
}

fn remove(path: &Path) {
    // Nothing more can be done about a temporary that cannot be removed.
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// Removes, once per folder and process, the temporaries of processes that are gone.
fn sweep(dir: Option<&Path>) {
    let dir = match dir {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    {
        let mut swept = lock(&SWEPT);
        if !swept.get_or_insert_with(HashSet::new).insert(dir.clone()) {
            return;
        }
    }
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    for entry in entries.flatten() {
        if let Some((pid, host)) = owner(&entry.file_name())
            && host == self::host()
            && !process_is_alive(pid)
        {
            log::info!(
                "removing {}, left by an interrupted run",
                entry.path().display()
            );
            remove(&entry.path());
        }
    }
}

/// This host's name as temporaries carry it: letters, digits and `-`, at most 32.
/// Read once: a process names all its temporaries alike, and writing a file does not
/// open /proc each time (a sequence writes thousands).
fn host() -> &'static str {
    static HOST: OnceLock<String> = OnceLock::new();
    HOST.get_or_init(|| {
        let name = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .or_else(|_| std::fs::read_to_string("/etc/hostname"))
            .unwrap_or_default();
        let name: String = name
            .trim()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
            .take(32)
            .collect();
        if name.is_empty() { "host".into() } else { name }
    })
}

/// Whether `path` names a temporary of this module's (of any process), such as a file
/// still being written.
pub fn is_temporary(path: &Path) -> bool {
    path.file_name()
        .is_some_and(|name| owner(&name.to_os_string()).is_some())
}

/// The process and host a temporary's name says wrote it, if it is one of ours.
fn owner(name: &OsString) -> Option<(u32, String)> {
    let name = name.to_str()?;
    let rest = name.strip_prefix('.')?.strip_suffix(SUFFIX)?;
    let (rest, host) = rest.rsplit_once('@')?;
    Some((rest.rsplit_once('.')?.1.parse().ok()?, host.to_owned()))
}

/// Whether a process `pid` runs (on a system without /proc, every one is assumed to).
fn process_is_alive(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new("/proc").join(pid.to_string()).exists()
}

/// Installs, once, the handler of SIGINT, SIGTERM and SIGHUP: it removes every
/// temporary still being written and exits with 128 + the signal's number.
pub fn clean_up_on_signals() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static INSTALLED: Once = Once::new();
    let mut result = Ok(());
    INSTALLED.call_once(|| {
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
            Ok(mut signals) => {
                let spawned = std::thread::Builder::new()
                    .name("shadelab-signals".into())
                    .spawn(move || {
                        if let Some(signal) = signals.forever().next() {
                            // Held to the end: no temporary is placed or added after this.
                            let live = lock(&LIVE);
                            for path in live.iter() {
                                remove(path);
                            }
                            // `_exit`: the drivers' threads are still running, and the
                            // exit handlers of the libraries they are in must not be.
                            signal_hook::low_level::exit(128 + signal);
                        }
                    });
                if let Err(e) = spawned {
                    result = Err(e);
                }
            }
            Err(e) => result = Err(e),
        }
    });
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder for one test, removed when the test ends (passed or not).
    struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn scratch(name: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("shadelab-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_file_is_whole_or_absent() {
        let dir = scratch("file");
        let path = dir.join("out.txt");
        write_file(&path, |e| e, |out| std::io::Write::write_all(out, b"whole")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"whole");
        let failed = write_file(
            &path,
            |e| e,
            |out| {
                std::io::Write::write_all(out, b"half")?;
                Err(std::io::Error::other("the disk is full"))
            },
        );
        assert!(failed.is_err());
        assert_eq!(
            std::fs::read(&path).unwrap(),
            b"whole",
            "the old file stays"
        );
        assert_eq!(names(&dir), ["out.txt"], "no temporary is left");
    }

    #[test]
    fn a_name_of_255_bytes_still_has_a_temporary_that_fits() {
        let dir = scratch("long");
        let name = format!("{}.png", "é".repeat(125)); // 254 bytes
        let path = dir.join(&name);
        let temp = temporary_path(&path);
        assert!(temp.file_name().unwrap().len() <= NAME_MAX);
        assert!(is_temporary(&temp) && !is_temporary(&path));
        assert_eq!(
            owner(&temp.file_name().unwrap().to_owned()),
            Some((std::process::id(), host().to_owned()))
        );
        write_file(&path, |e| e, |out| std::io::Write::write_all(out, b"x")).unwrap();
        assert_eq!(names(&dir), [name]);
    }

    #[test]
    fn a_temporary_left_by_a_dead_process_is_removed_by_the_next_write_there() {
        let dir = scratch("stale");
        // No process has pid 4194304 (above Linux's pid_max).
        let stale = dir.join(format!(".out.png.4194304@{}{SUFFIX}", host()));
        let other_host = dir.join(format!(".out.png.4194304@elsewhere{SUFFIX}"));
        let users = dir.join(".notes.4194304.tmp");
        std::fs::write(&other_host, b"another host's, being written").unwrap();
        std::fs::write(&stale, b"partial").unwrap();
        std::fs::write(&users, b"the user's").unwrap();
        write_file(
            &dir.join("other.png"),
            |e| e,
            |out| std::io::Write::write_all(out, b"x"),
        )
        .unwrap();
        assert_eq!(
            names(&dir),
            [
                ".notes.4194304.tmp".to_owned(),
                format!(".out.png.4194304@elsewhere{SUFFIX}"),
                "other.png".to_owned()
            ]
        );
    }

    #[test]
    fn a_folder_is_put_in_place_whole_or_not_at_all() {
        let dir = scratch("dir");
        let out = dir.join("gallery");
        write_dir(&out, |e| e, |d| std::fs::write(d.join("a.png"), b"a")).unwrap();
        assert_eq!(names(&out), ["a.png"]);
        let failed = write_dir(
            &out,
            |e| e,
            |d| {
                std::fs::write(d.join("b.png"), b"b")?;
                Err(std::io::Error::other("a picture failed"))
            },
        );
        assert!(failed.is_err());
        assert_eq!(names(&out), ["a.png"], "the old folder stays as it was");
        write_dir(&out, |e| e, |d| std::fs::write(d.join("c.png"), b"c")).unwrap();
        assert_eq!(
            names(&out),
            ["c.png"],
            "the new folder replaces the old whole"
        );
        assert_eq!(names(&dir), ["gallery"], "no temporary is left");
    }
}
