//! What the commands share: the global flags and the renderer they ask for, flag
//! parsers, the terminal's progress bar, and the verdicts printed at the end.

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

use anyhow::{Result, bail};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use shadelab::image::PngCompression;
use shadelab::resources::ResourceLog;
use shadelab::scene::{Component, Shading};
use shadelab::{AdapterInfo, DeviceSelector, RendererOptions, Validation};

/// Prints a line to stdout. A closed pipe (`shadelab info | head`) is not an error
/// worth a panic: the rest of the output is dropped.
macro_rules! say {
    ($($arg:tt)*) => {{
        let line = format!($($arg)*);
        let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), (line + "\n").as_bytes());
    }};
}
pub(crate) use say;

/// Where `--backend` has the work done.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// On the GPU, through Vulkan.
    Vulkan,
    /// With the CPU reference, which needs no Vulkan at all.
    Cpu,
}

/// The flags every command takes.
#[derive(Debug, clap::Args)]
pub struct GlobalArgs {
    /// The Vulkan device to use, by index, part of its name or UUID as `shadelab info`
    /// lists them. Example: --device llvmpipe
    #[arg(
        long,
        global = true,
        env = "SHADELAB_DEVICE",
        value_name = "INDEX|NAME|UUID"
    )]
    pub device: Option<DeviceSelector>,

    /// Run under VK_LAYER_KHRONOS_validation, log what it reports and fail if it
    /// reports anything. Example: --validation
    #[arg(long, global = true, env = "SHADELAB_VALIDATION", value_parser = clap::builder::BoolishValueParser::new())]
    pub validation: bool,

    /// The most memory one request (an image, a shape, the direction pairs) may take,
    /// instead of what the machine has available; a bigger request is refused before
    /// anything is allocated. Example: --max-memory 8G
    #[arg(long, global = true, value_name = "SIZE", value_parser = shadelab::memory::parse_bytes)]
    pub max_memory: Option<u64>,

    /// More log output: -v for info, -vv for debug. Example: -v
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
}

impl GlobalArgs {
    /// The device `--device` picks (the first suitable one without it).
    pub fn selector(&self) -> DeviceSelector {
        self.device.clone().unwrap_or_default()
    }

    /// The renderer the flags ask for, keeping compiled pipelines on disk unless
    /// `no_pipeline_cache`.
    pub fn renderer_options(&self, no_pipeline_cache: bool) -> RendererOptions {
        RendererOptions {
            device: self.selector(),
            validation: if self.validation {
                Validation::Required
            } else {
                Validation::Off
            },
            pipeline_cache_dir: if no_pipeline_cache {
                None
            } else {
                shadelab::render::default_cache_dir()
            },
            ..RendererOptions::default()
        }
    }
}

/// `--timeout`, of every command that waits for the GPU.
#[derive(Debug, clap::Args)]
pub struct TimeoutArg {
    /// Seconds the GPU may take for one frame (or a window's next image) before it
    /// counts as hung. Example: --timeout 120
    #[arg(
        long = "timeout",
        value_name = "SECONDS",
        default_value_t = 60.0,
        allow_hyphen_values = true
    )]
    pub seconds: f64,
}

impl TimeoutArg {
    /// The timeout, refused unless a positive number of seconds.
    pub fn duration(&self) -> Result<Duration> {
        seconds(self.seconds, "--timeout")
    }
}

/// `--no-pipeline-cache` and `--timeout`: how the commands that draw scenes open their
/// renderer.
#[derive(Debug, clap::Args)]
pub struct RendererArgs {
    /// Keep compiled pipelines in memory only, not in the on-disk cache
    /// (~/.cache/shadelab). Example: --no-pipeline-cache
    #[arg(long)]
    pub no_pipeline_cache: bool,

    #[command(flatten)]
    pub timeout: TimeoutArg,
}

