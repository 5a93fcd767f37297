//! Checking configs once, at the edge: every rule has its own error that
//! names the file, the key, the value and what would be valid. The rest of
//! the program only sees checked values.

use super::config::*;
use crate::dynamics::{CarLike, DifferentialDrive, Dynamics, Pose, Unicycle};
use crate::encoding::Encoding;
use crate::estimator::{SearchWindow, check_window};
use crate::popcode::{Centres, PopCode};
use crate::sensor::{Occlusion, RangeFinder};
use crate::structure::{Method, Structure};
use crate::world::WorldParams;
use std::path::{Path, PathBuf};

/// A configuration error: file, key, value and the fix. Its message is
/// complete on one line: it has no [`std::error::Error::source`], so
/// `{:#}` (anyhow's chain) does not print the cause twice.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read (the OS error).
    Read {
        /// File.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not a regular file, too large, or not UTF-8.
    File {
        /// File.
        file: PathBuf,
        /// What is wrong.
        problem: crate::bounded::BoundedError,
    },
    /// TOML syntax, unknown key or wrong type (the parser names line and key).
    Parse {
        /// File.
        file: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// A value out of range or inconsistent.
    Invalid {
        /// File.
        file: PathBuf,
        /// Dotted key.
        key: String,
        /// The value found.
        value: String,
        /// What is wrong and what would be valid.
        message: String,
    },
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigError::Read { file, source } => {
                write!(f, "{}: cannot read: {source}", file.display())
            }
            ConfigError::File { file, problem } => write!(f, "{}: {problem}", file.display()),
            ConfigError::Parse { file, message } => write!(f, "{}: {message}", file.display()),
            ConfigError::Invalid {
                file,
                key,
                value,
                message,
            } => write!(f, "{}: {key} = {value}: {message}", file.display()),
        }
    }
}

impl std::error::Error for ConfigError {}

pub(super) fn invalid(
    file: &Path,
    key: &str,
    value: impl std::fmt::Display,
    message: impl Into<String>,
) -> ConfigError {
    ConfigError::Invalid {
        file: file.to_path_buf(),
        key: key.to_string(),
        value: value.to_string(),
        message: message.into(),
    }
}

/// The robot kinematics of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotKind {
    /// Unicycle.
    Unicycle(Unicycle),
    /// Car-like.
    CarLike(CarLike),
    /// Differential drive.
    DifferentialDrive(DifferentialDrive),
}

impl RobotKind {
    /// A boxed [`Dynamics`].
    pub fn dynamics(&self) -> Box<dyn Dynamics> {
        match self {
            RobotKind::Unicycle(r) => Box::new(r.clone()),
            RobotKind::CarLike(r) => Box::new(r.clone()),
            RobotKind::DifferentialDrive(r) => Box::new(r.clone()),
        }
    }
}

/// A checked sensor. Camera textures and the scalar field belong to the
/// world and are drawn from the experiment's seed when the sensor is built.
#[derive(Clone, Debug)]
pub enum SensorSpec {
    /// A range-finder.
    RangeFinder(RangeFinder),
    /// A camera.
    Camera {
        /// Field of view, radians.
        fov: f32,
        /// Photoreceptors.
        pixels: usize,
        /// Longest ray, metres.
        max_range: f32,
        /// Noise σ.
        noise_std: f32,
        /// Mounting pose.
        mount: [f32; 3],
    },
    /// A field sampler.
    FieldSampler {
        /// Grid rows.
        rows: usize,
        /// Grid columns.
        cols: usize,
        /// Sensel spacing, metres.
        spacing: f32,
        /// Noise σ.
        noise_std: f32,
        /// Bumps of the field.
        bumps: usize,
    },
}

impl SensorSpec {
    /// Readings per frame.
    pub fn readings(&self) -> usize {
        match self {
            SensorSpec::RangeFinder(r) => r.rays,
            SensorSpec::Camera { pixels, .. } => *pixels,
            SensorSpec::FieldSampler { rows, cols, .. } => rows * cols,
        }
    }

    /// The range of the readings.
    pub fn range(&self) -> [f32; 2] {
        match self {
            SensorSpec::RangeFinder(r) => [r.min_range, r.max_range],
            _ => [0.0, 1.0],
        }
    }

    /// The readings' own domain (what a camera or field sampler is
    /// learned on).
    pub fn domain(&self) -> crate::domain::Domain {
        use crate::domain::Domain;
        match self {
            SensorSpec::RangeFinder(r) => Domain::new_1d(r.rays, r.is_full_circle()),
            SensorSpec::Camera { pixels, .. } => Domain::new_1d(*pixels, false),
            SensorSpec::FieldSampler { rows, cols, .. } => {
                Domain::new_2d(*rows, false, *cols, false)
            }
        }
    }

    /// The range-finder, if this is one.
    pub fn range_finder(&self) -> Option<&RangeFinder> {
        match self {
            SensorSpec::RangeFinder(r) => Some(r),
            _ => None,
        }
    }

    /// Build the sensor for a world; textures and field come from `seed`.
    pub fn build(&self, world: &crate::world::World, seed: u64) -> Box<dyn crate::sensor::Sensor> {
        let appearance = |bumps| {
            std::sync::Arc::new(crate::sensor::Appearance::generate(
                world.surfaces(),
                world.params().arena,
                bumps,
                seed,
            ))
        };
        match self {
            SensorSpec::RangeFinder(r) => Box::new(r.clone()),
            SensorSpec::Camera {
                fov,
                pixels,
                max_range,
                noise_std,
                mount,
            } => Box::new(crate::sensor::Camera {
                fov: *fov,
                pixels: *pixels,
                max_range: *max_range,
                noise_std: *noise_std,
                mount: *mount,
                appearance: appearance(0),
            }),
            SensorSpec::FieldSampler {
                rows,
                cols,
                spacing,
                noise_std,
                bumps,
            } => Box::new(crate::sensor::FieldSampler {
                rows: *rows,
                cols: *cols,
                spacing: *spacing,
                noise_std: *noise_std,
                appearance: appearance(*bumps),
            }),
        }
    }

    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        match self {
            SensorSpec::RangeFinder(r) => format!(
                "range-finder: {} rays over {:.0}°, range [{}, {}] m, noise σ = {} m, {} occlusions",
                r.rays,
                r.fov.to_degrees(),
                r.min_range,
                r.max_range,
                r.noise_std,
                r.occlusions.len()
            ),
            SensorSpec::Camera {
                fov,
                pixels,
                noise_std,
                ..
            } => {
                format!(
                    "camera: {pixels} photoreceptors over {:.0}°, luminance noise σ = {noise_std}",
                    fov.to_degrees()
                )
            }
            SensorSpec::FieldSampler {
                rows,
                cols,
                spacing,
                noise_std,
                bumps,
            } => format!(
                "field sampler: {rows}×{cols} sensels {spacing} m apart, field of {bumps} bumps, noise σ = {noise_std}"
            ),
        }
    }
}

/// A checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file.
    pub path: PathBuf,
    /// World generator parameters.
    pub world: WorldParams,
    /// Kinematics.
    pub robot: RobotKind,
    /// Body radius, metres.
    pub radius: f32,
    /// Integration step, seconds.
    pub dt: f64,
    /// Fixed start pose, if any.
    pub start: Option<Pose>,
    /// The sensor.
    pub sensor: SensorSpec,
    /// Frames per second.
    pub rate_hz: f64,
    /// Integration steps per frame.
    pub steps_per_frame: usize,
}

