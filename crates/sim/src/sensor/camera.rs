use super::texture::Appearance;
use super::{Sensor, SimRng};
use crate::dynamics::Pose;
use crate::world::World;
use dds::domain::Domain;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

/// A camera: a ring of `pixels` photoreceptors over a horizontal field of
/// view `fov` (< 360°), each reading the luminance of the surface its ray
/// hits (seeded texture per surface), with Gaussian noise, clamped to
/// [0, 1]. A ray that hits nothing within `max_range` reads 0.5.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Field of view, radians.
    pub fov: f32,
    /// Photoreceptors.
    pub pixels: usize,
    /// Longest ray, metres.
    pub max_range: f32,
    /// Luminance noise σ.
    pub noise_std: f32,
    /// Mounting pose on the robot: x, y (m), heading (rad).
    pub mount: [f32; 3],
    /// The world's textures.
    pub appearance: Arc<Appearance>,
}

impl Camera {
    /// Direction of pixel `i` in the sensor frame, radians (pixel 0 on the
    /// right).
    pub fn pixel_angle(&self, i: usize) -> f32 {
        pixel_angle(self.fov, self.pixels, i)
    }
}

/// Direction of pixel `i` of `pixels` over a field of view `fov`, in the
/// sensor frame, radians (positive to the left; pixel 0 on the right).
pub fn pixel_angle(fov: f32, pixels: usize, i: usize) -> f32 {
    -fov / 2.0 + (i as f32 + 0.5) * fov / pixels as f32
}

impl Sensor for Camera {
    fn len(&self) -> usize {
        self.pixels
    }

    fn wraps(&self) -> bool {
        false
    }

    fn range(&self) -> [f32; 2] {
        [0.0, 1.0]
    }

    fn domain(&self) -> Domain {
        Domain::new_1d(self.pixels, false)
    }

    fn observe(&self, world: &World, robot: &Pose, rng: &mut SimRng, out: &mut Vec<f32>) {
        let (s, c) = (robot.theta.sin() as f32, robot.theta.cos() as f32);
        let [mx, my, mt] = self.mount;
        let origin = [
            robot.x as f32 + c * mx - s * my,
            robot.y as f32 + s * mx + c * my,
        ];
        let heading = robot.theta as f32 + mt;
        let noise = Normal::new(0.0f32, self.noise_std.max(0.0)).expect("finite std");
        out.clear();
        for i in 0..self.pixels {
            let a = heading + self.pixel_angle(i);
            let v = match world.cast_hit(origin, [a.cos(), a.sin()], self.max_range) {
                Some(h) => self.appearance.luminance(h.surface, h.point),
                None => 0.5,
            };
            let v = if self.noise_std > 0.0 {
                v + noise.sample(rng)
            } else {
                v
            };
            out.push(v.clamp(0.0, 1.0));
        }
    }
}
