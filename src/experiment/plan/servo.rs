//! Servoing: from a start displaced from the goal pose by a random true
//! plan, close the loop every tuple interval. Three controllers share the
//! case and the step budget:
//! * **model**: from the current observation, predict every sequence of
//!   one or two commands with the learned maps; execute the first command
//!   of the one whose prediction is nearest the goal observation, or stop
//!   when none is predicted nearer than the current observation;
//! * **random** (a lower bound): a random plan of the displacement's
//!   length, drawn like the true plans;
//! * **oracle** (an upper bound): the same lookahead on the *poses*
//!   (kinematics without obstacles), with the pose error
//!   `t / t½ + r / r½` in units of half a command step.

use super::cases::{Case, execute, observe, pose_error, random_plan};
use crate::config::Single;
use crate::dynamics::Pose;
use crate::encoding::Encoding;
use crate::sensor::SimRng;
use crate::sim::Simulator;
use dds::diffeo::Diffeo;
use dds::plan::{Image, distance};

/// What servoing needs of the model.
pub struct Model<'a> {
    /// φ_j.
    pub maps: &'a [Diffeo],
    /// The encoding of the readings.
    pub encoding: &'a Encoding,
    /// Γ scale.
    pub tau: f32,
}

/// The first command of the best one- or two-command lookahead under
/// `score` (lower is better), or `None` when standing still scores best.
fn lookahead<S: Clone>(n: usize, now: &S, step: impl Fn(&S, usize) -> S, score: impl Fn(&S) -> f64) -> Option<usize> {
    let mut best = (score(now), None);
    for a in 0..n {
        let s1 = step(now, a);
        let d1 = score(&s1);
        if d1 < best.0 {
            best = (d1, Some(a));
        }
        for b in 0..n {
            let d2 = score(&step(&s1, b));
            if d2 < best.0 {
                best = (d2, Some(a));
            }
        }
    }
    best.1
}

/// Model servo from the case's start: the final pose and the steps taken.
pub fn model_servo(exp: &Single, sim: &mut Simulator, m: &Model, case: &Case, budget: usize) -> (Pose, usize) {
    sim.place(case.start);
    let goal = Image::certain(case.y1.clone());
    for step in 0..budget {
        let y = Image::certain(observe(sim, m.encoding));
        let next = lookahead(
            m.maps.len(),
            &y,
            |im, c| im.after(&m.maps[c]),
            |im| distance(im, &goal, m.tau),
        );
        match next {
            Some(c) => {
                sim.hold(c, exp.interval_frames);
            }
            None => return (sim.pose(), step),
        }
    }
    (sim.pose(), budget)
}

/// Oracle servo on the poses.
pub fn oracle_servo(exp: &Single, sim: &mut Simulator, case: &Case, budget: usize, half: (f64, f64)) -> (Pose, usize) {
    let dynamics = exp.scenario.robot.dynamics();
    let seconds = exp.interval_frames as f64 * exp.scenario.steps_per_frame as f64 * exp.scenario.dt;
    let twists: Vec<_> = exp.alphabet.iter().map(|&u| dynamics.twist(u)).collect();
    sim.place(case.start);
    let score = |p: &Pose| {
        let (t, r) = pose_error(p, &case.goal_pose);
        t / half.0 + r / half.1
    };
    for step in 0..budget {
        let now = sim.pose();
        let next = lookahead(twists.len(), &now, |p, c| p.integrate(twists[c], seconds), score);
        match next {
            Some(c) => {
                sim.hold(c, exp.interval_frames);
            }
            None => return (sim.pose(), step),
        }
    }
    (sim.pose(), budget)
}

/// A random plan of the case's length, executed.
pub fn random_servo(exp: &Single, sim: &mut Simulator, case: &Case, rng: &mut SimRng) -> Pose {
    let plan = random_plan(&exp.alphabet, case.truth.len(), rng);
    let (_, poses) = execute(sim, case.start, &plan, exp.interval_frames);
    *poses.last().expect("start included")
}
