//! The keys of a real-log experiment's `[log]` and `[odometry]`.

use super::{Dflt, FileKind::Experiment as E, Key, Range, closed, ints, key};
use crate::config::log::bounds as b;
use crate::reallog::MAX_BEAMS;

/// `log.beams`.
pub const LOG_BEAMS: Key = key(
    E,
    "log.beams",
    "integer",
    Dflt::Text("detected (the first scan's count)"),
    ints(1, MAX_BEAMS as i64),
    "Beams per scan; every scan must have them, and a given value must agree with the log.",
);
/// `log.max_gap_factor`.
pub const LOG_MAX_GAP_FACTOR: Key = key(
    E,
    "log.max_gap_factor",
    "number",
    Dflt::Real(b::DEFAULT_GAP_FACTOR),
    closed(b::GAP_FACTOR.0, b::GAP_FACTOR.1, "(median scan periods)"),
    "A pair of scans further apart than this many median periods is dropped.",
);
/// `log.error_codes_below_m`.
pub const LOG_ERROR_CODES_BELOW_M: Key = key(
    E,
    "log.error_codes_below_m",
    "number",
    Dflt::Text("0.02 for BreezySLAM, else 0 (none)"),
    closed(0.0, b::MAX_ERROR_CODES_BELOW_M, "m"),
    "Readings in (0, this) are the sensor's error codes and count as no return.",
);
/// `odometry.min_pairs`.
pub const ODOMETRY_MIN_PAIRS: Key = key(
    E,
    "odometry.min_pairs",
    "integer",
    Dflt::Int(b::DEFAULT_MIN_PAIRS),
    ints(b::MIN_PAIRS.0, b::MIN_PAIRS.1),
    "Commands with fewer training pairs are left out of the alphabet.",
);
/// `odometry.settle_pairs`.
pub const ODOMETRY_SETTLE_PAIRS: Key = key(
    E,
    "odometry.settle_pairs",
    "integer",
    Dflt::Int(b::DEFAULT_SETTLE_PAIRS),
    ints(0, 100),
    "Use a pair only when this many pairs before and after have its command (0 keeps every pair).",
);

/// The `[log]` and `[odometry]` keys.
pub const KEYS: &[Key] = &[
    key(
        E,
        "log.format",
        "string",
        Dflt::Required,
        Range::Choice(&["carmen", "breezyslam", "rosbag2"]),
        "The log's format (rosbag2: a directory with MCAP or SQLite3 storage, a .mcap or a .db3 file).",
    ),
    key(
        E,
        "log.path",
        "string",
        Dflt::Required,
        Range::Rule("a path relative to the experiment file (or --log)"),
        "The log.",
    ),
    key(
        E,
        "log.fov_deg",
        "number",
        Dflt::Text("from the log (needed for FLASER, RLASER, BreezySLAM)"),
        Range::Rule("(0, 360] degrees; must agree with the log's within 0.01°"),
        "Field of view: the angle from the first beam to the last.",
    ),
    LOG_BEAMS,
    key(
        E,
        "log.no_return_at",
        "number",
        Dflt::Text("none (no limit)"),
        Range::Rule("(0, 1e6] m"),
        "Readings at or beyond this range are no return.",
    ),
    key(
        E,
        "log.holdout_fraction",
        "number",
        Dflt::Real(b::HOLDOUT_FRACTION),
        Range::Rule("(0, 1)"),
        "The last fraction of the log (in time) is held out for testing.",
    ),
    LOG_MAX_GAP_FACTOR,
    key(
        E,
        "log.laser",
        "string",
        Dflt::Text("the one of FLASER and ROBOTLASER1 the log has"),
        Range::Choice(&["FLASER", "RLASER", "ROBOTLASER1", "RAWLASER1"]),
        "CARMEN only: the laser message that carries the scans.",
    ),
    key(
        E,
        "log.pose_from",
        "string",
        Dflt::Text("\"laser\" when the laser line has a pose, else \"ODOM\""),
        Range::Choice(&["laser", "ODOM"]),
        "CARMEN only: where the scans' poses come from.",
    ),
    key(
        E,
        "log.scan_topic",
        "string",
        Dflt::Str("/scan"),
        Range::Rule("a topic name starting with /"),
        "ROS 2 bags only: the sensor_msgs/msg/LaserScan topic.",
    ),
    key(
        E,
        "log.odom_topic",
        "string",
        Dflt::Str("/odom"),
        Range::Rule("a topic name starting with /"),
        "ROS 2 bags only: the nav_msgs/msg/Odometry topic (used when the bag has it).",
    ),
    key(
        E,
        "log.cmd_topic",
        "string",
        Dflt::Str("/cmd_vel"),
        Range::Rule("a topic name; \"\" ignores the commands"),
        "ROS 2 bags only: the Twist (or TwistStamped) command topic.",
    ),
    key(
        E,
        "log.odom_motion",
        "string",
        Dflt::Str("pose"),
        Range::Choice(&["pose", "twist"]),
        "ROS 2 bags only: commands from the motion between poses, or the odometry's twist.",
    ),
    key(
        E,
        "log.period_s",
        "number",
        Dflt::Text("none (the log's time stamps)"),
        Range::Rule("(0, 3600] s; CARMEN and BreezySLAM, not with poses from ODOM lines"),
        "Seconds between scans, for a log with no usable time.",
    ),
    LOG_ERROR_CODES_BELOW_M,
    key(
        E,
        "odometry.model",
        "string",
        Dflt::Required,
        Range::Choice(&["unicycle", "differential-drive"]),
        "How odometry becomes commands: (v, ω) from poses, or wheel ticks.",
    ),
    key(
        E,
        "odometry.deadband",
        "[number, number]",
        Dflt::Text("from the data"),
        Range::Rule("each in [0, 1000] (m/s, rad/s or wheel m/s)"),
        "Deadbands of the two command components.",
    ),
    key(
        E,
        "odometry.ticks_per_turn",
        "number",
        Dflt::Text("required for a differential drive"),
        Range::Rule("(0, 1e9]"),
        "Differential drive: ticks per wheel turn.",
    ),
    key(
        E,
        "odometry.wheel_radius",
        "number",
        Dflt::Text("required for a differential drive"),
        Range::Rule("(0, 10] m"),
        "Differential drive: wheel radius.",
    ),
    key(
        E,
        "odometry.commands",
        "string",
        Dflt::Str("wheels"),
        Range::Choice(&["wheels", "twist"]),
        "Differential drive: signs of the wheel speeds, or of v and ω (needs axle).",
    ),
    key(
        E,
        "odometry.axle",
        "number",
        Dflt::Text("required with commands = \"twist\""),
        Range::Rule("(0, 100] m"),
        "Differential drive with commands = \"twist\": axle width.",
    ),
    ODOMETRY_MIN_PAIRS,
    ODOMETRY_SETTLE_PAIRS,
];
