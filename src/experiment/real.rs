//! Experiments on real robot logs: a first pass over the log measures it
//! (beams, rate, velocity statistics for the deadbands, the time split, the
//! commands seen); the run then streams it a second time as frames.
//!
//! A pair of consecutive scans becomes a training tuple with the command
//! discretised from the odometry between them. A pair is dropped (and
//! counted) when the scans are further apart in time than
//! `max_gap_factor` median periods, when a neighbouring pair within
//! `settle_pairs` has another command, or when its command is not in the
//! alphabet (seen fewer than `min_pairs` times in the training part). The
//! first pass keeps each pair's outcome (one byte per scan); the second
//! pass streams the scans and reads it.

use super::check::{ConfigError, RobotKind, Scenario, SensorSpec, invalid};
use super::config::{ExperimentFile, LogSection, OdometrySection};
use crate::dynamics::{DifferentialDrive, Pose, Unicycle};
use crate::odometry::{CommandModel, auto_deadband, discretize, velocity};
use crate::reallog::{Format, Laser, MAX_BEAMS, ReadError, Reader, Scan};
use crate::sensor::RangeFinder;
use crate::sim::Frame;
use crate::world::WorldParams;
use std::path::{Path, PathBuf};

/// A measured real log, ready to run.
#[derive(Clone, Debug)]
pub struct RealLog {
    /// The log file.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Readings at or beyond this are invalid.
    pub no_return_at: f32,
    /// Deadbands used.
    pub deadband: [f64; 2],
    /// Whether they came from the data.
    pub deadband_from_data: bool,
    /// Pairs further apart than this (seconds) are dropped.
    pub max_gap_s: f64,
    /// Commands with at least `min_pairs` training pairs, canonical order.
    pub alphabet: Vec<[f64; 2]>,
    /// First held-out scan.
    pub holdout_from: u64,
    /// What the first pass measured.
    pub stats: LogStats,
    /// Per pair (scan k → k + 1): its command's index in `alphabet`, or
    /// `None` when the pair is dropped (gap, rare or unsettled command).
    /// One byte per scan: the only per-scan state kept between the passes.
    pub pair_commands: Vec<Option<u8>>,
}

/// What the first pass measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LogStats {
    /// Scans.
    pub scans: u64,
    /// Beams per scan.
    pub beams: usize,
    /// Seconds from the first to the last scan.
    pub duration_s: f64,
    /// Median time between scans.
    pub median_period_s: f64,
    /// Fraction of invalid readings.
    pub invalid_fraction: f64,
    /// Pairs dropped for a time gap.
    pub dropped_gap: u64,
    /// Pairs dropped because their command is too rare (not in the alphabet).
    pub dropped_rare_command: u64,
    /// Pairs dropped next to a command change (`settle_pairs`).
    pub dropped_unsettled: u64,
    /// Pairs on each side that must share a pair's command.
    pub settle_pairs: u64,
    /// Per canonical command: (command, training pairs, held-out pairs).
    pub pairs_per_command: Vec<([f64; 2], u64, u64)>,
    /// The minimum training pairs for a command to be learned.
    pub min_pairs: u64,
}

fn read_err(e: ReadError) -> ConfigError {
    match e {
        // the cause once, in the message (ConfigError::Read would also
        // show it as its source)
        ReadError::Io { file, cause } => ConfigError::Parse {
            file,
            message: format!("cannot read: {cause}"),
        },
        ReadError::Line {
            file,
            line,
            message,
        } => ConfigError::Parse {
            file,
            message: format!("line {line}: {message}"),
        },
    }
}

