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
    /// Scans dropped for a time before the previous scan's
    /// ([`super::clock`]).
    pub scans_time_back: u64,
    /// The line (text logs) or message (bags) of the first of them.
    pub first_time_back: Option<u64>,
    /// Odometry messages dropped for a time before the previous one's.
    pub odometry_time_back: u64,
    /// Steps between consecutive scans as read.
    pub time_steps: u64,
    /// Of them, the steps that do not go forward in time (≤ 0 s).
    pub time_steps_not_forward: u64,
    /// `log.period_s`, when the scans were taken as evenly spaced at it.
    pub period_s: Option<f64>,
    /// Readings in the sensor's error-code band (`log.error_codes_below_m`),
    /// taken as no return.
    pub error_codes: u64,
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

    /// Whether the log has no usable time: more than half of the steps
    /// between consecutive scans do not go forward, and no period was
    /// given to replace the times.
    pub fn time_unusable(&self) -> bool {
        self.period_s.is_none()
            && self.time_steps > 0
            && 2 * self.time_steps_not_forward > self.time_steps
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