/// A checked single experiment.
#[derive(Clone, Debug)]
pub struct Single {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The experiment file.
    pub path: PathBuf,
    /// Seed.
    pub seed: u64,
    /// Simulated seconds.
    pub duration_s: f64,
    /// Frames to simulate.
    pub frames: u64,
    /// The scenario.
    pub scenario: Scenario,
    /// Hold range in frames.
    pub hold_frames: (usize, usize),
    /// How readings become the learner's image.
    pub encoding: Encoding,
    /// Quantile population code: calibrate its centres on this many first
    /// training frames (the learner then uses the calibrated code).
    pub calibration_frames: Option<u64>,
    /// Search window.
    pub window: SearchWindow,
    /// Frames between the two observations of a tuple.
    pub interval_frames: usize,
    /// Drop tuples with contacts.
    pub skip_contacts: bool,
    /// The learner's preference for zero displacement.
    pub still_preference: f32,
    /// Learn on 8-bit quantised images with the exact 8-bit learner.
    pub images_u8: bool,
    /// Command alphabet.
    pub alphabet: Vec<[f64; 2]>,
    /// Decision-rule contrast.
    pub contrast: f64,
    /// How the tables are computed.
    pub method: Method,
    /// Expected structure (indices into the alphabet).
    pub expected: Structure,
    /// Held-out prediction, if enabled.
    pub prediction: Option<Prediction>,
    /// The real log this experiment learns from, if it is not simulated.
    pub real: Option<super::real::RealLog>,
}

/// Checked `[prediction]`.
#[derive(Clone, Debug)]
pub struct Prediction {
    /// Held-out frames simulated after the training frames.
    pub holdout_frames: u64,
    /// Horizons in tuple intervals, ascending.
    pub horizons: Vec<usize>,
    /// A cell is known after h steps when Γ ≤ h × this (signal units).
    pub known_per_step: f32,
    /// Predict with sub-cell flows ([`crate::flow`]) instead of the integer
    /// maps alone.
    pub subcell: bool,
}

/// A checked experiment: one run or several.
#[derive(Clone, Debug)]
pub enum Experiment {
    /// One robot.
    Single(Box<Single>),
    /// Several experiments run one after the other.
    Combined {
        /// Name.
        name: String,
        /// Description.
        description: String,
        /// The parts.
        runs: Vec<Single>,
    },
}

impl Single {
    /// The population code, for a range-finder experiment.
    pub fn popcode(&self) -> Option<&PopCode> {
        match &self.encoding {
            Encoding::PopCode(p) => Some(p),
            Encoding::Raw(_) => None,
        }
    }
}

impl Experiment {
    /// The experiment's name.
    pub fn name(&self) -> &str {
        match self {
            Experiment::Single(s) => &s.name,
            Experiment::Combined { name, .. } => name,
        }
    }

    /// Override the seed of every run.
    pub fn set_seed(&mut self, seed: u64) {
        match self {
            Experiment::Single(s) => s.seed = seed,
            Experiment::Combined { runs, .. } => runs.iter_mut().for_each(|r| r.seed = seed),
        }
    }
}

/// The 9 canonical commands (a, b), a, b ∈ {-1, 0, 1}, in row-major order
/// of a: (-1,-1), (-1,0), (-1,1), (0,-1), …
pub fn canonical_commands() -> Vec<[f64; 2]> {
    let mut v = Vec::new();
    for a in [-1.0, 0.0, 1.0] {
        for b in [-1.0, 0.0, 1.0] {
            v.push([a, b]);
        }
    }
    v
}

pub(super) fn read_toml<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = read_config_text(path)?;
    parse_toml(path, &text)
}

/// A config file's text, read with [`crate::bounded::read_text`]: a regular
/// file of at most [`crate::bounded::MAX_CONFIG_BYTES`] of UTF-8.
pub(super) fn read_config_text(path: &Path) -> Result<String, ConfigError> {
    use crate::bounded::{BoundedError, MAX_CONFIG_BYTES, read_text};
    read_text(path, MAX_CONFIG_BYTES).map_err(|e| match e {
        BoundedError::Io(source) => ConfigError::Read {
            file: path.to_path_buf(),
            source,
        },
        problem => ConfigError::File {
            file: path.to_path_buf(),
            problem,
        },
    })
}

fn parse_toml<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: one_line_toml_error(&e, text),
    })
}

/// A TOML error on one line: "line L, column C: `the line`: what is wrong".
fn one_line_toml_error(e: &toml::de::Error, text: &str) -> String {
    let what = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return what;
    };
    let at = span.start.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |p| p + 1);
    let line_end = text[at..].find('\n').map_or(text.len(), |p| at + p);
    let line_no = text[..at].matches('\n').count() + 1;
    let column = text[line_start..at].chars().count() + 1;
    let shown: String = text[line_start..line_end]
        .trim()
        .chars()
        .take(120)
        .collect();
    format!("line {line_no}, column {column}: `{shown}`: {what}")
}

