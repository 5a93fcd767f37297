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

    fn parse_carmen(&mut self, text: &str) -> Result<Option<Scan>, ReadError> {
        let mut it = text.split_whitespace();
        let Some(kind) = it.next() else {
            return Ok(None);
        };
        match kind {
            "FLASER" => {
                if !self.use_laser(Laser::Flaser)? {
                    return Ok(None);
                }
                // x y theta odom_x odom_y odom_theta ipc_timestamp host
                // logger_timestamp
                let (n, ranges) = self.counted_ranges(&mut it, "beam count", "FLASER", 9)?;
                let x = self.num(it.next(), "x")?;
                let y = self.num(it.next(), "y")?;
                let th = self.num(it.next(), "theta")?;
                for w in ["odom_x", "odom_y", "odom_theta"] {
                    self.num(it.next(), w)?;
                }
                let t = self.num(it.next(), "ipc_timestamp")?;
                if it.next().is_none() || it.next().is_none() {
                    return Err(
                        self.err("line ends before host and logger_timestamp (truncated?)".into())
                    );
                }
                if it.next().is_some() {
                    return Err(
                        self.err(format!("more fields than a FLASER line with {n} beams has"))
                    );
                }
                if !(x.is_finite() && y.is_finite() && th.is_finite() && t.is_finite()) {
                    return Err(self.err("pose or time is not finite".into()));
                }
                Ok(Some(Scan {
                    line: self.line,
                    t,
                    ranges,
                    odometry: Odometry::Pose([x, y, th]),
                }))
            }
            "ROBOTLASER1" => {
                if !self.use_laser(Laser::RobotLaser1)? {
                    return Ok(None);
                }
                // laser_type start_angle fov resolution max_range accuracy
                // remission_mode num_readings [ranges] num_remissions
                // [remissions] laser_pose(3) robot_pose(3) tv rv fwd side
                // turn timestamp host logger_timestamp
                for w in [
                    "laser_type",
                    "start_angle",
                    "field_of_view",
                    "angular_resolution",
                    "maximum_range",
                    "accuracy",
                    "remission_mode",
                ] {
                    self.num(it.next(), w)?;
                }
                // num_remissions, 3 + 3 poses, 5 values, timestamp, host,
                // logger_timestamp (without remissions)
                let (_, ranges) =
                    self.counted_ranges(&mut it, "num_readings", "ROBOTLASER1", 15)?;
                let m = self.num(it.next(), "num_remissions")?;
                if !(m >= 0.0 && m.fract() == 0.0 && m <= 100_000.0) {
                    return Err(self.err(format!("num_remissions {m} is not an integer")));
                }
                for i in 0..m as usize {
                    self.num(it.next(), &format!("remission {i}"))?;
                }
                for w in ["laser_x", "laser_y", "laser_theta"] {
                    self.num(it.next(), w)?;
                }
                let x = self.num(it.next(), "robot_x")?;
                let y = self.num(it.next(), "robot_y")?;
                let th = self.num(it.next(), "robot_theta")?;
                for w in [
                    "tv",
                    "rv",
                    "forward_safety_dist",
                    "side_safety_dist",
                    "turn_axis",
                ] {
                    self.num(it.next(), w)?;
                }
                let t = self.num(it.next(), "timestamp")?;
                if it.next().is_none() || it.next().is_none() {
                    return Err(
                        self.err("line ends before host and logger_timestamp (truncated?)".into())
                    );
                }
                if !(x.is_finite() && y.is_finite() && th.is_finite() && t.is_finite()) {
                    return Err(self.err("pose or time is not finite".into()));
                }
                Ok(Some(Scan {
                    line: self.line,
                    t,
                    ranges,
                    odometry: Odometry::Pose([x, y, th]),
                }))
            }
            "ODOM" => {
                for w in ["x", "y", "theta", "tv", "rv", "accel", "timestamp"] {
                    self.num(it.next(), w)?;
                }
                if it.next().is_none() || it.next().is_none() {
                    return Err(
                        self.err("line ends before host and logger_timestamp (truncated?)".into())
                    );
                }
                Ok(None)
            }
            k if k.starts_with('#') => Ok(None),
            "PARAM" | "SYNC" | "RAWLASER1" | "RAWLASER2" | "RAWLASER3" | "RAWLASER4"
            | "ROBOTLASER0" | "ROBOTLASER2" | "RLASER" | "LASER3" | "LASER4" | "TRUEPOS"
            | "NMEAGGA" | "NMEARMC" => Ok(None),
            other => Err(self.err(format!(
                "unknown message \"{}\"",
                other.chars().take(20).collect::<String>()
            ))),
        }
    }

    fn parse_breezy(&mut self, text: &str) -> Result<Option<Scan>, ReadError> {
        // count before collecting: no allocation for a damaged line
        let n = text.split_whitespace().count();
        if n == 0 {
            return Ok(None);
        }
        const FIRST_RANGE: usize = 24;
        let beams = match self.beams {
            Some(b) => b,
            None => n.saturating_sub(FIRST_RANGE),
        };
        if beams == 0 || beams > MAX_BEAMS || n != FIRST_RANGE + beams {
            return Err(self.err(format!(
                "{n} fields where a scan of {beams} beams has {} (timestamp, 23 fields, ranges; at most {MAX_BEAMS} beams)",
                FIRST_RANGE + beams
            )));
        }
        let toks: Vec<&str> = text.split_whitespace().collect();
        self.check_beams(beams)?;
        let t_us = self.num(Some(toks[0]), "timestamp_us")?;
        self.num(Some(toks[1]), "field 1")?;
        let left = self.num(Some(toks[2]), "left_ticks")?;
        let right = self.num(Some(toks[3]), "right_ticks")?;
        if !(t_us.is_finite() && left.is_finite() && right.is_finite()) {
            return Err(self.err("timestamp or wheel ticks are not finite".into()));
        }
        for (i, tok) in toks[4..FIRST_RANGE].iter().enumerate() {
            self.num(Some(tok), &format!("field {}", i + 4))?;
        }
        let mut ranges = Vec::with_capacity(beams);
        for (i, tok) in toks[FIRST_RANGE..].iter().enumerate() {
            let v = self.num(Some(tok), &format!("range {i}"))?;
            ranges.push(self.range(v, 0.001));
        }
        Ok(Some(Scan {
            line: self.line,
            t: t_us * 1e-6,
            ranges,
            odometry: Odometry::Ticks([left, right]),
        }))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn flaser(n: usize) -> String {
        let r: Vec<String> = (0..n)
            .map(|i| format!("{:.2}", 1.0 + i as f64 * 0.1))
            .collect();
        format!(
            "FLASER {n} {} 1.0 2.0 0.5 1.0 2.0 0.5 100.25 host 100.3",
            r.join(" ")
        )
    }

    fn read(text: &str, f: Format) -> Vec<Result<Scan, ReadError>> {
        Reader::new(Path::new("t.log"), text.as_bytes(), f, None, 80.0).collect()
    }

    #[test]
    fn reads_flaser_and_marks_no_return() {
        let text = format!(
            "# comment\n{}\nODOM 1 2 0.5 0 0 0 100.2 host 100.2\n{}\n",
            flaser(3),
            flaser(3).replace("1.10", "81.91")
        );
        let scans: Vec<Scan> = read(&text, Format::Carmen)
            .into_iter()
            .map(|s| s.unwrap())
            .collect();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].ranges, vec![1.0, 1.1, 1.2]);
        assert!(scans[1].ranges[1].is_nan());
        assert_eq!(scans[0].odometry, Odometry::Pose([1.0, 2.0, 0.5]));
        assert_eq!(scans[1].line, 4);
        assert_eq!(scans[0].t, 100.25);
    }

    #[test]
    fn reads_breezyslam() {
        let fields: Vec<String> = (0..24).map(|i| i.to_string()).collect();
        let line = format!("5000000 1 {} 0 1500 0 2500", fields[3..24].join(" "))
            .replacen(" 3 ", " 9 ", 1);
        let scans: Vec<Scan> = read(&format!("{line}\n{line}\n"), Format::BreezySlam)
            .into_iter()
            .map(|s| s.unwrap())
            .collect();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].t, 5.0);
        // fields 24.. are the ranges in mm: 1500 0 2500
        assert_eq!(scans[0].ranges.len(), 3);
        assert_eq!(scans[0].ranges[0], 1.5);
        assert!(scans[0].ranges[1].is_nan());
        assert_eq!(scans[0].odometry, Odometry::Ticks([9.0, 4.0]));
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let good = flaser(4);
        let cases = [
            (
                format!("{good}\n{}\n", good.replacen("FLASER 4", "FLASER 5", 1)),
                2,
                "FLASER announces 5 ranges but has only 4 values",
            ),
            (
                format!("{good}\n{}\n", good.replacen("1.20", "x1.2", 1)),
                2,
                "not a number",
            ),
            (
                format!("{good}\n{}\n", &good[..good.len() - 20]),
                2,
                "FLASER announces 4 ranges but has only 1 values",
            ),
            (
                format!("{}\n", good.replacen("FLASER", "BOGUS", 1)),
                1,
                "unknown message",
            ),
        ];
        for (text, line, what) in cases {
            let e = read(&text, Format::Carmen)
                .into_iter()
                .find_map(|r| r.err())
                .expect("an error");
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("t.log:{line}:")) && msg.contains(what),
                "{msg}"
            );
        }
    }
}