/// The valid ranges of the numeric keys of a real-log experiment.
pub mod bounds {
    /// `log.fov_deg`: (0, 360] degrees.
    pub const FOV_DEG: (f64, f64) = (0.0, 360.0);
    /// `log.no_return_at`: (0, 1e6] metres (or left out: no limit).
    pub const MAX_NO_RETURN_AT: f64 = 1e6;
    /// `log.max_gap_factor`: [1, 1000] median periods.
    pub const GAP_FACTOR: (f64, f64) = (1.0, 1000.0);
    /// `odometry.min_pairs`: [1, 1e9] pairs.
    pub const MIN_PAIRS: (i64, i64) = (1, 1_000_000_000);
    /// `odometry.ticks_per_turn`: (0, 1e9] ticks.
    pub const MAX_TICKS_PER_TURN: f64 = 1e9;
    /// `odometry.wheel_radius`: (0, 10] metres.
    pub const MAX_WHEEL_RADIUS: f64 = 10.0;
    /// `odometry.axle`: (0, 100] metres.
    pub const MAX_AXLE: f64 = 100.0;
    /// `odometry.deadband`: [0, 1000] (m/s, rad/s).
    pub const MAX_DEADBAND: f64 = 1000.0;
    /// `popcode.max_range`: (0, 1e4] metres.
    pub const MAX_RANGE: f64 = 1e4;
}

/// A positive finite number at most `max`, else an error naming the key.
fn positive_at_most(p: &Path, key: &str, v: f64, max: f64, unit: &str) -> Result<f64, ConfigError> {
    if v.is_finite() && v > 0.0 && v <= max {
        Ok(v)
    } else {
        Err(invalid(
            p,
            key,
            v,
            format!("must be a positive number of {unit}, at most {max}"),
        ))
    }
}

