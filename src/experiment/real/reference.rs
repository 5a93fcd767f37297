//! The geometric reference of a real-log run: a model-based one-step
//! predictor that users can hold the learned model against.
//!
//! The previous scan's returns are taken as points in the robot's frame,
//! moved by the log's own odometry between the two scans (the motion
//! `(dx, dy, dθ)` of the robot, expressed in the frame of the first scan),
//! and re-projected into the beams of the second: each beam takes the
//! nearest point that falls into its angular cell. A beam no point falls
//! into has no prediction (`NaN`, "unknown"), like a beam that saw nothing;
//! the caller encodes the predicted ranges like the data and scores them
//! on the cells both the learned model and the reference know.
//!
//! A beam that had no return in the previous scan is predicted to have
//! none in the next (`NaN`): what a laser misses — glass, dark or grazing
//! surfaces, open space beyond its reach — is missed from one scan to the
//! next by the same beams far more often than it moves with the points.
//! On a log where half the beams see nothing (the Hokuyo of BreezySLAM
//! exp1) a reference that filled them from the moved points would be
//! scored on returns the next scan does not have.
//!
//! It assumes the laser at the robot's origin (the mount offset, a few
//! centimetres on the logs we know, is ignored) and a static world, and it
//! fills no occlusions: exactly what the name says, a reference.

/// The robot's motion between two scans, in the frame of the first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Forward, metres.
    pub dx: f64,
    /// Left, metres.
    pub dy: f64,
    /// Turn, radians (counter-clockwise).
    pub dtheta: f64,
}

impl Motion {
    /// The motion between two odometry poses `[x, y, θ]` (world frame),
    /// expressed in the frame of the first.
    pub fn between(a: [f64; 3], b: [f64; 3]) -> Motion {
        let (wx, wy) = (b[0] - a[0], b[1] - a[1]);
        let (s, c) = a[2].sin_cos();
        Motion {
            dx: c * wx + s * wy,
            dy: -s * wx + c * wy,
            dtheta: wrap(b[2] - a[2]),
        }
    }
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut a = a % t;
    if a > t / 2.0 {
        a -= t;
    } else if a < -t / 2.0 {
        a += t;
    }
    a
}

/// The beams of a scan: `n` beams from `first` to `last` (radians, counter-
/// clockwise, the robot's forward direction at 0), evenly spaced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beams {
    /// Beams.
    pub n: usize,
    /// Angle of the first beam.
    pub first: f64,
    /// Angle of the last beam.
    pub last: f64,
}

impl Beams {
    fn step(&self) -> f64 {
        (self.last - self.first) / (self.n.max(2) - 1) as f64
    }

    fn angle(&self, k: usize) -> f64 {
        self.first + self.step() * k as f64
    }

    /// The beam whose angular cell holds `a` (none outside the field of
    /// view); a full circle wraps.
    fn beam_of(&self, a: f64) -> Option<usize> {
        let step = self.step();
        let full = (step * self.n as f64 - std::f64::consts::TAU).abs() < 1e-6;
        let mut rel = wrap(a - self.first);
        if rel < -0.5 * step {
            rel += std::f64::consts::TAU;
        }
        let k = (rel / step).round();
        if full {
            return Some((k as i64).rem_euclid(self.n as i64) as usize);
        }
        (k >= 0.0 && (k as usize) < self.n).then_some(k as usize)
    }
}

