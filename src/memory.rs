//! How much memory this process may allocate, and where that limit comes
//! from: the smallest of `DIFFEOLAB_MEMORY_LIMIT` (else 3/4 of the
//! machine's RAM), the address-space limit (`ulimit -v`, `RLIMIT_AS`, less
//! what the process maps already and a margin for threads and the
//! allocator), and 3/4 of the cgroup's memory limit (`memory.max`). Every
//! big buffer (learners, benchmark frames, buffered simulation frames) is
//! estimated and checked against it before it is allocated, so a setup
//! that cannot fit is refused with a message instead of killed.

use std::fmt;

/// Memory assumed when `/proc/meminfo` cannot be read: 8 GiB.
pub const FALLBACK_RAM_BYTES: u64 = 8 << 30;

/// The part of an address-space limit kept free for what no estimate
/// counts (thread stacks, the allocator's arenas, the binary itself): an
/// eighth of the limit, at least 256 MiB.
fn address_space_margin(limit: u64) -> u64 {
    (limit / 8).max(256 << 20)
}

/// Where a memory limit came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `DIFFEOLAB_MEMORY_LIMIT`.
    Env,
    /// 3/4 of the machine's RAM.
    Ram,
    /// The address-space limit (`ulimit -v`) of this many bytes.
    AddressSpace(u64),
    /// The cgroup's `memory.max` of this many bytes.
    Cgroup(u64),
}

/// A memory limit in bytes and its source.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    /// Bytes that may be allocated.
    pub bytes: u64,
    /// Where the bound came from.
    pub source: Source,
}

impl fmt::Display for Limit {
    /// "3.4 GB (the address-space limit `ulimit -v` of 4.3 GB, less what
    /// is mapped and a margin)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let gb = format_gb(self.bytes);
        match self.source {
            Source::Env => write!(f, "{gb} (DIFFEOLAB_MEMORY_LIMIT)"),
            Source::Ram => write!(
                f,
                "{gb} (3/4 of RAM; set DIFFEOLAB_MEMORY_LIMIT to change it)"
            ),
            Source::AddressSpace(as_limit) => write!(
                f,
                "{gb} (the address-space limit `ulimit -v` of {}, less what is mapped and a margin)",
                format_gb(as_limit)
            ),
            Source::Cgroup(max) => write!(
                f,
                "{gb} (3/4 of the cgroup's memory.max of {})",
                format_gb(max)
            ),
        }
    }
}

/// Bytes as decimal gigabytes, one decimal ("61.5 GB"); below 0.1 GB in
/// megabytes ("1.0 MB"), below 0.1 MB in bytes, so a small amount never
/// shows as "0.0 GB".
pub fn format_gb(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e8 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e5 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{bytes} bytes")
    }
}

/// The limit now: the smallest of the sources (see the module doc). A
/// set but malformed `DIFFEOLAB_MEMORY_LIMIT` is an error, never ignored.
pub fn limit() -> Result<Limit, String> {
    let base = match std::env::var_os("DIFFEOLAB_MEMORY_LIMIT") {
        Some(v) => {
            let text = v.to_string_lossy();
            let bytes = parse_memory(&text).ok_or_else(|| {
                format!(
                    "DIFFEOLAB_MEMORY_LIMIT = \"{text}\": give a number of bytes, optionally with a K, M, G or T suffix (e.g. 16G)"
                )
            })?;
            Limit {
                bytes,
                source: Source::Env,
            }
        }
        None => Limit {
            bytes: ram_bytes() / 4 * 3,
            source: Source::Ram,
        },
    };
    Ok(tightest(base, address_space(), cgroup()))
}

/// The smallest of `base` and the optional hard limits.
fn tightest(base: Limit, address_space: Option<Limit>, cgroup: Option<Limit>) -> Limit {
    [address_space, cgroup]
        .into_iter()
        .flatten()
        .fold(base, |a, b| if b.bytes < a.bytes { b } else { a })
}

/// `MemTotal` of `/proc/meminfo`, [`FALLBACK_RAM_BYTES`] if unreadable.
fn ram_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| kib_field(&m, "MemTotal:"))
        .unwrap_or(FALLBACK_RAM_BYTES)
}

