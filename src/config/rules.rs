//! The bounds of the numeric keys and the small checks shared by the
//! scenario, experiment and log checks.

use super::error::{ConfigError, invalid, num};
use std::path::Path;

/// Reject a key that was given but is not a parameter of this kind.
pub fn only_keys_of(
    file: &Path,
    section: &str,
    kind: &str,
    given: &[(&str, bool)],
    allowed: &[&str],
) -> Result<(), ConfigError> {
    match given.iter().find(|(k, g)| *g && !allowed.contains(k)) {
        Some((k, _)) => Err(invalid(
            file,
            &format!("{section}.{k}"),
            "(given)",
            format!(
                "is not a parameter of a {kind}; its parameters are {}",
                allowed.join(", ")
            ),
        )),
        None => Ok(()),
    }
}

/// A run's name, used as a directory name: non-empty, no slashes, not hidden.
pub fn check_name(file: &Path, name: &str) -> Result<(), ConfigError> {
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        return Err(invalid(
            file,
            "name",
            format!("\"{name}\""),
            "must be a non-empty name without slashes",
        ));
    }
    Ok(())
}

/// Longest length anywhere in a scenario (arena side, range, size), metres.
pub const MAX_LENGTH_M: f64 = 1000.0;
/// Most obstacles in a world (placement tries grow with their square).
pub const MAX_OBSTACLES: i64 = 1000;
/// Fewest obstacles a world must place, as a fraction of `world.obstacles`
/// (see [`crate::world::MIN_PLACED_FRACTION`]).
pub const MIN_PLACED_FRACTION: f64 = crate::world::MIN_PLACED_FRACTION;
/// Fastest linear speed (m/s) and wheel speed of a robot at u = 1.
pub const MAX_SPEED_M_S: f64 = 100.0;
/// Fastest angular speed of a robot at u = 1, rad/s.
pub const MAX_ANGULAR_RAD_S: f64 = 100.0;
/// Shortest integration step, seconds.
pub const MIN_DT_S: f64 = 1e-4;
/// Longest integration step, seconds.
pub const MAX_DT_S: f64 = 1.0;
/// Most integration steps per sensor frame.
pub const MAX_STEPS_PER_FRAME: f64 = 10_000.0;
/// Fastest sensor rate, Hz.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Most readings per frame (rays, pixels, sensels).
pub const MAX_READINGS: usize = 100_000;
/// Longest simulated duration (and held-out part, policy holds, tuple
/// interval, calibration), seconds.
pub const MAX_DURATION_S: f64 = 1e6;
/// Most frames a run simulates or reads (training plus held-out).
pub const MAX_FRAMES: f64 = 1e8;
/// Most integration steps a run simulates (frames × steps per frame).
pub const MAX_STEPS: f64 = 1e9;
/// Largest population-code `sigma_fraction`.
pub const MAX_SIGMA_FRACTION: f64 = 10.0;
/// Largest noise σ of a camera or field sampler (readings in [0, 1]).
pub const MAX_UNIT_NOISE: f64 = 10.0;

/// `v` finite and in `[lo, hi]` (or `(lo, hi]` when `open_lo`).
pub(crate) fn within(
    file: &Path,
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
    unit: &str,
) -> Result<f64, ConfigError> {
    let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
    if ok {
        Ok(v)
    } else {
        let b = if open_lo { '(' } else { '[' };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        Err(invalid(
            file,
            key,
            num(v),
            format!("must be a number in {b}{}, {}]{unit}", num(lo), num(hi)),
        ))
    }
}

/// A positive number at most `hi`.
pub(crate) fn pos_max(
    file: &Path,
    key: &str,
    v: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, ConfigError> {
    within(file, key, v, 0.0, hi, true, unit)
}

/// A number in `[0, hi]`.
pub(crate) fn nonneg_max(
    file: &Path,
    key: &str,
    v: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, ConfigError> {
    within(file, key, v, 0.0, hi, false, unit)
}

/// Frames in `seconds` at `rate_hz`, at most `max` (checked before the
/// conversion to an integer).
pub(crate) fn frames_of(
    file: &Path,
    key: &str,
    seconds: f64,
    rate_hz: f64,
    max: f64,
) -> Result<u64, ConfigError> {
    let frames = (seconds * rate_hz).round();
    if !(frames.is_finite() && frames <= max) {
        return Err(invalid(
            file,
            key,
            num(seconds),
            format!(
                "gives {frames:e} frames at sensor.rate_hz = {rate_hz}; a run has at most {MAX_FRAMES:e} frames (training and held-out together), so at most {:e} here",
                max.max(0.0)
            ),
        ));
    }
    Ok(frames as u64)
}

pub(crate) fn fmt3(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// A pose `[x, y, heading_deg]`: finite, |x|, |y| ≤ `max_xy`, |heading| ≤ 360.
pub(crate) fn pose3(
    file: &Path,
    key: &str,
    v: [f64; 3],
    max_xy: f64,
) -> Result<[f64; 3], ConfigError> {
    if !(v.iter().all(|x| x.is_finite())
        && v[0].abs() <= max_xy
        && v[1].abs() <= max_xy
        && v[2].abs() <= 360.0)
    {
        return Err(invalid(
            file,
            key,
            fmt3(&v),
            format!(
                "must be [x, y, heading_deg] with finite numbers, |x|, |y| ≤ {max_xy} m and |heading_deg| ≤ 360"
            ),
        ));
    }
    Ok(v)
}

pub(crate) fn pos(file: &Path, key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(file, key, num(v), "must be a positive number"))
    }
}

pub(crate) fn count(
    file: &Path,
    key: &str,
    v: i64,
    min: i64,
    max: i64,
) -> Result<usize, ConfigError> {
    if (min..=max).contains(&v) {
        Ok(v as usize)
    } else {
        Err(invalid(
            file,
            key,
            v,
            format!("must be an integer in [{min}, {max}]"),
        ))
    }
}

pub(crate) fn fmt_cmd(c: &[f64; 2]) -> String {
    format!("{:#}", crate::command::Command(*c))
}

/// The bound of a duration key (a hold, the tuple interval): given longer
/// than a simulated run, it is never completed; a default, or any value on
/// a real log (which has no policy), has only the general bound.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Upto {
    /// The run's duration, seconds.
    pub duration_s: f64,
    /// Simulated (not a real log).
    pub simulated: bool,
}

impl Upto {
    /// The bound and its unit, for a key `given` or not.
    pub fn bound(&self, given: bool) -> (f64, &'static str) {
        if given && self.simulated {
            (self.duration_s, "s (at most duration_s)")
        } else {
            (MAX_DURATION_S, "s")
        }
    }
}
