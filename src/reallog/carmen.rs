//! CARMEN logs: scans from `FLASER`, `RLASER`, `ROBOTLASER1` or
//! `RAWLASER1` lines, poses from the laser line or from `ODOM` lines; every
//! other message type (`PARAM`, `SYNC`, `TRUEPOS`, `NEFF`, …) is skipped
//! and counted. A message name is upper-case letters, digits and `_`, and
//! a message has fields: anything else is a damaged line.

use super::{Laser, Odometry, PoseFrom, ReadError, Reader, Scan};
use std::io::BufRead;
use std::str::SplitWhitespace;

/// A CARMEN message name: `[A-Z][A-Z0-9_]*`.
fn is_message_name(k: &str) -> bool {
    k.starts_with(|c: char| c.is_ascii_uppercase())
        && k.chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

impl<R: BufRead> Reader<R> {
    pub(super) fn parse_carmen(&mut self, text: &str) -> Result<Option<Scan>, ReadError> {
        let mut it = text.split_whitespace();
        let Some(kind) = it.next() else {
            return Ok(None);
        };
        if kind.starts_with('#') {
            return Ok(None);
        }
        if let Some(laser) = Laser::from_name(kind) {
            let used = self.use_laser(laser)?;
            self.counted(kind, used);
            return if used {
                self.laser_line(laser, it)
            } else {
                Ok(None)
            };
        }
        if kind == "ODOM" {
            return self.odom(it);
        }
        if !is_message_name(kind) {
            return Err(self.err(format!(
                "\"{}\" is not a CARMEN message name (upper-case letters, digits, _)",
                kind.chars().take(20).collect::<String>()
            )));
        }
        if it.next().is_none() {
            return Err(self.err(format!("a {kind} line with no fields (truncated line?)")));
        }
        self.counted(kind, false);
        Ok(None)
    }

    /// `ODOM x y theta tv rv accel timestamp host logger_timestamp`: a
    /// pose for scans that take theirs from `ODOM` lines, else checked and
    /// skipped.
    fn odom(&mut self, mut it: SplitWhitespace<'_>) -> Result<Option<Scan>, ReadError> {
        let mut v = [0.0; 7];
        for (x, w) in v
            .iter_mut()
            .zip(["x", "y", "theta", "tv", "rv", "accel", "timestamp"])
        {
            *x = self.num(it.next(), w)?;
        }
        self.tail(&mut it, "ODOM", "")?;
        let used = self.wants_odom();
        self.counted("ODOM", used);
        if used {
            let [x, y, th, _, _, _, t] = v;
            if !(x.is_finite() && y.is_finite() && th.is_finite() && t.is_finite()) {
                return Err(self.err("ODOM pose or time is not finite".into()));
            }
            self.odom_in(t, [x, y, th])?;
        }
        Ok(None)
    }

    /// `host logger_timestamp` and the end of the line.
    fn tail(&self, it: &mut SplitWhitespace<'_>, kind: &str, n: &str) -> Result<(), ReadError> {
        if it.next().is_none() || it.next().is_none() {
            return Err(self.err("line ends before host and logger_timestamp (truncated?)".into()));
        }
        if it.next().is_some() {
            return Err(self.err(format!("more fields than a {kind} line{n} has")));
        }
        Ok(())
    }

    fn laser_line(
        &mut self,
        laser: Laser,
        it: SplitWhitespace<'_>,
    ) -> Result<Option<Scan>, ReadError> {
        let (t, ranges, pose) = match laser {
            Laser::Flaser | Laser::Rlaser => self.flaser(laser, it)?,
            Laser::RobotLaser1 | Laser::RawLaser1 => self.laser1(laser, it)?,
        };
        let poses = self.poses_of(laser);
        let odometry = match (poses, pose) {
            (PoseFrom::Laser, Some(p)) => Odometry::Pose(p),
            (PoseFrom::Laser, None) => {
                return Err(self.err(format!(
                    "a {} line has no pose; take the poses from ODOM lines (log.pose_from = \"ODOM\")",
                    laser.name()
                )));
            }
            (PoseFrom::Odom, _) => Odometry::None,
        };
        let s = Scan {
            line: self.line,
            t,
            ranges,
            odometry,
            velocity: None,
        };
        self.scan_out(s, poses)
    }

    /// `FLASER|RLASER n r_1 .. r_n x y theta odom_x odom_y odom_theta
    /// ipc_timestamp host logger_timestamp`.
    #[allow(clippy::type_complexity)]
    fn flaser(
        &mut self,
        laser: Laser,
        mut it: SplitWhitespace<'_>,
    ) -> Result<(f64, Vec<f32>, Option<[f64; 3]>), ReadError> {
        let (n, ranges) = self.counted_ranges(&mut it, "beam count", laser.name(), 9)?;
        let x = self.num(it.next(), "x")?;
        let y = self.num(it.next(), "y")?;
        let th = self.num(it.next(), "theta")?;
        for w in ["odom_x", "odom_y", "odom_theta"] {
            self.num(it.next(), w)?;
        }
        let t = self.num(it.next(), "ipc_timestamp")?;
        self.tail(&mut it, laser.name(), &format!(" with {n} beams"))?;
        if !(x.is_finite() && y.is_finite() && th.is_finite() && t.is_finite()) {
            return Err(self.err("pose or time is not finite".into()));
        }
        Ok((t, ranges, Some([x, y, th])))
    }

    /// `ROBOTLASER1|RAWLASER1 laser_type start_angle fov resolution
    /// max_range accuracy remission_mode n r_1 .. r_n m rem_1 .. rem_m`,
    /// then (ROBOTLASER1) `laser_pose(3) robot_pose(3) tv rv fwd side
    /// turn`, then `timestamp host logger_timestamp`.
    #[allow(clippy::type_complexity)]
    fn laser1(
        &mut self,
        laser: Laser,
        mut it: SplitWhitespace<'_>,
    ) -> Result<(f64, Vec<f32>, Option<[f64; 3]>), ReadError> {
        let mut head = [0.0; 7];
        for (x, w) in head.iter_mut().zip([
            "laser_type",
            "start_angle",
            "field_of_view",
            "angular_resolution",
            "maximum_range",
            "accuracy",
            "remission_mode",
        ]) {
            *x = self.num(it.next(), w)?;
        }
        // num_remissions, (3 + 3 poses, 5 values,) timestamp, host,
        // logger_timestamp (without remissions)
        let after = if laser == Laser::RobotLaser1 { 15 } else { 4 };
        let (_, ranges) = self.counted_ranges(&mut it, "num_readings", laser.name(), after)?;
        self.check_angles(head[1], head[2])?;
        let m = self.num(it.next(), "num_remissions")?;
        if !(m >= 0.0 && m.fract() == 0.0 && m <= super::MAX_BEAMS as f64) {
            return Err(self.err(format!("num_remissions {m} is not an integer")));
        }
        for i in 0..m as usize {
            self.num(it.next(), &format!("remission {i}"))?;
        }
        let mut pose = None;
        if laser == Laser::RobotLaser1 {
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
            if !(x.is_finite() && y.is_finite() && th.is_finite()) {
                return Err(self.err("pose is not finite".into()));
            }
            pose = Some([x, y, th]);
        }
        let t = self.num(it.next(), "timestamp")?;
        self.tail(&mut it, laser.name(), " with its readings and remissions")?;
        if !t.is_finite() {
            return Err(self.err("time is not finite".into()));
        }
        Ok((t, ranges, pose))
    }
}
