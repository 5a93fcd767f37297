//! A pedestrian: a disc walking at a constant speed towards a goal, a new
//! goal when it arrives or when it has been stuck for a while.

use rapier2d::prelude::{RigidBodyHandle, Vector};

/// Within this distance of its goal a pedestrian has arrived, metres.
pub const ARRIVED: f32 = 0.1;
/// A step that covers less than this fraction of the distance asked is
/// stuck; this many stuck steps in a row and the pedestrian picks a new
/// goal.
pub const STUCK_FRACTION: f32 = 0.3;
/// See [`STUCK_FRACTION`].
pub const STUCK_STEPS: u32 = 10;

/// One pedestrian's state.
pub struct Pedestrian {
    /// Its kinematic body.
    pub body: RigidBodyHandle,
    /// Disc radius, metres.
    pub radius: f32,
    speed: f32,
    goal: Option<Vector>,
    stuck: u32,
}

impl Pedestrian {
    /// A pedestrian with no goal yet (it picks one after its first step).
    pub fn new(body: RigidBodyHandle, radius: f32, speed: f32) -> Self {
        Pedestrian {
            body,
            radius,
            speed,
            goal: None,
            stuck: 0,
        }
    }

    /// The translation it wants this step, from `at`.
    pub fn desired(&self, at: Vector, dt: f32) -> Vector {
        let Some(goal) = self.goal else {
            return Vector::ZERO;
        };
        let d = goal - at;
        let len = d.length();
        if len < 1e-6 {
            return Vector::ZERO;
        }
        d / len * (self.speed * dt).min(len)
    }

    /// After a step that reached `at` (moving `moved` of `asked` metres):
    /// a new goal from `pick(at, radius)` when it has arrived, has none, or
    /// is stuck.
    pub fn after_step(
        &mut self,
        at: Vector,
        moved: f32,
        asked: f32,
        mut pick: impl FnMut(Vector, f32) -> Vector,
    ) {
        if asked > 0.0 && moved < STUCK_FRACTION * asked {
            self.stuck += 1;
        } else {
            self.stuck = 0;
        }
        let arrived = self.goal.is_none_or(|g| (g - at).length() < ARRIVED);
        if arrived || self.stuck >= STUCK_STEPS {
            self.goal = Some(pick(at, self.radius));
            self.stuck = 0;
        }
    }
}
