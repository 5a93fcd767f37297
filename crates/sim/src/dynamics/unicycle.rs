use super::{Dynamics, Twist};

/// Unicycle: `u = (linear velocity, angular velocity)`, normalised.
#[derive(Clone, Debug, PartialEq)]
pub struct Unicycle {
    /// Forward speed at `u[0] = 1`, m/s.
    pub max_linear: f64,
    /// Angular speed at `u[1] = 1`, rad/s.
    pub max_angular: f64,
}

impl Dynamics for Unicycle {
    fn twist(&self, u: [f64; 2]) -> Twist {
        Twist {
            v: u[0] * self.max_linear,
            omega: u[1] * self.max_angular,
        }
    }
    fn name(&self) -> &'static str {
        "unicycle"
    }
    fn command_names(&self) -> [&'static str; 2] {
        ["linear velocity", "angular velocity"]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn scales_commands() {
        let r = Unicycle {
            max_linear: 0.3,
            max_angular: 0.4,
        };
        assert_eq!(
            r.twist([1.0, -1.0]),
            Twist {
                v: 0.3,
                omega: -0.4
            }
        );
    }
}
