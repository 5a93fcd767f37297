//! Test cases from the simulator: a start pose in free space, a random
//! true plan, and the observations before and after executing it.

use crate::config::Single;
use crate::dynamics::Pose;
use crate::encoding::Encoding;
use crate::sensor::SimRng;
use crate::sim::{Simulator, derive_seed, purpose};
use rand::{RngExt, SeedableRng};

/// One planning or servoing case.
#[derive(Clone, Debug)]
pub struct Case {
    /// Start pose.
    pub start: Pose,
    /// The true plan (alphabet indices), first command first.
    pub truth: Vec<usize>,
    /// The pose after executing it.
    pub goal_pose: Pose,
    /// The observation at the start (encoded).
    pub y0: Vec<f32>,
    /// The simulated observation after the true plan (encoded).
    pub y1: Vec<f32>,
}

/// Redraws of a case before giving up (the world is too cluttered).
pub const MAX_REDRAWS: usize = 1000;

/// The encoded observation at the simulator's pose.
pub fn observe(sim: &mut Simulator, enc: &Encoding) -> Vec<f32> {
    let readings = sim.observe();
    let mut y = Vec::new();
    enc.encode(&readings, &mut y);
    y
}

/// Execute `plan` from `start`, each command for one tuple interval;
/// whether it touched an obstacle, and the poses after each command
/// (the start first).
pub fn execute(
    sim: &mut Simulator,
    start: Pose,
    plan: &[usize],
    frames: usize,
) -> (bool, Vec<Pose>) {
    sim.place(start);
    let mut poses = vec![start];
    let mut contact = false;
    for &c in plan {
        contact |= sim.hold(c, frames);
        poses.push(sim.pose());
    }
    (contact, poses)
}

/// A random plan of `len` commands that move (a zero command is left out),
/// with no immediate undo (`u` then `−u`).
pub fn random_plan(alphabet: &[[f64; 2]], len: usize, rng: &mut SimRng) -> Vec<usize> {
    let moving: Vec<usize> = (0..alphabet.len())
        .filter(|&j| alphabet[j] != [0.0, 0.0])
        .collect();
    let mut plan: Vec<usize> = Vec::with_capacity(len);
    while plan.len() < len {
        let c = moving[rng.random_range(0..moving.len())];
        let undo = plan.last().is_some_and(|&l| {
            let (a, b) = (alphabet[l], alphabet[c]);
            a[0] == -b[0] && a[1] == -b[1]
        });
        if !undo {
            plan.push(c);
        }
    }
    plan
}

/// Case `index` of length `len` (stream `stream`: planning or servoing):
/// redrawn until the execution touches nothing. `None` after
/// [`MAX_REDRAWS`] tries.
pub fn draw(
    exp: &Single,
    sim: &mut Simulator,
    enc: &Encoding,
    (stream, len, index): (u64, usize, usize),
) -> Option<Case> {
    let base = derive_seed(derive_seed(exp.seed, purpose::PLAN), stream);
    let seed = derive_seed(derive_seed(base, len as u64), index as u64);
    let mut rng = SimRng::seed_from_u64(seed);
    let clearance = sim.radius() * 2.0 + 0.2;
    for _ in 0..MAX_REDRAWS {
        let p = sim.world().free_point(clearance, rng.random::<u64>())?;
        let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let start = Pose {
            x: p[0] as f64,
            y: p[1] as f64,
            theta,
        };
        let truth = random_plan(&exp.alphabet, len, &mut rng);
        sim.place(start);
        let y0 = observe(sim, enc);
        let (contact, poses) = execute(sim, start, &truth, exp.interval_frames);
        if contact {
            continue;
        }
        let y1 = observe(sim, enc);
        return Some(Case {
            start,
            goal_pose: *poses.last().expect("start included"),
            truth,
            y0,
            y1,
        });
    }
    None
}

/// Half a command step: the translation and the rotation of one tuple
/// interval of the fastest command (each separately), halved.
pub fn half_step(exp: &Single) -> (f64, f64) {
    let dynamics = exp.scenario.robot.dynamics();
    let seconds =
        exp.interval_frames as f64 * exp.scenario.steps_per_frame as f64 * exp.scenario.dt;
    let origin = Pose {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };
    let mut best = (0.0f64, 0.0f64);
    for &u in &exp.alphabet {
        let tw = dynamics.twist(u);
        let q = origin.integrate(tw, seconds);
        best.0 = best.0.max(q.x.hypot(q.y));
        best.1 = best.1.max((tw.omega * seconds).abs());
    }
    (best.0 / 2.0, best.1 / 2.0)
}

/// Translation (m) and rotation (rad) between two poses.
pub fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    let t = (a.x - b.x).hypot(a.y - b.y);
    let d = (a.theta - b.theta).rem_euclid(std::f64::consts::TAU);
    (t, d.min(std::f64::consts::TAU - d))
}
