//! The first pass over a log: per scan its time and the velocity since
//! the previous one, the beam count, the field of view and the median
//! period.

use super::read_err;
use crate::config::{ConfigError, RealLogSpec, invalid};
use crate::odometry::velocity;
use crate::reallog::{LogReader, ReadReport, Scan};
use std::path::Path;

/// The first pass: per scan its time and the velocity since the previous.
pub(super) struct Pass {
    pub(super) times: Vec<f64>,
    pub(super) vels: Vec<Option<[f64; 2]>>,
    pub(super) beams: usize,
    pub(super) invalid_fraction: f64,
    first_line: u64,
    last_line: u64,
    pub(super) read: ReadReport,
}

/// Read the log once: times, velocities, beams.
pub(super) fn first_pass(s: &RealLogSpec) -> Result<Pass, ConfigError> {
    let path = &s.path;
    let mut pass = Pass {
        times: Vec::new(),
        vels: Vec::new(),
        beams: 0,
        invalid_fraction: 0.0,
        first_line: 0,
        last_line: 0,
        read: ReadReport::default(),
    };
    let (mut invalid_n, mut total_n) = (0u64, 0u64);
    let mut prev: Option<Scan> = None;
    let mut reader = LogReader::open(&s.source()).map_err(read_err)?;
    for scan in reader.by_ref() {
        let scan = scan.map_err(read_err)?;
        pass.beams = scan.ranges.len();
        invalid_n += scan.ranges.iter().filter(|r| r.is_nan()).count() as u64;
        total_n += scan.ranges.len() as u64;
        if let Some(a) = &prev {
            let v = velocity(s.model, a, &scan);
            if v.is_none() && scan.t > a.t {
                return Err(invalid(
                    path,
                    "odometry.model",
                    format!("\"{}\"", s.model_name),
                    format!(
                        "line {}: the log's odometry does not fit this model (poses or velocities for \"unicycle\", wheel ticks for \"differential-drive\")",
                        scan.line
                    ),
                ));
            }
            pass.vels.push(v);
        }
        pass.times.push(scan.t);
        if pass.first_line == 0 {
            pass.first_line = scan.line;
        }
        pass.last_line = scan.line;
        prev = Some(scan);
    }
    pass.invalid_fraction = invalid_n as f64 / total_n.max(1) as f64;
    pass.read = reader.report().clone();
    Ok(pass)
}

/// Why a log may have given few scans: laser messages skipped, scans
/// without odometry.
pub(super) fn few_scans_hint(r: &ReadReport) -> String {
    let mut hint = String::new();
    for l in crate::reallog::Laser::ALL {
        if let Some(n) = r.skipped.get(l.name()) {
            hint += &format!(
                "; {n} {} lines were skipped (log.laser = \"{}\" reads them)",
                l.name(),
                l.name()
            );
        }
    }
    if r.scans_without_motion > 0 {
        hint += &format!(
            "; {} scans were skipped for having no odometry around them in time or no command before them",
            r.scans_without_motion
        );
    }
    hint
}

/// The scans' field of view: given (it must agree with the log's angles
/// when the log carries them, within 0.01°) or detected.
pub(super) fn field_of_view(s: &RealLogSpec, read: &ReadReport) -> Result<f64, ConfigError> {
    match (s.fov_deg, read.fov_deg()) {
        (Some(g), Some(d)) if (g - d).abs() > 0.01 => Err(invalid(
            &s.experiment,
            "log.fov_deg",
            g,
            format!(
                "the log's scans span {d}° (from the first beam to the last, as the log gives their angles); leave log.fov_deg out or give {d}"
            ),
        )),
        (Some(g), _) => Ok(g),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(invalid(
            &s.experiment,
            "log.fov_deg",
            "(missing)",
            "this log's scans do not carry their angles (FLASER, RLASER lines): give the field of view in degrees",
        )),
    }
}

/// The median period between scans (at least 10 scans, times increasing
/// at least once).
pub(super) fn median_period(path: &Path, pass: &Pass) -> Result<f64, ConfigError> {
    let times = &pass.times;
    if times.len() < 10 {
        return Err(invalid(
            path,
            "log.path",
            path.display(),
            format!(
                "only {} scans; a log needs at least 10{}",
                times.len(),
                few_scans_hint(&pass.read)
            ),
        ));
    }
    let mut dts: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    if dts.is_empty() {
        // the reader drops scans that go back in time, so the kept ones
        // are all equal
        return Err(invalid(
            path,
            "log.path",
            path.display(),
            format!(
                "no increasing timestamps: all {} scans (lines {} to {}) have time {}; consecutive scans need increasing times",
                times.len(),
                pass.first_line,
                pass.last_line,
                times[0]
            ),
        ));
    }
    dts.sort_by(f64::total_cmp);
    Ok(dts[dts.len() / 2])
}
