//! What a reader read: the message types (CARMEN) or topics (ROS 2 bags)
//! used and skipped with their counts, the topics used for what, and the
//! scans' geometry as detected.

use std::collections::BTreeMap;

/// A topic of a ROS 2 bag and what it was used for.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicUse {
    /// "scans", "odometry" or "commands".
    pub role: &'static str,
    /// Topic name.
    pub topic: String,
    /// Message type, e.g. `sensor_msgs/msg/LaserScan`.
    pub message_type: String,
    /// Messages read on it.
    pub messages: u64,
}

/// What a reader read, filled in as it streams.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadReport {
    /// Messages used, per CARMEN message type or bag topic.
    pub read: BTreeMap<String, u64>,
    /// Messages skipped (not used), per CARMEN message type or bag topic.
    pub skipped: BTreeMap<String, u64>,
    /// A bag's topics used, with their roles.
    pub topics: Vec<TopicUse>,
    /// The scans' angles of the first and last beam (radians), when the
    /// log carries them (ROBOTLASER1, RAWLASER1, LaserScan).
    pub angles: Option<[f64; 2]>,
    /// Scans skipped for having no odometry around them in time (before
    /// the first or after the last odometry message), or no command sent
    /// before them.
    pub scans_without_motion: u64,
    /// Where the pairs' commands come from, e.g. "inferred from odometry
    /// poses (FLASER)" or "as sent on /cmd_vel".
    pub commands_from: String,
}

impl ReadReport {
    /// Count one message of `kind` as read.
    pub fn count_read(&mut self, kind: &str) {
        count(&mut self.read, kind);
    }

    /// Count one message of `kind` as skipped.
    pub fn count_skipped(&mut self, kind: &str) {
        count(&mut self.skipped, kind);
    }

    /// The scans' field of view in degrees (last beam's angle minus the
    /// first's), when the log carries the angles.
    pub fn fov_deg(&self) -> Option<f64> {
        // to the f32 precision of a ROS scan's angles: 180°, not 180.000005°
        self.angles
            .map(|[a, b]| ((b - a) as f32).to_degrees() as f64)
    }
}

fn count(m: &mut BTreeMap<String, u64>, kind: &str) {
    // no allocation per message once the kind is known
    if let Some(n) = m.get_mut(kind) {
        *n += 1;
    } else {
        m.insert(kind.to_string(), 1);
    }
}