/// Reject a key that was given but is not a parameter of this kind.
pub(super) fn only_keys_of(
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
pub(super) fn check_name(file: &Path, name: &str) -> Result<(), ConfigError> {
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

/// The population code's centres: `"uniform"` (None) or `"quantiles"`,
/// calibrated on `calibration_s` seconds (default 120) of training frames
/// at `rate_hz` (Some(frames)). `calibration_s` applies to quantiles only.
pub(super) fn popcode_centres(
    file: &Path,
    centres_key: &str,
    centres: &str,
    calibration_key: &str,
    calibration_s: Option<f64>,
    rate_hz: f64,
) -> Result<Option<u64>, ConfigError> {
    match centres {
        "uniform" => match calibration_s {
            Some(_) => Err(invalid(
                file,
                calibration_key,
                "(given)",
                format!("applies with {centres_key} = \"quantiles\" only"),
            )),
            None => Ok(None),
        },
        "quantiles" => {
            let s = pos_max(
                file,
                calibration_key,
                calibration_s.unwrap_or(120.0),
                MAX_DURATION_S,
                "s",
            )?;
            Ok(Some(
                frames_of(file, calibration_key, s, rate_hz, MAX_FRAMES)?.max(1),
            ))
        }
        other => Err(invalid(
            file,
            centres_key,
            format!("\"{other}\""),
            "must be \"uniform\" (cells uniform in metres, the paper) or \"quantiles\" (uniform over the readings' distribution)",
        )),
    }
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

/// A number as a user wrote it, short: 1e308 rather than 309 digits.
pub(super) fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// `v` finite and in `[lo, hi]` (or `(lo, hi]` when `open_lo`).
fn within(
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
fn pos_max(file: &Path, key: &str, v: f64, hi: f64, unit: &str) -> Result<f64, ConfigError> {
    within(file, key, v, 0.0, hi, true, unit)
}

/// A number in `[0, hi]`.
fn nonneg_max(file: &Path, key: &str, v: f64, hi: f64, unit: &str) -> Result<f64, ConfigError> {
    within(file, key, v, 0.0, hi, false, unit)
}

/// Frames in `seconds` at `rate_hz`, at most `max` (checked before the
/// conversion to an integer).
fn frames_of(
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

/// Bytes the learner of an experiment takes: the learner and its inverse
/// (the same learner on the reversed tuples), plus `buffered_images`
/// f32 images of the domain.
pub fn learner_memory_bytes(
    domain: &crate::domain::Domain,
    window: &SearchWindow,
    n_commands: usize,
    images_u8: bool,
    buffered_images: u64,
) -> u64 {
    let one = if images_u8 {
        crate::estimator_u8::memory_bytes(domain, window, n_commands)
    } else {
        crate::estimator::memory_bytes(domain, window, n_commands)
    };
    one.saturating_mul(2)
        .saturating_add(buffered_images.saturating_mul(4 * domain.len() as u64))
}

/// Refuse a learner larger than `limit` bytes, naming the window key.
#[allow(clippy::too_many_arguments)]
pub(super) fn check_learner_memory(
    file: &Path,
    key: &str,
    domain: &crate::domain::Domain,
    window: &SearchWindow,
    n_commands: usize,
    images_u8: bool,
    buffered_images: u64,
    limit: u64,
) -> Result<(), ConfigError> {
    let needed = learner_memory_bytes(domain, window, n_commands, images_u8, buffered_images);
    if needed > limit {
        return Err(invalid(
            file,
            key,
            format!("[{}, {}]", window.rows, window.cols),
            format!(
                "the {} learner of {n_commands} commands (and its inverse) on the {}×{} domain with a {}×{} window would need {}; the limit is {} (DIFFEOLAB_MEMORY_LIMIT or 3/4 of RAM); use a smaller window, fewer popcode rows or cells, or a smaller sensor",
                if images_u8 { "u8" } else { "f32" },
                domain.rows.len,
                domain.cols.len,
                2 * window.rows + 1,
                2 * window.cols + 1,
                crate::bench::format_gb(needed),
                crate::bench::format_gb(limit)
            ),
        ));
    }
    Ok(())
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// A pose `[x, y, heading_deg]`: finite, |x|, |y| ≤ `max_xy`, |heading| ≤ 360.
fn pose3(file: &Path, key: &str, v: [f64; 3], max_xy: f64) -> Result<[f64; 3], ConfigError> {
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

/// A robot speed at u = 1, m/s.
fn speed(file: &Path, key: &str, v: f64) -> Result<f64, ConfigError> {
    pos_max(file, key, v, MAX_SPEED_M_S, "m/s")
}

fn pos(file: &Path, key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(file, key, num(v), "must be a positive number"))
    }
}

fn count(file: &Path, key: &str, v: i64, min: i64, max: i64) -> Result<usize, ConfigError> {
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

fn fmt_cmd(c: &[f64; 2]) -> String {
    format!("[{}, {}]", c[0], c[1])
}

fn range_finder(p: &Path, s: &SensorSection) -> Result<RangeFinder, ConfigError> {
    let mut sensor = match s.preset.as_deref() {
        None | Some("360") => RangeFinder::full_circle(360),
        Some("hokuyo-270") => RangeFinder::hokuyo(270),
        Some(other) => {
            return Err(invalid(
                p,
                "sensor.preset",
                format!("\"{other}\""),
                "valid presets are \"360\", \"hokuyo-270\"",
            ));
        }
    };
    if let Some(fov) = s.fov_deg {
        if !(fov.is_finite() && fov > 0.0 && fov <= 360.0) {
            return Err(invalid(
                p,
                "sensor.fov_deg",
                fov,
                "field of view must be in (0, 360] degrees",
            ));
        }
        sensor.fov = if fov == 360.0 {
            std::f32::consts::TAU
        } else {
            (fov as f32).to_radians()
        };
    }
    if let Some(n) = s.rays {
        sensor.rays = count(p, "sensor.rays", n, 1, MAX_READINGS as i64)?;
    }
    if let Some(v) = s.min_range {
        sensor.min_range = nonneg_max(p, "sensor.min_range", v, MAX_LENGTH_M, "m")? as f32;
    }
    if let Some(v) = s.max_range {
        sensor.max_range = pos_max(p, "sensor.max_range", v, MAX_LENGTH_M, "m")? as f32;
    }
    if sensor.max_range <= sensor.min_range {
        return Err(invalid(
            p,
            "sensor.max_range",
            sensor.max_range,
            format!("must exceed sensor.min_range ({})", sensor.min_range),
        ));
    }
    if let Some(v) = s.noise_std {
        sensor.noise_std = nonneg_max(
            p,
            "sensor.noise_std",
            v,
            sensor.max_range as f64,
            "m (at most sensor.max_range)",
        )? as f32;
    }
    if let Some(m) = s.mount {
        let [x, y, h] = pose3(p, "sensor.mount", m, MAX_LENGTH_M)?;
        sensor.mount = [x as f32, y as f32, (h as f32).to_radians()];
    }
    if let Some(occ) = &s.occlusions {
        sensor.occlusions = Vec::new();
        for (k, o) in occ.iter().enumerate() {
            let half = sensor.fov.to_degrees() as f64 / 2.0;
            if !(o.from_deg.is_finite()
                && o.to_deg.is_finite()
                && o.from_deg < o.to_deg
                && o.from_deg >= -180.0
                && o.to_deg <= 180.0)
            {
                return Err(invalid(
                    p,
                    &format!("sensor.occlusions[{k}]"),
                    format!("[{}, {}]", o.from_deg, o.to_deg),
                    format!(
                        "needs from_deg < to_deg within [-180, 180] (the field of view is ±{half} degrees)"
                    ),
                ));
            }
            sensor.occlusions.push(Occlusion {
                from: (o.from_deg as f32).to_radians(),
                to: (o.to_deg as f32).to_radians(),
                range: pos_max(
                    p,
                    &format!("sensor.occlusions[{k}].range"),
                    o.range,
                    MAX_LENGTH_M,
                    "m",
                )? as f32,
            });
        }
    }
    Ok(sensor)
}

/// Load and check a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, ConfigError> {
    let f: ScenarioFile = read_toml(path)?;
    check_scenario(path, f)
}

/// Check a scenario given as TOML text; `origin` names it in errors.
pub fn load_scenario_str(text: &str, origin: &Path) -> Result<Scenario, ConfigError> {
    check_scenario(origin, parse_toml(origin, text)?)
}

fn check_scenario(path: &Path, f: ScenarioFile) -> Result<Scenario, ConfigError> {
    let p = path;
    let dw = WorldParams::default();
    let w = &f.world;
    let arena = w.arena.unwrap_or([dw.arena[0] as f64, dw.arena[1] as f64]);
    for (k, v) in arena.iter().enumerate() {
        if !(v.is_finite() && (1.0..=1000.0).contains(v)) {
            return Err(invalid(
                p,
                &format!("world.arena[{k}]"),
                v,
                "arena sides must be in [1, 1000] metres",
            ));
        }
    }
    let size = w
        .obstacle_size
        .unwrap_or([dw.size[0] as f64, dw.size[1] as f64]);
    let side = arena[0].min(arena[1]);
    if !(size[0].is_finite()
        && size[1].is_finite()
        && size[0] > 0.0
        && size[0] <= size[1]
        && size[1] <= side)
    {
        return Err(invalid(
            p,
            "world.obstacle_size",
            format!("[{}, {}]", size[0], size[1]),
            format!(
                "must be [min, max] with 0 < min ≤ max ≤ {side} (the smaller arena side), metres"
            ),
        ));
    }
    let world = WorldParams {
        arena: [arena[0] as f32, arena[1] as f32],
        obstacles: count(
            p,
            "world.obstacles",
            w.obstacles.unwrap_or(dw.obstacles as i64),
            0,
            MAX_OBSTACLES,
        )?,
        size: [size[0] as f32, size[1] as f32],
        min_free_space: nonneg_max(
            p,
            "world.min_free_space",
            w.min_free_space.unwrap_or(dw.min_free_space as f64),
            side / 2.0,
            "m (half the smaller arena side)",
        )? as f32,
        nonconvex_fraction: {
            let v = w.nonconvex_fraction.unwrap_or(dw.nonconvex_fraction as f64);
            if !(0.0..=1.0).contains(&v) {
                return Err(invalid(
                    p,
                    "world.nonconvex_fraction",
                    v,
                    "must be in [0, 1]",
                ));
            }
            v as f32
        },
    };

    let r = &f.robot;
    let allowed: &[&str] = match r.kind.as_str() {
        "unicycle" => &["max_linear", "max_angular"],
        "car-like" => &["max_linear", "max_steering_deg", "wheelbase"],
        "differential-drive" => &["max_wheel", "axle"],
        other => {
            return Err(invalid(
                p,
                "robot.kind",
                format!("\"{other}\""),
                "valid kinds are \"unicycle\", \"car-like\", \"differential-drive\"",
            ));
        }
    };
    let given = [
        ("max_linear", r.max_linear.is_some()),
        ("max_angular", r.max_angular.is_some()),
        ("max_steering_deg", r.max_steering_deg.is_some()),
        ("wheelbase", r.wheelbase.is_some()),
        ("max_wheel", r.max_wheel.is_some()),
        ("axle", r.axle.is_some()),
    ];
    only_keys_of(p, "robot", &format!("{} robot", r.kind), &given, allowed)?;
    let robot = match r.kind.as_str() {
        "unicycle" => RobotKind::Unicycle(Unicycle {
            max_linear: speed(p, "robot.max_linear", r.max_linear.unwrap_or(0.3))?,
            max_angular: pos_max(
                p,
                "robot.max_angular",
                r.max_angular.unwrap_or(0.4),
                MAX_ANGULAR_RAD_S,
                "rad/s",
            )?,
        }),
        "car-like" => {
            let deg = pos(
                p,
                "robot.max_steering_deg",
                r.max_steering_deg.unwrap_or(35.0),
            )?;
            if deg >= 80.0 {
                return Err(invalid(
                    p,
                    "robot.max_steering_deg",
                    deg,
                    "must be below 80 degrees",
                ));
            }
            RobotKind::CarLike(CarLike {
                max_linear: speed(p, "robot.max_linear", r.max_linear.unwrap_or(0.3))?,
                max_steering: deg.to_radians(),
                wheelbase: pos_max(
                    p,
                    "robot.wheelbase",
                    r.wheelbase.unwrap_or(0.5),
                    MAX_LENGTH_M,
                    "m",
                )?,
            })
        }
        _ => RobotKind::DifferentialDrive(DifferentialDrive {
            max_wheel: speed(p, "robot.max_wheel", r.max_wheel.unwrap_or(0.2))?,
            axle: pos_max(p, "robot.axle", r.axle.unwrap_or(0.5), MAX_LENGTH_M, "m")?,
        }),
    };
    // The robot must fit: a random start needs 2 r + 0.2 m of clearance
    // on both sides (see `Simulator::new`).
    let max_radius = side / 4.0 - 0.1;
    let radius = pos(p, "robot.radius", r.radius.unwrap_or(0.2))?;
    if radius >= max_radius {
        return Err(invalid(
            p,
            "robot.radius",
            radius,
            format!(
                "the robot must fit in the {} m × {} m arena (world.arena): the radius must be below {max_radius} m (a quarter of the smaller side less 0.1 m)",
                arena[0], arena[1]
            ),
        ));
    }
    let dt = within(
        p,
        "robot.dt",
        r.dt.unwrap_or(0.05),
        MIN_DT_S,
        MAX_DT_S,
        false,
        "s",
    )?;
    let start = match r.start {
        None => None,
        Some(v) => {
            let [x, y, h] = pose3(p, "robot.start", v, MAX_LENGTH_M)?;
            if !(x >= radius && x <= arena[0] - radius && y >= radius && y <= arena[1] - radius) {
                return Err(invalid(
                    p,
                    "robot.start",
                    fmt3(&v),
                    format!(
                        "the robot (radius {radius} m) must start inside the {} m × {} m arena: x in [{radius}, {}], y in [{radius}, {}]",
                        arena[0],
                        arena[1],
                        arena[0] - radius,
                        arena[1] - radius
                    ),
                ));
            }
            Some(Pose {
                x,
                y,
                theta: h.to_radians(),
            })
        }
    };

    let s = &f.sensor;
    let sensor_keys: &[&str] = match s.kind.as_str() {
        "range-finder" => &[
            "preset",
            "fov_deg",
            "rays",
            "min_range",
            "max_range",
            "noise_std",
            "mount",
            "occlusions",
        ],
        "camera" => &["fov_deg", "pixels", "max_range", "noise_std", "mount"],
        "field-sampler" => &["grid", "spacing", "noise_std", "field_bumps"],
        other => {
            return Err(invalid(
                p,
                "sensor.kind",
                format!("\"{other}\""),
                "valid kinds are \"range-finder\", \"camera\", \"field-sampler\"",
            ));
        }
    };
    let given = [
        ("preset", s.preset.is_some()),
        ("fov_deg", s.fov_deg.is_some()),
        ("rays", s.rays.is_some()),
        ("min_range", s.min_range.is_some()),
        ("max_range", s.max_range.is_some()),
        ("noise_std", s.noise_std.is_some()),
        ("mount", s.mount.is_some()),
        ("occlusions", s.occlusions.is_some()),
        ("pixels", s.pixels.is_some()),
        ("grid", s.grid.is_some()),
        ("spacing", s.spacing.is_some()),
        ("field_bumps", s.field_bumps.is_some()),
    ];
    let mut sensor_all = sensor_keys.to_vec();
    sensor_all.push("rate_hz");
    only_keys_of(p, "sensor", &s.kind, &given, &sensor_all)?;
    let rate_hz = pos_max(
        p,
        "sensor.rate_hz",
        s.rate_hz.unwrap_or(10.0),
        MAX_RATE_HZ,
        "Hz",
    )?;
    let sensor = match s.kind.as_str() {
        "camera" => {
            let fov = s.fov_deg.unwrap_or(70.0);
            if !(fov.is_finite() && fov > 0.0 && fov < 360.0) {
                return Err(invalid(
                    p,
                    "sensor.fov_deg",
                    fov,
                    "a camera's field of view must be in (0, 360) degrees",
                ));
            }
            let mount = pose3(p, "sensor.mount", s.mount.unwrap_or([0.0; 3]), MAX_LENGTH_M)?;
            SensorSpec::Camera {
                fov: (fov as f32).to_radians(),
                pixels: count(
                    p,
                    "sensor.pixels",
                    s.pixels.unwrap_or(64),
                    2,
                    MAX_READINGS as i64,
                )?,
                max_range: pos_max(
                    p,
                    "sensor.max_range",
                    s.max_range.unwrap_or(30.0),
                    MAX_LENGTH_M,
                    "m",
                )? as f32,
                noise_std: nonneg_max(
                    p,
                    "sensor.noise_std",
                    s.noise_std.unwrap_or(0.01),
                    MAX_UNIT_NOISE,
                    "(luminance is in [0, 1])",
                )? as f32,
                mount: [
                    mount[0] as f32,
                    mount[1] as f32,
                    (mount[2] as f32).to_radians(),
                ],
            }
        }
        "field-sampler" => {
            let [r, c] = s.grid.unwrap_or([12, 12]);
            let rows = count(p, "sensor.grid[0]", r, 2, 10_000)?;
            let cols = count(p, "sensor.grid[1]", c, 2, 10_000)?;
            if rows * cols > MAX_READINGS {
                return Err(invalid(
                    p,
                    "sensor.grid",
                    format!("[{rows}, {cols}]"),
                    format!("rows × cols must be at most {MAX_READINGS} sensels"),
                ));
            }
            let spacing = pos_max(
                p,
                "sensor.spacing",
                s.spacing.unwrap_or(0.1),
                MAX_LENGTH_M / (rows.max(cols) - 1) as f64,
                "m (the grid may span at most 1000 m)",
            )?;
            SensorSpec::FieldSampler {
                rows,
                cols,
                spacing: spacing as f32,
                noise_std: nonneg_max(
                    p,
                    "sensor.noise_std",
                    s.noise_std.unwrap_or(0.005),
                    MAX_UNIT_NOISE,
                    "(the field is in [0, 1])",
                )? as f32,
                bumps: count(
                    p,
                    "sensor.field_bumps",
                    s.field_bumps.unwrap_or(40),
                    1,
                    100_000,
                )?,
            }
        }
        _ => SensorSpec::RangeFinder(range_finder(p, s)?),
    };
    let period = 1.0 / rate_hz;
    let steps = (period / dt).round();
    if steps > MAX_STEPS_PER_FRAME {
        return Err(invalid(
            p,
            "robot.dt",
            dt,
            format!(
                "gives {} integration steps per sensor frame (1/sensor.rate_hz = {} s); at most {MAX_STEPS_PER_FRAME}",
                num(steps),
                num(period)
            ),
        ));
    }
    if steps < 1.0 || ((steps * dt) - period).abs() > 1e-9 * period.max(1.0) {
        return Err(invalid(
            p,
            "robot.dt",
            dt,
            format!(
                "the sensor period 1/rate_hz = {period} s must be a whole number of time steps"
            ),
        ));
    }
    Ok(Scenario {
        path: path.to_path_buf(),
        world,
        robot,
        radius: radius as f32,
        dt,
        start,
        sensor,
        rate_hz,
        steps_per_frame: steps as usize,
    })
}

/// Load and check an experiment file (and its scenario, or its parts).
pub fn load_experiment(path: &Path) -> Result<Experiment, ConfigError> {
    load_experiment_with(path, None)
}

/// Load and check an experiment; for a real-log experiment, `log`
/// overrides the file's `log.path`.
pub fn load_experiment_with(path: &Path, log: Option<&Path>) -> Result<Experiment, ConfigError> {
    load_experiment_in(path, log, &mut Vec::new())
}

/// Load an experiment; `chain` holds the canonical paths of the combined
/// experiments being loaded around it, so a file that includes itself
/// (directly or through others) is an error, not an endless recursion.
fn load_experiment_in(
    path: &Path,
    log: Option<&Path>,
    chain: &mut Vec<PathBuf>,
) -> Result<Experiment, ConfigError> {
    let f: ExperimentFile = read_toml(path)?;
    check_experiment(path, f, log, chain)
}

/// Check an experiment given as TOML text; `origin` names it in errors
/// and its directory is where the scenario and runs are looked up.
pub fn load_experiment_str(text: &str, origin: &Path) -> Result<Experiment, ConfigError> {
    check_experiment(origin, parse_toml(origin, text)?, None, &mut Vec::new())
}

fn check_experiment(
    path: &Path,
    f: ExperimentFile,
    log: Option<&Path>,
    chain: &mut Vec<PathBuf>,
) -> Result<Experiment, ConfigError> {
    check_name(path, &f.name)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    if let Some(runs) = &f.runs {
        let extra = [
            ("scenario", f.scenario.is_some()),
            ("seed", f.seed.is_some()),
            ("duration_s", f.duration_s.is_some()),
            ("policy", f.policy.is_some()),
            ("popcode", f.popcode.is_some()),
            ("learner", f.learner.is_some()),
            ("structure", f.structure.is_some()),
            ("expected", f.expected.is_some()),
        ];
        if let Some((k, _)) = extra.iter().find(|(_, g)| *g) {
            return Err(invalid(
                path,
                k,
                "(given)",
                "a combined experiment (with `runs`) takes only name, description and runs",
            ));
        }
        if runs.is_empty() {
            return Err(invalid(
                path,
                "runs",
                "[]",
                "list at least one experiment file",
            ));
        }
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        chain.push(canonical(path));
        let mut parts = Vec::new();
        for r in runs {
            let run = dir.join(r);
            let c = canonical(&run);
            if let Some(k) = chain.iter().position(|q| *q == c) {
                let names: Vec<String> = chain[k..]
                    .iter()
                    .chain(std::iter::once(&c))
                    .map(|q| q.display().to_string())
                    .collect();
                return Err(invalid(
                    path,
                    "runs",
                    format!("\"{r}\""),
                    format!(
                        "includes itself: {}; a combined experiment lists single experiments",
                        names.join(" → ")
                    ),
                ));
            }
            match load_experiment_in(&run, None, chain)? {
                Experiment::Single(s) => parts.push(*s),
                Experiment::Combined { .. } => {
                    return Err(invalid(
                        path,
                        "runs",
                        format!("\"{r}\""),
                        "a combined experiment cannot include another",
                    ));
                }
            }
        }
        chain.pop();
        return Ok(Experiment::Combined {
            name: f.name.clone(),
            description: f.description.clone().unwrap_or_default(),
            runs: parts,
        });
    }
    if f.log.is_some() {
        if f.scenario.is_some() {
            return Err(invalid(
                path,
                "scenario",
                "(given)",
                "an experiment has either a scenario or a [log], not both",
            ));
        }
        let (scenario, real) = super::real::prepare(path, &f, log)?;
        return check_single(path, &f, scenario, Some(real))
            .map(|s| Experiment::Single(Box::new(s)));
    }
    if log.is_some() {
        return Err(invalid(
            path,
            "log",
            "(missing)",
            "--log applies to experiments with a [log] section",
        ));
    }
    let scenario_rel = f.scenario.as_ref().ok_or_else(|| {
        invalid(
            path,
            "scenario",
            "(missing)",
            "give the scenario file, relative to this file",
        )
    })?;
    let scenario = load_scenario(&dir.join(scenario_rel))?;
    check_single(path, &f, scenario, None).map(|s| Experiment::Single(Box::new(s)))
}

fn check_single(
    p: &Path,
    f: &ExperimentFile,
    scenario: Scenario,
    real: Option<super::real::RealLog>,
) -> Result<Single, ConfigError> {
    let seed = f.seed.unwrap_or(1);
    if seed < 0 {
        return Err(invalid(p, "seed", seed, "must be an integer ≥ 0"));
    }
    if real.is_some() && f.duration_s.is_some() {
        return Err(invalid(
            p,
            "duration_s",
            "(given)",
            "a real log's duration is the log's; hold out a part with log.holdout_fraction",
        ));
    }
    let duration_s = match &real {
        Some(r) => (r.holdout_from as f64 / scenario.rate_hz).max(1.0),
        None => f.duration_s.unwrap_or(1200.0),
    };
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= MAX_DURATION_S) {
        return Err(invalid(
            p,
            "duration_s",
            num(duration_s),
            format!("must be a positive number of seconds, at most {MAX_DURATION_S:e}"),
        ));
    }
    let frames = match &real {
        Some(r) => r.holdout_from,
        None => frames_of(p, "duration_s", duration_s, scenario.rate_hz, MAX_FRAMES)?,
    };
    if frames < 2 {
        return Err(invalid(
            p,
            "duration_s",
            duration_s,
            "gives fewer than 2 frames at the sensor rate",
        ));
    }
    let policy = f.policy.clone().unwrap_or(PolicySection {
        min_hold_s: None,
        max_hold_s: None,
    });
    // A hold (or tuple interval) given longer than the run is never
    // completed; a default applies as it is (a real log has no policy:
    // only the general bound applies).
    let upto = |given: bool| match (given, &real) {
        (true, None) => (duration_s, "s (at most duration_s)"),
        _ => (MAX_DURATION_S, "s"),
    };
    let (hold_max, hold_unit) = upto(policy.min_hold_s.is_some());
    let min_hold = pos_max(
        p,
        "policy.min_hold_s",
        policy.min_hold_s.unwrap_or(2.0),
        hold_max,
        hold_unit,
    )?;
    let (hold_max, hold_unit) = upto(policy.max_hold_s.is_some());
    let max_hold = pos_max(
        p,
        "policy.max_hold_s",
        policy.max_hold_s.unwrap_or(6.0),
        hold_max,
        hold_unit,
    )?;
    if max_hold < min_hold {
        return Err(invalid(
            p,
            "policy.max_hold_s",
            max_hold,
            format!("must be ≥ policy.min_hold_s ({min_hold})"),
        ));
    }
    let to_frames = |s: f64| ((s * scenario.rate_hz).round() as usize).max(1);

    let mut calibration_frames = None;
    let encoding = match scenario.sensor.range_finder() {
        Some(rf) => {
            let pc = f.popcode.clone().unwrap_or(PopCodeSection {
                rows: None,
                cells: None,
                sigma_fraction: None,
                max_range: None,
                centres: None,
                calibration_s: None,
            });
            let rays = rf.rays;
            let rows = count(
                p,
                "popcode.rows",
                pc.rows.unwrap_or(90.min(rays as i64)),
                1,
                rays as i64,
            )?;
            if real.is_none() && rays % rows != 0 {
                return Err(invalid(
                    p,
                    "popcode.rows",
                    rows,
                    format!(
                        "must divide the number of rays ({rays}) so each row groups the same number of rays"
                    ),
                ));
            }
            let cells = count(p, "popcode.cells", pc.cells.unwrap_or(64), 1, 10_000)?;
            let sigma_fraction = pos_max(
                p,
                "popcode.sigma_fraction",
                pc.sigma_fraction.unwrap_or(0.01),
                MAX_SIGMA_FRACTION,
                "(of the range)",
            )?;
            calibration_frames = popcode_centres(
                p,
                "popcode.centres",
                pc.centres.as_deref().unwrap_or("uniform"),
                "popcode.calibration_s",
                pc.calibration_s,
                scenario.rate_hz,
            )?;
            let [lo, hi] = [rf.min_range, rf.max_range];
            Encoding::PopCode(PopCode {
                readings: rays,
                rows,
                cells,
                lo: 0.0f32.min(lo),
                hi,
                sigma: (sigma_fraction as f32) * (hi - 0.0f32.min(lo)),
                wraps: rf.is_full_circle(),
                centres: Centres::Uniform,
            })
        }
        None => {
            if f.popcode.is_some() {
                return Err(invalid(
                    p,
                    "popcode",
                    "(given)",
                    "the population code applies to range-finders only; a camera or field sampler is learned on its own readings",
                ));
            }
            Encoding::Raw(scenario.sensor.domain())
        }
    };
    let domain = encoding.domain();

    let l = f.learner.clone().unwrap_or(LearnerSection {
        tuple_interval_s: None,
        search_radius_cells: None,
        search_radius_fraction: None,
        skip_contacts: None,
        still_preference: None,
        commands: None,
        images: None,
    });
    let interval_s = pos_max(
        p,
        "learner.tuple_interval_s",
        l.tuple_interval_s.unwrap_or(if real.is_some() {
            1.0 / scenario.rate_hz
        } else {
            1.0
        }),
        upto(l.tuple_interval_s.is_some()).0,
        upto(l.tuple_interval_s.is_some()).1,
    )?;
    let interval_frames = (interval_s * scenario.rate_hz).round() as usize;
    if interval_frames < 1
        || (real.is_none()
            && ((interval_frames as f64 / scenario.rate_hz) - interval_s).abs() > 1e-6)
    {
        return Err(invalid(
            p,
            "learner.tuple_interval_s",
            interval_s,
            format!(
                "must be a whole number of sensor frames (1/{} s each)",
                scenario.rate_hz
            ),
        ));
    }
    let window = match (l.search_radius_cells, l.search_radius_fraction) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                p,
                "learner.search_radius_fraction",
                "(given)",
                "give either search_radius_cells or search_radius_fraction, not both",
            ));
        }
        (Some([r, c]), None) => SearchWindow {
            rows: count(p, "learner.search_radius_cells[0]", r, 0, 10_000)?,
            cols: count(p, "learner.search_radius_cells[1]", c, 0, 10_000)?,
        },
        (None, Some(m)) => {
            if !(m.is_finite() && m > 0.0 && m < 1.0) {
                return Err(invalid(
                    p,
                    "learner.search_radius_fraction",
                    m,
                    "must be in (0, 1)",
                ));
            }
            SearchWindow {
                rows: (m * domain.rows.len as f64).round() as usize,
                cols: (m * domain.cols.len as f64).round() as usize,
            }
        }
        (None, None) => SearchWindow { rows: 7, cols: 7 },
    };
    if let Err(e) = check_window(&domain, &window) {
        let key = if l.search_radius_fraction.is_some() {
            "learner.search_radius_fraction"
        } else {
            "learner.search_radius_cells"
        };
        return Err(invalid(
            p,
            key,
            format!("[{}, {}]", window.rows, window.cols),
            format!("{e} (domain {}×{})", domain.rows.len, domain.cols.len),
        ));
    }
    let alphabet = match (&real, &l.commands) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                p,
                "learner.commands",
                "(given)",
                "a real log's commands come from its odometry ([odometry] deadband, min_pairs)",
            ));
        }
        (Some(r), None) => r.alphabet.clone(),
        (None, c) => match c {
            None => canonical_commands(),
            Some(c) => {
                for (k, u) in c.iter().enumerate() {
                    if !u.iter().all(|v| v.is_finite() && (-1.0..=1.0).contains(v)) {
                        return Err(invalid(
                            p,
                            &format!("learner.commands[{k}]"),
                            fmt_cmd(u),
                            "commands are normalised to [-1, 1]²",
                        ));
                    }
                    if c[..k].contains(u) {
                        return Err(invalid(
                            p,
                            &format!("learner.commands[{k}]"),
                            fmt_cmd(u),
                            "appears twice",
                        ));
                    }
                }
                if c.len() < 2 {
                    return Err(invalid(
                        p,
                        "learner.commands",
                        c.len(),
                        "needs at least 2 commands",
                    ));
                }
                c.clone()
            }
        },
    };
    let contrast = f.structure.as_ref().and_then(|s| s.contrast).unwrap_or(4.0);
    if !(contrast.is_finite() && contrast > 1.0 && contrast <= 1e6) {
        return Err(invalid(
            p,
            "structure.contrast",
            num(contrast),
            "must be a number > 1, at most 1e6",
        ));
    }
    let method = match f.structure.as_ref().and_then(|s| s.method.as_deref()) {
        None => Method::Paper,
        Some(m) => Method::from_name(m).ok_or_else(|| {
            let names: Vec<_> = Method::ALL
                .iter()
                .map(|m| format!("\"{}\"", m.name()))
                .collect();
            invalid(
                p,
                "structure.method",
                format!("\"{m}\""),
                format!("valid methods are {}", names.join(", ")),
            )
        })?,
    };
    let pr = f.prediction.clone().unwrap_or(PredictionSection {
        enabled: None,
        holdout_s: None,
        horizons: None,
        known_per_step: None,
        subcell: None,
    });
    let prediction = if pr.enabled.unwrap_or(true) {
        let holdout_s = pos_max(
            p,
            "prediction.holdout_s",
            pr.holdout_s.unwrap_or(240.0),
            MAX_DURATION_S,
            "s",
        )?;
        let mut horizons = Vec::new();
        for (k, &h) in pr
            .horizons
            .clone()
            .unwrap_or(vec![1, 2, 4, 8])
            .iter()
            .enumerate()
        {
            horizons.push(count(p, &format!("prediction.horizons[{k}]"), h, 1, 1000)?);
        }
        if horizons.is_empty() || horizons.windows(2).any(|w| w[0] >= w[1]) {
            return Err(invalid(
                p,
                "prediction.horizons",
                format!("{horizons:?}"),
                "give increasing horizons ≥ 1, e.g. [1, 2, 4, 8]",
            ));
        }
        let kb = pos_max(
            p,
            "prediction.known_per_step",
            pr.known_per_step.unwrap_or(0.05),
            1000.0,
            "(signal units)",
        )?;
        let hold_s = (horizons[horizons.len() - 1] + 1) as f64 * interval_s;
        if real.is_none() && holdout_s < hold_s * alphabet.len() as f64 {
            return Err(invalid(
                p,
                "prediction.holdout_s",
                holdout_s,
                format!(
                    "too short: holding each of the {} commands for {hold_s} s (the longest horizon plus one interval) needs at least {} s",
                    alphabet.len(),
                    hold_s * alphabet.len() as f64
                ),
            ));
        }
        // the popcode's activations lie in [0, 1]
        // Training and held-out frames together stay within MAX_FRAMES.
        let holdout_frames = match real {
            Some(_) => 0,
            None => frames_of(
                p,
                "prediction.holdout_s",
                holdout_s,
                scenario.rate_hz,
                MAX_FRAMES - frames as f64,
            )?,
        };
        Some(Prediction {
            holdout_frames,
            horizons,
            known_per_step: kb as f32,
            subcell: pr.subcell.unwrap_or(true),
        })
    } else {
        None
    };
    let images_u8 = match l.images.as_deref().unwrap_or("f32") {
        "f32" => false,
        "u8" => true,
        other => {
            return Err(invalid(
                p,
                "learner.images",
                format!("\"{other}\""),
                "must be \"f32\" (the images as they are) or \"u8\" (quantised to 8 bits, learned by the exact 8-bit learner)",
            ));
        }
    };
    if real.is_none() {
        let total = frames + prediction.as_ref().map_or(0, |p| p.holdout_frames);
        let steps = total as f64 * scenario.steps_per_frame as f64;
        if steps > MAX_STEPS {
            return Err(invalid(
                p,
                "duration_s",
                duration_s,
                format!(
                    "{total} frames of {} integration steps each (robot.dt = {} s in {}) make {steps:e} steps; at most {MAX_STEPS:e}",
                    scenario.steps_per_frame,
                    scenario.dt,
                    scenario.path.display()
                ),
            ));
        }
    }
    // The images buffered: the tuple window, and prediction's horizon and
    // powers of the maps (one per command and horizon, two words a cell).
    let buffered_images = interval_frames as u64
        + 1
        + prediction.as_ref().map_or(0, |pr| {
            (pr.horizons[pr.horizons.len() - 1] * interval_frames) as u64
                + 1
                + 2 * (alphabet.len() * pr.horizons.len()) as u64
        });
    let limit = crate::bench::memory_limit_bytes()
        .map_err(|m| invalid(p, "learner", "(the learner)", m))?;
    check_learner_memory(
        p,
        if l.search_radius_fraction.is_some() {
            "learner.search_radius_fraction"
        } else {
            "learner.search_radius_cells"
        },
        &domain,
        &window,
        alphabet.len(),
        images_u8,
        buffered_images,
        limit,
    )?;
    let e = f.expected.clone().unwrap_or_default();
    // In a real log, an expected command that was not seen often enough
    // drops out of the grading (the report lists the commands learned).
    let mut e = e;
    if real.is_some() {
        let seen = |u: &[f64; 2]| alphabet.contains(u);
        e.null_commands.retain(seen);
        e.redundant_groups.iter_mut().for_each(|g| g.retain(seen));
        e.redundant_groups.retain(|g| g.len() >= 2);
        e.reversible_pairs.retain(|[a, b]| seen(a) && seen(b));
    }
    let index = |key: String, u: &[f64; 2]| {
        alphabet
            .iter()
            .position(|a| a == u)
            .ok_or_else(|| invalid(p, &key, fmt_cmd(u), "is not in the command alphabet"))
    };
    let mut expected = Structure::default();
    for (k, u) in e.null_commands.iter().enumerate() {
        expected
            .null_commands
            .push(index(format!("expected.null_commands[{k}]"), u)?);
    }
    for (k, g) in e.redundant_groups.iter().enumerate() {
        let mut v = Vec::new();
        for (m, u) in g.iter().enumerate() {
            v.push(index(format!("expected.redundant_groups[{k}][{m}]"), u)?);
        }
        if v.len() < 2 {
            return Err(invalid(
                p,
                &format!("expected.redundant_groups[{k}]"),
                v.len(),
                "a group has at least 2 commands",
            ));
        }
        expected.redundant_groups.push(v);
    }
    for (k, [a, b]) in e.reversible_pairs.iter().enumerate() {
        let x = index(format!("expected.reversible_pairs[{k}][0]"), a)?;
        let y = index(format!("expected.reversible_pairs[{k}][1]"), b)?;
        expected.reversible_pairs.push((x, y));
    }
    Ok(Single {
        name: f.name.clone(),
        description: f.description.clone().unwrap_or_default(),
        path: p.to_path_buf(),
        seed: seed as u64,
        duration_s,
        frames,
        hold_frames: (to_frames(min_hold), to_frames(max_hold)),
        encoding,
        calibration_frames,
        window,
        interval_frames,
        skip_contacts: l.skip_contacts.unwrap_or(true),
        still_preference: {
            let v = l.still_preference.unwrap_or(0.0);
            if !(0.0..1.0).contains(&v) {
                return Err(invalid(
                    p,
                    "learner.still_preference",
                    v,
                    "must be in [0, 1)",
                ));
            }
            v as f32
        },
        images_u8,
        alphabet,
        contrast,
        method,
        prediction: match (prediction, &real) {
            (Some(mut pr), Some(r)) => {
                pr.holdout_frames = r.stats.scans - r.holdout_from;
                Some(pr)
            }
            (pr, _) => pr,
        },
        real,
        expected: expected.canonical(),
        scenario,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORIGIN: &str = "scenarios/test.toml";

    /// The shipped unicycle scenario with `key = value` set in `[section]`
    /// (replacing the key's line if it has one).
    fn scenario_with(section: &str, line: &str) -> String {
        let base = std::fs::read_to_string("scenarios/unicycle-360.toml").unwrap();
        let key = line.split('=').next().unwrap().trim();
        let mut current = String::new();
        let mut replaced = false;
        let mut out = Vec::new();
        for l in base.lines() {
            if l.starts_with('[') {
                current = l.trim_matches(['[', ']']).to_string();
            }
            let k = l.split('=').next().unwrap_or("").trim();
            if current == section && !key.is_empty() && k == key {
                out.push(line.to_string());
                replaced = true;
            } else {
                out.push(l.to_string());
            }
        }
        let mut text = out.join("\n") + "\n";
        if !replaced {
            text = text.replace(&format!("[{section}]\n"), &format!("[{section}]\n{line}\n"));
        }
        text
    }

    fn scenario_err(section: &str, line: &str) -> String {
        load_scenario_str(&scenario_with(section, line), Path::new(ORIGIN))
            .unwrap_err()
            .to_string()
    }

    /// An experiment in `experiments/` on the unicycle scenario.
    fn experiment_err(body: &str) -> String {
        let text = format!("name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n{body}\n");
        match load_experiment_str(&text, Path::new("experiments/test.toml")) {
            Ok(_) => panic!("accepted: {body}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn shipped_scenario_is_accepted() {
        let text = std::fs::read_to_string("scenarios/unicycle-360.toml").unwrap();
        assert!(load_scenario_str(&text, Path::new(ORIGIN)).is_ok());
    }

    #[test]
    fn non_finite_and_off_world_start_are_refused() {
        let e = scenario_err("robot", "start = [nan, 1, 0]");
        assert!(
            e.starts_with("scenarios/test.toml: robot.start = [NaN, 1, 0]:"),
            "{e}"
        );
        let e = scenario_err("robot", "start = [50, 50, 0]");
        assert!(
            e.contains("robot.start = [50, 50, 0]") && e.contains("x in [0.2, 9.8]"),
            "{e}"
        );
        let e = scenario_err("sensor", "mount = [0, inf, 0]");
        assert!(e.contains("sensor.mount = [0, inf, 0]"), "{e}");
    }

    #[test]
    fn huge_values_are_refused_with_their_bound() {
        let e = scenario_err("sensor", "noise_std = 1e308");
        assert!(
            e.contains("sensor.noise_std = 1e308") && e.contains("[0, 8] m"),
            "{e}"
        );
        let e = scenario_err("robot", "max_linear = 1e308");
        assert!(
            e.contains("robot.max_linear = 1e308") && e.contains("(0, 100] m/s"),
            "{e}"
        );
        let e = scenario_err("robot", "dt = 1e-9");
        assert!(
            e.contains("robot.dt = 1e-9") && e.contains("[0.0001, 1] s"),
            "{e}"
        );
        let e = scenario_err("world", "obstacle_size = [100, 200]");
        assert!(e.contains("world.obstacle_size = [100, 200]"), "{e}");
        let e = scenario_err("world", "min_free_space = 5");
        assert!(
            e.contains("world.min_free_space = 5") && e.contains("[0, 4] m"),
            "{e}"
        );
    }

    #[test]
    fn robot_must_fit_in_the_arena() {
        let e = scenario_err("robot", "radius = 100");
        assert!(
            e.starts_with("scenarios/test.toml: robot.radius = 100:"),
            "{e}"
        );
        assert!(e.contains("must fit in the 10 m × 8 m arena"), "{e}");
    }

    #[test]
    fn huge_durations_are_refused() {
        let e = experiment_err("duration_s = 1e9");
        assert!(
            e.contains("duration_s = 1000000000") && e.contains("at most 1e6"),
            "{e}"
        );
        let e = experiment_err("duration_s = 1e308");
        assert!(e.contains("duration_s = 1e308"), "{e}");
        let e = experiment_err("duration_s = 60.0\n[prediction]\nholdout_s = 1e308");
        assert!(e.contains("prediction.holdout_s = 1e308"), "{e}");
        let e = experiment_err("duration_s = 60.0\n[policy]\nmax_hold_s = 1e308");
        assert!(
            e.contains("policy.max_hold_s = 1e308") && e.contains("at most duration_s"),
            "{e}"
        );
        let e = experiment_err("duration_s = 60.0\n[popcode]\nsigma_fraction = 1e308");
        assert!(
            e.contains("popcode.sigma_fraction = 1e308") && e.contains("(0, 10]"),
            "{e}"
        );
    }

    #[test]
    fn frames_are_counted_without_overflow() {
        // 1e6 s at 1000 Hz is 1e9 frames: above the frame bound.
        let e = frames_of(Path::new("x.toml"), "duration_s", 1e6, 1000.0, MAX_FRAMES)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("duration_s = 1000000") && e.contains("1e9 frames"),
            "{e}"
        );
        assert_eq!(
            frames_of(Path::new("x.toml"), "duration_s", 1200.0, 10.0, MAX_FRAMES).unwrap(),
            12000
        );
    }

    #[test]
    fn oversized_learner_is_refused() {
        let d = crate::domain::Domain::new_2d(90, true, 64, false);
        let w = SearchWindow { rows: 7, cols: 7 };
        let p = Path::new("e.toml");
        let key = "learner.search_radius_cells";
        assert!(check_learner_memory(p, key, &d, &w, 9, false, 11, 1 << 30).is_ok());
        let e = check_learner_memory(p, key, &d, &w, 9, false, 11, 1 << 20)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("e.toml: learner.search_radius_cells = [7, 7]:"),
            "{e}"
        );
        assert!(
            e.contains("would need") && e.contains("the limit is 0.0 GB"),
            "{e}"
        );
    }

    #[test]
    fn combined_experiment_that_includes_itself_is_refused() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(
            d.path().join("a.toml"),
            "name = \"a\"\nruns = [\"b.toml\"]\n",
        )
        .unwrap();
        std::fs::write(
            d.path().join("b.toml"),
            "name = \"b\"\nruns = [\"a.toml\"]\n",
        )
        .unwrap();
        let e = load_experiment(&d.path().join("a.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("runs = \"a.toml\": includes itself:"), "{e}");
        assert!(e.contains("a.toml → ") && e.contains("b.toml → "), "{e}");
        std::fs::write(
            d.path().join("s.toml"),
            "name = \"s\"\nruns = [\"s.toml\"]\n",
        )
        .unwrap();
        let e = load_experiment(&d.path().join("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("runs = \"s.toml\": includes itself"), "{e}");
    }

    #[test]
    fn file_errors_are_one_line_without_a_repeated_cause() {
        let e = load_scenario(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "/dev/zero: not a regular file (it is a device); give a file"
        );
        let e = load_scenario(Path::new("/nonexistent/x.toml")).unwrap_err();
        assert!(std::error::Error::source(&e).is_none());
        let shown = format!("{:#}", anyhow::Error::from(e));
        assert_eq!(shown.matches("No such file").count(), 1, "{shown}");
    }

    #[test]
    fn too_few_obstacles_placed_is_an_error_naming_the_scenario() {
        let text = scenario_with("world", "")
            .replace("obstacle_size = [0.3, 1.2]", "obstacle_size = [3.0, 4.0]");
        let scenario = load_scenario_str(&text, Path::new(ORIGIN)).unwrap();
        let exp = experiment_with(scenario);
        let e = crate::experiment::pipeline::simulator(&exp)
            .err()
            .expect("too few obstacles")
            .to_string();
        assert!(
            e.starts_with("scenarios/test.toml: world.obstacles = 28: placed "),
            "{e}"
        );
        assert!(
            e.contains("of 28 obstacles") && e.contains("world.obstacle_size"),
            "{e}"
        );
    }

    fn experiment_with(scenario: Scenario) -> Single {
        let text = "name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\nduration_s = 30.0\n[prediction]\nenabled = false\n";
        match load_experiment_str(text, Path::new("experiments/test.toml")).unwrap() {
            Experiment::Single(mut s) => {
                s.scenario = scenario;
                *s
            }
            _ => unreachable!(),
        }
    }
}
