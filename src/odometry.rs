//! From odometry to a discrete command alphabet.
//!
//! Between two consecutive scans the robot's velocities are measured from
//! the odometry: `(v, ω)` from two poses (the displacement expressed in the
//! first pose's frame, over the time between the scans), or the left and
//! right wheel rim speeds from wheel-tick increments. Each component is
//! then discretised by its sign with a deadband: `|x| ≤ deadband` is 0, so
//! the commands are the 9 canonical `(a, b)`, `a, b ∈ {−1, 0, 1}`.

use crate::reallog::{Odometry, Scan};

/// How velocities are measured from odometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CommandModel {
    /// `(v, ω)` from poses: forward velocity (m/s), angular velocity (rad/s).
    Unicycle,
    /// `(v_left, v_right)` from wheel ticks (m/s), or, with `twist_axle`,
    /// the twist `(v, ω) = ((v_l + v_r)/2, (v_r − v_l)/axle)` they imply.
    DifferentialDrive {
        /// Ticks per wheel turn.
        ticks_per_turn: f64,
        /// Wheel radius, metres.
        wheel_radius: f64,
        /// Report the twist `(v, ω)` for this axle width (metres) instead
        /// of the wheel speeds: forward arcs, which are all (+, +) in wheel
        /// speeds, then separate from straight motion.
        twist_axle: Option<f64>,
    },
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut a = a.rem_euclid(t);
    if a > std::f64::consts::PI {
        a -= t;
    }
    a
}

/// The two velocity components between scans `a` and `b`, or `None` when
/// the time step is not positive or the odometry does not fit the model.
/// A unicycle takes scan `a`'s own velocity when it has one (a command as
/// sent, or the odometry's twist), else the motion between the poses.
pub fn velocity(model: CommandModel, a: &Scan, b: &Scan) -> Option<[f64; 2]> {
    let dt = b.t - a.t;
    if !(dt > 0.0 && dt.is_finite()) {
        return None;
    }
    if let (CommandModel::Unicycle, Some(v)) = (model, a.velocity) {
        // the velocity in effect from scan a on: sent, or the odometry's twist
        return Some(v);
    }
    match (model, a.odometry, b.odometry) {
        (CommandModel::Unicycle, Odometry::Pose([x0, y0, t0]), Odometry::Pose([x1, y1, t1])) => {
            let (dx, dy) = (x1 - x0, y1 - y0);
            let forward = dx * t0.cos() + dy * t0.sin();
            Some([forward / dt, wrap(t1 - t0) / dt])
        }
        (
            CommandModel::DifferentialDrive {
                ticks_per_turn,
                wheel_radius,
                twist_axle,
            },
            Odometry::Ticks([l0, r0]),
            Odometry::Ticks([l1, r1]),
        ) => {
            let k = std::f64::consts::TAU * wheel_radius / ticks_per_turn / dt;
            let (vl, vr) = ((l1 - l0) * k, (r1 - r0) * k);
            Some(match twist_axle {
                Some(axle) => [(vl + vr) / 2.0, (vr - vl) / axle],
                None => [vl, vr],
            })
        }
        _ => None,
    }
}

/// The sign of each component, 0 inside the deadband.
///
/// ```
/// use diffeolab::odometry::discretize;
/// assert_eq!(discretize([0.5, -0.01], [0.1, 0.05]), [1.0, 0.0]);
/// assert_eq!(discretize([-0.2, 0.3], [0.1, 0.05]), [-1.0, 1.0]);
/// ```
pub fn discretize(v: [f64; 2], deadband: [f64; 2]) -> [f64; 2] {
    let s = |x: f64, d: f64| {
        if x > d {
            1.0
        } else if x < -d {
            -1.0
        } else {
            0.0
        }
    };
    [s(v[0], deadband[0]), s(v[1], deadband[1])]
}

