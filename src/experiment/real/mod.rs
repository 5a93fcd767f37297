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

mod commands;
mod frames;
mod pass;
pub mod reference;
#[cfg(test)]
mod tests;

pub use crate::config::log::bounds;
use crate::config::{
    ConfigError, Experiment, Loaded, LogRun, RealLogSpec, RobotKind, Scenario, SensorSpec, Single,
    canonical_commands, invalid,
};
pub use crate::config::{LogStats, RealLog};
use crate::dynamics::{DifferentialDrive, Pose, Unicycle};
use crate::odometry::CommandModel;
use crate::reallog::ReadError;
use crate::sensor::RangeFinder;
use crate::world::WorldParams;

use commands::{Counts, commands, count_pairs};
pub use frames::frames;
use pass::{field_of_view, first_pass, median_period};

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

/// Measure a real log (the first pass) and build the scenario that
/// describes it. Scans that go back in time are dropped by the reader and
/// counted; a log with no usable time needs `log.period_s`; `learner.tuple_interval_s`, if given, at most the training part.
pub fn prepare_log(s: &RealLogSpec) -> Result<(Scenario, RealLog), ConfigError> {
    let p = &s.experiment;
    let pass = first_pass(s)?;
    usable_time(s, &pass)?;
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
    let pair_values = (0..pass.vels.len())
        .map(|k| {
            let dt = times[k + 1] - times[k];
            pass.vels[k].filter(|_| dt > 0.0 && dt <= max_gap_s)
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
        pair_values,
        model: s.model,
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

/// A log with no usable time (more than half the steps between its scans
/// do not go forward) needs `log.period_s`.
fn usable_time(s: &RealLogSpec, pass: &pass::Pass) -> Result<(), ConfigError> {
    let r = &pass.read;
    if !r.time_unusable() {
        return Ok(());
    }
    let fix = if s.format == crate::reallog::Format::Rosbag2 {
        "stamp the bag's messages (log.period_s, which takes scans as evenly spaced, applies to CARMEN and BreezySLAM logs)"
    } else {
        "give log.period_s, the seconds between scans, and they are taken as evenly spaced in the log's order"
    };
    Err(invalid(
        &s.experiment,
        "log.period_s",
        "(missing)",
        format!(
            "{}: no usable time: {} of the {} steps between consecutive scans do not go forward in time (all time stamps equal, or time running backwards); {fix}",
            s.path.display(),
            r.time_steps_not_forward,
            r.time_steps
        ),
    ))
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
