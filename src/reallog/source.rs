//! One opener for every log format: a [`LogSource`] says what to read, a
//! [`LogReader`] streams its scans and reports what it read.

use super::rosbag2::{BagReader, Topics};
use super::{Format, Laser, PoseFrom, ReadError, ReadReport, Reader, Scan};
use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;

/// What to read from a log: the checked `[log]` section.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSource {
    /// The log file (or a rosbag2 directory).
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// CARMEN: the laser message that carries the scans.
    pub laser: Option<Laser>,
    /// CARMEN: where the scans' poses come from.
    pub pose_from: Option<PoseFrom>,
    /// Beams every scan must have (`None`: the first scan's count).
    pub beams: Option<usize>,
    /// Readings at or beyond this range (m) are "no return".
    pub no_return_at: f32,
    /// ROS 2 bags: the topics.
    pub topics: Topics,
    /// Text logs: take the scans as evenly spaced at this period (s)
    /// instead of their own times.
    pub period_s: Option<f64>,
    /// Readings in `(0, this)` metres are the sensor's error codes: no
    /// return, counted (0: none).
    pub error_codes_below: f32,
}

/// The scans of a log of any format.
pub enum LogReader {
    /// A CARMEN or BreezySLAM text log.
    Text(Box<Reader<BufReader<File>>>),
    /// A ROS 2 bag.
    Bag(Box<BagReader>),
}

impl LogReader {
    /// Open the log `s` names.
    pub fn open(s: &LogSource) -> Result<Self, ReadError> {
        Ok(match s.format {
            Format::Rosbag2 => LogReader::Bag(Box::new(
                BagReader::open(&s.path, &s.topics, s.beams, s.no_return_at)?
                    .error_codes_below(s.error_codes_below),
            )),
            f => LogReader::Text(Box::new(
                Reader::open(&s.path, f, s.beams, s.no_return_at)?
                    .laser(s.laser)
                    .pose_from(s.pose_from)
                    .period(s.period_s)
                    .error_codes_below(s.error_codes_below),
            )),
        })
    }

    /// What was read so far: complete once the reader returned `None`.
    pub fn report(&self) -> &ReadReport {
        match self {
            LogReader::Text(r) => r.report(),
            LogReader::Bag(r) => r.report(),
        }
    }
}

impl Iterator for LogReader {
    type Item = Result<Scan, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            LogReader::Text(r) => r.next(),
            LogReader::Bag(r) => r.next(),
        }
    }
}
