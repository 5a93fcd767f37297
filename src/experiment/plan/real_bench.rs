//! The planning benchmark on a real log (`diffeolab plan` of a real-log
//! experiment): plans between two scans of the log's held-out part, 1, 2
//! and 3 tuple intervals apart, graded by the log's own odometry (see
//! [`super::log_scans`]: the motion the plan's commands would produce
//! against the true relative pose between the scans, within half a step),
//! beside a random plan of the same length graded the same way.
//!
//! The start scans are spread evenly over the held-out scans from which
//! the log holds a command for every pair up to the goal scan (no gap), so
//! the same log and model give the same cases; the searches run in
//! parallel and are pure, and the random plans are drawn from a seed of
//! the experiment's, in case order.

use super::Learned;
use super::cases::random_plan;
use super::goal::{Endpoints, GoalPlan, GoalSettings, LogEnds, plan_to_goal};
use super::log_scans::{self, Motions, Track};
use crate::config::Single;
use crate::sensor::SimRng;
use crate::sim::{derive_seed, purpose};
use dds::tuples::NO_COMMAND;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

/// Tuple intervals between start and goal scans.
pub const APART: [usize; 3] = [1, 2, 3];

/// Agreement asked of the plans (pooled over [`APART`]).
pub const AGREEMENT_ASKED: f64 = 0.8;

/// One case.
#[derive(Clone, Debug, Serialize)]
pub struct RealCase {
    /// Tuple intervals between the scans.
    pub tuples_apart: usize,
    /// The plan, as plan.json → `goal_plan` gives it (with the scans, the
    /// log's relative pose, the plan's motion and whether they agree).
    pub plan: GoalPlan,
    /// A random plan of the plan's length (moving commands, no immediate
    /// undo).
    pub random_commands: Vec<Vec<f64>>,
    /// Its motion within half a step of the log's.
    pub random_agrees: bool,
}

/// One row per distance.
#[derive(Clone, Debug, Serialize)]
pub struct RealRow {
    /// Tuple intervals between the scans.
    pub tuples_apart: usize,
    /// Cases.
    pub cases: usize,
    /// Fraction with a plan found.
    pub found: f64,
    /// Fraction whose plan's motion agrees with the odometry.
    pub agreement: f64,
    /// The same for random plans of the same length.
    pub random_agreement: f64,
    /// Mean nodes of the search.
    pub mean_nodes: f64,
}

/// plan.json of the real-log benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct RealFile {
    /// Experiment name.
    pub experiment: String,
    /// The log.
    pub log: String,
    /// Planner.
    pub planner: String,
    /// Longest plan.
    pub max_length: usize,
    /// Half a step (m, rad).
    pub half_step: [f64; 2],
    /// Each command's mean motion over one interval (x, y, θ) and its
    /// training tuples.
    pub command_motions: Vec<(Vec<f64>, Option<[f64; 3]>, usize)>,
    /// Rows.
    pub rows: Vec<RealRow>,
    /// Pooled agreement, random agreement, and whether the clause holds
    /// (agreement ≥ 0.8 and above the random plans').
    pub agreement: f64,
    /// Pooled random agreement.
    pub random_agreement: f64,
    /// The clause holds.
    pub passes: bool,
    /// Every case.
    pub cases: Vec<RealCase>,
}

/// The start scans of pairs `apart` intervals apart: `n` spread evenly
/// over the held-out scans whose pairs up to the goal all carry a command.
pub fn starts(track: &Track, interval: usize, apart: usize, n: usize) -> Vec<u64> {
    let span = interval * apart;
    let total = track.poses.len();
    let from = track.holdout_from as usize;
    let ok: Vec<u64> = (from..total.saturating_sub(span))
        .filter(|&i| track.commands[i..i + span].iter().all(|&c| c != NO_COMMAND))
        .map(|i| i as u64)
        .collect();
    let n = n.min(ok.len());
    (0..n).map(|m| ok[m * ok.len() / n]).collect()
}

