//! Readers for real robot logs, streamed line by line in constant memory:
//! CARMEN (`FLASER`, `ROBOTLASER1`, `ODOM`) and the BreezySLAM `.dat`
//! format. Every malformed line is an error that names the file and the
//! line: a wrong beam count, a non-numeric field, a truncated line.
//!
//! # Invalid readings
//! A reading that is not a finite number, is ≤ 0, or is at least
//! `no_return_at` is *invalid* and becomes `NaN`. The population code gives
//! an invalid reading no activation at all, so a no-return beam never looks
//! like an obstacle at maximum range.

use crate::bounded::{BoundedError, Lines, MAX_LINE_BYTES, open_regular};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// The most beams a scan may have (a count above it is a damaged line).
pub const MAX_BEAMS: usize = 100_000;

/// Odometry attached to a scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Odometry {
    /// A pose (x, y in metres, heading in radians).
    Pose([f64; 3]),
    /// Cumulative wheel ticks (left, right).
    Ticks([f64; 2]),
}

/// One scan of a real log.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// 1-based line number.
    pub line: u64,
    /// Time, seconds.
    pub t: f64,
    /// Ranges in metres; invalid readings are NaN.
    pub ranges: Vec<f32>,
    /// Odometry at the scan.
    pub odometry: Odometry,
}

/// A log format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// CARMEN text log.
    Carmen,
    /// BreezySLAM `.dat`: `timestamp_us unused left_ticks right_ticks
    /// <20 unused> r_1 .. r_n` (millimetres).
    BreezySlam,
}

/// A log reading error: the file, the line, what is wrong.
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
}

/// Which CARMEN laser message carries the scans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Laser {
    /// `FLASER` (front laser, with the robot pose).
    Flaser,
    /// `ROBOTLASER1`.
    RobotLaser1,
}

impl Laser {
    /// The message name, as in the log and in `log.laser`.
    pub fn name(self) -> &'static str {
        match self {
            Laser::Flaser => "FLASER",
            Laser::RobotLaser1 => "ROBOTLASER1",
        }
    }
}

/// Streams the scans of a log.
///
/// Valid time stamps are finite and never decrease from one scan to the
/// next (equal stamps are allowed; the experiment drops such a pair). A
/// CARMEN log must carry its scans in one laser message type: a log with
/// both `FLASER` and `ROBOTLASER1` lines (two messages per scan) is refused
/// unless [`Reader::laser`] chooses one.
pub struct Reader<R: BufRead> {
    file: PathBuf,
    lines: Lines<R>,
    format: Format,
    beams: Option<usize>,
    beams_given: bool,
    no_return_at: f32,
    line: u64,
    done: bool,
    laser: Option<Laser>,
    laser_seen: Option<(Laser, u64)>,
    prev_t: Option<(f64, u64)>,
}

impl Reader<BufReader<std::fs::File>> {
    /// Open a log file.
    pub fn open(
        path: &Path,
        format: Format,
        beams: Option<usize>,
        no_return_at: f32,
    ) -> Result<Self, ReadError> {
        let f = open_regular(path).map_err(|cause| ReadError::Io {
            file: path.to_path_buf(),
            cause,
        })?;
        Ok(Reader::new(
            path,
            BufReader::new(f),
            format,
            beams,
            no_return_at,
        ))
    }
}

impl<R: BufRead> Reader<R> {
    /// Read from any buffered source; `file` names it in errors. `beams`,
    /// if given, is the beam count every scan must have (else the first
    /// scan sets it).
    pub fn new(file: &Path, r: R, format: Format, beams: Option<usize>, no_return_at: f32) -> Self {
        Reader {
            file: file.to_path_buf(),
            lines: Lines::new(r, MAX_LINE_BYTES),
            format,
            beams,
            beams_given: beams.is_some(),
            no_return_at,
            line: 0,
            done: false,
            laser: None,
            laser_seen: None,
            prev_t: None,
        }
    }

    /// Read the scans of this CARMEN laser message only (`None`: the one
    /// message type the log has), skipping the other.
    pub fn laser(mut self, laser: Option<Laser>) -> Self {
        self.laser = laser;
        self
    }

