//! Robot dynamics: a normalised command `u ∈ [-1,1]²` becomes a body twist
//! (linear velocity `v` along the heading, angular velocity `ω`), and a
//! constant twist is integrated over a time step exactly (motion along a
//! circular arc).
//!
//! One trait, one file per robot: [`Unicycle`], [`CarLike`],
//! [`DifferentialDrive`].

mod car_like;
mod differential_drive;
mod unicycle;

pub use car_like::CarLike;
pub use differential_drive::DifferentialDrive;
pub use unicycle::Unicycle;

use serde::Serialize;

/// A planar pose: position (m) and heading (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Pose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading, radians, in (-π, π].
    pub theta: f64,
}

/// A body twist: forward velocity (m/s) and angular velocity (rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Twist {
    /// Forward velocity, m/s.
    pub v: f64,
    /// Angular velocity, rad/s (counter-clockwise positive).
    pub omega: f64,
}

/// A robot's kinematics, from normalised commands to twists.
pub trait Dynamics: Send + Sync {
    /// The twist produced by the normalised command `u ∈ [-1,1]²`.
    fn twist(&self, u: [f64; 2]) -> Twist;
    /// A short name ("unicycle", "car-like", "differential-drive").
    fn name(&self) -> &'static str;
    /// What each of the two command components means, for reports.
    fn command_names(&self) -> [&'static str; 2];
}

fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut a = a.rem_euclid(t);
    if a > std::f64::consts::PI {
        a -= t;
    }
    a
}

impl Pose {
    /// The pose reached by holding `twist` for `dt` seconds, integrated
    /// exactly (a straight line when ω = 0, a circular arc otherwise).
    ///
    /// ```
    /// use sim::dynamics::{Pose, Twist};
    /// let p = Pose { x: 0.0, y: 0.0, theta: 0.0 };
    /// // a quarter circle of radius 1
    /// let q = p.integrate(Twist { v: 1.0, omega: 1.0 }, std::f64::consts::FRAC_PI_2);
    /// assert!((q.x - 1.0).abs() < 1e-12 && (q.y - 1.0).abs() < 1e-12);
    /// ```
    pub fn integrate(&self, twist: Twist, dt: f64) -> Pose {
        let Twist { v, omega } = twist;
        let th = self.theta;
        let dth = omega * dt;
        let (x, y) = if dth.abs() < 1e-9 {
            // second-order expansion of the arc for tiny rotations
            let mid = th + dth / 2.0;
            (self.x + v * dt * mid.cos(), self.y + v * dt * mid.sin())
        } else {
            let r = v / omega;
            (
                self.x + r * ((th + dth).sin() - th.sin()),
                self.y - r * ((th + dth).cos() - th.cos()),
            )
        };
        Pose {
            x,
            y,
            theta: wrap_angle(th + dth),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_and_turn_in_place() {
        let p = Pose {
            x: 1.0,
            y: 2.0,
            theta: std::f64::consts::FRAC_PI_2,
        };
        let q = p.integrate(Twist { v: 0.5, omega: 0.0 }, 2.0);
        assert!((q.x - 1.0).abs() < 1e-12 && (q.y - 3.0).abs() < 1e-12);
        let q = p.integrate(Twist { v: 0.0, omega: 1.0 }, 1.0);
        assert_eq!((q.x, q.y), (1.0, 2.0));
        assert!((q.theta - (std::f64::consts::FRAC_PI_2 + 1.0)).abs() < 1e-12);
    }

    #[test]
    fn exact_integration_composes() {
        // Two half steps equal one full step for a constant twist.
        let p = Pose {
            x: 0.3,
            y: -0.2,
            theta: 0.7,
        };
        let tw = Twist {
            v: 0.4,
            omega: -0.9,
        };
        let a = p.integrate(tw, 0.8);
        let b = p.integrate(tw, 0.4).integrate(tw, 0.4);
        assert!((a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12);
        assert!((a.theta - b.theta).abs() < 1e-12);
    }
}
