//! Experiments on real robot logs: a first pass over the log measures it
//! (beams, rate, velocity statistics for the deadbands, the time split, the
//! commands seen); the run then streams it a second time as frames.
//!
//! Loading an experiment ([`crate::config`]) reads no log: a `[log]`
//! experiment loads as a [`LogRun`]; [`measure`] runs the first pass and
//! finishes the check, right before the run.
//!
//! A pair of consecutive scans becomes a training tuple with the command
//! discretised from the odometry between them. A pair is dropped (and
//! counted) when the scans are further apart in time than
//! `max_gap_factor` median periods, when a neighbouring pair within
//! `settle_pairs` has another command, or when its command is not in the
//! alphabet (seen fewer than `min_pairs` times in the training part). The
//! first pass keeps each pair's outcome (one byte per scan); the second
//! pass streams the scans and reads it.

pub use crate::config::log::bounds;
use crate::config::{
    ConfigError, Experiment, Loaded, LogRun, RealLogSpec, RobotKind, Scenario, SensorSpec, Single,
    canonical_commands, invalid,
};
pub use crate::config::{LogStats, RealLog};
use crate::dynamics::{DifferentialDrive, Pose, Unicycle};
use crate::odometry::{CommandModel, auto_deadband, discretize, velocity};
use crate::reallog::{LogReader, ReadError, ReadReport, Scan};
use crate::sensor::RangeFinder;
use crate::sim::Frame;
use crate::world::WorldParams;
use dds::tuples::NO_COMMAND;
use std::path::Path;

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
        ReadError::Bag { file, at, message } => ConfigError::Parse {
            file,
            message: format!("{at}: {message}"),
        },
    }
}

/// Measure the real logs of a loaded experiment and finish its check:
/// the step between loading and running that reads the logs.
pub fn measure(loaded: Loaded) -> Result<Experiment, ConfigError> {
    loaded.finish(measure_run)
}

/// Measure one `[log]` run's log and check the experiment on it.
pub fn measure_run(run: LogRun) -> Result<Single, ConfigError> {
    let own =
        crate::config::overrides::of(&run.overrides, crate::config::overrides::Target::Experiment);
    let (scenario, real) = prepare_log(&run.spec)
        .map_err(|e| crate::config::overrides::attribute(e, &run.path, &own))?;
    crate::config::experiment::finish_log_run(run, scenario, real)
}

/// The first pass: per scan its time and the velocity since the previous.
struct Pass {
    times: Vec<f64>,
    vels: Vec<Option<[f64; 2]>>,
    beams: usize,
    invalid_fraction: f64,
    first_line: u64,
    last_line: u64,
    read: ReadReport,
}

/// Read the log once: times, velocities, beams.
fn first_pass(s: &RealLogSpec) -> Result<Pass, ConfigError> {
    let path = &s.path;
    let mut pass = Pass {
        times: Vec::new(),
        vels: Vec::new(),
        beams: 0,
        invalid_fraction: 0.0,
        first_line: 0,
        last_line: 0,
        read: ReadReport::default(),
    };
    let (mut invalid_n, mut total_n) = (0u64, 0u64);
    let mut prev: Option<Scan> = None;
    let mut reader = LogReader::open(&s.source()).map_err(read_err)?;
    for scan in reader.by_ref() {
        let scan = scan.map_err(read_err)?;
        pass.beams = scan.ranges.len();
        invalid_n += scan.ranges.iter().filter(|r| r.is_nan()).count() as u64;
        total_n += scan.ranges.len() as u64;
        if let Some(a) = &prev {
            let v = velocity(s.model, a, &scan);
            if v.is_none() && scan.t > a.t {
                return Err(invalid(
                    path,
                    "odometry.model",
                    format!("\"{}\"", s.model_name),
                    format!(
                        "line {}: the log's odometry does not fit this model (poses or velocities for \"unicycle\", wheel ticks for \"differential-drive\")",
                        scan.line
                    ),
                ));
            }
            pass.vels.push(v);
        }
        pass.times.push(scan.t);
        if pass.first_line == 0 {
            pass.first_line = scan.line;
        }
        pass.last_line = scan.line;
        prev = Some(scan);
    }
    pass.invalid_fraction = invalid_n as f64 / total_n.max(1) as f64;
    pass.read = reader.report().clone();
    Ok(pass)
}

/// Why a log may have given few scans: laser messages skipped, scans
/// without odometry.
fn few_scans_hint(r: &ReadReport) -> String {
    let mut hint = String::new();
    for l in crate::reallog::Laser::ALL {
        if let Some(n) = r.skipped.get(l.name()) {
            hint += &format!(
                "; {n} {} lines were skipped (log.laser = \"{}\" reads them)",
                l.name(),
                l.name()
            );
        }
    }
    if r.scans_without_motion > 0 {
        hint += &format!(
            "; {} scans were skipped for having no odometry around them in time or no command before them",
            r.scans_without_motion
        );
    }
    hint
}

