//! Servoing: from a start displaced from the goal pose by a random true
//! plan, close the loop every tuple interval. Three controllers share the
//! case and the step budget:
//! * **model**: from the current observation, predict every sequence of
//!   one or two commands with the learned maps; execute the first command
//!   of the one whose prediction gains most on the goal observation
//!   ([`dds::plan::gain`]: nearer the goal than the current observation,
//!   both measured with the prediction's certainty weights), or stop when
//!   none gains;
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
use dds::plan::{Image, gain};

/// What servoing needs of the model.
pub struct Model<'a> {
    /// φ_j.
    pub maps: &'a [Diffeo],
    /// The encoding of the readings.
    pub encoding: &'a Encoding,
    /// Γ scale.
    pub tau: f32,
}

/// The first command of the best one- or two-command lookahead by `gain`
/// (how much nearer the goal a state is than now; higher is better), or
/// `None` when no sequence gains (standing still is best). Ties go to the
/// shorter sequence, so a do-nothing command is never taken as the first
/// of two. `depth` 1 looks at single commands only.
pub fn lookahead<S>(
    depth: usize,
    n: usize,
    now: &S,
    step: impl Fn(&S, usize) -> S,
    gain: impl Fn(&S) -> f64,
) -> Option<usize> {
    let firsts: Vec<S> = (0..n).map(|a| step(now, a)).collect();
    let mut best = (0.0, None);
    for (a, s1) in firsts.iter().enumerate() {
        let g = gain(s1);
        if g > best.0 {
            best = (g, Some(a));
        }
    }
    if depth < 2 {
        return best.1;
    }
    let mut two = best;
    for (a, s1) in firsts.iter().enumerate() {
        for b in 0..n {
            let g = gain(&step(s1, b));
            if g > two.0 {
                two = (g, Some(a));
            }
        }
    }
    two.1
}

/// Model servo from the case's start: the final pose and the steps taken.
pub fn model_servo(
    exp: &Single,
    sim: &mut Simulator,
    m: &Model,
    case: &Case,
    budget: usize,
) -> (Pose, usize) {
    sim.place(case.start);
    let goal = Image::certain(case.y1.clone());
    for step in 0..budget {
        let y = Image::certain(observe(sim, m.encoding));
        let next = lookahead(
            2,
            m.maps.len(),
            &y,
            |im, c| im.after(&m.maps[c]),
            |im| gain(&y, im, &goal, m.tau),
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
pub fn oracle_servo(
    exp: &Single,
    sim: &mut Simulator,
    case: &Case,
    budget: usize,
    half: (f64, f64),
) -> (Pose, usize) {
    let dynamics = exp.scenario.robot.dynamics();
    let seconds =
        exp.interval_frames as f64 * exp.scenario.steps_per_frame as f64 * exp.scenario.dt;
    let twists: Vec<_> = exp.alphabet.iter().map(|&u| dynamics.twist(u)).collect();
    sim.place(case.start);
    let score = |p: &Pose| {
        let (t, r) = pose_error(p, &case.goal_pose);
        t / half.0 + r / half.1
    };
    for step in 0..budget {
        let now = sim.pose();
        let here = score(&now);
        let next = lookahead(
            2,
            twists.len(),
            &now,
            |p, c| p.integrate(twists[c], seconds),
            |p| here - score(p),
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

/// A random plan of the case's length, executed.
pub fn random_servo(exp: &Single, sim: &mut Simulator, case: &Case, rng: &mut SimRng) -> Pose {
    let plan = random_plan(&exp.alphabet, case.truth.len(), rng);
    let (_, poses) = execute(sim, case.start, &plan, exp.interval_frames);
    *poses.last().expect("start included")
}
