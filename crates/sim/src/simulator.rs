//! The simulator: a robot body in a world, driven by the exploration
//! policy, read by a sensor at a fixed rate. No I/O: it yields [`Frame`]s.
//!
//! Frame `k` holds the observation `y_k` taken at `t_k`, the pose at `t_k`,
//! the command `u_k` held over `[t_k, t_{k+1})`, and whether the robot
//! touched an obstacle while moving from `t_{k-1}` to `t_k`.
//!
//! The robot is a disc, a kinematic body in the rapier2d world of
//! [`crate::physics`]: a step that would run into a wall, an obstacle or a
//! pedestrian stops at the surface and slides along it (motion into the
//! surface is dropped); boxes are pushed. Either way the contact is
//! recorded and the pose stays in free space. Pedestrians and boxes move
//! with every integration step; the sensors see them where they are at
//! each frame.

use crate::dynamics::{Dynamics, Pose};
use crate::physics::Physics;
use crate::policy::{Held, Policy};
use crate::sensor::{Sensor, SimRng};
use crate::world::World;
use rand::SeedableRng;
use serde::Serialize;

/// One frame of the simulation (see the module docs for timing).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Frame index.
    pub index: u64,
    /// Time, seconds.
    pub t: f64,
    /// Robot pose at `t`.
    pub pose: Pose,
    /// Index of the command held from `t` to the next frame;
    /// [`CONTINUOUS`] when a command value outside the alphabet is held
    /// (a continuous policy): see `value`.
    pub command: usize,
    /// The command value held from `t` to the next frame (normalised: the
    /// alphabet's entry for an index); `None` where the source records no
    /// value (a real log's frame, whose pair's command is `command`).
    pub value: Option<[f64; 2]>,
    /// Whether a contact occurred on the way to this frame.
    pub contact: bool,
    /// Sensor readings at `t`.
    pub readings: Vec<f32>,
}

/// The command index of a frame that holds a command value outside the
/// alphabet (a continuous policy); equal to [`dds::tuples::NO_COMMAND`],
/// so a discrete learner never learns from such frames.
pub const CONTINUOUS: usize = dds::tuples::NO_COMMAND;

/// Derive an independent seed for one purpose from the experiment seed.
pub fn derive_seed(seed: u64, purpose: u64) -> u64 {
    // splitmix64 of (seed, purpose)
    let mut z = seed ^ purpose.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed purposes.
pub mod purpose {
    /// World generation.
    pub const WORLD: u64 = 1;
    /// Start pose.
    pub const START: u64 = 2;
    /// Sensor noise.
    pub const NOISE: u64 = 3;
    /// Exploration policy.
    pub const POLICY: u64 = 4;
    /// Camera textures and the scalar field of the world.
    pub const APPEARANCE: u64 = 5;
    /// Random nuisances of a sweep (permutations of labels or sensels).
    pub const NUISANCE: u64 = 6;
    /// The start, policy and noise streams of one shard of a simulation
    /// (then derived again with the shard's index).
    pub const SHARD: u64 = 7;
    /// The start poses and true plans of the planning benchmark.
    pub const PLAN: u64 = 8;
    /// Where the pedestrians and boxes start and where pedestrians walk.
    pub const MOVERS: u64 = 9;
}

/// A running simulation.
pub struct Simulator {
    world: World,
    dynamics: Box<dyn Dynamics>,
    radius: f32,
    alphabet: Vec<[f64; 2]>,
    sensor: Box<dyn Sensor>,
    policy: Policy,
    dt: f64,
    steps_per_frame: usize,
    pose: Pose,
    index: u64,
    hold_left: usize,
    command: usize,
    value: [f64; 2],
    contact: bool,
    contacts_total: u64,
    noise_rng: SimRng,
    policy_rng: SimRng,
    physics: Physics,
}

/// Everything needed to build a [`Simulator`] (already checked).
pub struct SimSetup {
    /// The world.
    pub world: World,
    /// The robot's kinematics.
    pub dynamics: Box<dyn Dynamics>,
    /// Robot body radius, metres.
    pub radius: f32,
    /// The command alphabet (normalised commands).
    pub alphabet: Vec<[f64; 2]>,
    /// The sensor.
    pub sensor: Box<dyn Sensor>,
    /// The exploration policy.
    pub policy: Policy,
    /// Integration time step, seconds.
    pub dt: f64,
    /// Integration steps per sensor frame.
    pub steps_per_frame: usize,
    /// Experiment seed (noise and policy streams are derived from it).
    pub seed: u64,
    /// Start pose; `None` picks a random free pose from the seed.
    pub start: Option<Pose>,
}

/// Why a simulation could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scenario's world or robot does not work out (too few obstacles
    /// placed, no free start): the file, the key, the value and the fix.
    #[error("{file}: {key} = {value}: {message}")]
    Scenario {
        /// The scenario file.
        file: std::path::PathBuf,
        /// Dotted key.
        key: String,
        /// The value found.
        value: String,
        /// What went wrong and what to change.
        message: String,
    },
    /// No free start pose.
    #[error(
        "no free start position with {0} m of clearance in this world; use fewer or smaller obstacles or a larger arena"
    )]
    NoFreeStart(f32),
    /// The given start pose is not free.
    #[error(
        "start pose ({x}, {y}) is not in free space (clearance {clearance:.3} m < robot radius {radius} m)"
    )]
    StartBlocked {
        /// x
        x: f64,
        /// y
        y: f64,
        /// clearance found
        clearance: f32,
        /// robot radius
        radius: f32,
    },
}