/// Run the benchmark: `progress` gets the cases done.
pub fn benchmark(
    exp: &Single,
    l: &Learned,
    s: GoalSettings,
    mut progress: impl FnMut(u64),
) -> Result<RealFile, String> {
    let real = exp.real.as_ref().ok_or("a real-log experiment")?;
    let interval = exp.interval_frames;
    // the track first (poses and commands), then the scans the cases use
    let (track, _) = log_scans::read(real, &l.encoding, &[])?;
    if !track.has_poses {
        return Err(format!(
            "{}: the log carries no odometry poses, which grade the plans; the real-log benchmark needs a log with poses",
            real.path.display()
        ));
    }
    let motions = Motions::of(&track, exp.alphabet.len(), interval);
    let pairs: Vec<(usize, u64, u64)> = APART
        .iter()
        .flat_map(|&k| {
            starts(&track, interval, k, exp.planning.cases)
                .into_iter()
                .map(move |i| (k, i, i + (k * interval) as u64))
        })
        .collect();
    let mut wanted: Vec<u64> = pairs.iter().flat_map(|&(_, i, j)| [i, j]).collect();
    wanted.sort_unstable();
    wanted.dedup();
    let (_, obs) = log_scans::read(real, &l.encoding, &wanted)?;
    let plans: Vec<GoalPlan> = pairs
        .par_iter()
        .map(|&(_, i, j)| {
            let ends = Endpoints {
                start: obs[&i].clone(),
                goal: obs[&j].clone(),
                poses: None,
                log: Some(LogEnds {
                    start_scan: i,
                    goal_scan: j,
                    truth: Some(log_scans::relative(
                        &track.poses[i as usize],
                        &track.poses[j as usize],
                    )),
                    motions: motions.clone(),
                }),
            };
            plan_to_goal(exp, l, &ends, s, None).plan
        })
        .collect();
    progress(plans.len() as u64);
    let mut rng = SimRng::seed_from_u64(derive_seed(derive_seed(exp.seed, purpose::PLAN), 4));
    let cases: Vec<RealCase> = pairs
        .iter()
        .zip(plans)
        .map(|(&(k, i, j), plan)| {
            let random = random_plan(&exp.alphabet, plan.commands.len(), &mut rng);
            let truth = log_scans::relative(&track.poses[i as usize], &track.poses[j as usize]);
            RealCase {
                tuples_apart: k,
                random_commands: random.iter().map(|&c| exp.alphabet[c].to_vec()).collect(),
                random_agrees: motions.grade(&random, truth).agrees,
                plan,
            }
        })
        .collect();
    let rate = |v: &[&RealCase], f: &dyn Fn(&RealCase) -> bool| {
        v.iter().filter(|c| f(c)).count() as f64 / v.len().max(1) as f64
    };
    let agrees = |c: &RealCase| c.plan.motion_agrees == Some(true);
    let rows: Vec<RealRow> = APART
        .iter()
        .map(|&k| {
            let v: Vec<&RealCase> = cases.iter().filter(|c| c.tuples_apart == k).collect();
            RealRow {
                tuples_apart: k,
                cases: v.len(),
                found: rate(&v, &|c| c.plan.found),
                agreement: rate(&v, &agrees),
                random_agreement: rate(&v, &|c| c.random_agrees),
                mean_nodes: v.iter().map(|c| c.plan.nodes as f64).sum::<f64>()
                    / v.len().max(1) as f64,
            }
        })
        .collect();
    let all: Vec<&RealCase> = cases.iter().collect();
    let (agreement, random_agreement) = (rate(&all, &agrees), rate(&all, &|c| c.random_agrees));
    Ok(RealFile {
        experiment: exp.name.clone(),
        log: real.path.display().to_string(),
        planner: s.planner.name().to_string(),
        max_length: s.max_length,
        half_step: [motions.half_step.0, motions.half_step.1],
        command_motions: exp
            .alphabet
            .iter()
            .zip(&motions.per_command)
            .zip(&motions.tuples)
            .map(|((u, m), &t)| (u.to_vec(), *m, t))
            .collect(),
        rows,
        agreement,
        random_agreement,
        passes: !cases.is_empty() && agreement >= AGREEMENT_ASKED && agreement > random_agreement,
        cases,
    })
}

/// plan.md of the real-log benchmark; `model` names the model.
pub fn markdown(f: &RealFile, model: &str) -> String {
    let mut s = format!(
        "# Planning on a real log: {}\n\nLog: {}. Model: {model}. Planner `{}`, plans of at most {} commands (ε from the nearest canonical plan, as for a goal the user gives).\n\n\
         Pairs of held-out scans 1, 2 and 3 tuple intervals apart (spread evenly over the held-out scans with a command for every pair between them). A plan *agrees* when the motion its commands would produce (each command's mean motion over one interval of the log's training part) is within half a step ({:.3} m, {:.3} rad) of the log's odometry between the scans; a random plan of the same length is graded the same way.\n\n\
         | tuples apart | cases | plan found | plan agrees | random plan agrees | mean nodes |\n|---|---|---|---|---|---|\n",
        f.experiment, f.log, f.planner, f.max_length, f.half_step[0], f.half_step[1]
    );
    for r in &f.rows {
        s += &format!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.0} |\n",
            r.tuples_apart, r.cases, r.found, r.agreement, r.random_agreement, r.mean_nodes
        );
    }
    s += &format!(
        "\n## Acceptance\n\n- For scan pairs 1–3 tuples apart the plan's motion agrees with the odometry within half a step in ≥ {:.0} % of cases, and more often than a random plan of the same length: {:.1} % against the random plans' {:.1} %: {}.\n",
        100.0 * AGREEMENT_ASKED,
        100.0 * f.agreement,
        100.0 * f.random_agreement,
        if f.passes { "passes" } else { "FAILS" }
    );
    s += "\n## Commands' mean motion over one interval (training part)\n\n| command | x (m) | y (m) | θ (rad) | tuples |\n|---|---|---|---|---|\n";
    for (u, m, t) in &f.command_motions {
        match m {
            Some(m) => {
                s += &format!(
                    "| {u:?} | {:.3} | {:.3} | {:.3} | {t} |\n",
                    m[0], m[1], m[2]
                )
            }
            None => s += &format!("| {u:?} | – | – | – | 0 |\n"),
        }
    }
    s
}