/// Measure a real log and build the scenario that describes it.
///
/// Valid values: `log.fov_deg` in (0, 360]; `log.beams` in [1, 100000];
/// `log.no_return_at` in (0, 1e6] m; `log.holdout_fraction` in (0, 1);
/// `log.max_gap_factor` in [1, 1000]; `odometry.min_pairs` in [1, 1e9];
/// `odometry.settle_pairs` in [0, 100]; `odometry.ticks_per_turn` in
/// (0, 1e9]; `odometry.wheel_radius` in (0, 10] m; `odometry.axle` in
/// (0, 100] m; `odometry.deadband` in [0, 1000]; `popcode.max_range` in
/// (0, 1e4] m; `learner.tuple_interval_s` at most the training part of the
/// log. Time stamps must not decrease and must increase at least once.
pub fn prepare(
    p: &Path,
    f: &ExperimentFile,
    log_override: Option<&Path>,
) -> Result<(Scenario, RealLog), ConfigError> {
    let l: &LogSection = f.log.as_ref().expect("called for [log] experiments");
    let o: OdometrySection = f.odometry.clone().ok_or_else(|| {
        invalid(
            p,
            "odometry",
            "(missing)",
            "a [log] experiment needs [odometry] model = \"unicycle\" or \"differential-drive\"",
        )
    })?;
    let format = match l.format.as_str() {
        "carmen" => Format::Carmen,
        "breezyslam" => Format::BreezySlam,
        other => {
            return Err(invalid(
                p,
                "log.format",
                format!("\"{other}\""),
                "valid formats are \"carmen\", \"breezyslam\"",
            ));
        }
    };
    if o.model == "unicycle" {
        super::check::only_keys_of(
            p,
            "odometry",
            "unicycle odometry",
            &[
                ("ticks_per_turn", o.ticks_per_turn.is_some()),
                ("wheel_radius", o.wheel_radius.is_some()),
                ("commands", o.commands.is_some()),
                ("axle", o.axle.is_some()),
            ],
            &["model", "deadband", "min_pairs", "settle_pairs"],
        )?;
    }
    let model = match o.model.as_str() {
        "unicycle" => CommandModel::Unicycle,
        "differential-drive" => CommandModel::DifferentialDrive {
            ticks_per_turn: positive_at_most(
                p,
                "odometry.ticks_per_turn",
                o.ticks_per_turn.ok_or_else(|| {
                    invalid(
                        p,
                        "odometry.ticks_per_turn",
                        "(missing)",
                        "a differential drive needs ticks_per_turn",
                    )
                })?,
                bounds::MAX_TICKS_PER_TURN,
                "ticks per wheel turn",
            )?,
            wheel_radius: positive_at_most(
                p,
                "odometry.wheel_radius",
                o.wheel_radius.ok_or_else(|| {
                    invalid(
                        p,
                        "odometry.wheel_radius",
                        "(missing)",
                        "a differential drive needs wheel_radius (m)",
                    )
                })?,
                bounds::MAX_WHEEL_RADIUS,
                "metres",
            )?,
            twist_axle: match o.commands.as_deref().unwrap_or("wheels") {
                "wheels" => {
                    if o.axle.is_some() {
                        return Err(invalid(
                            p,
                            "odometry.axle",
                            "(given)",
                            "applies to commands = \"twist\" only",
                        ));
                    }
                    None
                }
                "twist" => {
                    let a = o.axle.ok_or_else(|| {
                        invalid(
                            p,
                            "odometry.axle",
                            "(missing)",
                            "commands = \"twist\" needs the axle width (m) to turn wheel speeds into (v, ω)",
                        )
                    })?;
                    Some(positive_at_most(
                        p,
                        "odometry.axle",
                        a,
                        bounds::MAX_AXLE,
                        "metres (the axle width)",
                    )?)
                }
                other => {
                    return Err(invalid(
                        p,
                        "odometry.commands",
                        format!("\"{other}\""),
                        "must be \"wheels\" (signs of the wheel speeds) or \"twist\" (signs of v and ω)",
                    ));
                }
            },
        },
        other => {
            return Err(invalid(
                p,
                "odometry.model",
                format!("\"{other}\""),
                "valid models are \"unicycle\", \"differential-drive\"",
            ));
        }
    };
    if !(l.fov_deg > 0.0 && l.fov_deg <= 360.0) {
        return Err(invalid(p, "log.fov_deg", l.fov_deg, "must be in (0, 360]"));
    }
    let no_return_at = l.no_return_at.unwrap_or(f64::INFINITY);
    if !(no_return_at > 0.0
        && (no_return_at <= bounds::MAX_NO_RETURN_AT || l.no_return_at.is_none()))
    {
        return Err(invalid(
            p,
            "log.no_return_at",
            no_return_at,
            format!(
                "must be a positive range in metres, at most {}; leave it out for no limit",
                bounds::MAX_NO_RETURN_AT
            ),
        ));
    }
    let hf = l.holdout_fraction.unwrap_or(0.25);
    if !(hf > 0.0 && hf < 1.0) {
        return Err(invalid(p, "log.holdout_fraction", hf, "must be in (0, 1)"));
    }
    let gap_factor = l.max_gap_factor.unwrap_or(3.0);
    if !(gap_factor >= bounds::GAP_FACTOR.0 && gap_factor <= bounds::GAP_FACTOR.1) {
        return Err(invalid(
            p,
            "log.max_gap_factor",
            gap_factor,
            format!(
                "must be in [{}, {}] (median scan periods)",
                bounds::GAP_FACTOR.0,
                bounds::GAP_FACTOR.1
            ),
        ));
    }
    let min_pairs = o.min_pairs.unwrap_or(20);
    if !(bounds::MIN_PAIRS.0..=bounds::MIN_PAIRS.1).contains(&min_pairs) {
        return Err(invalid(
            p,
            "odometry.min_pairs",
            min_pairs,
            format!(
                "must be an integer in [{}, {}]",
                bounds::MIN_PAIRS.0,
                bounds::MIN_PAIRS.1
            ),
        ));
    }
    let settle = o.settle_pairs.unwrap_or(1);
    if !(0..=100).contains(&settle) {
        return Err(invalid(
            p,
            "odometry.settle_pairs",
            settle,
            "must be an integer in [0, 100]",
        ));
    }
    if let Some(d) = o.deadband
        && !d.iter().all(|x| (0.0..=bounds::MAX_DEADBAND).contains(x))
    {
        return Err(invalid(
            p,
            "odometry.deadband",
            format!("[{}, {}]", d[0], d[1]),
            format!(
                "deadbands are numbers in [0, {}] (m/s, rad/s or wheel m/s)",
                bounds::MAX_DEADBAND
            ),
        ));
    }
    let max_range = f.popcode.as_ref().and_then(|x| x.max_range).unwrap_or(10.0);
    positive_at_most(
        p,
        "popcode.max_range",
        max_range,
        bounds::MAX_RANGE,
        "metres",
    )?;
    let laser = match l.laser.as_deref() {
        None => None,
        Some(_) if format != Format::Carmen => {
            return Err(invalid(
                p,
                "log.laser",
                "(given)",
                "applies to CARMEN logs (format = \"carmen\") only",
            ));
        }
        Some("FLASER") => Some(Laser::Flaser),
        Some("ROBOTLASER1") => Some(Laser::RobotLaser1),
        Some(other) => {
            return Err(invalid(
                p,
                "log.laser",
                format!("\"{other}\""),
                "must be \"FLASER\" or \"ROBOTLASER1\" (the laser message that carries the scans)",
            ));
        }
    };
    let path = match log_override {
        Some(x) => x.to_path_buf(),
        None => p.parent().unwrap_or(Path::new(".")).join(&l.path),
    };

    // Pass 1: times, velocities, beams.
    let mut times = Vec::new();
    let mut vels: Vec<Option<[f64; 2]>> = Vec::new();
    let mut beams = 0;
    let (mut invalid_n, mut total_n) = (0u64, 0u64);
    let mut prev: Option<Scan> = None;
    let (mut first_line, mut last_line) = (0u64, 0u64);
    let want = match l.beams {
        Some(b) if (1..=MAX_BEAMS as i64).contains(&b) => Some(b as usize),
        Some(b) => {
            return Err(invalid(
                p,
                "log.beams",
                b,
                format!("must be an integer in [1, {MAX_BEAMS}]"),
            ));
        }
        None => None,
    };
    for s in Reader::open(&path, format, want, no_return_at as f32)
        .map_err(read_err)?
        .laser(laser)
    {
        let s = s.map_err(read_err)?;
        beams = s.ranges.len();
        invalid_n += s.ranges.iter().filter(|r| r.is_nan()).count() as u64;
        total_n += s.ranges.len() as u64;
        if let Some(a) = &prev {
            let v = velocity(model, a, &s);
            if v.is_none() && s.t > a.t {
                return Err(invalid(
                    &path,
                    "odometry.model",
                    format!("\"{}\"", o.model),
                    format!(
                        "line {}: the log's odometry does not fit this model (poses for \"unicycle\", wheel ticks for \"differential-drive\")",
                        s.line
                    ),
                ));
            }
            vels.push(v);
        }
        times.push(s.t);
        if first_line == 0 {
            first_line = s.line;
        }
        last_line = s.line;
        prev = Some(s);
    }
    if times.len() < 10 {
        return Err(invalid(
            &path,
            "log.path",
            path.display(),
            format!("only {} scans; a log needs at least 10", times.len()),
        ));
    }
    let mut dts: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    if dts.is_empty() {
        // the reader refuses decreasing times, so all are equal
        return Err(invalid(
            &path,
            "log.path",
            path.display(),
            format!(
                "no increasing timestamps: all {} scans (lines {} to {}) have time {}; consecutive scans need increasing times",
                times.len(),
                first_line,
                last_line,
                times[0]
            ),
        ));
    }
    dts.sort_by(f64::total_cmp);
    let median = dts[dts.len() / 2];
    let max_gap_s = gap_factor * median;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let split = t0 + (1.0 - hf) * (t1 - t0);
    let holdout_from = times
        .iter()
        .position(|&t| t >= split)
        .unwrap_or(times.len()) as u64;
    let ok_pair = |k: usize| {
        let dt = times[k + 1] - times[k];
        dt > 0.0 && dt <= max_gap_s && vels[k].is_some()
    };
    let train: Vec<[f64; 2]> = (0..vels.len())
        .filter(|&k| (k as u64) < holdout_from && ok_pair(k))
        .filter_map(|k| vels[k])
        .collect();
    let (deadband, from_data) = match o.deadband {
        Some(d) => (d, false),
        None => (auto_deadband(&train), true),
    };
    let settle = settle as usize;
    let canon = super::check::canonical_commands();
    let cmdv: Vec<Option<usize>> = (0..vels.len())
        .map(|k| {
            ok_pair(k).then(|| {
                let u = discretize(vels[k].expect("ok pair"), deadband);
                canon.iter().position(|c| *c == u).expect("canonical")
            })
        })
        .collect();
    let settled = |k: usize| {
        k >= settle
            && k + settle < cmdv.len()
            && (k - settle..=k + settle).all(|m| cmdv[m] == cmdv[k])
    };
    let mut per = vec![(0u64, 0u64); canon.len()];
    let mut gaps = 0;
    let mut unsettled = 0;
    for k in 0..vels.len() {
        let Some(j) = cmdv[k] else {
            gaps += 1;
            continue;
        };
        if !settled(k) {
            unsettled += 1;
            continue;
        }
        if (k as u64) < holdout_from {
            per[j].0 += 1;
        } else {
            per[j].1 += 1;
        }
    }
    let alphabet: Vec<[f64; 2]> = canon
        .iter()
        .zip(&per)
        .filter(|(_, c)| c.0 >= min_pairs as u64)
        .map(|(u, _)| *u)
        .collect();
    if alphabet.len() < 2 {
        return Err(invalid(
            p,
            "odometry.min_pairs",
            min_pairs,
            format!("fewer than 2 commands have that many training pairs ({per:?})"),
        ));
    }
    let rare: u64 = canon
        .iter()
        .zip(&per)
        .filter(|(u, _)| !alphabet.contains(u))
        .map(|(_, c)| c.0 + c.1)
        .sum();
    let stats = LogStats {
        scans: times.len() as u64,
        beams,
        duration_s: t1 - t0,
        median_period_s: median,
        invalid_fraction: invalid_n as f64 / total_n.max(1) as f64,
        dropped_gap: gaps,
        dropped_rare_command: rare,
        dropped_unsettled: unsettled,
        settle_pairs: settle as u64,
        pairs_per_command: canon
            .iter()
            .zip(&per)
            .map(|(u, c)| (*u, c.0, c.1))
            .collect(),
        min_pairs: min_pairs as u64,
    };
    if let Some(ti) = f.learner.as_ref().and_then(|x| x.tuple_interval_s) {
        let train_s = times[(holdout_from as usize).min(times.len() - 1)] - t0;
        if !(ti.is_finite() && ti > 0.0 && ti <= train_s) {
            return Err(invalid(
                p,
                "learner.tuple_interval_s",
                ti,
                format!(
                    "must be a positive number of seconds, at most the training part of the log ({train_s} s)"
                ),
            ));
        }
    }
    let fov = if l.fov_deg == 360.0 {
        std::f32::consts::TAU
    } else {
        (l.fov_deg as f32).to_radians()
    };
    let robot = match model {
        CommandModel::Unicycle => RobotKind::Unicycle(Unicycle {
            max_linear: 1.0,
            max_angular: 1.0,
        }),
        CommandModel::DifferentialDrive {
            twist_axle: Some(_),
            ..
        } => RobotKind::Unicycle(Unicycle {
            max_linear: 1.0,
            max_angular: 1.0,
        }),
        CommandModel::DifferentialDrive { .. } => RobotKind::DifferentialDrive(DifferentialDrive {
            max_wheel: 1.0,
            axle: 1.0,
        }),
    };
    let scenario = Scenario {
        path: path.clone(),
        world: WorldParams::default(),
        robot,
        radius: 0.2,
        dt: median,
        start: Some(Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        }),
        sensor: SensorSpec::RangeFinder(RangeFinder {
            fov,
            rays: beams,
            min_range: 0.0,
            max_range: max_range as f32,
            noise_std: 0.0,
            mount: [0.0; 3],
            occlusions: vec![],
            beam_warp: 0.0,
        }),
        rate_hz: 1.0 / median,
        steps_per_frame: 1,
    };
    let pair_commands: Vec<Option<u8>> = (0..cmdv.len())
        .map(|k| {
            let j = cmdv[k].filter(|_| settled(k))?;
            alphabet
                .iter()
                .position(|c| *c == canon[j])
                .map(|x| x as u8)
        })
        .collect();
    let real = RealLog {
        pair_commands,
        path,
        format,
        no_return_at: no_return_at as f32,
        deadband,
        deadband_from_data: from_data,
        max_gap_s,
        alphabet,
        holdout_from,
        stats,
    };
    Ok((scenario, real))
}

