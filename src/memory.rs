//! How much memory one request may take, checked before it is taken: a size the user
//! controls (an image, a shape, a number of direction pairs) is estimated in bytes
//! and refused, with what it would take, when that is more than the machine has
//! available (MemAvailable) or than the limit set with [`set_limit`] (`--max-memory`).
//! Refusing up front is what keeps a typo from aborting the process mid-allocation.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The limit set by [`set_limit`], in bytes (0: none, the machine's memory decides).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// A request refused for the memory it would take.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{what} would take about {}, more than {}; ask for less, or raise the limit with --max-memory",
    human(*needed),
    limit_words(*limit, *set)
)]
pub struct MemoryError {
    /// What was asked for, in the user's words.
    pub what: String,
    /// The bytes it would take (an estimate).
    pub needed: u64,
    /// The bytes it may take.
    pub limit: u64,
    /// Whether the limit is `--max-memory`'s (else the machine's available memory).
    pub set: bool,
}

fn limit_words(limit: u64, set: bool) -> String {
    if set {
        format!("the {} that --max-memory allows", human(limit))
    } else {
        format!("the {} this machine has available", human(limit))
    }
}

/// Sets the most bytes one request may take (`None`: what the machine has available).
pub fn set_limit(bytes: Option<u64>) {
    LIMIT.store(bytes.unwrap_or(0), Ordering::Relaxed);
}

/// The memory the system says it can give without swapping (Linux's MemAvailable).
pub fn available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// Refuses `needed` bytes for `what` when they are more than `--max-memory` allows, or
/// than the machine has available.
pub fn reserve(what: impl FnOnce() -> String, needed: u64) -> Result<(), MemoryError> {
    let (limit, set) = match LIMIT.load(Ordering::Relaxed) {
        0 => match available_for(needed) {
            Some(available) => (available, false),
            None => return Ok(()),
        },
        set => (set, true),
    };
    if needed > limit {
        return Err(MemoryError {
            what: what(),
            needed,
            limit,
            set,
        });
    }
    Ok(())
}

/// The machine's available memory as last read, and what was reserved since.
struct Reading {
    at: Instant,
    available: u64,
    reserved_since: u64,
}

static LAST_READING: Mutex<Option<Reading>> = Mutex::new(None);

/// How long a reading of `/proc/meminfo` stands for requests that fit in it.
const READING_LASTS: Duration = Duration::from_millis(100);

/// What the machine has available for a request of `needed` bytes: the last reading
/// less what was reserved since, where that reading is recent, what was reserved since
/// is under an eighth of it and the request fits; else (and so before any refusal) a
/// fresh reading. Reading `/proc/meminfo` for each of 100,000 small meshes of a glTF
/// file took 6 s of system time; counting what was reserved since keeps many small
/// requests from adding up past the memory unnoticed between readings.
fn available_for(needed: u64) -> Option<u64> {
    let mut last = LAST_READING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    available_given(&mut last, needed, Instant::now(), available)
}

/// [`available_for`] with the last reading, the time and the reader given.
fn available_given(
    last: &mut Option<Reading>,
    needed: u64,
    now: Instant,
    read: impl FnOnce() -> Option<u64>,
) -> Option<u64> {
    if let Some(reading) = last.as_mut() {
        let left = reading.available.saturating_sub(reading.reserved_since);
        if now.saturating_duration_since(reading.at) < READING_LASTS
            && reading.reserved_since <= reading.available / 8
            && needed <= left
        {
            reading.reserved_since += needed;
            return Some(left);
        }
    }
    let available = read()?;
    *last = Some(Reading {
        at: now,
        available,
        reserved_since: if needed <= available { needed } else { 0 },
    });
    Some(available)
}

/// `bytes` for people: `512 B`, `3.2 MB`, `25.8 GB`, `18.4 EB`.
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 6] = ["kB", "MB", "GB", "TB", "PB", "EB"];
    if bytes < 1000 {
        return format!("{bytes} B");
    }
    let mut value = bytes as f64 / 1000.0;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    format!("{value:.1} {}", UNITS[unit])
}

/// `--max-memory`'s `N`, `NkB`/`NK`, `NM`, `NG`, `NT` (powers of 1000; a trailing `B`
/// is optional): the bytes.
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let bad = || format!("`{text}` is not a size such as 512M or 8G");
    let t = text.trim();
    let t = t.strip_suffix(['B', 'b']).unwrap_or(t);
    let (number, scale) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 1e3),
        Some('m' | 'M') => (&t[..t.len() - 1], 1e6),
        Some('g' | 'G') => (&t[..t.len() - 1], 1e9),
        Some('t' | 'T') => (&t[..t.len() - 1], 1e12),
        _ => (t, 1.0),
    };
    let value: f64 = number.trim().parse().map_err(|_| bad())?;
    let bytes = value * scale;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(bad());
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_and_print_as_people_write_them() {
        assert_eq!(parse_bytes("512M"), Ok(512_000_000));
        assert_eq!(parse_bytes("8G"), Ok(8_000_000_000));
        assert_eq!(parse_bytes("1.5 GB"), Ok(1_500_000_000));
        assert_eq!(parse_bytes("4096"), Ok(4096));
        assert!(parse_bytes("-1G").is_err());
        assert!(parse_bytes("lots").is_err());
        assert_eq!(human(999), "999 B");
        assert_eq!(human(25_769_803_776), "25.8 GB");
        assert_eq!(human(u64::MAX), "18.4 EB");
    }

    #[test]
    fn a_reading_stands_for_requests_that_fit_in_what_is_left_of_it() {
        const MB: u64 = 1_000_000;
        let start = Instant::now();
        let mut last = None;
        let reads = std::cell::Cell::new(0);
        let mut ask = |needed: u64, after_ms: u64, machine: u64| {
            let now = start + Duration::from_millis(after_ms);
            available_given(&mut last, needed, now, || {
                reads.set(reads.get() + 1);
                Some(machine)
            })
        };
        // The first request reads; small ones within 100 ms are counted against it.
        assert_eq!(ask(MB, 0, 800 * MB), Some(800 * MB));
        assert_eq!(ask(MB, 10, 800 * MB), Some(799 * MB));
        assert_eq!(ask(MB, 20, 800 * MB), Some(798 * MB));
        // One that does not fit in what is left is told a fresh reading (here the
        // machine has freed memory meanwhile): a refusal is never from an old one.
        assert_eq!(ask(900 * MB, 30, 1000 * MB), Some(1000 * MB));
        // The 100 ms are over: read again.
        assert_eq!(ask(MB, 200, 700 * MB), Some(700 * MB));
        // Once an eighth of the reading is reserved since, read again however soon.
        assert_eq!(ask(88 * MB, 201, 700 * MB), Some(699 * MB));
        assert_eq!(ask(MB, 202, 600 * MB), Some(600 * MB));
        assert_eq!(reads.get(), 4);
    }

    #[test]
    fn the_machine_says_how_much_it_has() {
        let bytes = available().expect("Linux says MemAvailable");
        assert!(bytes > 1 << 20, "{bytes}");
    }
}