#[cfg(test)]
mod hostile_tests {
    use super::*;

    fn first_error(text: &[u8], beams: Option<usize>) -> String {
        Reader::new(Path::new("t.log"), text, Format::Carmen, beams, 80.0)
            .find_map(|r| r.err())
            .expect("an error")
            .to_string()
    }

    fn flaser(t: f64) -> String {
        format!("FLASER 3 1.0 1.1 1.2 1.0 2.0 0.5 1.0 2.0 0.5 {t} host {t}\n")
    }

    #[test]
    fn reversed_times_name_the_line_and_equal_times_pass() {
        let text = format!("{}{}{}", flaser(2.0), flaser(2.0), flaser(1.5));
        let e = first_error(text.as_bytes(), None);
        assert_eq!(
            e,
            "t.log:3: time 1.5 is before the previous scan's 2 (line 2); a log's time stamps must not decrease"
        );
        let e = first_error(flaser(f64::INFINITY).replace("inf", "inf").as_bytes(), None);
        assert!(e.contains("t.log:1:") && e.contains("not finite"), "{e}");
    }

    #[test]
    fn short_flaser_lines_say_how_many_values() {
        let e = first_error(
            b"FLASER 5 1.0 1.1 1.0 2.0 0.5 1.0 2.0 0.5 7.0 host 7.0\n",
            None,
        );
        assert_eq!(
            e,
            "t.log:1: FLASER announces 5 ranges but has only 2 values (before the 9 fields that follow the ranges; truncated line?)"
        );
        let e = first_error(b"FLASER 1000000000 1.0\n", None);
        assert!(
            e.contains("t.log:1: beam count 1000000000 is not an integer in [1, 100000]"),
            "{e}"
        );
    }

