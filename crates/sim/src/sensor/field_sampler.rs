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