/// The default deadbands from the data: a tenth of the 90th percentile of
/// each component's magnitude, so that "still" is small compared with the
/// robot's typical motion whatever its units and speed.
pub fn auto_deadband(samples: &[[f64; 2]]) -> [f64; 2] {
    let q = |k: usize| {
        let mut v: Vec<f64> = samples
            .iter()
            .map(|s| s[k].abs())
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        0.1 * v[((v.len() - 1) as f64 * 0.9).round() as usize]
    };
    [q(0), q(1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(t: f64, odometry: Odometry) -> Scan {
        Scan {
            line: 1,
            t,
            ranges: vec![],
            odometry,
            velocity: None,
        }
    }

    #[test]
    fn velocities_from_poses_and_ticks() {
        let a = scan(0.0, Odometry::Pose([1.0, 1.0, std::f64::consts::FRAC_PI_2]));
        let b = scan(
            0.5,
            Odometry::Pose([1.0, 1.2, std::f64::consts::FRAC_PI_2 + 0.1]),
        );
        let v = velocity(CommandModel::Unicycle, &a, &b).unwrap();
        assert!((v[0] - 0.4).abs() < 1e-9 && (v[1] - 0.2).abs() < 1e-9);
        // backwards is negative
        let v = velocity(
            CommandModel::Unicycle,
            &b,
            &scan(1.0, Odometry::Pose([1.0, 1.0, 1.6708])),
        )
        .unwrap();
        assert!(v[0] < 0.0);
        let m = CommandModel::DifferentialDrive {
            ticks_per_turn: 2000.0,
            wheel_radius: 0.077,
            twist_axle: None,
        };
        let v = velocity(
            m,
            &scan(0.0, Odometry::Ticks([0.0, 0.0])),
            &scan(0.1, Odometry::Ticks([100.0, -50.0])),
        )
        .unwrap();
        assert!((v[0] - 100.0 * std::f64::consts::TAU * 0.077 / 2000.0 / 0.1).abs() < 1e-9);
        assert!(v[1] < 0.0);
        assert_eq!(velocity(m, &a, &b), None);
        // the twist of the same wheel speeds: v = (l + r)/2, ω = (r − l)/axle
        let t = CommandModel::DifferentialDrive {
            ticks_per_turn: 2000.0,
            wheel_radius: 0.077,
            twist_axle: Some(0.33),
        };
        let w = velocity(
            t,
            &scan(0.0, Odometry::Ticks([0.0, 0.0])),
            &scan(0.1, Odometry::Ticks([100.0, -50.0])),
        )
        .unwrap();
        assert!((w[0] - (v[0] + v[1]) / 2.0).abs() < 1e-9);
        assert!((w[1] - (v[1] - v[0]) / 0.33).abs() < 1e-9);
        assert_eq!(velocity(CommandModel::Unicycle, &b, &a), None);
    }

    /// Headings wrap at ±π: from π − 0.05 to −π + 0.05 is a left turn of
    /// 0.1 rad (not −2π + 0.1), the other way a right turn; forward is
    /// along the heading also there (facing −x, moving −x is forward).
    #[test]
    fn heading_differences_wrap_at_plus_minus_pi() {
        use std::f64::consts::PI;
        let p = |t: f64, x: f64, th: f64| scan(t, Odometry::Pose([x, 0.0, th]));
        let v = velocity(
            CommandModel::Unicycle,
            &p(0.0, 0.0, PI - 0.05),
            &p(0.5, -0.1, -PI + 0.05),
        )
        .unwrap();
        assert!((v[1] - 0.2).abs() < 1e-9, "{v:?}");
        assert!((v[0] - 0.2 * (PI - 0.05).cos().abs()).abs() < 1e-9, "{v:?}");
        let v = velocity(
            CommandModel::Unicycle,
            &p(0.0, 0.0, -PI + 0.05),
            &p(0.5, 0.0, PI - 0.05),
        )
        .unwrap();
        assert!((v[1] + 0.2).abs() < 1e-9, "{v:?}");
        // a whole turn and a bit between two scans reads as the bit
        let v = velocity(
            CommandModel::Unicycle,
            &p(0.0, 0.0, 0.1),
            &p(1.0, 0.0, 0.3 + 2.0 * PI),
        )
        .unwrap();
        assert!((v[1] - 0.2).abs() < 1e-9, "{v:?}");
        // exactly π either way is +π (the half-open interval (−π, π])
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
    }

    #[test]
    fn deadband_scales_with_the_data() {
        let s: Vec<[f64; 2]> = (0..100).map(|i| [i as f64 * 0.01, -(i as f64)]).collect();
        let d = auto_deadband(&s);
        assert!((d[0] - 0.1 * 0.89).abs() < 1e-9 && (d[1] - 8.9).abs() < 1e-9);
    }
}