/// The scans' field of view: given (it must agree with the log's angles
/// when the log carries them, within 0.01°) or detected.
fn field_of_view(s: &RealLogSpec, read: &ReadReport) -> Result<f64, ConfigError> {
    match (s.fov_deg, read.fov_deg()) {
        (Some(g), Some(d)) if (g - d).abs() > 0.01 => Err(invalid(
            &s.experiment,
            "log.fov_deg",
            g,
            format!(
                "the log's scans span {d}° (from the first beam to the last, as the log gives their angles); leave log.fov_deg out or give {d}"
            ),
        )),
        (Some(g), _) => Ok(g),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(invalid(
            &s.experiment,
            "log.fov_deg",
            "(missing)",
            "this log's scans do not carry their angles (FLASER, RLASER lines): give the field of view in degrees",
        )),
    }
}

/// The median period between scans (at least 10 scans, times increasing
/// at least once).
fn median_period(path: &Path, pass: &Pass) -> Result<f64, ConfigError> {
    let times = &pass.times;
    if times.len() < 10 {
        return Err(invalid(
            path,
            "log.path",
            path.display(),
            format!(
                "only {} scans; a log needs at least 10{}",
                times.len(),
                few_scans_hint(&pass.read)
            ),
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
            path,
            "log.path",
            path.display(),
            format!(
                "no increasing timestamps: all {} scans (lines {} to {}) have time {}; consecutive scans need increasing times",
                times.len(),
                pass.first_line,
                pass.last_line,
                times[0]
            ),
        ));
    }
    dts.sort_by(f64::total_cmp);
    Ok(dts[dts.len() / 2])
}

/// The pairs' commands: per pair its canonical command (`None`: a gap)
/// and whether it is settled.
struct Commands {
    deadband: [f64; 2],
    from_data: bool,
    /// Per pair, the index of its command in the canonical commands.
    canonical: Vec<Option<usize>>,
    /// Per pair, kept (not next to a command change).
    settled: Vec<bool>,
}

/// Discretise the pairs' velocities; deadbands from the training pairs
/// unless given.
fn commands(s: &RealLogSpec, pass: &Pass, max_gap_s: f64, holdout_from: u64) -> Commands {
    let (times, vels) = (&pass.times, &pass.vels);
    let ok_pair = |k: usize| {
        let dt = times[k + 1] - times[k];
        dt > 0.0 && dt <= max_gap_s && vels[k].is_some()
    };
    let train: Vec<[f64; 2]> = (0..vels.len())
        .filter(|&k| (k as u64) < holdout_from && ok_pair(k))
        .filter_map(|k| vels[k])
        .collect();
    let (deadband, from_data) = match s.deadband {
        Some(d) => (d, false),
        None => (auto_deadband(&train), true),
    };
    let canon = canonical_commands();
    let cmdv: Vec<Option<usize>> = (0..vels.len())
        .map(|k| {
            ok_pair(k).then(|| {
                let u = discretize(vels[k].expect("ok pair"), deadband);
                canon.iter().position(|c| *c == u).expect("canonical")
            })
        })
        .collect();
    let settle = s.settle_pairs;
    let settled = (0..cmdv.len())
        .map(|k| {
            k >= settle
                && k + settle < cmdv.len()
                && (k - settle..=k + settle).all(|m| cmdv[m] == cmdv[k])
        })
        .collect();
    Commands {
        deadband,
        from_data,
        canonical: cmdv,
        settled,
    }
}

/// Per canonical command its (training, held-out) settled pairs, and the
/// pairs dropped for a gap or next to a command change.
struct Counts {
    per: Vec<(u64, u64)>,
    gaps: u64,
    unsettled: u64,
}

fn count_pairs(c: &Commands, holdout_from: u64) -> Counts {
    let mut per = vec![(0u64, 0u64); canonical_commands().len()];
    let (mut gaps, mut unsettled) = (0, 0);
    for (k, cmd) in c.canonical.iter().enumerate() {
        let Some(j) = *cmd else {
            gaps += 1;
            continue;
        };
        if !c.settled[k] {
            unsettled += 1;
            continue;
        }
        if (k as u64) < holdout_from {
            per[j].0 += 1;
        } else {
            per[j].1 += 1;
        }
    }
    Counts {
        per,
        gaps,
        unsettled,
    }
}

