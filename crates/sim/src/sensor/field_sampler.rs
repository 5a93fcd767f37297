use super::texture::Appearance;
use super::{Sensor, SimRng};
use crate::dynamics::Pose;
use crate::world::World;
use dds::domain::Domain;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

/// A field sampler: a `rows × cols` grid of sensels on the robot, `spacing`
/// metres apart, centred on the robot and turning with it, each reading the
/// world's smooth scalar field at its position, with Gaussian noise.
/// Row 0 is the front row; column 0 the leftmost.
#[derive(Clone, Debug)]
pub struct FieldSampler {
    /// Grid rows (along the heading).
    pub rows: usize,
    /// Grid columns (across).
    pub cols: usize,
    /// Distance between sensels, metres.
    pub spacing: f32,
    /// Noise σ.
    pub noise_std: f32,
    /// The world's field.
    pub appearance: Arc<Appearance>,
}

impl Sensor for FieldSampler {
    fn len(&self) -> usize {
        self.rows * self.cols
    }

    fn wraps(&self) -> bool {
        false
    }

    fn range(&self) -> [f32; 2] {
        [0.0, 1.0]
    }

    fn domain(&self) -> Domain {
        Domain::new_2d(self.rows, false, self.cols, false)
    }

    fn observe(&self, _world: &World, robot: &Pose, rng: &mut SimRng, out: &mut Vec<f32>) {
        let (s, c) = (robot.theta.sin() as f32, robot.theta.cos() as f32);
        let noise = Normal::new(0.0f32, self.noise_std.max(0.0)).expect("finite std");
        out.clear();
        for r in 0..self.rows {
            for k in 0..self.cols {
                // robot frame: x forward, y left
                let fx = ((self.rows - 1) as f32 / 2.0 - r as f32) * self.spacing;
                let fy = ((self.cols - 1) as f32 / 2.0 - k as f32) * self.spacing;
                let p = [
                    robot.x as f32 + c * fx - s * fy,
                    robot.y as f32 + s * fx + c * fy,
                ];
                let v = self.appearance.field(p);
                out.push(if self.noise_std > 0.0 {
                    v + noise.sample(rng)
                } else {
                    v
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldParams;
    use rand::SeedableRng;

    fn sampler() -> (FieldSampler, World) {
        let p = WorldParams {
            arena: [10.0, 8.0],
            obstacles: 0,
            ..WorldParams::default()
        };
        let w = World::generate(&p, 0);
        let a = Appearance::generate(w.surfaces(), p.arena, 12, 5);
        let f = FieldSampler {
            rows: 3,
            cols: 4,
            spacing: 0.5,
            noise_std: 0.0,
            appearance: Arc::new(a),
        };
        (f, w)
    }

    /// Sensel (r, k) reads the field at the robot's position plus
    /// `((rows−1)/2 − r, (cols−1)/2 − k) · spacing` in the robot frame (x
    /// forward, y left): row 0 in front, column 0 on the left, turning
    /// with the robot.
    #[test]
    fn sensels_sit_on_a_grid_that_turns_with_the_robot() {
        let (f, w) = sampler();
        let mut rng = SimRng::seed_from_u64(0);
        let mut out = vec![];
        for theta in [0.0, std::f64::consts::FRAC_PI_2] {
            let pose = Pose {
                x: 5.0,
                y: 4.0,
                theta,
            };
            f.observe(&w, &pose, &mut rng, &mut out);
            assert_eq!(out.len(), 12);
            for r in 0..3 {
                for k in 0..4 {
                    let (fx, fy) = ((1.0 - r as f32) * 0.5, (1.5 - k as f32) * 0.5);
                    let p = if theta == 0.0 {
                        [5.0 + fx, 4.0 + fy]
                    } else {
                        [5.0 - fy, 4.0 + fx]
                    };
                    let want = f.appearance.field(p);
                    assert!((out[r * 4 + k] - want).abs() < 1e-5, "θ {theta} ({r}, {k})");
                }
            }
        }
        // the field varies, so the test sees the positions
        assert!(out.iter().any(|&v| (v - out[0]).abs() > 1e-3));
    }

    /// Driving forward by one spacing moves the content one row back:
    /// `y1[r] = y0[r − 1]`, a pull-back φ(r, k) = (r − 1, k).
    #[test]
    fn a_step_forward_shifts_the_rows_back() {
        let (f, w) = sampler();
        let mut rng = SimRng::seed_from_u64(0);
        let (mut y0, mut y1) = (vec![], vec![]);
        let th: f64 = 0.3;
        f.observe(
            &w,
            &Pose {
                x: 5.0,
                y: 4.0,
                theta: th,
            },
            &mut rng,
            &mut y0,
        );
        let step = Pose {
            x: 5.0 + 0.5 * th.cos(),
            y: 4.0 + 0.5 * th.sin(),
            theta: th,
        };
        f.observe(&w, &step, &mut rng, &mut y1);
        for r in 1..3 {
            for k in 0..4 {
                assert!(
                    (y1[r * 4 + k] - y0[(r - 1) * 4 + k]).abs() < 1e-4,
                    "({r}, {k})"
                );
            }
        }
        assert!(
            (0..4).any(|k| (y1[k] - y0[k]).abs() > 1e-4),
            "the front row sees new ground"
        );
    }

    #[test]
    fn noise_is_added_only_when_asked() {
        let (mut f, w) = sampler();
        let pose = Pose {
            x: 5.0,
            y: 4.0,
            theta: 0.0,
        };
        let (mut a, mut b) = (vec![], vec![]);
        f.observe(&w, &pose, &mut SimRng::seed_from_u64(1), &mut a);
        f.noise_std = 0.05;
        f.observe(&w, &pose, &mut SimRng::seed_from_u64(1), &mut b);
        assert!(a.iter().zip(&b).any(|(x, y)| x != y));
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.5));
        assert_eq!(f.domain(), Domain::new_2d(3, false, 4, false));
        assert!(!f.wraps());
    }
}