/// The ranges the second scan would read if the first scan's returns
/// stayed where they were and the robot moved by `m`: the nearest point per
/// beam, `NaN` where no point falls. `prev` holds ranges in metres, `NaN`
/// (or non-positive) for no return.
pub fn predict(prev: &[f32], beams: Beams, m: Motion) -> Vec<f32> {
    let mut out = vec![f32::NAN; beams.n];
    let (s, c) = m.dtheta.sin_cos();
    for (k, &r) in prev.iter().enumerate().take(beams.n) {
        if !(r.is_finite() && r > 0.0) {
            continue;
        }
        let a = beams.angle(k);
        let (px, py) = (r as f64 * a.cos() - m.dx, r as f64 * a.sin() - m.dy);
        // into the second frame: rotate by −dθ
        let (qx, qy) = (c * px + s * py, -s * px + c * py);
        let Some(b) = beams.beam_of(qy.atan2(qx)) else {
            continue;
        };
        let range = qx.hypot(qy) as f32;
        if out[b].is_nan() || range < out[b] {
            out[b] = range;
        }
    }
    // what the laser missed stays missed (module doc)
    for (o, &r) in out.iter_mut().zip(prev) {
        if !(r.is_finite() && r > 0.0) {
            *o = f32::NAN;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A robot at the origin in a square room of half-side `h`, turned by
    /// `theta`: the range of each beam.
    fn room(beams: Beams, x: f64, y: f64, theta: f64, h: f64) -> Vec<f32> {
        (0..beams.n)
            .map(|k| {
                let a = theta + beams.angle(k);
                let (dx, dy) = (a.cos(), a.sin());
                let tx = if dx > 0.0 {
                    (h - x) / dx
                } else {
                    (-h - x) / dx
                };
                let ty = if dy > 0.0 {
                    (h - y) / dy
                } else {
                    (-h - y) / dy
                };
                tx.min(ty) as f32
            })
            .collect()
    }

    fn full_circle(n: usize) -> Beams {
        Beams {
            n,
            first: -PI,
            last: PI - 2.0 * PI / n as f64,
        }
    }

    fn mean_abs(a: &[f32], b: &[f32]) -> (f64, usize) {
        let v: Vec<f64> = a
            .iter()
            .zip(b)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| (x - y).abs() as f64)
            .collect();
        (v.iter().sum::<f64>() / v.len() as f64, v.len())
    }

    #[test]
    fn a_move_in_a_room_is_predicted_from_the_odometry() {
        let b = full_circle(720);
        let (x0, y0, t0) = (0.3, -0.2, 0.4);
        let (x1, y1, t1) = (0.55, -0.05, 0.55);
        let before = room(b, x0, y0, t0, 4.0);
        let after = room(b, x1, y1, t1, 4.0);
        let m = Motion::between([x0, y0, t0], [x1, y1, t1]);
        let pred = predict(&before, b, m);
        let (err, n) = mean_abs(&pred, &after);
        let (still, _) = mean_abs(&before, &after);
        assert!(n > 650, "{n} beams predicted");
        assert!(err < 0.03, "reference error {err} m");
        assert!(still > 0.15, "nothing-changes error {still} m");
        // the wrong direction of motion is much worse: the test can fail
        let wrong = Motion {
            dx: -m.dx,
            dy: -m.dy,
            dtheta: -m.dtheta,
        };
        let (bad, _) = mean_abs(&predict(&before, b, wrong), &after);
        assert!(bad > 5.0 * err, "{bad} vs {err}");
    }

    #[test]
    fn the_motion_is_expressed_in_the_first_frame() {
        let m = Motion::between([1.0, 1.0, PI / 2.0], [1.0, 2.0, PI / 2.0]);
        assert!((m.dx - 1.0).abs() < 1e-12 && m.dy.abs() < 1e-12, "{m:?}");
        let m = Motion::between([0.0, 0.0, 3.0], [0.0, 0.0, -3.0]);
        assert!((m.dtheta - (2.0 * PI - 6.0)).abs() < 1e-12);
    }

    #[test]
    fn beams_outside_the_field_of_view_and_no_returns_stay_unknown() {
        // 180° forward laser, 181 beams; a turn of 90° puts half the points
        // behind the new field of view.
        let b = Beams {
            n: 181,
            first: -PI / 2.0,
            last: PI / 2.0,
        };
        let mut prev = vec![2.0f32; 181];
        prev[90] = f32::NAN;
        let pred = predict(
            &prev,
            b,
            Motion {
                dx: 0.0,
                dy: 0.0,
                dtheta: PI / 2.0,
            },
        );
        // new beam k (angle k − 90°) sees old angle k°, old beam 90 + k
        assert!(pred[0].is_nan(), "old beam 90 had no return");
        assert!(
            pred[1..90].iter().all(|r| (r - 2.0).abs() < 1e-5),
            "{:?}",
            &pred[..5]
        );
        assert!(pred[90].is_nan(), "beam 90 missed before: missed again");
        assert!(pred[91..].iter().all(|r| r.is_nan()));
    }

    #[test]
    fn a_beam_that_saw_nothing_is_predicted_to_see_nothing() {
        // a room seen by a half-blind laser: every other beam misses; a
        // small forward move would fill the blind beams from their
        // neighbours' points, but they stay blind
        let b = full_circle(360);
        let mut before = room(b, 0.0, 0.0, 0.0, 4.0);
        for k in (0..360).step_by(2) {
            before[k] = f32::NAN;
        }
        let m = Motion {
            dx: 0.2,
            dy: 0.0,
            dtheta: 0.0,
        };
        let pred = predict(&before, b, m);
        for k in 0..360 {
            if before[k].is_nan() {
                assert!(
                    pred[k].is_nan(),
                    "beam {k} saw nothing, predicted {}",
                    pred[k]
                );
            }
        }
        let seen = pred.iter().filter(|r| r.is_finite()).count();
        assert!(seen > 40, "{seen} of the 180 sighted beams predicted");
    }
}
