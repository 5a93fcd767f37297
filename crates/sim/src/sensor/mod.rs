//! Sensors: what the robot reads at a pose. One trait, one file per sensor.
//!
//! A sensor does no I/O; its noise comes from the caller's seeded RNG, drawn
//! sequentially so results do not depend on the thread count.

mod camera;
mod camera2d;
mod field_sampler;
mod range_finder;
mod texture;

pub use camera::{Camera, pixel_angle as camera_pixel_angle};
pub use camera2d::{Camera2d, Camera2dParams};
pub use field_sampler::FieldSampler;
pub use range_finder::{NoReturn, Occlusion, RangeFinder};
pub use texture::Appearance;

use crate::dynamics::Pose;

use crate::world::World;

/// The RNG type of the simulation (seeded, reproducible across platforms).
pub type SimRng = rand::rngs::ChaCha8Rng;

/// A sensor mounted on the robot.
pub trait Sensor: Send + Sync {
    /// Number of readings per observation.
    fn len(&self) -> usize;
    /// Never true: a sensor has readings.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Read the world from the robot pose, writing `len()` values to `out`.
    fn observe(&self, world: &World, robot: &Pose, rng: &mut SimRng, out: &mut Vec<f32>);
    /// Whether the readings' index wraps around (a full circle).
    fn wraps(&self) -> bool;
    /// The valid range of readings `[lo, hi]`.
    fn range(&self) -> [f32; 2];
    /// The readings' own domain (1D for a ring of sensels, 2D for a grid).
    fn domain(&self) -> dds::domain::Domain;
}
