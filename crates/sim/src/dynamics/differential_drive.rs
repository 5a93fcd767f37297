use super::{Dynamics, Twist};

/// Differential drive: `u = (left wheel velocity, right wheel velocity)`,
/// normalised. `v = (v_l + v_r)/2`, `ω = (v_r − v_l)/axle`.
#[derive(Clone, Debug, PartialEq)]
pub struct DifferentialDrive {
    /// Wheel rim speed at `u = ±1`, m/s.
    pub max_wheel: f64,
    /// Distance between the wheels, metres.
    pub axle: f64,
}

impl Dynamics for DifferentialDrive {
    fn twist(&self, u: [f64; 2]) -> Twist {
        let vl = u[0] * self.max_wheel;
        let vr = u[1] * self.max_wheel;
        Twist {
            v: 0.5 * (vl + vr),
            omega: (vr - vl) / self.axle,
        }
    }
    fn name(&self) -> &'static str {
        "differential-drive"
    }
    fn command_names(&self) -> [&'static str; 2] {
        ["left wheel velocity", "right wheel velocity"]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn wheels_to_twist() {
        let r = DifferentialDrive {
            max_wheel: 0.2,
            axle: 0.4,
        };
        assert_eq!(r.twist([1.0, 1.0]), Twist { v: 0.2, omega: 0.0 });
        assert_eq!(r.twist([-1.0, 1.0]), Twist { v: 0.0, omega: 1.0 });
    }
}
