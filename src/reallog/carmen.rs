//! CARMEN logs: FLASER and ROBOTLASER1 scans with their poses; the other
//! message types a CARMEN log carries are read past.

use super::{Laser, Odometry, ReadError, Reader, Scan};
use std::io::BufRead;

impl<R: BufRead> Reader<R> {
    pub(super) fn parse_carmen(&mut self, text: &str) -> Result<Option<Scan>, ReadError> {
        let mut it = text.split_whitespace();
        let Some(kind) = it.next() else {
            return Ok(None);
        };
        match kind {
            "FLASER" => self.flaser(it),
            "ROBOTLASER1" => self.robotlaser1(it),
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

    fn flaser(&mut self, mut it: std::str::SplitWhitespace<'_>) -> Result<Option<Scan>, ReadError> {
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
            return Err(self.err("line ends before host and logger_timestamp (truncated?)".into()));
        }
        if it.next().is_some() {
            return Err(self.err(format!("more fields than a FLASER line with {n} beams has")));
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

    fn robotlaser1(
        &mut self,
        mut it: std::str::SplitWhitespace<'_>,
    ) -> Result<Option<Scan>, ReadError> {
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
        let (_, ranges) = self.counted_ranges(&mut it, "num_readings", "ROBOTLASER1", 15)?;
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
            return Err(self.err("line ends before host and logger_timestamp (truncated?)".into()));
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
}