    /// Whether a line of laser message `kind` is read (`false`: skipped,
    /// another message type was chosen), or an error when the log mixes
    /// laser message types and none was chosen.
    fn use_laser(&mut self, kind: Laser) -> Result<bool, ReadError> {
        if let Some(want) = self.laser {
            return Ok(want == kind);
        }
        match self.laser_seen {
            None => {
                self.laser_seen = Some((kind, self.line));
                Ok(true)
            }
            Some((k, _)) if k == kind => Ok(true),
            Some((k, first)) => Err(self.err(format!(
                "a {} message after {} messages (first at line {first}): the log has two laser messages per scan; choose one with log.laser = \"{}\" or \"{}\"",
                kind.name(),
                k.name(),
                k.name(),
                kind.name()
            ))),
        }
    }

    fn err(&self, message: String) -> ReadError {
        ReadError::Line {
            file: self.file.clone(),
            line: self.line,
            message,
        }
    }

    fn num(&self, tok: Option<&str>, what: &str) -> Result<f64, ReadError> {
        let tok = tok.ok_or_else(|| self.err(format!("line ends before {what} (truncated?)")))?;
        tok.parse::<f64>()
            .map_err(|_| self.err(format!("{what}: \"{tok}\" is not a number")))
    }

    fn check_beams(&mut self, n: usize) -> Result<(), ReadError> {
        match self.beams {
            Some(b) if b != n && self.beams_given => {
                Err(self.err(format!("the log's scans have {n} beams; log.beams = {b}")))
            }
            Some(b) if b != n => {
                Err(self.err(format!("{n} beams where the log's earlier scans have {b}")))
            }
            Some(_) => Ok(()),
            None => {
                self.beams = Some(n);
                Ok(())
            }
        }
    }

    /// A beam count (named `what`) followed by that many ranges in metres.
    /// `after`: the fields that must follow the ranges (the line is
    /// refused before the ranges are read when it is too short for them).
    fn counted_ranges<'a>(
        &mut self,
        it: &mut (impl Iterator<Item = &'a str> + Clone),
        what: &str,
        message: &str,
        after: usize,
    ) -> Result<(usize, Vec<f32>), ReadError> {
        let n = self.num(it.next(), what)?;
        if !(n >= 1.0 && n.fract() == 0.0 && n <= MAX_BEAMS as f64) {
            return Err(self.err(format!("{what} {n} is not an integer in [1, {MAX_BEAMS}]")));
        }
        let n = n as usize;
        let rest = it.clone().count();
        if rest < n + after {
            return Err(self.err(format!(
                "{message} announces {n} ranges but has only {} values (before the {after} fields that follow the ranges; truncated line?)",
                rest.saturating_sub(after)
            )));
        }
        self.check_beams(n)?;
        let mut ranges = Vec::with_capacity(n);
        for i in 0..n {
            let v = self.num(it.next(), &format!("range {i}"))?;
            ranges.push(self.range(v, 1.0));
        }
        Ok((n, ranges))
    }

    fn range(&self, v: f64, scale: f64) -> f32 {
        let r = (v * scale) as f32;
        if r.is_finite() && r > 0.0 && r < self.no_return_at {
            r
        } else {
            f32::NAN
        }
    }

    /// Refuse a scan whose time is before the previous scan's.
    fn in_time_order(&mut self, s: Scan) -> Result<Scan, ReadError> {
        if let Some((t, line)) = self.prev_t
            && s.t < t
        {
            return Err(self.err(format!(
                "time {} is before the previous scan's {t} (line {line}); a log's time stamps must not decrease",
                s.t
            )));
        }
        self.prev_t = Some((s.t, s.line));
        Ok(s)
    }
}

impl<R: BufRead> Iterator for Reader<R> {
    type Item = Result<Scan, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        loop {
            let text = match self.lines.next()? {
                Ok(t) => t,
                Err(cause) => {
                    self.done = true;
                    return Some(Err(ReadError::Io {
                        file: self.file.clone(),
                        cause,
                    }));
                }
            };
            self.line += 1;
            let r = match self.format {
                Format::Carmen => self.parse_carmen(&text),
                Format::BreezySlam => self.parse_breezy(&text),
            };
            let r = r.and_then(|s| match s {
                Some(s) => self.in_time_order(s).map(Some),
                None => Ok(None),
            });
            match r {
                Ok(Some(s)) => return Some(Ok(s)),
                Ok(None) => continue,
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            }
        }
    }
}

mod breezyslam;
mod carmen;
#[cfg(test)]
mod tests;