/// Measure a real log (the first pass) and build the scenario that
/// describes it. Time stamps must not decrease and must increase at least
/// once; `learner.tuple_interval_s`, if given, at most the training part.
pub fn prepare_log(s: &RealLogSpec) -> Result<(Scenario, RealLog), ConfigError> {
    let p = &s.experiment;
    let pass = first_pass(s)?;
    let median = median_period(&s.path, &pass)?;
    let times = &pass.times;
    let max_gap_s = s.max_gap_factor * median;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let split = t0 + (1.0 - s.holdout_fraction) * (t1 - t0);
    let holdout_from = times
        .iter()
        .position(|&t| t >= split)
        .unwrap_or(times.len()) as u64;
    let c = commands(s, &pass, max_gap_s, holdout_from);
    let canon = canonical_commands();
    let Counts {
        per,
        gaps,
        unsettled,
    } = count_pairs(&c, holdout_from);
    let alphabet: Vec<[f64; 2]> = canon
        .iter()
        .zip(&per)
        .filter(|(_, c)| c.0 >= s.min_pairs)
        .map(|(u, _)| *u)
        .collect();
    if alphabet.len() < 2 {
        return Err(invalid(
            p,
            "odometry.min_pairs",
            s.min_pairs,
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
        beams: pass.beams,
        duration_s: t1 - t0,
        median_period_s: median,
        invalid_fraction: pass.invalid_fraction,
        dropped_gap: gaps,
        dropped_rare_command: rare,
        dropped_unsettled: unsettled,
        settle_pairs: s.settle_pairs as u64,
        pairs_per_command: canon
            .iter()
            .zip(&per)
            .map(|(u, c)| (*u, c.0, c.1))
            .collect(),
        min_pairs: s.min_pairs,
    };
    if let Some(ti) = s.tuple_interval_s {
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
    let pair_commands: Vec<Option<u8>> = (0..c.canonical.len())
        .map(|k| {
            let j = c.canonical[k].filter(|_| c.settled[k])?;
            alphabet
                .iter()
                .position(|u| *u == canon[j])
                .map(|x| x as u8)
        })
        .collect();
    let fov_deg = field_of_view(s, &pass.read)?;
    let scenario = log_scenario(s, fov_deg, pass.beams, median);
    let source = crate::reallog::LogSource {
        beams: Some(pass.beams),
        ..s.source()
    };
    let real = RealLog {
        source,
        read: pass.read.clone(),
        fov_deg,
        pair_commands,
        path: s.path.clone(),
        format: s.format,
        no_return_at: s.no_return_at as f32,
        deadband: c.deadband,
        deadband_from_data: c.from_data,
        max_gap_s,
        alphabet,
        holdout_from,
        stats,
    };
    Ok((scenario, real))
}

/// The scenario that describes a measured log: a range-finder of its
/// beams at its median rate, on kinematics that match its commands.
fn log_scenario(s: &RealLogSpec, fov_deg: f64, beams: usize, median: f64) -> Scenario {
    let fov = if fov_deg == 360.0 {
        std::f32::consts::TAU
    } else {
        (fov_deg as f32).to_radians()
    };
    let unicycle = RobotKind::Unicycle(Unicycle {
        max_linear: 1.0,
        max_angular: 1.0,
    });
    let robot = match s.model {
        CommandModel::Unicycle => unicycle,
        CommandModel::DifferentialDrive {
            twist_axle: Some(_),
            ..
        } => unicycle,
        CommandModel::DifferentialDrive { .. } => RobotKind::DifferentialDrive(DifferentialDrive {
            max_wheel: 1.0,
            axle: 1.0,
        }),
    };
    Scenario {
        path: s.path.clone(),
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
            max_range: s.max_range as f32,
            noise_std: 0.0,
            mount: [0.0; 3],
            occlusions: vec![],
            beam_warp: 0.0,
            noise_proportional: 0.0,
            dropout: 0.0,
            // unused: a log's readings are read, not simulated (its
            // no-returns are NaN already)
            no_return: crate::sensor::NoReturn::MaxRange,
            angular_jitter_std: 0.0,
        }),
        rate_hz: 1.0 / median,
        steps_per_frame: 1,
    }
}

/// Stream the log as frames: frame k carries scan k and the command of the
/// pair (k, k + 1); a dropped pair has no command ([`NO_COMMAND`]: no tuple
/// is learned from it, whatever `skip_contacts` says) and marks frame k + 1
/// as arrived "with a contact", so no prediction spans it.
pub fn frames(real: &RealLog) -> Result<impl Iterator<Item = Result<Frame, ReadError>>, ReadError> {
    let reader = LogReader::open(&real.source)?;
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
                    let frame = to_frame(&a, index, cmd.unwrap_or(NO_COMMAND), arrived_bad);
                    index += 1;
                    prev = Some((s, cmd.is_none()));
                    return Some(Ok(frame));
                }
                None => {
                    finished = true;
                    return prev
                        .take()
                        .map(|(a, bad)| Ok(to_frame(&a, index, NO_COMMAND, bad)));
                }
            }
        }
    }))
}

