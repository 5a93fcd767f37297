//! Pairing scans with odometry that comes in other messages: each scan
//! takes the odometry interpolated at its time between the odometry
//! message just before it and the one just after it (exactly that message
//! when the times are equal). Scans wait in a bounded queue until the
//! odometry after them arrives; a scan before the first odometry or after
//! the last is skipped and counted.

use super::Scan;
use std::collections::VecDeque;

/// The most scans that may wait for the odometry after them: more means
/// the odometry stopped (or its time stamps are not those of the scans).
pub const MAX_WAITING: usize = 1000;

/// Odometry at one time: x, y, heading and, when known, the twist (v, ω).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odo {
    /// Time, seconds.
    pub t: f64,
    /// x, y (m), heading (rad).
    pub pose: [f64; 3],
    /// Forward and angular velocity.
    pub twist: [f64; 2],
}

/// What the scans take from the odometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Take {
    /// The pose only.
    Pose,
    /// The pose and the twist (as the scan's velocity).
    PoseAndTwist,
}

/// The pairing of a stream of scans with a stream of odometry.
#[derive(Debug)]
pub struct Track {
    take: Take,
    before: Option<Odo>,
    after: Option<Odo>,
    waiting: VecDeque<Scan>,
    ready: VecDeque<Scan>,
    /// Scans skipped: no odometry before or after them.
    pub skipped: u64,
    /// Odometry messages dropped: their time is before the previous one's.
    pub odometry_back: u64,
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let a = a.rem_euclid(t);
    if a > std::f64::consts::PI { a - t } else { a }
}

/// `a` and `b` mixed: `a` at `f = 0`, exactly `b` at `f = 1`.
fn mix(a: &Odo, b: &Odo, t: f64) -> ([f64; 3], [f64; 2]) {
    if t == a.t {
        return (a.pose, a.twist);
    }
    if t == b.t {
        return (b.pose, b.twist);
    }
    let f = (t - a.t) / (b.t - a.t);
    let l = |x: f64, y: f64| x + (y - x) * f;
    (
        [
            l(a.pose[0], b.pose[0]),
            l(a.pose[1], b.pose[1]),
            a.pose[2] + wrap(b.pose[2] - a.pose[2]) * f,
        ],
        [l(a.twist[0], b.twist[0]), l(a.twist[1], b.twist[1])],
    )
}

impl Track {
    /// A new pairing.
    pub fn new(take: Take) -> Self {
        Track {
            take,
            before: None,
            after: None,
            waiting: VecDeque::new(),
            ready: VecDeque::new(),
            skipped: 0,
            odometry_back: 0,
        }
    }

    /// An odometry message; one whose time is before the previous one's
    /// (a glitch, e.g. a time stamp of 0 between two others) is dropped
    /// and counted.
    pub fn odometry(&mut self, o: Odo) -> Result<(), String> {
        if let Some(a) = &self.after
            && o.t < a.t
        {
            self.odometry_back += 1;
            return Ok(());
        }
        self.before = self.after.replace(o);
        while self.waiting.front().is_some_and(|s| s.t <= o.t) {
            let s = self.waiting.pop_front().expect("front");
            self.resolve(s);
        }
        Ok(())
    }

    /// A scan: ready at once when the odometry after it is known, else it
    /// waits (at most [`MAX_WAITING`] scans).
    pub fn scan(&mut self, s: Scan) -> Result<(), String> {
        let now = self.waiting.is_empty() && self.after.is_some_and(|a| s.t <= a.t);
        if now {
            self.resolve(s);
            return Ok(());
        }
        if self.waiting.len() >= MAX_WAITING {
            return Err(format!(
                "{MAX_WAITING} scans in a row with no odometry at or after their time (the last odometry is at {}): the odometry stops, or its time stamps are not those of the scans",
                self.after
                    .map_or("(none yet)".to_string(), |a| a.t.to_string())
            ));
        }
        self.waiting.push_back(s);
        Ok(())
    }

    fn resolve(&mut self, mut s: Scan) {
        let b = self.after.expect("resolved with odometry after the scan");
        let (pose, twist) = if s.t == b.t {
            (b.pose, b.twist)
        } else {
            match self.before {
                Some(a) if a.t <= s.t => mix(&a, &b, s.t),
                _ => {
                    self.skipped += 1;
                    return;
                }
            }
        };
        s.odometry = super::Odometry::Pose(pose);
        if self.take == Take::PoseAndTwist {
            s.velocity = Some(twist);
        }
        self.ready.push_back(s);
    }

    /// The end of the log: scans still waiting are after the last
    /// odometry, and skipped.
    pub fn finish(&mut self) {
        self.skipped += self.waiting.len() as u64;
        self.waiting.clear();
    }

    /// The next scan with its odometry, in the order they came.
    pub fn pop(&mut self) -> Option<Scan> {
        self.ready.pop_front()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reallog::Odometry;

    fn scan(t: f64) -> Scan {
        Scan {
            line: 1,
            t,
            ranges: vec![],
            odometry: Odometry::None,
            velocity: None,
        }
    }

    fn odo(t: f64, x: f64, th: f64) -> Odo {
        Odo {
            t,
            pose: [x, 0.0, th],
            twist: [x, th],
        }
    }

    #[test]
    fn scans_take_the_odometry_interpolated_at_their_time() {
        let mut k = Track::new(Take::PoseAndTwist);
        k.scan(scan(0.5)).unwrap(); // before any odometry: skipped
        k.odometry(odo(1.0, 1.0, 3.0)).unwrap();
        k.scan(scan(1.0)).unwrap(); // equal time: exactly that odometry
        k.scan(scan(1.5)).unwrap();
        k.odometry(odo(2.0, 2.0, -3.0)).unwrap();
        k.scan(scan(3.0)).unwrap(); // after the last: skipped at the end
        k.finish();
        let a = k.pop().unwrap();
        assert_eq!(a.odometry, Odometry::Pose([1.0, 0.0, 3.0]));
        let b = k.pop().unwrap();
        let Odometry::Pose(p) = b.odometry else {
            panic!()
        };
        assert_eq!(p[0], 1.5);
        // the heading turns the short way across ±π
        let short = (std::f64::consts::TAU - 6.0) / 2.0;
        assert!((p[2] - (3.0 + short)).abs() < 1e-12, "{p:?}");
        assert_eq!(b.velocity.unwrap()[0], 1.5);
        assert!(k.pop().is_none());
        assert_eq!(k.skipped, 2);
        // odometry back in time: dropped and counted, the pairing goes on
        k.odometry(odo(1.0, 0.0, 0.0)).unwrap();
        assert_eq!(k.odometry_back, 1);
        k.scan(scan(2.0)).unwrap();
        assert_eq!(k.pop().unwrap().odometry, Odometry::Pose([2.0, 0.0, -3.0]));
    }

    #[test]
    fn waiting_is_bounded() {
        let mut k = Track::new(Take::Pose);
        for i in 0..MAX_WAITING {
            k.scan(scan(i as f64)).unwrap();
        }
        let e = k.scan(scan(1e9)).unwrap_err();
        assert!(e.contains("1000 scans in a row"), "{e}");
    }
}
