//! Scan times as logs have them. A scan whose time is before the previous
//! scan's (a glitch of one scan in a long log) is dropped and counted,
//! not a reason to refuse the whole log. Every step between consecutive
//! scans as read is counted, and those that do not go forward in time:
//! when more than half do not (all time stamps 0, time running
//! backwards throughout) the log has no usable time
//! ([`ReadReport::time_unusable`]), and the experiment asks for
//! `log.period_s`. With a period given, the scans are taken as evenly
//! spaced at it, in the order of the log, and none is dropped for its
//! time.

use super::{ReadReport, Scan};

/// The time keeping of a stream of scans.
#[derive(Clone, Debug, Default)]
pub struct ScanClock {
    period_s: Option<f64>,
    /// The last kept scan's time.
    kept: Option<f64>,
    /// The last scan's time as read.
    raw: Option<f64>,
    /// Scans let out.
    out: u64,
}

impl ScanClock {
    /// A clock that keeps the scans' own times (`None`) or takes them as
    /// evenly spaced at `period_s` seconds.
    pub fn new(period_s: Option<f64>) -> Self {
        ScanClock {
            period_s,
            ..ScanClock::default()
        }
    }

    /// The scan with its time, or `None` when it is dropped for going back
    /// in time (counted in `report`).
    pub fn admit(&mut self, mut s: Scan, report: &mut ReadReport) -> Option<Scan> {
        if let Some(prev) = self.raw {
            report.time_steps += 1;
            // times are finite (the readers refuse others)
            if s.t <= prev {
                report.time_steps_not_forward += 1;
            }
        }
        self.raw = Some(s.t);
        if let Some(p) = self.period_s {
            report.period_s = Some(p);
            s.t = self.out as f64 * p;
        } else if let Some(k) = self.kept
            && s.t < k
        {
            report.scans_time_back += 1;
            report.first_time_back.get_or_insert(s.line);
            return None;
        } else {
            self.kept = Some(s.t);
        }
        self.out += 1;
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reallog::Odometry;

    fn scan(line: u64, t: f64) -> Scan {
        Scan {
            line,
            t,
            ranges: vec![1.0],
            odometry: Odometry::None,
            velocity: None,
        }
    }

    fn run(times: &[f64], period: Option<f64>) -> (Vec<f64>, ReadReport) {
        let mut c = ScanClock::new(period);
        let mut r = ReadReport::default();
        let kept = times
            .iter()
            .enumerate()
            .filter_map(|(i, &t)| c.admit(scan(i as u64 + 1, t), &mut r))
            .map(|s| s.t)
            .collect();
        (kept, r)
    }

    #[test]
    fn a_scan_back_in_time_is_dropped_and_counted() {
        let (kept, r) = run(&[1.0, 2.0, 1.9, 3.0, 3.0, 4.0], None);
        assert_eq!(kept, [1.0, 2.0, 3.0, 3.0, 4.0]);
        assert_eq!((r.scans_time_back, r.first_time_back), (1, Some(3)));
        assert_eq!((r.time_steps, r.time_steps_not_forward), (5, 2));
        assert!(!r.time_unusable());
    }

    #[test]
    fn no_usable_time_is_recognised_and_a_period_spaces_the_scans() {
        for times in [[0.0; 5], [5.0, 4.0, 3.0, 2.0, 1.0]] {
            let (_, r) = run(&times, None);
            assert!(r.time_unusable(), "{times:?}");
            let (kept, r) = run(&times, Some(0.5));
            assert_eq!(kept, [0.0, 0.5, 1.0, 1.5, 2.0]);
            assert_eq!(r.scans_time_back, 0);
            assert!(!r.time_unusable(), "a period makes the time usable");
        }
        // exactly half the steps not forward: still usable
        let (_, r) = run(&[0.0, 1.0, 1.0, 2.0, 2.0], None);
        assert!(!r.time_unusable());
    }
}
