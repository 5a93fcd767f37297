use super::{Dynamics, Twist};

/// Car-like (kinematic bicycle): `u = (driving velocity, steering angle)`,
/// normalised. `ω = v · tan(δ) / wheelbase`, so it cannot turn in place:
/// with `u[0] = 0` every steering angle leaves the robot still.
#[derive(Clone, Debug, PartialEq)]
pub struct CarLike {
    /// Driving speed at `u[0] = 1`, m/s.
    pub max_linear: f64,
    /// Steering angle at `u[1] = 1`, radians.
    pub max_steering: f64,
    /// Distance between the axles, metres.
    pub wheelbase: f64,
}

impl Dynamics for CarLike {
    fn twist(&self, u: [f64; 2]) -> Twist {
        let v = u[0] * self.max_linear;
        let delta = u[1] * self.max_steering;
        Twist {
            v,
            omega: v * delta.tan() / self.wheelbase,
        }
    }
    fn name(&self) -> &'static str {
        "car-like"
    }
    fn command_names(&self) -> [&'static str; 2] {
        ["driving velocity", "steering angle"]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn cannot_turn_in_place() {
        let r = CarLike {
            max_linear: 0.3,
            max_steering: 0.6,
            wheelbase: 0.5,
        };
        assert_eq!(r.twist([0.0, 1.0]), Twist { v: 0.0, omega: 0.0 });
        let t = r.twist([-1.0, 1.0]);
        assert!(t.v < 0.0 && t.omega < 0.0);
    }
}