    #[test]
    fn beam_count_mismatch_names_both_sides() {
        let e = first_error(flaser(1.0).as_bytes(), Some(100_000_000));
        assert_eq!(
            e,
            "t.log:1: the log's scans have 3 beams; log.beams = 100000000"
        );
        let text = format!(
            "{}FLASER 2 1.0 1.1 1.0 2.0 0.5 1.0 2.0 0.5 3.0 host 3.0\n",
            flaser(1.0)
        );
        let e = first_error(text.as_bytes(), None);
        assert_eq!(e, "t.log:2: 2 beams where the log's earlier scans have 3");
    }

    #[test]
    fn two_laser_messages_per_scan_are_detected_and_choosable() {
        let robot = "ROBOTLASER1 0 -1.57 3.14 0.01 80 0.1 0 3 1.0 1.1 1.2 0 0 0 0 1.0 2.0 0.5 0 0 0 0 0 1.0 host 1.0\n";
        let text = format!("{}{robot}", flaser(1.0));
        let e = first_error(text.as_bytes(), None);
        assert!(
            e.starts_with("t.log:2: a ROBOTLASER1 message after FLASER messages (first at line 1)")
                && e.contains("log.laser = \"FLASER\" or \"ROBOTLASER1\""),
            "{e}"
        );
        for (laser, line) in [(Laser::Flaser, 1), (Laser::RobotLaser1, 2)] {
            let scans: Vec<Scan> =
                Reader::new(Path::new("t"), text.as_bytes(), Format::Carmen, None, 80.0)
                    .laser(Some(laser))
                    .map(|s| s.unwrap())
                    .collect();
            assert_eq!(scans.len(), 1);
            assert_eq!(scans[0].line, line);
        }
        // a short ROBOTLASER1 line
        let e = first_error(b"ROBOTLASER1 0 -1.57 3.14 0.01 80 0.1 0 300 1.0 1.1 1.2 0 0 0 0 1.0 2.0 0.5 0 0 0 0 0 1.0 host 1.0\n", None);
        assert_eq!(
            e,
            "t.log:1: ROBOTLASER1 announces 300 ranges but has only 3 values (before the 15 fields that follow the ranges; truncated line?)"
        );
    }

    #[test]
    fn breezyslam_beam_count_is_bounded() {
        let line = format!("{}\n", vec!["1"; 24 + MAX_BEAMS + 1].join(" "));
        let e = Reader::new(
            Path::new("b.dat"),
            line.as_bytes(),
            Format::BreezySlam,
            None,
            80.0,
        )
        .find_map(|r| r.err())
        .expect("an error")
        .to_string();
        assert!(
            e.starts_with("b.dat:1: 100025 fields where a scan of 100001 beams"),
            "{e}"
        );
    }

    #[test]
    fn bytes_devices_and_missing_files() {
        let text = format!("{}FLASER 3 1.0 xx", flaser(1.0));
        let mut bytes = text.into_bytes();
        let n = bytes.len();
        bytes[n - 2] = 0xff;
        let e = first_error(&bytes, None);
        assert!(
            e.starts_with("t.log: line 2, byte ") && e.contains("not UTF-8"),
            "{e}"
        );
        let e = Reader::open(Path::new("/dev/zero"), Format::Carmen, None, 80.0)
            .err()
            .expect("refused")
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: not a regular file (it is a device); give a file"
        );
        let e = Reader::open(Path::new("/nonexistent/x.clf"), Format::Carmen, None, 80.0)
            .err()
            .expect("missing");
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(e.to_string().matches("No such file").count(), 1, "{e}");
    }
}
