//! What a long run holds, sampled as it goes: the process's resident memory and open
//! file descriptors (from Linux's /proc) and the device memory gpu-allocator manages.
//! A run of thousands of frames should hold as much at its last frame as at an early
//! one; a buffer, a file or a few bytes left behind each frame make a figure that
//! climbs (docs/soak.md). `render --frames` and `bench` sample with `--resource-log`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::image::OutputError;
use crate::memory::human;
use crate::vk::DeviceMemoryStats;

/// What the process and the device held after some frame of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ResourceSample {
    /// Frames completed in the series when it was taken (0: before the first).
    pub frame: u64,
    /// Resident memory (VmRSS) in KiB; `None` where the system does not say (no /proc).
    pub resident_kib: Option<u64>,
    /// Open file descriptors (see [`open_fds`]); `None` where the system does not say.
    pub open_fds: Option<u64>,
    /// The device memory allocated.
    pub device: DeviceMemoryStats,
}

impl ResourceSample {
    /// The process's figures now, with `device`'s, after `frame` frames.
    pub fn now(frame: u64, device: DeviceMemoryStats) -> Self {
        ResourceSample {
            frame,
            resident_kib: resident_kib(),
            open_fds: open_fds(),
            device,
        }
    }
}

/// This process's resident memory in KiB (VmRSS of /proc/self/status), where the
/// system says.
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// This process's open file descriptors (the entries of /proc/self/fd), where the
/// system says. Two kinds are left out, as they come and go with each frame and say
/// nothing of a leak: the listing's own, and those of files being written through
/// [`crate::atomic`] at that moment (an encoder thread's temporary, open for the
/// millisecond it is written; a descriptor leaked after the rename shows under the
/// file's final name and is counted).
pub fn open_fds() -> Option<u64> {
    let entries = std::fs::read_dir("/proc/self/fd").ok()?;
    let own = Path::new("/proc")
        .join(std::process::id().to_string())
        .join("fd");
    // A descriptor closed since it was listed has no link left to read.
    let targets = entries
        .flatten()
        .filter_map(|entry| std::fs::read_link(entry.path()).ok());
    Some(count_fds(targets, &own))
}

/// The descriptors [`open_fds`] counts among those open on `targets`; `listing` is the
/// folder being listed.
fn count_fds(targets: impl Iterator<Item = PathBuf>, listing: &Path) -> u64 {
    targets
        .filter(|target| target != listing && !crate::atomic::is_temporary(target))
        .count() as u64
}

/// The samples of one run: a render, or one benchmark scene.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Series {
    /// What ran.
    pub name: String,
    /// The samples, in the order taken.
    pub samples: Vec<ResourceSample>,
    every: u64,
}

impl Series {
    /// Samples after `frame` frames when that is a multiple of the log's interval (0,
    /// before the first frame, is one); `device` is asked only then.
    pub fn frame(&mut self, frame: u64, device: impl FnOnce() -> DeviceMemoryStats) {
        if frame % self.every == 0 {
            self.samples.push(ResourceSample::now(frame, device()));
        }
    }

    /// Samples once the run has ended after `frames` frames and settled (its files
    /// written), replacing a sample taken mid-run at the same frame.
    pub fn finish(&mut self, frames: u64, device: DeviceMemoryStats) {
        if self.samples.last().is_some_and(|s| s.frame == frames) {
            self.samples.pop();
        }
        self.samples.push(ResourceSample::now(frames, device));
    }
}

/// The samples of a whole command, series by series, taken every `every` frames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResourceLog {
    every: u64,
    series: Vec<Series>,
}

/// The CSV's header, one sample a row.
const CSV_HEADER: &str =
    "series,frame,resident_kib,open_fds,allocations,allocated_bytes,reserved_bytes,blocks";

impl ResourceLog {
    /// A log sampling every `every` frames (at least 1).
    pub fn new(every: u64) -> Self {
        ResourceLog {
            every: every.max(1),
            series: Vec::new(),
        }
    }

    /// Frames between samples.
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Starts a series named `name` and returns it to be sampled.
    pub fn series(&mut self, name: impl Into<String>) -> &mut Series {
        self.series.push(Series {
            name: name.into(),
            samples: Vec::new(),
            every: self.every,
        });
        let last = self.series.len() - 1;
        &mut self.series[last]
    }

    /// Every series, in the order started.
    pub fn all(&self) -> &[Series] {
        &self.series
    }

    /// One row per sample under [`CSV_HEADER`]'s columns; a figure the system does
    /// not give is an empty field.
    pub fn to_csv(&self) -> String {
        let mut out = format!("{CSV_HEADER}\n");
        let field = |v: Option<u64>| v.map(|v| v.to_string()).unwrap_or_default();
        for series in &self.series {
            let name = crate::csv::field(&series.name);
            for s in &series.samples {
                let d = &s.device;
                let _ = writeln!(
                    out,
                    "{name},{},{},{},{},{},{},{}",
                    s.frame,
                    field(s.resident_kib),
                    field(s.open_fds),
                    d.allocations,
                    d.allocated_bytes,
                    d.reserved_bytes,
                    d.blocks
                );
            }
        }
        out
    }

