//! The simulator's log format: JSON Lines, streamed in constant memory.
//!
//! ```text
//! {"format":"diffeolab-log","version":1, ...header...}
//! {"k":0,"t":0.0,"pose":[x,y,theta],"u":4,"contact":false,"y":[r_1,...,r_n]}
//! ...
//! {"end":{"frames":N}}
//! ```
//!
//! * `k` is the frame index (0, 1, 2, … without gaps), `t` seconds.
//! * `pose` is the robot pose at `t` (metres, radians).
//! * `u` is the index into the header's `alphabet` of the command held
//!   from `t` to the next frame; `contact` tells whether the robot touched
//!   an obstacle on the way to this frame.
//! * `y` holds the sensor readings at `t` (metres; f32 written exactly).
//! * The `end` line makes a complete log: a log without it is truncated.
//!
//! Writers write to a temporary file and rename it at the end, so an
//! interrupted run never leaves a file that looks whole.

use crate::dynamics::Pose;
use crate::simulator::Frame;
use serde::{Deserialize, Serialize};
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The log's first line.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Always "diffeolab-log".
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// The experiment that produced it.
    pub experiment: String,
    /// Seed used.
    pub seed: u64,
    /// Robot kind.
    pub robot: String,
    /// Seconds between frames.
    pub frame_period_s: f64,
    /// Command alphabet.
    pub alphabet: Vec<[f64; 2]>,
    /// Readings per frame.
    pub readings: usize,
    /// Valid reading range.
    pub range: [f32; 2],
    /// Arena size, metres.
    pub arena: [f32; 2],
    /// Obstacles as convex parts (for plots).
    pub obstacles: Vec<Vec<Vec<[f32; 2]>>>,
    /// Index of the first held-out frame (for prediction; never learned),
    /// if the log has a held-out part.
    #[serde(default)]
    pub holdout_from: Option<u64>,
    /// `[index, count]` when the log is one shard of a simulation
    /// (`simulate --shard I/N`): its own start, policy and noise streams.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<[u64; 2]>,
}

/// The most readings a frame of a log may have (as a sensor may have).
pub const MAX_READINGS: usize = 100_000;
/// The most shards a simulation is split into (as `simulate --shard`).
pub const MAX_SHARDS: u64 = 4096;

impl Header {
    /// Check every field against its valid range: `Err` names the field,
    /// its value and what would be valid. A log's first line is checked
    /// so before anything uses it (a shard count of 0 divides by zero).
    pub fn check(&self) -> Result<(), String> {
        let bad = |field: &str, value: String, valid: &str| {
            Err(format!("header field `{field}` = {value}: {valid}"))
        };
        if self.format != "diffeolab-log" || self.version != 1 {
            return Err(format!(
                "format \"{}\" version {}: expected \"diffeolab-log\" version 1",
                self.format, self.version
            ));
        }
        for (field, v) in [("experiment", &self.experiment), ("robot", &self.robot)] {
            if v.trim().is_empty() {
                return bad(field, format!("{v:?}"), "must name it (not empty)");
            }
        }
        let p = self.frame_period_s;
        if !(p.is_finite() && p > 0.0 && p <= 3600.0) {
            return bad(
                "frame_period_s",
                p.to_string(),
                "must be a positive number of seconds, at most 3600",
            );
        }
        if self.alphabet.is_empty() || self.alphabet.len() > 255 {
            return bad(
                "alphabet",
                format!("({} commands)", self.alphabet.len()),
                "must hold 1 to 255 commands",
            );
        }
        if let Some(u) = self
            .alphabet
            .iter()
            .find(|u| !u.iter().all(|x| x.is_finite()))
        {
            return bad(
                "alphabet",
                format!("{u:?}"),
                "commands must be finite numbers",
            );
        }
        if !(1..=MAX_READINGS).contains(&self.readings) {
            return bad(
                "readings",
                self.readings.to_string(),
                &format!("must be an integer in [1, {MAX_READINGS}]"),
            );
        }
        let [lo, hi] = self.range;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi) {
            return bad(
                "range",
                format!("{:?}", self.range),
                "must be [min, max] with 0 ≤ min < max, finite",
            );
        }
        let [w, h] = self.arena;
        if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
            return bad(
                "arena",
                format!("{:?}", self.arena),
                "must be [width, height] in metres, positive and finite",
            );
        }
        let finite = |q: &[f32; 2]| q.iter().all(|x| x.is_finite());
        if let Some(q) = self
            .obstacles
            .iter()
            .flatten()
            .flatten()
            .find(|q| !finite(q))
        {
            return bad("obstacles", format!("point {q:?}"), "points must be finite");
        }
        if let Some([index, count]) = self.shard
            && !(index < count && count <= MAX_SHARDS)
        {
            return bad(
                "shard",
                format!("[{index}, {count}]"),
                &format!("must be [index, count] with 0 ≤ index < count ≤ {MAX_SHARDS}"),
            );
        }
        Ok(())
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameLine {
    k: u64,
    t: f64,
    pose: [f64; 3],
    u: usize,
    /// The value held, for a continuous policy's frame (`u` is then
    /// [`crate::simulator::CONTINUOUS`]); absent for an alphabet command.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    v: Option<[f64; 2]>,
    contact: bool,
    y: Vec<Option<f32>>,
}

