//! ROS 2 bags: scans from a `sensor_msgs/msg/LaserScan` topic, poses (or
//! twists) from a `nav_msgs/msg/Odometry` topic, commands as sent from a
//! `geometry_msgs/msg/Twist` (or `TwistStamped`) topic when the bag has
//! one.
//!
//! Messages are read in storage order (the order they were recorded).
//! Scans and odometry are timed by their header stamps (a stamp never set,
//! 0, takes the bag's receive time); each scan takes the odometry
//! interpolated at its stamp ([`super::pairing`]). A command is in effect
//! from when it was recorded until the next: each scan takes the last
//! command recorded before it, and the pair (scan k, scan k + 1) is
//! learned with scan k's command. Scans before the first command are
//! skipped and counted.

use super::clock::ScanClock;
use super::pairing::{Odo, Take, Track};
use super::{MAX_BEAMS, Odometry, ReadError, ReadReport, Scan, TopicUse};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::rc::Rc;

pub mod cdr;
pub mod mcap_file;
pub mod metadata;
pub mod msgs;
pub mod sqlite_file;

use metadata::Storage;
use msgs::{LASER_SCAN, ODOMETRY, TWIST, TWIST_STAMPED};

/// A topic of a bag.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Topic {
    /// Name.
    pub name: String,
    /// Message type.
    pub type_name: String,
}

/// What the odometry topic gives the scans.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OdomMotion {
    /// Poses: a pair's command is inferred from the motion between them.
    #[default]
    Pose,
    /// Twists: a pair's command is the twist at its first scan.
    Twist,
}

/// The topics to read (`None`: the default name, used when the bag has it,
/// except the scans', which must be there).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Topics {
    /// `log.scan_topic` (default `/scan`).
    pub scan: Option<String>,
    /// `log.odom_topic` (default `/odom`).
    pub odom: Option<String>,
    /// `log.cmd_topic` (default `/cmd_vel`; `""`: no commands).
    pub cmd: Option<String>,
    /// `log.odom_motion`.
    pub odom_motion: OdomMotion,
}

/// Default `log.scan_topic`.
pub const DEFAULT_SCAN_TOPIC: &str = "/scan";
/// Default `log.odom_topic`.
pub const DEFAULT_ODOM_TOPIC: &str = "/odom";
/// Default `log.cmd_topic`.
pub const DEFAULT_CMD_TOPIC: &str = "/cmd_vel";

/// One message from a storage file; `data` only for the topics wanted.
pub struct Raw {
    /// Topic.
    pub topic: Rc<str>,
    /// Its message type.
    pub type_name: Rc<str>,
    /// Its serialisation ("cdr").
    pub encoding: Rc<str>,
    /// When the bag recorded it, ns.
    pub log_time: u64,
    /// The serialised message.
    pub data: Option<Vec<u8>>,
}

/// A storage's messages, in order.
pub trait Source {
    /// The next message, `None` at the end.
    fn next_message(&mut self) -> Option<Result<Raw, ReadError>>;
}

/// The topics chosen and their types.
#[derive(Clone, Debug)]
struct Chosen {
    scan: Topic,
    odom: Option<Topic>,
    cmd: Option<Topic>,
}

