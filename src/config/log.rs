//! Checks of a real-log experiment's `[log]` and `[odometry]` sections.
//! They read no log: the result is a [`RealLogSpec`] that
//! [`crate::experiment::real::measure`] reads.

use super::checked::RealLogSpec;
use super::error::{ConfigError, invalid};
use super::file::{ExperimentFile, LogSection, OdometrySection};
use super::keys::log as key;
use super::rules::only_keys_of;
use crate::odometry::CommandModel;
use crate::reallog::rosbag2::{OdomMotion, Topics};
use crate::reallog::{Format, Laser, PoseFrom};
use std::path::Path;

/// The valid ranges and defaults of the keys of a real-log experiment.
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
    /// Default `log.holdout_fraction`.
    pub const HOLDOUT_FRACTION: f64 = 0.25;
    /// Default `log.max_gap_factor`.
    pub const DEFAULT_GAP_FACTOR: f64 = 3.0;
    /// Default `odometry.min_pairs`.
    pub const DEFAULT_MIN_PAIRS: i64 = 20;
    /// Default `odometry.settle_pairs`.
    pub const DEFAULT_SETTLE_PAIRS: i64 = 1;
    /// Default `popcode.max_range` of a real log, metres.
    pub const DEFAULT_MAX_RANGE: f64 = 10.0;
    /// `log.period_s`: (0, 3600] seconds.
    pub const MAX_PERIOD_S: f64 = 3600.0;
    /// `log.error_codes_below_m`: [0, 1] metres.
    pub const MAX_ERROR_CODES_BELOW_M: f64 = 1.0;
    /// Default `log.error_codes_below_m` of a BreezySLAM log: its Hokuyo
    /// URG-04LX reports errors as values under 20 mm.
    pub const URG_ERROR_CODES_BELOW_M: f64 = 0.02;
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

/// Check the `[log]` and `[odometry]` sections of `f` (which has a `[log]`).
///
/// Valid values: `log.format` "carmen", "breezyslam" or "rosbag2";
/// `log.fov_deg` in (0, 360] (needed for BreezySLAM, else checked against
/// the log when it carries its angles); `log.beams` in [1, 100000];
/// `log.laser` and `log.pose_from` (CARMEN), `log.scan_topic`,
/// `log.odom_topic`, `log.cmd_topic`, `log.odom_motion` (ROS 2 bags);
/// `log.no_return_at` in (0, 1e6] m; `log.holdout_fraction` in (0, 1);
/// `log.max_gap_factor` in [1, 1000]; `log.period_s` in (0, 3600] s
/// (CARMEN and BreezySLAM, not with poses from `ODOM` lines);
/// `log.error_codes_below_m` in [0, 1] m (default 0.02 for BreezySLAM,
/// else 0); `odometry.min_pairs` in [1, 1e9];
/// `odometry.settle_pairs` in [0, 100]; `odometry.ticks_per_turn` in
/// (0, 1e9]; `odometry.wheel_radius` in (0, 10] m; `odometry.axle` in
/// (0, 100] m; `odometry.deadband` in [0, 1000]; `popcode.max_range` in
/// (0, 1e4] m. `learner.tuple_interval_s` (at most the training part of
/// the log) and the time stamps are checked when the log is measured.
pub fn check_log(
    p: &Path,
    f: &ExperimentFile,
    log_override: Option<&Path>,
) -> Result<RealLogSpec, ConfigError> {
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
        "rosbag2" => Format::Rosbag2,
        other => {
            return Err(invalid(
                p,
                "log.format",
                format!("\"{other}\""),
                "valid formats are \"carmen\", \"breezyslam\", \"rosbag2\"",
            ));
        }
    };
    let topics = topics(p, l, format)?;
    let pose_from = pose_from(p, l, format)?;
    if format == Format::Rosbag2 && o.model != "unicycle" {
        return Err(invalid(
            p,
            "odometry.model",
            format!("\"{}\"", o.model),
            "a ROS 2 bag's motion is (v, ω): poses, twists or commands; use model = \"unicycle\"",
        ));
    }
    if format == Format::BreezySlam && l.fov_deg.is_none() {
        return Err(invalid(
            p,
            "log.fov_deg",
            "(missing)",
            "BreezySLAM lines do not carry the field of view: give it in degrees",
        ));
    }
    let model = odometry_model(p, &o)?;
    let (no_return_at, holdout_fraction, max_gap_factor) = log_numbers(p, l)?;
    let (min_pairs, settle_pairs) = odometry_numbers(p, &o)?;
    let max_range = f
        .popcode
        .as_ref()
        .and_then(|x| x.max_range)
        .unwrap_or(bounds::DEFAULT_MAX_RANGE);
    positive_at_most(
        p,
        "popcode.max_range",
        max_range,
        bounds::MAX_RANGE,
        "metres",
    )?;
    let laser = laser(p, l, format)?;
    let path = match log_override {
        Some(x) => x.to_path_buf(),
        None => p.parent().unwrap_or(Path::new(".")).join(&l.path),
    };
    let beams = l.beams.map(|b| key::LOG_BEAMS.int(p, b)).transpose()?;
    Ok(RealLogSpec {
        experiment: p.to_path_buf(),
        path,
        format,
        laser,
        beams,
        no_return_at,
        holdout_fraction,
        max_gap_factor,
        min_pairs,
        settle_pairs,
        deadband: o.deadband,
        model,
        model_name: o.model.clone(),
        fov_deg: l.fov_deg,
        pose_from,
        topics,
        max_range,
        tuple_interval_s: f.learner.as_ref().and_then(|x| x.tuple_interval_s),
        period_s: period(p, l, format, laser, pose_from)?,
        error_codes_below_m: error_codes_below(p, l, format)?,
    })
}