fn to_frame(s: &Scan, index: u64, command: usize, arrived_bad: bool) -> Frame {
    let pose = match s.odometry {
        crate::reallog::Odometry::Pose([x, y, theta]) => Pose { x, y, theta },
        crate::reallog::Odometry::Ticks(_) | crate::reallog::Odometry::None => Pose {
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
    use crate::config::{ConfigError, Experiment};
    use std::path::{Path, PathBuf};

    /// Load and measure, as a run does.
    fn load_experiment(p: &Path) -> Result<Experiment, ConfigError> {
        crate::config::load_experiment(p).and_then(super::measure)
    }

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
                "fov_deg = 180.0\nlaser = \"LASER9\"",
                "log.laser = \"LASER9\"",
            ),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\nscan_topic = \"/scan\"",
                "log.scan_topic = (given): applies to ROS 2 bags",
            ),
            (
                "fov_deg = 180.0",
                "fov_deg = 180.0\npose_from = \"GPS\"",
                "log.pose_from = \"GPS\"",
            ),
            (
                "format = \"carmen\"",
                "format = \"rosbag2\"\nodom_motion = \"wheels\"",
                "log.odom_motion = \"wheels\"",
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

    /// The measured log of a CARMEN log at `times` with these keys.
    fn measured(
        dir: &Path,
        (hold, settle, min): (f64, usize, u64),
        times: &[f64],
    ) -> Result<crate::config::RealLog, String> {
        let p = dir.join("t.toml");
        let toml = format!(
            "name = \"t\"\n[log]\nformat = \"carmen\"\npath = \"t.clf\"\nfov_deg = 180.0\nholdout_fraction = {hold}\nmax_gap_factor = 3.0\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = {min}\nsettle_pairs = {settle}\n[learner]\nsearch_radius_cells = [1, 1]\n"
        );
        std::fs::write(&p, toml).unwrap();
        std::fs::write(dir.join("t.clf"), carmen(times)).unwrap();
        match load_experiment(&p) {
            Ok(Experiment::Single(e)) => Ok(e.real.clone().unwrap()),
            Ok(_) => panic!("single"),
            Err(e) => Err(e.to_string()),
        }
    }

    /// `prepare`: 30 scans 0.1 s apart, forward over pairs 0..9 and still
    /// over 10..28 (see `carmen`). The hold-out split is by time; settling
    /// drops the pairs within `settle_pairs` of a command change or of an
    /// end; a gap longer than `max_gap_factor` median periods drops its
    /// pair; a command needs `min_pairs` training pairs, exactly.
    #[test]
    fn settle_min_pairs_hold_out_and_gaps_count_as_documented() {
        let d = tempfile::tempdir().unwrap();
        let t = times(30);
        // split at 0 + 0.5 · 2.9 = 1.45 s: the first held-out scan is 15
        let r = measured(d.path(), (0.5, 0, 1), &t).unwrap();
        assert_eq!(r.holdout_from, 15);
        let per = |r: &crate::config::RealLog, u: [f64; 2]| {
            let (_, a, b) = r.stats.pairs_per_command.iter().find(|p| p.0 == u).unwrap();
            (*a, *b)
        };
        let (fwd, still) = ([1.0, 0.0], [0.0, 0.0]);
        assert_eq!((per(&r, fwd), per(&r, still)), ((10, 0), (5, 14)));
        assert_eq!((r.stats.dropped_unsettled, r.stats.dropped_gap), (0, 0));
        assert!(r.alphabet.contains(&fwd) && r.alphabet.contains(&still));
        // settle_pairs = 1: pairs 0, 9, 10 and 28 are unsettled
        let r = measured(d.path(), (0.5, 1, 1), &t).unwrap();
        assert_eq!(r.stats.dropped_unsettled, 4);
        assert_eq!((per(&r, fwd), per(&r, still)), ((8, 0), (4, 13)));
        let unsettled: Vec<usize> = (0..29).filter(|&k| r.pair_commands[k].is_none()).collect();
        assert_eq!(unsettled, [0, 9, 10, 28]);
        // min_pairs: the still command has 5 training pairs; 5 keeps it, 6 does not
        assert!(measured(d.path(), (0.5, 0, 5), &t).is_ok());
        let e = measured(d.path(), (0.5, 0, 6), &t).unwrap_err();
        assert!(
            e.contains("odometry.min_pairs") && e.contains("fewer than 2 commands"),
            "{e}"
        );
        // a 5 s gap before scan 20: that pair is dropped, the others kept
        let mut g = t.clone();
        for x in &mut g[20..] {
            *x += 5.0;
        }
        let r = measured(d.path(), (0.5, 0, 1), &g).unwrap();
        assert_eq!(r.stats.dropped_gap, 1);
        assert!(r.pair_commands[19].is_none() && r.pair_commands[18].is_some());
        assert!((r.stats.median_period_s - 0.1).abs() < 1e-9);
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