/// Stream the log as frames: frame k carries scan k and the command of the
/// pair (k, k + 1); a dropped pair marks frame k + 1 as arrived "with a
/// contact", so no tuple or prediction spans it.
pub fn frames(real: &RealLog) -> Result<impl Iterator<Item = Result<Frame, ReadError>>, ReadError> {
    let reader = Reader::open(
        &real.path,
        real.format,
        Some(real.stats.beams),
        real.no_return_at,
    )?;
    let r = real.clone();
    let mut prev: Option<(Scan, bool)> = None;
    let mut index = 0u64;
    let mut reader = reader.fuse();
    let mut finished = false;
    Ok(std::iter::from_fn(move || {
        if finished {
            return None;
        }
        loop {
            match reader.next() {
                Some(Err(e)) => {
                    finished = true;
                    return Some(Err(e));
                }
                Some(Ok(s)) => {
                    let Some((a, arrived_bad)) = prev.take() else {
                        prev = Some((s, false));
                        continue;
                    };
                    let cmd = r
                        .pair_commands
                        .get(index as usize)
                        .copied()
                        .flatten()
                        .map(|j| j as usize);
                    let frame = to_frame(&a, index, cmd.unwrap_or(0), arrived_bad);
                    index += 1;
                    prev = Some((s, cmd.is_none()));
                    return Some(Ok(frame));
                }
                None => {
                    finished = true;
                    return prev.take().map(|(a, bad)| Ok(to_frame(&a, index, 0, bad)));
                }
            }
        }
    }))
}