impl FrameLine {
    fn of(f: &Frame) -> FrameLine {
        FrameLine {
            k: f.index,
            t: f.t,
            pose: [f.pose.x, f.pose.y, f.pose.theta],
            u: f.command,
            v: f.value
                .filter(|_| f.command == crate::simulator::CONTINUOUS),
            contact: f.contact,
            y: f.readings.iter().map(|&v| Some(v)).collect(),
        }
    }
}

/// The bytes `f` takes in a log, its newline included: times the frames of
/// a run, about the log's size (to check before writing one).
pub fn frame_bytes(f: &Frame) -> u64 {
    serde_json::to_vec(&FrameLine::of(f)).map_or(0, |v| v.len() as u64 + 1)
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EndLine {
    end: EndInfo,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EndInfo {
    frames: u64,
}

/// A log error: the file, the line, what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// I/O.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Reading failed: not a regular file, OS error, a line too long or
    /// not UTF-8 (the cause is shown once, in the message).
    #[error("{file}: {cause}")]
    Read {
        /// File.
        file: PathBuf,
        /// Cause.
        cause: crate::bounded::BoundedError,
    },
    /// A malformed line.
    #[error("{file}:{line}: {message}")]
    Line {
        /// File.
        file: PathBuf,
        /// 1-based line number.
        line: u64,
        /// What is wrong.
        message: String,
    },
}

/// Writes a log, atomically: into `.NAME.partial-PID` beside it, renamed
/// by [`LogWriter::finish`]; dropped unfinished, the partial file is removed.
pub struct LogWriter {
    path: PathBuf,
    tmp: PathBuf,
    out: BufWriter<std::fs::File>,
    frames: u64,
    done: bool,
}

impl Drop for LogWriter {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl LogWriter {
    /// Start a log at `path` with `header`.
    pub fn create(path: &Path, header: &Header) -> Result<Self, LogError> {
        let io = |source| LogError::Io {
            file: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let name = path
            .file_name()
            .map_or("log".into(), |n| n.to_string_lossy());
        let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let f = std::fs::File::create(&tmp).map_err(io)?;
        let mut out = BufWriter::new(f);
        serde_json::to_writer(&mut out, header).map_err(|e| io(e.into()))?;
        out.write_all(b"\n").map_err(io)?;
        Ok(LogWriter {
            path: path.to_path_buf(),
            tmp,
            out,
            frames: 0,
            done: false,
        })
    }

    /// Append a frame.
    pub fn write(&mut self, f: &Frame) -> Result<(), LogError> {
        let line = FrameLine::of(f);
        let io = |source| LogError::Io {
            file: self.tmp.clone(),
            source,
        };
        serde_json::to_writer(&mut self.out, &line).map_err(|e| io(e.into()))?;
        self.out.write_all(b"\n").map_err(io)?;
        self.frames += 1;
        Ok(())
    }

    /// Write the end line and move the log into place.
    pub fn finish(mut self) -> Result<u64, LogError> {
        let io = |source| LogError::Io {
            file: self.path.clone(),
            source,
        };
        serde_json::to_writer(
            &mut self.out,
            &EndLine {
                end: EndInfo {
                    frames: self.frames,
                },
            },
        )
        .map_err(|e| io(e.into()))?;
        self.out.write_all(b"\n").map_err(io)?;
        self.out.flush().map_err(io)?;
        std::fs::rename(&self.tmp, &self.path).map_err(io)?;
        self.done = true;
        Ok(self.frames)
    }
}

/// Reads a log as a stream of frames.
pub struct LogReader {
    file: PathBuf,
    lines: crate::bounded::Lines<BufReader<std::fs::File>>,
    header: Header,
    line: u64,
    next_k: u64,
    done: bool,
}

impl LogReader {
    /// Open a log and read its header.
    pub fn open(path: &Path) -> Result<Self, LogError> {
        let read = |cause| LogError::Read {
            file: path.to_path_buf(),
            cause,
        };
        let mut lines = crate::bounded::Lines::open(path).map_err(read)?;
        let err = |line, message: String| LogError::Line {
            file: path.to_path_buf(),
            line,
            message,
        };
        let first = match lines.next() {
            None => return Err(err(1, "empty file: expected a diffeolab-log header".into())),
            Some(l) => l.map_err(read)?,
        };
        let header: Header = serde_json::from_str(&first)
            .map_err(|e| err(1, format!("not a diffeolab-log header: {e}")))?;
        header.check().map_err(|m| err(1, m))?;
        Ok(LogReader {
            file: path.to_path_buf(),
            lines,
            header,
            line: 1,
            next_k: 0,
            done: false,
        })
    }

    /// The header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    fn err(&self, message: String) -> LogError {
        LogError::Line {
            file: self.file.clone(),
            line: self.line,
            message,
        }
    }

    /// The command value of a frame: the alphabet's entry for its index,
    /// or a continuous policy's value `v` (index [`crate::simulator::CONTINUOUS`]).
    fn value_of(&self, f: &FrameLine) -> Result<[f64; 2], LogError> {
        let n = self.header.alphabet.len();
        match (f.u, f.v) {
            (u, None) if u < n => Ok(self.header.alphabet[u]),
            (crate::simulator::CONTINUOUS, Some(v)) if v.iter().all(|x| x.is_finite()) => Ok(v),
            (crate::simulator::CONTINUOUS, Some(v)) => Err(self.err(format!(
                "command value `v` = {v:?}: must be two finite numbers"
            ))),
            (crate::simulator::CONTINUOUS, None) => Err(self.err(format!(
                "command index {} (a continuous policy's value) without its value `v`",
                f.u
            ))),
            (u, Some(_)) if u < n => Err(self.err(format!(
                "command index {u} of the alphabet with a value `v`: `v` goes with index {} only",
                crate::simulator::CONTINUOUS
            ))),
            (u, _) => Err(self.err(format!("command index {u} outside the alphabet of {n}"))),
        }
    }

    fn parse(&mut self, text: &str) -> Result<Option<Frame>, LogError> {
        if text.starts_with("{\"end\"") {
            let end: EndLine =
                serde_json::from_str(text).map_err(|e| self.err(format!("bad end line: {e}")))?;
            if end.end.frames != self.next_k {
                return Err(self.err(format!(
                    "end line says {} frames but the log holds {}: the log is damaged",
                    end.end.frames, self.next_k
                )));
            }
            if let Some(h) = self.header.holdout_from
                && h > self.next_k
            {
                return Err(self.err(format!(
                    "the header's `holdout_from` = {h} is past the log's {} frames: the header does not belong to these frames",
                    self.next_k
                )));
            }
            self.done = true;
            return Ok(None);
        }
        let f: FrameLine =
            serde_json::from_str(text).map_err(|e| self.err(format!("bad frame: {e}")))?;
        if f.k != self.next_k {
            return Err(self.err(format!(
                "frame index {} where {} was expected (frames missing or out of order)",
                f.k, self.next_k
            )));
        }
        if f.y.len() != self.header.readings {
            return Err(self.err(format!(
                "{} readings where the header says {}",
                f.y.len(),
                self.header.readings
            )));
        }
        let value = self.value_of(&f)?;
        if !(f.t.is_finite() && f.pose.iter().all(|v| v.is_finite())) {
            return Err(self.err("time or pose is not a finite number".into()));
        }
        let mut readings = Vec::with_capacity(f.y.len());
        for (i, v) in f.y.iter().enumerate() {
            match v {
                Some(v) if v.is_finite() => readings.push(*v),
                _ => {
                    return Err(
                        self.err(format!("reading {i} is not a finite number (NaN or null)"))
                    );
                }
            }
        }
        self.next_k += 1;
        Ok(Some(Frame {
            index: f.k,
            t: f.t,
            pose: Pose {
                x: f.pose[0],
                y: f.pose[1],
                theta: f.pose[2],
            },
            command: f.u,
            value: Some(value),
            contact: f.contact,
            readings,
        }))
    }
}

impl Iterator for LogReader {
    type Item = Result<Frame, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            match self.lines.next() {
                None => {
                    if self.done {
                        return None;
                    }
                    self.done = true;
                    return Some(Err(self.err(format!(
                        "truncated log: no end line after {} frames (the run that wrote it was interrupted?)",
                        self.next_k
                    ))));
                }
                Some(Err(cause)) => {
                    self.done = true;
                    return Some(Err(LogError::Read {
                        file: self.file.clone(),
                        cause,
                    }));
                }
                Some(Ok(text)) => {
                    self.line += 1;
                    if text.trim().is_empty() {
                        // blank lines (also after the end line) are not data
                        continue;
                    }
                    if self.done {
                        return Some(Err(self.err(
                            "data after the end line (only blank lines may follow it)".into(),
                        )));
                    }
                    match self.parse(&text) {
                        Ok(Some(f)) => return Some(Ok(f)),
                        Ok(None) => continue,
                        Err(e) => {
                            self.done = true;
                            return Some(Err(e));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            format: "diffeolab-log".into(),
            version: 1,
            experiment: "t".into(),
            seed: 1,
            robot: "unicycle".into(),
            frame_period_s: 0.1,
            alphabet: vec![[0.0, 0.0], [1.0, 0.0]],
            readings: 3,
            range: [0.0, 8.0],
            arena: [5.0, 5.0],
            obstacles: vec![],
            holdout_from: Some(3),
            shard: None,
        }
    }

    fn frame(k: u64) -> Frame {
        Frame {
            index: k,
            t: k as f64 * 0.1,
            pose: Pose {
                x: 1.0,
                y: 2.0,
                theta: 0.1 * k as f64,
            },
            command: (k % 2) as usize,
            value: Some([(k % 2) as f64, 0.0]),
            contact: k == 3,
            readings: vec![1.0 / 3.0, 2.5, 7.999_999],
        }
    }

    fn write_log(dir: &Path, n: u64) -> PathBuf {
        let p = dir.join("x.jsonl");
        let mut w = LogWriter::create(&p, &header()).unwrap();
        for k in 0..n {
            w.write(&frame(k)).unwrap();
        }
        w.finish().unwrap();
        p
    }

    #[test]
    fn round_trip_is_exact() {
        let d = tempfile::tempdir().unwrap();
        let p = write_log(d.path(), 5);
        let r = LogReader::open(&p).unwrap();
        assert_eq!(r.header(), &header());
        let frames: Vec<Frame> = r.map(|f| f.unwrap()).collect();
        assert_eq!(frames, (0..5).map(frame).collect::<Vec<_>>());
    }

    /// A continuous policy's values are written beside index
    /// [`crate::simulator::CONTINUOUS`] and read back exactly; an alphabet
    /// frame's line is as before (no `v`); a continuous index without `v`
    /// is refused.
    #[test]
    fn continuous_values_round_trip() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("c.jsonl");
        let mut w = LogWriter::create(&p, &header()).unwrap();
        let mut frames: Vec<Frame> = (0..5).map(frame).collect();
        for (k, f) in frames.iter_mut().enumerate().skip(1) {
            f.command = crate::simulator::CONTINUOUS;
            f.value = Some([0.31 / k as f64, -0.1 * k as f64]);
        }
        for f in &frames {
            w.write(f).unwrap();
        }
        w.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(!text.lines().nth(1).unwrap().contains("\"v\""));
        let back: Vec<Frame> = LogReader::open(&p).unwrap().map(|f| f.unwrap()).collect();
        assert_eq!(back, frames);
        let line = text.lines().nth(2).unwrap();
        let cut = line.find(",\"v\":").unwrap();
        let end = cut + line[cut..].find(']').unwrap() + 1;
        let without = text.replacen(&line[cut..end], "", 1);
        let e = error_of(&without);
        assert!(e.contains(":3:") && e.contains("without its value"), "{e}");
    }

    fn error_of(text: &str) -> String {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("bad.jsonl");
        std::fs::write(&p, text).unwrap();
        match LogReader::open(&p) {
            Err(e) => e.to_string(),
            Ok(r) => r
                .filter_map(|f| f.err())
                .map(|e| e.to_string())
                .next()
                .expect("an error"),
        }
    }

    #[test]
    fn corruptions_name_the_line() {
        let d = tempfile::tempdir().unwrap();
        let good = std::fs::read_to_string(write_log(d.path(), 4)).unwrap();
        let lines: Vec<&str> = good.lines().collect();
        // truncated: no end line
        let e = error_of(&lines[..4].join("\n"));
        assert!(e.contains("truncated"), "{e}");
        // cut in the middle of a frame line
        let e = error_of(&format!("{}\n{}", lines[..2].join("\n"), &lines[2][..20]));
        assert!(e.contains("bad.jsonl:3:"), "{e}");
        // NaN reading (JSON null)
        let e = error_of(&good.replace("\"y\":[0.33333334", "\"y\":[null"));
        assert!(e.contains(":2:") && e.contains("reading 0"), "{e}");
        // wrong beam count
        let e = error_of(&good.replacen(",2.5,", ",", 1));
        assert!(e.contains(":2:") && e.contains("2 readings"), "{e}");
        // non-numeric field
        let e = error_of(&good.replacen("2.5", "\"abc\"", 1));
        assert!(e.contains(":2:"), "{e}");
        // missing frame
        let e = error_of(&[lines[0], lines[1], lines[3], lines[4], lines[5]].join("\n"));
        assert!(e.contains(":3:") && e.contains("expected"), "{e}");
        // not a log
        let e = error_of("hello\n");
        assert!(e.contains(":1:"), "{e}");
    }

    #[test]
    fn devices_bytes_and_missing_files_are_one_line_errors() {
        // /dev/zero is refused at once (no endless line read into memory)
        let e = LogReader::open(Path::new("/dev/zero"))
            .err()
            .expect("refused");
        assert_eq!(
            e.to_string(),
            "/dev/zero: not a regular file (it is a device); give a file"
        );
        let d = tempfile::tempdir().unwrap();
        let e = LogReader::open(d.path()).err().expect("refused");
        assert!(e.to_string().contains("a directory"), "{e}");
        // not UTF-8: the line and byte are named
        let good = std::fs::read_to_string(write_log(d.path(), 2)).unwrap();
        let mut bytes = good.into_bytes();
        let second = bytes.iter().position(|&b| b == b'\n').unwrap() + 3;
        bytes[second] = 0xff;
        let p = d.path().join("bin.jsonl");
        std::fs::write(&p, &bytes).unwrap();
        let e = LogReader::open(&p)
            .unwrap()
            .find_map(|f| f.err())
            .expect("an error")
            .to_string();
        assert!(e.contains("bin.jsonl: line 2, byte 3: not UTF-8"), "{e}");
        // a missing file: the OS message once, with no source to repeat it
        let e = LogReader::open(&d.path().join("missing.jsonl"))
            .err()
            .expect("missing");
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(e.to_string().matches("No such file").count(), 1, "{e}");
    }
}