impl RendererArgs {
    /// The renderer these flags and the global ones ask for.
    pub fn options(&self, global: &GlobalArgs) -> Result<RendererOptions> {
        Ok(RendererOptions {
            timeout: self.timeout.duration()?,
            ..global.renderer_options(self.no_pipeline_cache)
        })
    }
}

/// `--resource-log` and `--resource-every`, of the commands that draw many frames.
#[derive(Debug, clap::Args)]
pub struct ResourceArgs {
    /// Sample, every --resource-every frames, the process's resident memory (VmRSS) and
    /// open file descriptors and the device memory allocated (gpu-allocator's
    /// allocations and bytes), and write them to this CSV when the run ends, also when
    /// it fails; a line per run on stderr sums them up (docs/soak.md). Each run is a
    /// series of rows: the orbit of render --frames; each bench scene, its floor and each
    /// sweep point, counted from the first warm-up frame. Linux gives the process's
    /// figures; elsewhere their fields are empty. Example: --resource-log soak.csv
    #[arg(long, value_name = "FILE.csv")]
    pub resource_log: Option<PathBuf>,

    /// Frames between two samples of --resource-log. Example: --resource-every 1000
    #[arg(
        long,
        value_name = "N",
        default_value_t = 100,
        requires = "resource_log",
        value_parser = whole_number(1, u64::MAX),
        allow_hyphen_values = true
    )]
    pub resource_every: u64,
}

impl ResourceArgs {
    /// The log to sample into, when one is asked for; its folder is checked first.
    pub fn log(&self) -> Result<Option<ResourceLog>> {
        match &self.resource_log {
            Some(path) => {
                check_output_dir(path)?;
                Ok(Some(ResourceLog::new(self.resource_every)))
            }
            None => Ok(None),
        }
    }

    /// Writes what `log` sampled and sums it up on stderr, then gives back `outcome`:
    /// a run that failed (a leak that ran out of memory) still leaves its figures.
    pub fn finish<T>(&self, log: Option<ResourceLog>, outcome: Result<T>) -> Result<T> {
        let (Some(path), Some(log)) = (&self.resource_log, log) else {
            return outcome;
        };
        for line in log.summary() {
            eprintln!("resources: {line}");
        }
        // The error names the file.
        let written = log.save(path);
        let value = outcome?;
        written?;
        Ok(value)
    }
}

/// A library enum with a name per value, parsed by that name: `--shading gouraud`,
/// `--component specular`. The names come from the library, so a flag's possible
/// values are the ones the scene format takes.
pub trait Named: FromStr<Err = String> + Copy + Send + Sync + 'static {
    /// Every value.
    fn all() -> &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;
}

impl Named for Shading {
    fn all() -> &'static [Self] {
        &Shading::ALL
    }
    fn name(self) -> &'static str {
        Shading::name(self)
    }
}

impl Named for Component {
    fn all() -> &'static [Self] {
        &Component::ALL
    }
    fn name(self) -> &'static str {
        Component::name(self)
    }
}

impl Named for PngCompression {
    fn all() -> &'static [Self] {
        &PngCompression::ALL
    }
    fn name(self) -> &'static str {
        PngCompression::name(self)
    }
}

/// The parser of a [`Named`] flag: clap lists and completes the names, and the flag's
/// value is typed.
pub fn named<T: Named>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::all().iter().map(|v| v.name())).try_map(|s| s.parse::<T>())
}

/// `--msaa N`: samples per pixel, 1, 2, 4 or 8.
pub fn msaa() -> impl TypedValueParser<Value = u32> {
    PossibleValuesParser::new(["1", "2", "4", "8"]).try_map(|s| s.parse::<u32>())
}

/// `--plot FILE.svg`: a path whose extension says SVG, which is what is written.
pub fn svg_path(text: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(text);
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => Ok(path),
        _ => Err(format!("`{text}`: the plot is SVG; name it FILE.svg")),
    }
}