/// `log.period_s`: text logs whose scans do not take their poses from
/// `ODOM` lines by time.
fn period(
    p: &Path,
    l: &LogSection,
    format: Format,
    laser: Option<Laser>,
    pose_from: Option<PoseFrom>,
) -> Result<Option<f64>, ConfigError> {
    let Some(v) = l.period_s else {
        return Ok(None);
    };
    if format == Format::Rosbag2 {
        return Err(invalid(
            p,
            "log.period_s",
            v,
            "applies to CARMEN and BreezySLAM logs only (a bag's messages carry their stamps)",
        ));
    }
    if pose_from == Some(PoseFrom::Odom) || laser == Some(Laser::RawLaser1) {
        return Err(invalid(
            p,
            "log.period_s",
            v,
            "the scans take their poses from ODOM lines at their times, which a log without usable time does not have; use a laser message with poses (log.pose_from = \"laser\")",
        ));
    }
    positive_at_most(p, "log.period_s", v, bounds::MAX_PERIOD_S, "seconds").map(Some)
}

/// `log.error_codes_below_m` (default: the URG's 20 mm for BreezySLAM).
fn error_codes_below(p: &Path, l: &LogSection, format: Format) -> Result<f64, ConfigError> {
    let default = if format == Format::BreezySlam {
        bounds::URG_ERROR_CODES_BELOW_M
    } else {
        0.0
    };
    key::LOG_ERROR_CODES_BELOW_M.real(p, l.error_codes_below_m.unwrap_or(default))
}