    /// Writes [`ResourceLog::to_csv`] to `path`, whole or not at all.
    pub fn save(&self, path: &Path) -> Result<(), OutputError> {
        crate::image::write_text(path, &self.to_csv())
    }

    /// A line per series: each figure at its first sample after frame 0 and at its
    /// last, with the least and the most between them.
    pub fn summary(&self) -> Vec<String> {
        self.series.iter().map(summarize).collect()
    }
}

/// A series' line of [`ResourceLog::summary`].
fn summarize(series: &Series) -> String {
    // Frame 0 is before the first frame, when caches and pools have yet to fill.
    let after: Vec<&ResourceSample> = series.samples.iter().filter(|s| s.frame > 0).collect();
    let (Some(first), Some(last)) = (after.first(), after.last()) else {
        return format!("{}: no frame was sampled", series.name);
    };
    let figure =
        |what: &str, value: fn(&ResourceSample) -> Option<u64>, show: fn(u64) -> String| {
            let values: Option<Vec<u64>> = after.iter().map(|s| value(s)).collect();
            match values.as_deref() {
                Some([start, .., end] | [start @ end]) => {
                    let min = values.iter().flatten().min().copied().unwrap_or(*start);
                    let max = values.iter().flatten().max().copied().unwrap_or(*end);
                    format!(
                        "{what} {} -> {} (min {}, max {})",
                        show(*start),
                        show(*end),
                        show(min),
                        show(max)
                    )
                }
                _ => format!("{what} unavailable (no /proc)"),
            }
        };
    let bytes: fn(u64) -> String = human;
    let count: fn(u64) -> String = |n| n.to_string();
    let figures = [
        figure(
            "resident memory",
            |s| s.resident_kib.map(|k| k * 1024),
            bytes,
        ),
        figure("open fds", |s| s.open_fds, count),
        figure(
            "device allocations",
            |s| Some(s.device.allocations as u64),
            count,
        ),
        figure(
            "device memory allocated",
            |s| Some(s.device.allocated_bytes),
            bytes,
        ),
    ];
    format!(
        "{}, frames {} -> {}: {}",
        series.name,
        first.frame,
        last.frame,
        figures.join("; ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn device(allocations: usize) -> DeviceMemoryStats {
        DeviceMemoryStats {
            allocations,
            allocated_bytes: 4096 * allocations as u64,
            reserved_bytes: 1 << 20,
            blocks: 1,
        }
    }

    #[test]
    fn the_process_says_what_it_holds() {
        let resident = resident_kib().expect("Linux has VmRSS");
        assert!(resident > 100, "{resident} KiB");
        // Other tests open and close files meanwhile: only a lower bound holds here
        // (tests/soak.rs counts in a process of its own).
        let fds = open_fds().expect("Linux has /proc/self/fd");
        assert!(fds >= 1, "{fds}");
    }

    #[test]
    fn the_listing_and_files_being_written_are_not_counted() {
        let listing = Path::new("/proc/7/fd");
        let targets = [
            "/dev/null",
            "/proc/7/fd",
            "/tmp/out/frame-0001.png",
            "socket:[12345]",
        ]
        .map(PathBuf::from);
        let writing = crate::atomic::temporary_path(Path::new("/tmp/out/frame-0002.png"));
        let all = targets.into_iter().chain([writing]);
        assert_eq!(count_fds(all, listing), 3);
    }

    #[test]
    fn a_log_samples_every_n_frames_and_the_settled_last_one() {
        let mut log = ResourceLog::new(100);
        let series = log.series("shading:brdf=phong,fast");
        for frame in 0..=250 {
            series.frame(frame, || device(3));
        }
        series.finish(250, device(4));
        let frames: Vec<u64> = log.all()[0].samples.iter().map(|s| s.frame).collect();
        assert_eq!(frames, [0, 100, 200, 250]);

        let csv = log.to_csv();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        let row: Vec<&str> = lines.nth(3).unwrap().split(',').collect();
        // The quoted name holds a comma: one field more when split naively.
        assert_eq!(row.len(), CSV_HEADER.split(',').count() + 1, "{row:?}");
        assert_eq!(&row[2..3], ["250"]);
        assert_eq!(&row[5..], ["4", "16384", "1048576", "1"]);

        let summary = log.summary();
        assert!(
            summary[0].contains("frames 100 -> 250")
                && summary[0].contains("device allocations 3 -> 4 (min 3, max 4)"),
            "{summary:?}"
        );
    }
}