fn to_frame(s: &Scan, index: u64, command: usize, arrived_bad: bool) -> Frame {
    let pose = match s.odometry {
        crate::reallog::Odometry::Pose([x, y, theta]) => Pose { x, y, theta },
        crate::reallog::Odometry::Ticks(_) => Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        },
    };
    Frame {
        index,
        t: s.t,
        pose,
        command,
        contact: arrived_bad,
        readings: s.ranges.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::check::{ConfigError, load_experiment};
    use std::path::{Path, PathBuf};

    /// A CARMEN log of scans at `times`, driving forward.
    fn carmen(times: &[f64]) -> String {
        times
            .iter()
            .enumerate()
            .map(|(k, t)| {
                // forward for 10 scans, then still: two commands
                let x = k.min(10) as f64 * 0.1;
                format!("FLASER 3 1.0 2.0 3.0 {x} 0 0 {x} 0 0 {t} host {t}\n")
            })
            .collect()
    }

    const BASE: &str = "name = \"t\"\n[log]\nformat = \"carmen\"\npath = \"t.clf\"\nfov_deg = 180.0\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = 1\nsettle_pairs = 0\n";

    fn error(dir: &Path, toml: &str, log: &str) -> String {
        let p = dir.join("t.toml");
        std::fs::write(&p, toml).unwrap();
        std::fs::write(dir.join("t.clf"), log).unwrap();
        match load_experiment(&p) {
            Err(e) => e.to_string(),
            Ok(_) => "(accepted)".into(),
        }
    }

    fn times(n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 * 0.1).collect()
    }

    #[test]
    fn numeric_keys_are_bounded_and_named() {
        let d = tempfile::tempdir().unwrap();
        let log = carmen(&times(20));
        let cases = [
            ("[popcode]\nmax_range = nan\n", "popcode.max_range = NaN"),
            ("[popcode]\nmax_range = 0.0\n", "popcode.max_range = 0"),
            ("[popcode]\nmax_range = 1e300\n", "at most 10000"),
            (
                "[learner]\ntuple_interval_s = 1e300\n",
                "learner.tuple_interval_s",
            ),
        ];
        for (extra, want) in cases {
            let e = error(d.path(), &format!("{BASE}{extra}"), &log);
            assert!(e.contains("t.toml") && e.contains(want), "{extra}: {e}");
        }
        let swaps = [
            ("fov_deg = 180.0", "fov_deg = nan", "log.fov_deg = NaN"),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\nbeams = 100000000",
                "log.beams = 100000000: must be an integer in [1, 100000]",
            ),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\nmax_gap_factor = inf",
                "log.max_gap_factor = inf",
            ),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\nno_return_at = 1e300",
                "log.no_return_at",
            ),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\nlaser = \"RAWLASER1\"",
                "log.laser = \"RAWLASER1\"",
            ),
            (
                "min_pairs = 1",
                "min_pairs = 9223372036854775807",
                "odometry.min_pairs = 9223372036854775807",
            ),
            (
                "min_pairs = 1",
                "min_pairs = 1\ndeadband = [0.1, nan]",
                "odometry.deadband = [0.1, NaN]",
            ),
            (
                "min_pairs = 1",
                "min_pairs = 1\ndeadband = [1e300, 0.1]",
                "in [0, 1000]",
            ),
            (
                "settle_pairs = 0",
                "settle_pairs = -1",
                "odometry.settle_pairs = -1",
            ),
        ];
        for (from, to, want) in swaps {
            let e = error(d.path(), &BASE.replace(from, to), &log);
            assert!(e.contains("t.toml") && e.contains(want), "{to}: {e}");
        }
        let dd = BASE
            .replace("\"unicycle\"", "\"differential-drive\"")
            .replace("\"carmen\"", "\"breezyslam\"");
        let cases = [
            (
                "ticks_per_turn = 0.0\nwheel_radius = 0.1",
                "odometry.ticks_per_turn = 0",
            ),
            (
                "ticks_per_turn = 2000.0\nwheel_radius = -0.1",
                "odometry.wheel_radius = -0.1",
            ),
            (
                "ticks_per_turn = 2000.0\nwheel_radius = inf",
                "odometry.wheel_radius = inf",
            ),
            (
                "ticks_per_turn = 2000.0\nwheel_radius = 0.1\ncommands = \"twist\"\naxle = 1e9",
                "odometry.axle = 1000000000",
            ),
        ];
        for (extra, want) in cases {
            let t = dd.replace("min_pairs = 1", &format!("min_pairs = 1\n{extra}"));
            let e = error(d.path(), &t, &log);
            assert!(e.contains("t.toml") && e.contains(want), "{extra}: {e}");
        }
    }

    #[test]
    fn equal_and_reversed_timestamps_are_clear_errors() {
        let d = tempfile::tempdir().unwrap();
        let e = error(d.path(), BASE, &carmen(&[5.0; 12]));
        assert!(
            e.contains("t.clf")
                && e.contains("no increasing timestamps: all 12 scans (lines 1 to 12) have time 5"),
            "{e}"
        );
        let mut t = times(12);
        t.reverse();
        let e = error(d.path(), BASE, &carmen(&t));
        assert!(
            e.contains("t.clf")
                && e.contains("line 2: time 1 is before the previous scan's 1.1 (line 1)"),
            "{e}"
        );
        // a repeated stamp inside an increasing log is valid (that pair is dropped)
        let mut t = times(30);
        t[5] = t[4];
        let p = d.path().join("t.toml");
        std::fs::write(&p, BASE).unwrap();
        std::fs::write(d.path().join("t.clf"), carmen(&t)).unwrap();
        assert!(!matches!(
            load_experiment(&p),
            Err(ConfigError::Parse { .. })
        ));
    }

    #[test]
    fn unreadable_logs_name_the_file_once() {
        let d = tempfile::tempdir().unwrap();
        let e = error(d.path(), &BASE.replace("t.clf", "/dev/zero"), "");
        assert!(
            e.contains("/dev/zero: cannot read: not a regular file (it is a device)"),
            "{e}"
        );
        let p: PathBuf = d.path().join("t.toml");
        std::fs::write(&p, BASE.replace("t.clf", "missing.clf")).unwrap();
        let e = load_experiment(&p).err().unwrap();
        assert!(std::error::Error::source(&e).is_none(), "{e}");
        assert_eq!(e.to_string().matches("No such file").count(), 1, "{e}");
    }
}