fn listing(topics: &[Topic]) -> String {
    if topics.is_empty() {
        return "(no topics)".into();
    }
    topics
        .iter()
        .map(|t| format!("{} ({})", t.name, t.type_name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Pick one role's topic: `given` must be there with one of `types`; the
/// default is used when there.
fn pick(
    topics: &[Topic],
    key: &str,
    given: Option<&str>,
    default: &str,
    types: &[&str],
) -> Result<Option<Topic>, String> {
    let name = given.unwrap_or(default);
    if name.is_empty() {
        return Ok(None);
    }
    match topics.iter().find(|t| t.name == name) {
        Some(t) if types.contains(&t.type_name.as_str()) => Ok(Some(t.clone())),
        Some(t) => Err(format!(
            "log.{key} = \"{name}\" has type {}, not {}; the bag's topics: {}",
            t.type_name,
            types.join(" or "),
            listing(topics)
        )),
        None if given.is_some() || key == "scan_topic" => Err(format!(
            "log.{key} = \"{name}\"{}: the bag has no such topic; its topics: {}",
            if given.is_none() {
                " (the default)"
            } else {
                ""
            },
            listing(topics)
        )),
        None => Ok(None),
    }
}

fn choose(topics: &[Topic], want: &Topics) -> Result<Chosen, String> {
    let scan = pick(
        topics,
        "scan_topic",
        want.scan.as_deref(),
        DEFAULT_SCAN_TOPIC,
        &[LASER_SCAN],
    )?
    .expect("the scan topic is required");
    let odom = pick(
        topics,
        "odom_topic",
        want.odom.as_deref(),
        DEFAULT_ODOM_TOPIC,
        &[ODOMETRY],
    )?;
    let cmd = pick(
        topics,
        "cmd_topic",
        want.cmd.as_deref(),
        DEFAULT_CMD_TOPIC,
        &[TWIST, TWIST_STAMPED],
    )?;
    if odom.is_none() && cmd.is_none() {
        return Err(format!(
            "no motion: the bag has neither odometry (log.odom_topic, {ODOMETRY}) nor commands (log.cmd_topic, {TWIST}); its topics: {}",
            listing(topics)
        ));
    }
    if want.odom_motion == OdomMotion::Twist && odom.is_none() {
        return Err("log.odom_motion = \"twist\" needs an odometry topic (log.odom_topic)".into());
    }
    if let (OdomMotion::Twist, Some(c)) = (want.odom_motion, &cmd) {
        return Err(format!(
            "log.odom_motion = \"twist\" and commands as sent on {}: choose one (log.cmd_topic = \"\" ignores the commands)",
            c.name
        ));
    }
    Ok(Chosen { scan, odom, cmd })
}

/// Streams the scans of a ROS 2 bag (see the module doc).
pub struct BagReader {
    file: PathBuf,
    source: Box<dyn Source>,
    chosen: Chosen,
    track: Option<Track>,
    cmd: Option<[f64; 2]>,
    beams: Option<usize>,
    beams_given: bool,
    no_return_at: f32,
    error_below: f32,
    angles: Option<([f32; 2], u64)>,
    clock: ScanClock,
    index: u64,
    done: bool,
    report: ReadReport,
}

impl BagReader {
    /// Open the bag at `path` (a rosbag2 directory, an `.mcap` or a
    /// `.db3` file) and choose its topics. `beams`, if given, is the beam
    /// count every scan must have.
    pub fn open(
        path: &Path,
        want: &Topics,
        beams: Option<usize>,
        no_return_at: f32,
    ) -> Result<Self, ReadError> {
        let layout = metadata::layout(path)?;
        let topics = match (&layout.topics, layout.storage) {
            (Some(t), _) => t.clone(),
            (None, Storage::Mcap) => mcap_file::McapSource::topics(&layout.files)?,
            (None, Storage::Sqlite3) => sqlite_file::SqliteSource::topics(&layout.files)?,
        };
        let chosen = choose(&topics, want).map_err(|message| ReadError::Bag {
            file: path.to_path_buf(),
            at: "topics".into(),
            message,
        })?;
        let wanted: BTreeSet<String> = [
            Some(&chosen.scan),
            chosen.odom.as_ref(),
            chosen.cmd.as_ref(),
        ]
        .into_iter()
        .flatten()
        .map(|t| t.name.clone())
        .collect();
        let source: Box<dyn Source> = match layout.storage {
            Storage::Mcap => Box::new(mcap_file::McapSource::new(&layout.files, wanted)),
            Storage::Sqlite3 => Box::new(sqlite_file::SqliteSource::new(&layout.files, wanted)),
        };
        let take = match want.odom_motion {
            OdomMotion::Pose => Take::Pose,
            OdomMotion::Twist => Take::PoseAndTwist,
        };
        let mut report = ReadReport::default();
        let roles = [
            ("scans", Some(&chosen.scan)),
            ("odometry", chosen.odom.as_ref()),
            ("commands", chosen.cmd.as_ref()),
        ];
        for (role, t) in roles {
            if let Some(t) = t {
                report.topics.push(TopicUse {
                    role,
                    topic: t.name.clone(),
                    message_type: t.type_name.clone(),
                    messages: 0,
                });
            }
        }
        report.commands_from = match (&chosen.cmd, &chosen.odom) {
            (Some(c), _) => format!("as sent on {} ({})", c.name, c.type_name),
            (None, Some(o)) if take == Take::PoseAndTwist => {
                format!("odometry twists on {}", o.name)
            }
            (None, Some(o)) => format!("inferred from odometry poses on {}", o.name),
            (None, None) => unreachable!("choose requires odometry or commands"),
        };
        Ok(BagReader {
            file: path.to_path_buf(),
            source,
            track: chosen.odom.is_some().then(|| Track::new(take)),
            chosen,
            cmd: None,
            beams,
            beams_given: beams.is_some(),
            no_return_at,
            error_below: 0.0,
            angles: None,
            clock: ScanClock::new(None),
            index: 0,
            done: false,
            report,
        })
    }

    /// Readings in `(0, below)` metres are the sensor's error codes, not
    /// ranges: no return, counted in the report (0: none).
    pub fn error_codes_below(mut self, below: f32) -> Self {
        self.error_below = below;
        self
    }

    /// What was read so far: complete once the reader returned `None`.
    pub fn report(&self) -> &ReadReport {
        &self.report
    }

    fn err(&self, topic: &str, message: String) -> ReadError {
        ReadError::Bag {
            file: self.file.clone(),
            at: format!("message {} on {topic}", self.index),
            message,
        }
    }

    fn role_count(&mut self, role: &str) {
        if let Some(t) = self.report.topics.iter_mut().find(|t| t.role == role) {
            t.messages += 1;
        }
    }

    /// One message: a scan out now (`Some`), or taken in.
    fn take(&mut self, m: Raw) -> Result<Option<Scan>, ReadError> {
        let Some(data) = m.data else {
            self.report.count_skipped(&m.topic);
            return Ok(None);
        };
        if &*m.encoding != "cdr" {
            return Err(self.err(
                &m.topic,
                format!("serialization \"{}\": only CDR is read", m.encoding),
            ));
        }
        if &*m.type_name == "(no schema)" {
            return Err(self.err(&m.topic, "its channel has no schema (message type)".into()));
        }
        self.report.count_read(&m.topic);
        let log_t = m.log_time as f64 * 1e-9;
        let topic = m.topic.clone();
        if *m.topic == *self.chosen.scan.name {
            self.role_count("scans");
            return self.scan(&data, log_t).map_err(|e| self.err(&topic, e));
        }
        if self
            .chosen
            .odom
            .as_ref()
            .is_some_and(|t| *t.name == *m.topic)
        {
            self.role_count("odometry");
            let o = msgs::Odom::decode(&data).map_err(|e| self.err(&topic, e))?;
            let odo = Odo {
                t: o.stamp.unwrap_or(log_t),
                pose: o.pose,
                twist: o.twist,
            };
            let track = self.track.as_mut().expect("odometry has a track");
            track.odometry(odo).map_err(|e| self.err(&topic, e))?;
            return Ok(None);
        }
        self.role_count("commands");
        let stamped = &*m.type_name == TWIST_STAMPED;
        self.cmd = Some(msgs::command(&data, stamped).map_err(|e| self.err(&topic, e))?);
        Ok(None)
    }

    /// A `LaserScan`: checked, its ranges marked, then out or waiting for
    /// the odometry after it.
    fn scan(&mut self, data: &[u8], log_t: f64) -> Result<Option<Scan>, String> {
        let m = msgs::LaserScan::decode(data)?;
        let n = m.ranges.len();
        if !(1..=MAX_BEAMS).contains(&n) {
            return Err(format!("{n} ranges: a scan has 1 to {MAX_BEAMS}"));
        }
        match self.beams {
            Some(b) if b != n && self.beams_given => {
                return Err(format!("the bag's scans have {n} beams; log.beams = {b}"));
            }
            Some(b) if b != n => {
                return Err(format!("{n} beams where the bag's earlier scans have {b}"));
            }
            _ => self.beams = Some(n),
        }
        self.check_angles(&m)?;
        let lo = if m.range_min.is_finite() {
            m.range_min
        } else {
            0.0
        };
        let hi = if m.range_max.is_nan() {
            f32::INFINITY
        } else {
            m.range_max
        };
        let codes = m
            .ranges
            .iter()
            .filter(|&&r| r > 0.0 && r < self.error_below)
            .count();
        self.report.error_codes += codes as u64;
        let ranges = m
            .ranges
            .iter()
            .map(|&r| {
                let ok = r.is_finite()
                    && r > 0.0
                    && r >= lo
                    && r <= hi
                    && r < self.no_return_at
                    && r >= self.error_below;
                if ok { r } else { f32::NAN }
            })
            .collect();
        let s = Scan {
            line: self.index,
            t: m.stamp.unwrap_or(log_t),
            ranges,
            odometry: Odometry::None,
            velocity: self.cmd,
        };
        if self.chosen.cmd.is_some() && self.cmd.is_none() {
            self.report.scans_without_motion += 1;
            return Ok(None);
        }
        match self.track.as_mut() {
            Some(t) => t.scan(s).map(|_| None),
            None => Ok(Some(s)),
        }
    }

    fn check_angles(&mut self, m: &msgs::LaserScan) -> Result<(), String> {
        let a = [m.angle_min, m.angle_max];
        if !(a[0].is_finite() && a[1].is_finite() && a[1] > a[0]) {
            return Err(format!(
                "angle_min {} and angle_max {}: finite, with angle_min < angle_max",
                a[0], a[1]
            ));
        }
        match self.angles {
            None => {
                self.angles = Some((a, self.index));
                self.report.angles = Some([a[0] as f64, a[1] as f64]);
                Ok(())
            }
            Some((b, _)) if b == a => Ok(()),
            Some((b, at)) => Err(format!(
                "angles {} to {} rad, where the scans before (from message {at}) span {} to {}; a bag's scans must share their angles",
                a[0], a[1], b[0], b[1]
            )),
        }
    }

    /// The scan with its time, or `None` when dropped for going back in
    /// time ([`super::clock`]).
    fn in_time_order(&mut self, s: Scan) -> Option<Scan> {
        self.clock.admit(s, &mut self.report)
    }

    fn finish(&mut self) {
        if let Some(t) = self.track.as_mut() {
            t.finish();
            self.report.scans_without_motion += t.skipped;
            self.report.odometry_time_back += t.odometry_back;
        }
    }
}

impl Iterator for BagReader {
    type Item = Result<Scan, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.track.as_mut().and_then(|t| t.pop()) {
                match self.in_time_order(s) {
                    Some(s) => return Some(Ok(s)),
                    None => continue,
                }
            }
            if self.done {
                return None;
            }
            let r = match self.source.next_message() {
                None => {
                    self.done = true;
                    self.finish();
                    continue;
                }
                Some(Err(e)) => Err(e),
                Some(Ok(m)) => {
                    self.index += 1;
                    self.take(m)
                }
            };
            match r.map(|s| s.and_then(|s| self.in_time_order(s))) {
                Ok(Some(s)) => return Some(Ok(s)),
                Ok(None) => continue,
                Err(e) => {
                    self.done = true;
                    self.track = None;
                    return Some(Err(e));
                }
            }
        }
    }
}
