//! The text logs' reader (CARMEN, BreezySLAM): line by line, with a
//! line-numbered error for every malformed line.

use super::clock::ScanClock;
use super::pairing::{Take, Track};
use super::{Format, Laser, MAX_BEAMS, PoseFrom, ReadError, ReadReport, Scan};
use crate::bounded::{Lines, MAX_LINE_BYTES, open_regular};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Streams the scans of a text log (CARMEN or BreezySLAM).
///
/// Valid time stamps are finite; a scan whose time is before the previous
/// scan's is dropped and counted ([`super::clock`]; equal stamps are
/// allowed, the experiment drops such a pair), or with [`Reader::period`]
/// the scans are taken as evenly spaced. A CARMEN log must carry its scans
/// in one laser message type: a log with both `FLASER` and `ROBOTLASER1`
/// lines (two messages per scan) is refused unless [`Reader::laser`]
/// chooses one; `RLASER` and `RAWLASER1` lines carry the scans only when
/// chosen. Message types not used are skipped and counted in
/// [`Reader::report`].
pub struct Reader<R: BufRead> {
    file: PathBuf,
    lines: Lines<R>,
    format: Format,
    pub(super) beams: Option<usize>,
    beams_given: bool,
    no_return_at: f32,
    error_below: f32,
    pub(super) line: u64,
    done: bool,
    laser: Option<Laser>,
    laser_seen: Option<(Laser, u64)>,
    pose_from: Option<PoseFrom>,
    track: Track,
    angles: Option<([f64; 2], u64)>,
    report: ReadReport,
    clock: ScanClock,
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
            error_below: 0.0,
            line: 0,
            done: false,
            laser: None,
            laser_seen: None,
            pose_from: None,
            track: Track::new(Take::Pose),
            angles: None,
            report: ReadReport::default(),
            clock: ScanClock::new(None),
        }
    }

    /// Readings in `(0, below)` metres are the sensor's error codes, not
    /// ranges: no return, counted in the report (0: none).
    pub fn error_codes_below(mut self, below: f32) -> Self {
        self.error_below = below;
        self
    }

    /// Take the scans as evenly spaced at `period_s` seconds instead of
    /// their own times (`None`: their own times).
    pub fn period(mut self, period_s: Option<f64>) -> Self {
        self.clock = ScanClock::new(period_s);
        self
    }

    /// Read the scans of this CARMEN laser message only (`None`: the one
    /// of `FLASER` and `ROBOTLASER1` the log has), skipping the others.
    pub fn laser(mut self, laser: Option<Laser>) -> Self {
        self.laser = laser;
        self
    }

    /// Where CARMEN scans take their pose (`None`: from the laser line
    /// when it carries one, else from `ODOM` lines).
    pub fn pose_from(mut self, from: Option<PoseFrom>) -> Self {
        self.pose_from = from;
        self
    }

    /// What was read so far: complete once the reader returned `None`.
    pub fn report(&self) -> &ReadReport {
        &self.report
    }

    /// Where the scans of laser message `kind` take their pose.
    pub(super) fn poses_of(&self, kind: Laser) -> PoseFrom {
        match self.pose_from {
            Some(p) => p,
            None if kind.has_pose() => PoseFrom::Laser,
            None => PoseFrom::Odom,
        }
    }

    /// Whether a line of laser message `kind` is read (`false`: skipped,
    /// another message type was chosen), or an error when the log mixes
    /// laser message types and none was chosen.
    pub(super) fn use_laser(&mut self, kind: Laser) -> Result<bool, ReadError> {
        if let Some(want) = self.laser {
            return Ok(want == kind);
        }
        if !kind.by_default() {
            return Ok(false);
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

    /// The angles of the first and last beam of a line that carries them;
    /// every scan must have the same.
    pub(super) fn check_angles(&mut self, first: f64, fov: f64) -> Result<(), ReadError> {
        if !(first.is_finite()
            && fov.is_finite()
            && fov > 0.0
            && fov <= std::f64::consts::TAU + 1e-6)
        {
            return Err(self.err(format!(
                "start_angle {first}, field_of_view {fov}: a field of view is a number of radians in (0, 2π]"
            )));
        }
        let a = [first, first + fov];
        match self.angles {
            None => {
                self.angles = Some((a, self.line));
                self.report.angles = Some(a);
                Ok(())
            }
            Some((b, _)) if b == a => Ok(()),
            Some((b, line)) => Err(self.err(format!(
                "beams from {} to {} rad, where the scans before (from line {line}) span {} to {} rad; a log's scans must share their angles",
                a[0], a[1], b[0], b[1]
            ))),
        }
    }

    /// A scan read from a line: out now, or after the `ODOM` lines around it.
    pub(super) fn scan_out(&mut self, s: Scan, poses: PoseFrom) -> Result<Option<Scan>, ReadError> {
        match poses {
            PoseFrom::Laser => Ok(Some(s)),
            PoseFrom::Odom => {
                self.track.scan(s).map_err(|m| self.err(m))?;
                Ok(None)
            }
        }
    }

    /// An `ODOM` pose, for scans that take theirs from `ODOM` lines.
    pub(super) fn odom_in(&mut self, t: f64, pose: [f64; 3]) -> Result<(), ReadError> {
        let o = super::pairing::Odo {
            t,
            pose,
            twist: [0.0; 2],
        };
        self.track.odometry(o).map_err(|m| self.err(m))
    }

    /// Whether any scan takes its pose from `ODOM` lines.
    pub(super) fn wants_odom(&self) -> bool {
        let kind = self.laser.or(self.laser_seen.map(|l| l.0));
        match kind {
            Some(k) => self.poses_of(k) == PoseFrom::Odom,
            None => self.pose_from == Some(PoseFrom::Odom),
        }
    }

    pub(super) fn counted(&mut self, kind: &str, used: bool) {
        if used {
            self.report.count_read(kind);
        } else {
            self.report.count_skipped(kind);
        }
    }

    pub(super) fn err(&self, message: String) -> ReadError {
        ReadError::Line {
            file: self.file.clone(),
            line: self.line,
            message,
        }
    }

    pub(super) fn num(&self, tok: Option<&str>, what: &str) -> Result<f64, ReadError> {
        let tok = tok.ok_or_else(|| self.err(format!("line ends before {what} (truncated?)")))?;
        tok.parse::<f64>()
            .map_err(|_| self.err(format!("{what}: \"{tok}\" is not a number")))
    }

    pub(super) fn check_beams(&mut self, n: usize) -> Result<(), ReadError> {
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
    pub(super) fn counted_ranges<'a>(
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

    pub(super) fn range(&mut self, v: f64, scale: f64) -> f32 {
        let r = (v * scale) as f32;
        if r.is_finite() && r > 0.0 && r < self.error_below {
            self.report.error_codes += 1;
            return f32::NAN;
        }
        if r.is_finite() && r > 0.0 && r < self.no_return_at {
            r
        } else {
            f32::NAN
        }
    }

    /// The scan with its time, or `None` when dropped for going back in
    /// time.
    fn in_time_order(&mut self, s: Scan) -> Option<Scan> {
        self.clock.admit(s, &mut self.report)
    }
}

impl<R: BufRead> Reader<R> {
    /// The next scan with its pose ready, in time order.
    fn ready(&mut self) -> Option<Scan> {
        while let Some(s) = self.track.pop() {
            if let Some(s) = self.in_time_order(s) {
                return Some(s);
            }
        }
        None
    }

    /// The end of the log: scans waiting for an `ODOM` after them are
    /// skipped and counted.
    fn finish(&mut self) {
        self.track.finish();
        self.report.scans_without_motion = self.track.skipped;
        self.report.odometry_time_back = self.track.odometry_back;
        let kind = self.laser.or(self.laser_seen.map(|l| l.0));
        self.report.commands_from = match (self.format, kind) {
            (Format::BreezySlam, _) => "inferred from wheel ticks".into(),
            (_, Some(k)) if self.poses_of(k) == PoseFrom::Odom => {
                format!(
                    "inferred from odometry poses (ODOM, at the {} times)",
                    k.name()
                )
            }
            (_, Some(k)) => format!("inferred from odometry poses ({})", k.name()),
            (_, None) => "inferred from odometry poses".into(),
        };
    }
}

impl<R: BufRead> Iterator for Reader<R> {
    type Item = Result<Scan, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.ready() {
                return Some(Ok(s));
            }
            if self.done {
                return None;
            }
            let text = match self.lines.next() {
                None => {
                    self.done = true;
                    self.finish();
                    continue;
                }
                Some(Ok(t)) => t,
                Some(Err(cause)) => {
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
                Format::Rosbag2 => Err(self.err("a ROS 2 bag is not a text log".into())),
            };
            let r = r.map(|s| s.and_then(|s| self.in_time_order(s)));
            match r {
                Ok(Some(s)) => return Some(Ok(s)),
                Ok(None) => continue,
                Err(e) => {
                    self.done = true;
                    self.track = Track::new(Take::Pose);
                    return Some(Err(e));
                }
            }
        }
    }
}