/// `WIDTHxHEIGHT`, e.g. `800x600`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not WIDTHxHEIGHT, e.g. 800x600");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// `value` seconds from the flag `flag`: positive and not absurdly large.
pub fn seconds(value: f64, flag: &str) -> Result<Duration> {
    Duration::try_from_secs_f64(value)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| anyhow::anyhow!("{flag} must be a positive number of seconds"))
}

/// Writes `text` to `path` through the atomic path: the file is whole or absent. (Its
/// error names the file.)
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    Ok(shadelab::image::write_text::<shadelab::image::OutputError>(
        path, text,
    )?)
}

/// A parser of whole numbers from `min` to `max` whose refusal says the range, also
/// for a negative number or one beyond 2^64 (what clap's unsigned parsers call "an
/// invalid digit" or "too large to fit in target type").
pub fn whole_number(
    min: u64,
    max: u64,
) -> impl Fn(&str) -> std::result::Result<u64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let range = || format!("a whole number from {min} to {max}");
        let value: i128 = text
            .trim()
            .parse()
            .map_err(|_| format!("`{text}` is not {}", range()))?;
        u64::try_from(value)
            .ok()
            .filter(|v| (min..=max).contains(v))
            .ok_or_else(|| format!("{value} is not {}", range()))
    }
}

/// Refuses, before any time is spent, outputs that cannot be written (see
/// [`check_output_dir`]) and two flags naming one file, which would overwrite each
/// other.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<()> {
    let named: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|&(flag, path)| path.map(|p| (flag, p)))
        .collect();
    for (i, &(flag, path)) in named.iter().enumerate() {
        check_output_dir(path)?;
        let same = |other: &Path| std::path::absolute(other).ok() == std::path::absolute(path).ok();
        if let Some((other_flag, _)) = named[..i].iter().find(|(_, other)| same(other)) {
            bail!(
                "{other_flag} and {flag} both name {}: one would overwrite the other",
                path.display()
            );
        }
    }
    Ok(())
}

/// Refuses an output whose folder does not exist, or that is a folder itself, before
/// any time is spent on it.
pub fn check_output_dir(out: &Path) -> Result<()> {
    if out.is_dir() {
        bail!("{} is a folder; name a file to write", out.display());
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if dir.exists() && !dir.is_dir() {
        bail!(
            "{}: {} is a file, not a folder",
            out.display(),
            dir.display()
        );
    }
    if !dir.is_dir() {
        bail!(
            "{}: the folder {} does not exist",
            out.display(),
            dir.display()
        );
    }
    Ok(())
}

/// A progress bar of `len` steps on the terminal only: piped or redirected output
/// stays clean.
pub fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal as _;
    let bar = if std::io::stdout().is_terminal() {
        indicatif::ProgressBar::new(len)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Fails when the validation layer reported anything on the device `log` watches
/// (with `--validation`).
pub fn validation_verdict(log: &shadelab::ValidationLog) -> Result<()> {
    let report = log.report();
    if !report.is_clean() {
        bail!(
            "the validation layer reported {} error(s) and {} warning(s)",
            report.errors,
            report.warnings
        );
    }
    Ok(())
}

/// Says so when the device is a CPU rasterizer: its timings are not a GPU's.
pub fn warn_if_software(adapter: &AdapterInfo) {
    if adapter.is_software() {
        log::warn!(
            "{} is a software rasterizer running on the CPU: right for tests and offscreen \
             renders, not for GPU timings",
            adapter.name
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_as_width_by_height() {
        assert_eq!(parse_size("800x600"), Ok((800, 600)));
        assert_eq!(parse_size(" 64 X 48 "), Ok((64, 48)));
        assert!(parse_size("800").is_err());
        assert!(parse_size("800x-1").is_err());
    }

    #[test]
    fn every_named_value_parses_by_its_name() {
        for &s in Shading::all() {
            assert_eq!(Named::name(s).parse::<Shading>(), Ok(s));
        }
        for &c in Component::all() {
            assert_eq!(Named::name(c).parse::<Component>(), Ok(c));
        }
    }
}