/// `odometry.model` and its parameters.
fn odometry_model(p: &Path, o: &OdometrySection) -> Result<CommandModel, ConfigError> {
    if o.model == "unicycle" {
        only_keys_of(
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
    let needed =
        |key: &str, v: Option<f64>, what: &str| v.ok_or_else(|| invalid(p, key, "(missing)", what));
    match o.model.as_str() {
        "unicycle" => Ok(CommandModel::Unicycle),
        "differential-drive" => Ok(CommandModel::DifferentialDrive {
            ticks_per_turn: positive_at_most(
                p,
                "odometry.ticks_per_turn",
                needed(
                    "odometry.ticks_per_turn",
                    o.ticks_per_turn,
                    "a differential drive needs ticks_per_turn",
                )?,
                bounds::MAX_TICKS_PER_TURN,
                "ticks per wheel turn",
            )?,
            wheel_radius: positive_at_most(
                p,
                "odometry.wheel_radius",
                needed(
                    "odometry.wheel_radius",
                    o.wheel_radius,
                    "a differential drive needs wheel_radius (m)",
                )?,
                bounds::MAX_WHEEL_RADIUS,
                "metres",
            )?,
            twist_axle: twist_axle(p, o)?,
        }),
        other => Err(invalid(
            p,
            "odometry.model",
            format!("\"{other}\""),
            "valid models are \"unicycle\", \"differential-drive\"",
        )),
    }
}

/// A differential drive's `odometry.commands` and `odometry.axle`.
fn twist_axle(p: &Path, o: &OdometrySection) -> Result<Option<f64>, ConfigError> {
    match o.commands.as_deref().unwrap_or("wheels") {
        "wheels" => {
            if o.axle.is_some() {
                return Err(invalid(
                    p,
                    "odometry.axle",
                    "(given)",
                    "applies to commands = \"twist\" only",
                ));
            }
            Ok(None)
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
            Ok(Some(positive_at_most(
                p,
                "odometry.axle",
                a,
                bounds::MAX_AXLE,
                "metres (the axle width)",
            )?))
        }
        other => Err(invalid(
            p,
            "odometry.commands",
            format!("\"{other}\""),
            "must be \"wheels\" (signs of the wheel speeds) or \"twist\" (signs of v and ω)",
        )),
    }
}

/// `log.fov_deg`, `log.no_return_at`, `log.holdout_fraction`,
/// `log.max_gap_factor`.
fn log_numbers(p: &Path, l: &LogSection) -> Result<(f64, f64, f64), ConfigError> {
    if let Some(fov) = l.fov_deg
        && !(fov > 0.0 && fov <= 360.0)
    {
        return Err(invalid(p, "log.fov_deg", fov, "must be in (0, 360]"));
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
    let hf = l.holdout_fraction.unwrap_or(bounds::HOLDOUT_FRACTION);
    if !(hf > 0.0 && hf < 1.0) {
        return Err(invalid(p, "log.holdout_fraction", hf, "must be in (0, 1)"));
    }
    let gap_factor =
        key::LOG_MAX_GAP_FACTOR.real(p, l.max_gap_factor.unwrap_or(bounds::DEFAULT_GAP_FACTOR))?;
    Ok((no_return_at, hf, gap_factor))
}

/// `odometry.min_pairs`, `odometry.settle_pairs`, `odometry.deadband`.
fn odometry_numbers(p: &Path, o: &OdometrySection) -> Result<(u64, usize), ConfigError> {
    let min_pairs =
        key::ODOMETRY_MIN_PAIRS.int(p, o.min_pairs.unwrap_or(bounds::DEFAULT_MIN_PAIRS))?;
    let settle = key::ODOMETRY_SETTLE_PAIRS
        .int(p, o.settle_pairs.unwrap_or(bounds::DEFAULT_SETTLE_PAIRS))?;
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
    Ok((min_pairs as u64, settle))
}

/// `log.laser`: CARMEN only.
fn laser(p: &Path, l: &LogSection, format: Format) -> Result<Option<Laser>, ConfigError> {
    match l.laser.as_deref() {
        None => Ok(None),
        Some(_) if format != Format::Carmen => Err(invalid(
            p,
            "log.laser",
            "(given)",
            "applies to CARMEN logs (format = \"carmen\") only",
        )),
        Some(name) => Laser::from_name(name).map(Some).ok_or_else(|| {
            invalid(
                p,
                "log.laser",
                format!("\"{name}\""),
                "must be \"FLASER\", \"RLASER\", \"ROBOTLASER1\" or \"RAWLASER1\" (the laser message that carries the scans)",
            )
        }),
    }
}

/// `log.pose_from`: CARMEN only.
fn pose_from(p: &Path, l: &LogSection, format: Format) -> Result<Option<PoseFrom>, ConfigError> {
    match l.pose_from.as_deref() {
        None => Ok(None),
        Some(_) if format != Format::Carmen => Err(invalid(
            p,
            "log.pose_from",
            "(given)",
            "applies to CARMEN logs (format = \"carmen\") only",
        )),
        Some("laser") => Ok(Some(PoseFrom::Laser)),
        Some("ODOM") => Ok(Some(PoseFrom::Odom)),
        Some(other) => Err(invalid(
            p,
            "log.pose_from",
            format!("\"{other}\""),
            "must be \"laser\" (the laser line's pose) or \"ODOM\" (ODOM lines)",
        )),
    }
}

/// `log.scan_topic`, `log.odom_topic`, `log.cmd_topic`,
/// `log.odom_motion`: ROS 2 bags only.
fn topics(p: &Path, l: &LogSection, format: Format) -> Result<Topics, ConfigError> {
    let keys = [
        ("scan_topic", &l.scan_topic),
        ("odom_topic", &l.odom_topic),
        ("cmd_topic", &l.cmd_topic),
        ("odom_motion", &l.odom_motion),
    ];
    for (key, v) in keys {
        if v.is_some() && format != Format::Rosbag2 {
            return Err(invalid(
                p,
                &format!("log.{key}"),
                "(given)",
                "applies to ROS 2 bags (format = \"rosbag2\") only",
            ));
        }
    }
    for (key, v) in &keys[..2] {
        if v.as_deref().is_some_and(|t| !t.starts_with('/')) {
            return Err(invalid(
                p,
                &format!("log.{key}"),
                format!("\"{}\"", v.as_deref().unwrap_or("")),
                "a topic name starts with / (e.g. \"/scan\")",
            ));
        }
    }
    let odom_motion = match l.odom_motion.as_deref() {
        None | Some("pose") => OdomMotion::Pose,
        Some("twist") => OdomMotion::Twist,
        Some(other) => {
            return Err(invalid(
                p,
                "log.odom_motion",
                format!("\"{other}\""),
                "must be \"pose\" (commands from the motion between poses) or \"twist\" (the odometry's twist)",
            ));
        }
    };
    Ok(Topics {
        scan: l.scan_topic.clone(),
        odom: l.odom_topic.clone(),
        cmd: l.cmd_topic.clone(),
        odom_motion,
    })
}