/// A `Name:   1234 kB` line of a `/proc` file, in bytes.
fn kib_field(text: &str, name: &str) -> Option<u64> {
    text.lines()
        .find_map(|l| l.strip_prefix(name))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse::<u64>().ok())
        .map(|kb| kb.saturating_mul(1024))
}

/// What the soft `RLIMIT_AS` leaves: the limit less the address space
/// mapped now (`VmSize`) and [`address_space_margin`].
fn address_space() -> Option<Limit> {
    let total = rustix::process::getrlimit(rustix::process::Resource::As).current?;
    let mapped = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| kib_field(&s, "VmSize:"))
        .unwrap_or(0);
    Some(address_space_left(total, mapped))
}

fn address_space_left(total: u64, mapped: u64) -> Limit {
    Limit {
        bytes: total
            .saturating_sub(mapped)
            .saturating_sub(address_space_margin(total)),
        source: Source::AddressSpace(total),
    }
}

/// 3/4 of the `memory.max` of this process's cgroup (v2), if it is set.
fn cgroup() -> Option<Limit> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let rel = own.lines().find_map(|l| l.strip_prefix("0::"))?;
    let dir = std::path::Path::new("/sys/fs/cgroup").join(rel.trim_start_matches('/'));
    let max = std::fs::read_to_string(dir.join("memory.max"))
        .ok()?
        .trim()
        .parse::<u64>()
        .ok()?;
    Some(Limit {
        bytes: max / 4 * 3,
        source: Source::Cgroup(max),
    })
}

fn parse_memory(s: &str) -> Option<u64> {
    let s = s.trim();
    let (num, mult) = match s.char_indices().last()? {
        (i, 'K' | 'k') => (&s[..i], 1u64 << 10),
        (i, 'M' | 'm') => (&s[..i], 1 << 20),
        (i, 'G' | 'g') => (&s[..i], 1 << 30),
        (i, 'T' | 't') => (&s[..i], 1 << 40),
        _ => (s, 1),
    };
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v > 0.0 && v * (mult as f64) < 1.8e19).then(|| (v * mult as f64) as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amounts_show_in_a_unit_that_is_not_zero() {
        assert_eq!(format_gb(61_500_000_000), "61.5 GB");
        assert_eq!(format_gb(100_000_000), "0.1 GB");
        assert_eq!(format_gb(99_999_999), "100.0 MB");
        assert_eq!(format_gb(1 << 20), "1.0 MB");
        assert_eq!(format_gb(4096), "4096 bytes");
    }

    #[test]
    fn memory_limits_parse() {
        assert_eq!(parse_memory("16G"), Some(16 << 30));
        assert_eq!(parse_memory("1000"), Some(1000));
        assert_eq!(parse_memory("1.5k"), Some(1536));
        assert_eq!(parse_memory("lots"), None);
        assert_eq!(parse_memory("-1G"), None);
        assert_eq!(parse_memory("inf"), None);
    }

    #[test]
    fn the_tightest_source_wins_and_is_named() {
        let env = Limit {
            bytes: 64 << 30,
            source: Source::Env,
        };
        // 4 GiB of address space, 100 MiB mapped: 4 GiB − 100 MiB − 512 MiB.
        let space = address_space_left(4 << 30, 100 << 20);
        assert_eq!(space.bytes, (4096 - 100 - 512) << 20);
        let l = tightest(env, Some(space), None);
        assert_eq!(l, space);
        let shown = l.to_string();
        assert!(
            shown.starts_with("3.7 GB (the address-space limit `ulimit -v` of 4.3 GB"),
            "{shown}"
        );
        let cg = Limit {
            bytes: 1 << 30,
            source: Source::Cgroup(4 << 30),
        };
        assert_eq!(tightest(env, Some(space), Some(cg)), cg);
        assert_eq!(tightest(env, None, None), env);
        // A mapping larger than the limit leaves nothing, not an overflow.
        assert_eq!(address_space_left(1 << 30, 2 << 30).bytes, 0);
    }
}