impl Simulator {
    /// Start a simulation.
    pub fn new(s: SimSetup) -> Result<Self, SimError> {
        let pose = match s.start {
            Some(p) => {
                let (c, _) = s.world.clearance([p.x as f32, p.y as f32]);
                if c < s.radius {
                    return Err(SimError::StartBlocked {
                        x: p.x,
                        y: p.y,
                        clearance: c,
                        radius: s.radius,
                    });
                }
                p
            }
            None => {
                let seed = derive_seed(s.seed, purpose::START);
                let clearance = s.radius * 2.0 + 0.2;
                let p = s
                    .world
                    .free_point(clearance, seed)
                    .ok_or(SimError::NoFreeStart(clearance))?;
                let theta =
                    (seed % 3600) as f64 / 3600.0 * std::f64::consts::TAU - std::f64::consts::PI;
                Pose {
                    x: p[0] as f64,
                    y: p[1] as f64,
                    theta,
                }
            }
        };
        let physics = Physics::new(
            &s.world,
            s.radius,
            &pose,
            derive_seed(s.seed, purpose::MOVERS),
        );
        let mut world = s.world;
        world.set_movers(physics.outlines());
        let value = s.alphabet.first().copied().unwrap_or([0.0, 0.0]);
        Ok(Simulator {
            world,
            physics,
            dynamics: s.dynamics,
            radius: s.radius,
            alphabet: s.alphabet,
            sensor: s.sensor,
            policy: s.policy,
            dt: s.dt,
            steps_per_frame: s.steps_per_frame,
            pose,
            index: 0,
            hold_left: 0,
            command: 0,
            value,
            contact: false,
            contacts_total: 0,
            noise_rng: SimRng::seed_from_u64(derive_seed(s.seed, purpose::NOISE)),
            policy_rng: SimRng::seed_from_u64(derive_seed(s.seed, purpose::POLICY)),
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The sensor.
    pub fn sensor(&self) -> &dyn Sensor {
        self.sensor.as_ref()
    }

    /// Switch to another policy from the next hold on (the current hold
    /// ends now).
    pub fn set_policy(&mut self, policy: Policy) {
        self.policy = policy;
        self.hold_left = 0;
    }

    /// Frames with a contact so far.
    pub fn contacts(&self) -> u64 {
        self.contacts_total
    }

    /// Seconds between frames.
    pub fn frame_period(&self) -> f64 {
        self.dt * self.steps_per_frame as f64
    }

    /// The robot's pose now.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Put the robot at `pose` (no check of free space: give a pose the
    /// world's clearance allows).
    pub fn place(&mut self, pose: Pose) {
        self.pose = pose;
        self.physics.place(&pose);
    }

    /// The sensor's readings at the current pose (draws sensor noise).
    pub fn observe(&mut self) -> Vec<f32> {
        let mut readings = Vec::with_capacity(self.sensor.len());
        self.sensor
            .observe(&self.world, &self.pose, &mut self.noise_rng, &mut readings);
        readings
    }

    /// Hold command `command` for `frames` frames outside the policy, as
    /// [`Simulator::next_frame`] moves; whether any step touched an
    /// obstacle.
    pub fn hold(&mut self, command: usize, frames: usize) -> bool {
        let mut contact = false;
        for _ in 0..frames {
            contact |= self.advance(self.alphabet[command]);
        }
        contact
    }

    /// The physics: pedestrians placed, boxes placed.
    pub fn movers(&self) -> (usize, usize) {
        (self.physics.pedestrians(), self.physics.boxes())
    }

    /// Hold the command value `u` for one frame's integration steps;
    /// whether any step touched something.
    fn advance(&mut self, u: [f64; 2]) -> bool {
        let twist = self.dynamics.twist(u);
        let mut contact = false;
        for _ in 0..self.steps_per_frame {
            let next = self.pose.integrate(twist, self.dt);
            let (p, hit) = self.physics.step(&self.pose, &next, self.dt as f32);
            contact |= hit;
            self.pose = p;
        }
        if self.physics.has_movers() {
            self.world.set_movers(self.physics.outlines());
        }
        contact
    }

    /// The robot body's radius, metres.
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// Observe, choose the command, then move to the next frame's pose.
    pub fn next_frame(&mut self) -> Frame {
        let mut readings = Vec::with_capacity(self.sensor.len());
        self.sensor
            .observe(&self.world, &self.pose, &mut self.noise_rng, &mut readings);
        if self.hold_left == 0 {
            let (held, k) = self.policy.next(&mut self.policy_rng);
            (self.command, self.value) = match held {
                Held::Index(j) => (j, self.alphabet[j]),
                Held::Value(u) => (CONTINUOUS, u),
            };
            self.hold_left = k;
        }
        self.hold_left -= 1;
        let frame = Frame {
            index: self.index,
            t: self.index as f64 * self.frame_period(),
            pose: self.pose,
            command: self.command,
            value: Some(self.value),
            contact: self.contact,
            readings,
        };
        let contact = self.advance(self.value);
        self.contact = contact;
        self.contacts_total += contact as u64;
        self.index += 1;
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Unicycle;
    use crate::policy::RandomHold;
    use crate::sensor::RangeFinder;
    use crate::world::WorldParams;

    fn setup(seed: u64) -> SimSetup {
        let world = World::generate(&WorldParams::default(), derive_seed(seed, purpose::WORLD));
        SimSetup {
            world,
            dynamics: Box::new(Unicycle {
                max_linear: 0.5,
                max_angular: 0.4,
            }),
            radius: 0.2,
            alphabet: vec![[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]],
            sensor: Box::new(RangeFinder::full_circle(36)),
            policy: Policy::RandomHold(RandomHold {
                n_commands: 3,
                min_frames: 5,
                max_frames: 40,
            }),
            dt: 0.05,
            steps_per_frame: 2,
            seed,
            start: None,
        }
    }

    #[test]
    fn same_seed_same_frames() {
        let mut a = Simulator::new(setup(5)).unwrap();
        let mut b = Simulator::new(setup(5)).unwrap();
        for _ in 0..200 {
            assert_eq!(a.next_frame(), b.next_frame());
        }
    }

    #[test]
    fn robot_never_enters_obstacles() {
        let mut s = Simulator::new(setup(2)).unwrap();
        for _ in 0..3000 {
            let f = s.next_frame();
            let (c, _) = s.world().clearance([f.pose.x as f32, f.pose.y as f32]);
            assert!(c >= 0.2 * 0.999, "clearance {c} at frame {}", f.index);
        }
        assert!(
            s.contacts() > 0,
            "a long random walk in clutter should touch something"
        );
    }

    #[test]
    fn a_continuous_policy_holds_values_outside_the_alphabet() {
        use crate::policy::ContinuousHold;
        let mut s = Simulator::new(SimSetup {
            policy: Policy::Continuous(ContinuousHold {
                min_frames: 5,
                max_frames: 20,
                still: 0.0,
            }),
            ..setup(3)
        })
        .unwrap();
        let frames: Vec<Frame> = (0..400).map(|_| s.next_frame()).collect();
        assert!(frames.iter().all(|f| f.command == CONTINUOUS));
        let values: Vec<[f64; 2]> = frames.iter().map(|f| f.value.unwrap()).collect();
        let changes = values.windows(2).filter(|w| w[0] != w[1]).count();
        assert!(
            (20..=80).contains(&changes),
            "{changes} changes in 400 frames"
        );
        assert!(
            values
                .iter()
                .any(|u| setup(3).alphabet.iter().all(|a| a != u))
        );
        // the robot moves by the value held: a forward value moves it
        let moved = frames
            .windows(2)
            .filter(|w| w[0].value.unwrap()[0].abs() > 0.5 && !w[1].contact)
            .all(|w| (w[1].pose.x - w[0].pose.x).hypot(w[1].pose.y - w[0].pose.y) > 1e-3);
        assert!(moved);
    }

    #[test]
    fn an_alphabet_policy_records_the_alphabet_value() {
        let mut s = Simulator::new(setup(1)).unwrap();
        for _ in 0..100 {
            let f = s.next_frame();
            assert_eq!(f.value, Some(setup(1).alphabet[f.command]));
        }
    }

    #[test]
    fn commands_are_held() {
        let mut s = Simulator::new(setup(1)).unwrap();
        let cmds: Vec<usize> = (0..500).map(|_| s.next_frame().command).collect();
        let mut run = 1;
        for w in cmds.windows(2) {
            if w[0] == w[1] {
                run += 1;
            } else {
                assert!(run >= 5, "a hold shorter than the minimum");
                run = 1;
            }
        }
    }
}
