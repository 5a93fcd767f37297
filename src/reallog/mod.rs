//! Readers for real robot logs, streamed in constant memory: CARMEN text
//! logs (any of them: the message types not used are skipped and
//! counted), the BreezySLAM `.dat` format, and ROS 2 bags (rosbag2
//! directories with MCAP or SQLite3 storage, or a bare `.mcap` file).
//! Every malformed line or record is an error that names the file and the
//! line (text logs) or the message (bags).
//!
//! # Invalid readings
//! A reading that is not a finite number, is ≤ 0, is in the sensor's
//! error-code band `(0, error_codes_below)` (a Hokuyo URG's values under
//! 20 mm are error codes, not ranges; counted), or is at least
//! `no_return_at` is *invalid* and becomes `NaN`; so is a ROS reading
//! outside the scan's `[range_min, range_max]` (REP 117: ±inf and NaN are
//! no return).
//!
//! # Time
//! A scan whose time is before the previous scan's is dropped and
//! counted, and so is odometry that goes back in time; a log with no
//! usable time is recognised and its scans can be taken as evenly spaced
//! ([`clock`]). The population code gives an invalid reading no activation
//! at all, so a no-return beam never looks like an obstacle at maximum
//! range.
//!
//! # Odometry between scans
//! When the poses come from another message than the scans (CARMEN `ODOM`
//! lines, a ROS `nav_msgs/msg/Odometry` topic), each scan takes the pose
//! interpolated at its time stamp between the odometry just before and
//! just after it ([`pairing`]); a scan before the first or after the last
//! odometry is skipped and counted.

use crate::bounded::BoundedError;
use std::path::PathBuf;

pub mod clock;
pub mod pairing;
pub mod report;
pub mod rosbag2;
pub mod source;
mod text;

mod breezyslam;
mod carmen;
#[cfg(test)]
mod tests;

pub use report::{ReadReport, TopicUse};
pub use source::{LogReader, LogSource};
pub use text::Reader;

/// The most beams a scan may have (a count above it is a damaged line).
pub const MAX_BEAMS: usize = 100_000;

/// Odometry attached to a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Odometry {
    /// A pose (x, y in metres, heading in radians).
    Pose([f64; 3]),
    /// Cumulative wheel ticks (left, right).
    Ticks([f64; 2]),
    /// None: the log's commands come as sent (a ROS 2 bag with a command
    /// topic and no odometry topic), so no pose is known.
    None,
}

/// One scan of a real log.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Where it is: the 1-based line of a text log, or the 1-based message
    /// of a ROS 2 bag (all topics counted, in storage order).
    pub line: u64,
    /// Time, seconds.
    pub t: f64,
    /// Ranges in metres; invalid readings are NaN.
    pub ranges: Vec<f32>,
    /// Odometry at the scan.
    pub odometry: Odometry,
    /// The robot's velocity `(v m/s, ω rad/s)` in effect from this scan
    /// on, when the log has it: the command last sent before the scan (a
    /// ROS 2 command topic), or the odometry's twist at the scan when
    /// chosen (`log.odom_motion = "twist"`). `None`: the command of a
    /// pair of scans is inferred from their odometry.
    pub velocity: Option<[f64; 2]>,
}

/// A log format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// CARMEN text log.
    Carmen,
    /// BreezySLAM `.dat`: `timestamp_us unused left_ticks right_ticks
    /// <20 unused> r_1 .. r_n` (millimetres).
    BreezySlam,
    /// ROS 2 bag: a rosbag2 directory (`metadata.yaml` and MCAP or
    /// SQLite3 storage), a bare `.mcap` file or a `.db3` file.
    Rosbag2,
}

/// A log reading error: the file, the line or message, what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// I/O, not a regular file, a line too long or not UTF-8 (the cause
    /// is in the message once, not repeated as a `source`).
    #[error("{file}: {cause}")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        cause: BoundedError,
    },
    /// A malformed line.
    #[error("{file}:{line}: {message}")]
    Line {
        /// File.
        file: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A malformed bag, or one message of it (`at` says which: "message
    /// 17 on /scan", "metadata.yaml", "topics").
    #[error("{file}: {at}: {message}")]
    Bag {
        /// File.
        file: PathBuf,
        /// Where in the file.
        at: String,
        /// What is wrong.
        message: String,
    },
}

/// Which CARMEN laser message carries the scans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Laser {
    /// `FLASER` (front laser, with the robot pose).
    Flaser,
    /// `RLASER` (rear laser, with the robot pose).
    Rlaser,
    /// `ROBOTLASER1` (angles, ranges, remissions, laser and robot pose).
    RobotLaser1,
    /// `RAWLASER1` (angles, ranges, remissions; no pose: the poses come
    /// from `ODOM` lines).
    RawLaser1,
}

impl Laser {
    /// Every laser message, in the order of `log.laser`'s valid values.
    pub const ALL: [Laser; 4] = [
        Laser::Flaser,
        Laser::Rlaser,
        Laser::RobotLaser1,
        Laser::RawLaser1,
    ];

    /// The message name, as in the log and in `log.laser`.
    pub fn name(self) -> &'static str {
        match self {
            Laser::Flaser => "FLASER",
            Laser::Rlaser => "RLASER",
            Laser::RobotLaser1 => "ROBOTLASER1",
            Laser::RawLaser1 => "RAWLASER1",
        }
    }

    /// The laser message named `name`.
    pub fn from_name(name: &str) -> Option<Laser> {
        Laser::ALL.into_iter().find(|l| l.name() == name)
    }

    /// Whether its lines carry the robot's pose (else it comes from `ODOM`).
    pub fn has_pose(self) -> bool {
        self != Laser::RawLaser1
    }

    /// Whether it carries the scans of a log that does not choose
    /// (`log.laser` left out): `FLASER` and `ROBOTLASER1`; the rear laser
    /// and the raw laser only when chosen.
    pub fn by_default(self) -> bool {
        matches!(self, Laser::Flaser | Laser::RobotLaser1)
    }
}

/// Where a CARMEN scan's pose comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseFrom {
    /// The laser line's own robot pose.
    Laser,
    /// `ODOM` lines, interpolated at the scan's time.
    Odom,
}
