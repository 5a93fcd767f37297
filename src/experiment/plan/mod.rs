//! The planning and servoing benchmark (`diffeolab plan`): plans found
//! with the learned maps ([`dds::plan`]) are executed in the simulator and
//! graded against its ground truth, which the planner never sees.
//!
//! Cases are drawn and executed in one simulator, in a fixed order, so the
//! same seed gives the same cases and grades; the searches themselves run
//! in parallel (they are pure). Only the timing fields depend on the
//! machine (and a search's result, if its time limit is hit).

pub mod cases;
pub mod goal;
pub mod goal_input;
pub mod log_scans;
pub mod real_bench;
pub mod report;
pub mod servo;
pub mod servo_goal;

use crate::config::Single;
use crate::dynamics::Pose;
use crate::encoding::Encoding;
use crate::sensor::SimRng;
use crate::sim::{Simulator, derive_seed, purpose};
use cases::{Case, execute, observe, pose_error};
use dds::diffeo::Diffeo;
use dds::plan::{Canon, Image, Planner, Problem, Search, distance};
use dds::structure::{Commutation, Structure, Tables, commutation};
use rand::SeedableRng;
use rayon::prelude::*;
use report::{CasePlan, CaseRecord, PlanFile, PlannerRow, ServoRow};
use std::time::Instant;

/// What the benchmark needs of a learned model.
pub struct Learned {
    /// How readings become images.
    pub encoding: Encoding,
    /// φ_j.
    pub maps: Vec<Diffeo>,
    /// φ_j⁻¹ (learned, or computed from φ_j).
    pub inverses: Vec<Diffeo>,
    /// Γ scale.
    pub tau: f32,
    /// Tables of the experiment's method.
    pub tables: Tables,
    /// Structure detected with the experiment's method.
    pub structure: Structure,
}

/// One search of one case, graded.
#[derive(Clone, Debug)]
pub struct Graded {
    /// The search.
    pub search: Search,
    /// Seconds it took.
    pub seconds: f64,
    /// Final pose error (m, rad) of the executed plan, when one was found.
    pub pose_error: Option<(f64, f64)>,
    /// The real observation's distance to `y1` after executing it.
    pub real_distance: Option<f64>,
    /// Whether the final pose is within half a step of the goal pose.
    pub true_success: bool,
}

/// A case worked through for the plot: the plan's predictions and the
/// executed trajectory.
pub struct Worked {
    /// The case.
    pub case: Case,
    /// The planner and its plan.
    pub planner: Planner,
    /// The plan.
    pub plan: Vec<usize>,
    /// The prediction after each command of the plan.
    pub predictions: Vec<Image>,
    /// The executed poses (start first).
    pub poses: Vec<Pose>,
    /// The poses of the true plan (start first).
    pub true_poses: Vec<Pose>,
}

/// The benchmark's results.
pub struct Benchmark {
    /// What plan.json holds.
    pub file: PlanFile,
    /// The commutation table and commuting pairs.
    pub commutation: Commutation,
    /// One case worked through.
    pub worked: Option<Worked>,
    /// Total seconds.
    pub seconds: f64,
}

/// Units of progress: one per case (planning and servoing).
pub fn total_work(exp: &Single) -> u64 {
    let p = &exp.planning;
    (p.cases * (p.lengths.len() + p.servo_lengths.len())) as u64
}

/// The canonical-sequence rules of the learned structure.
pub fn canon_of(exp: &Single, l: &Learned) -> (Canon, Commutation) {
    let c = commutation(&l.maps, &l.tables, &l.structure, exp.contrast);
    (Canon::new(l.maps.len(), &l.structure, &c.pairs), c)
}

fn problem<'a>(l: &'a Learned, canon: &Canon, case: &Case) -> Problem<'a> {
    let mut p = Problem {
        maps: &l.maps,
        inverses: &l.inverses,
        start: Image::certain(case.y0.clone()),
        goal: Image::certain(case.y1.clone()),
        eps: 0.0,
        tau: l.tau,
    };
    p.eps = p.tolerance(&case.truth, canon);
    p
}

/// Execute a found plan and grade it.
fn grade(
    exp: &Single,
    sim: &mut Simulator,
    l: &Learned,
    case: &Case,
    search: Search,
    seconds: f64,
    half: (f64, f64),
) -> Graded {
    let Some(plan) = &search.plan else {
        return Graded {
            search,
            seconds,
            pose_error: None,
            real_distance: None,
            true_success: false,
        };
    };
    let (_, poses) = execute(sim, case.start, plan, exp.interval_frames);
    let end = poses.last().expect("start included");
    let (t, r) = pose_error(end, &case.goal_pose);
    let y = Image::certain(observe(sim, &l.encoding));
    let real = distance(&y, &Image::certain(case.y1.clone()), l.tau);
    Graded {
        search,
        seconds,
        pose_error: Some((t, r)),
        real_distance: Some(real),
        true_success: t <= half.0 && r <= half.1,
    }
}

/// Draw `n` cases of length `len` from `stream`.
fn draw_all(
    exp: &Single,
    sim: &mut Simulator,
    enc: &Encoding,
    stream: u64,
    len: usize,
    n: usize,
) -> Result<Vec<Case>, String> {
    (0..n)
        .map(|k| {
            cases::draw(exp, sim, enc, (stream, len, k)).ok_or_else(|| {
                format!(
                    "{}: no collision-free true plan of length {len} found in {} tries; use a less cluttered world or shorter [planning] lengths",
                    exp.path.display(),
                    cases::MAX_REDRAWS
                )
            })
        })
        .collect()
}

/// Plan every case of one length with every planner, then grade.
fn plan_length(
    exp: &Single,
    sim: &mut Simulator,
    l: &Learned,
    canon: &Canon,
    cases: &[Case],
) -> Vec<Vec<Graded>> {
    let half = cases::half_step(exp);
    let searched: Vec<Vec<(Search, f64)>> = cases
        .par_iter()
        .map(|case| {
            let p = problem(l, canon, case);
            exp.planning
                .planners
                .iter()
                .map(|&pl| {
                    let t = Instant::now();
                    let s = dds::plan::plan(pl, &p, canon, exp.planning.limits);
                    (s, t.elapsed().as_secs_f64())
                })
                .collect()
        })
        .collect();
    searched
        .into_iter()
        .zip(cases)
        .map(|(per, case)| {
            per.into_iter()
                .map(|(s, t)| grade(exp, sim, l, case, s, t, half))
                .collect()
        })
        .collect()
}

/// The servo rows of one length.
fn servo_length(
    exp: &Single,
    sim: &mut Simulator,
    l: &Learned,
    cases: &[Case],
    len: usize,
) -> ServoRow {
    let half = cases::half_step(exp);
    let budget = exp.planning.servo_budget.unwrap_or(3 * len + 4);
    let m = servo::Model {
        maps: &l.maps,
        encoding: &l.encoding,
        tau: l.tau,
    };
    let mut rng = SimRng::seed_from_u64(derive_seed(
        derive_seed(derive_seed(exp.seed, purpose::PLAN), 3),
        len as u64,
    ));
    let ok = |p: &Pose, c: &Case| {
        let (t, r) = pose_error(p, &c.goal_pose);
        t <= half.0 && r <= half.1
    };
    let (mut s, mut rs, mut os, mut steps) = (0usize, 0usize, 0usize, 0usize);
    for c in cases {
        let (p, k) = servo::model_servo(exp, sim, &m, c, budget);
        s += ok(&p, c) as usize;
        steps += k;
        rs += ok(&servo::random_servo(exp, sim, c, &mut rng), c) as usize;
        os += ok(&servo::oracle_servo(exp, sim, c, budget, half).0, c) as usize;
    }
    let n = cases.len().max(1) as f64;
    ServoRow {
        length: len,
        cases: cases.len(),
        success_rate: s as f64 / n,
        random_success_rate: rs as f64 / n,
        oracle_success_rate: os as f64 / n,
        mean_steps: steps as f64 / n,
        budget,
    }
}

/// What plan.json records of each case of one length.
fn records_of(exp: &Single, len: usize, cases: &[Case], graded: &[Vec<Graded>]) -> Vec<CaseRecord> {
    let values = |plan: &[usize]| -> Vec<Vec<f64>> {
        plan.iter().map(|&c| exp.alphabet[c].to_vec()).collect()
    };
    let pose = |p: &Pose| [p.x, p.y, p.theta];
    cases
        .iter()
        .zip(graded)
        .map(|(c, per)| CaseRecord {
            length: len,
            start_pose: pose(&c.start),
            goal_pose: pose(&c.goal_pose),
            true_plan: values(&c.truth),
            plans: per
                .iter()
                .zip(&exp.planning.planners)
                .map(|(g, pl)| CasePlan {
                    planner: pl.name().to_string(),
                    commands: g.search.plan.as_deref().map(values),
                    true_success: g.true_success,
                })
                .collect(),
        })
        .collect()
}

/// The worked case: the first case of the length nearest 3 that a planner
/// solved, with the first planner (in order) that solved it.
fn worked(
    exp: &Single,
    sim: &mut Simulator,
    l: &Learned,
    canon: &Canon,
    cases: &[Case],
    graded: &[Vec<Graded>],
) -> Option<Worked> {
    for (case, per) in cases.iter().zip(graded) {
        for (g, &pl) in per.iter().zip(&exp.planning.planners) {
            if let (Some(plan), true) = (&g.search.plan, g.true_success) {
                let p = problem(l, canon, case);
                let predictions = (1..=plan.len()).map(|k| p.predict(&plan[..k])).collect();
                let (_, poses) = execute(sim, case.start, plan, exp.interval_frames);
                let (_, true_poses) = execute(sim, case.start, &case.truth, exp.interval_frames);
                return Some(Worked {
                    case: case.clone(),
                    planner: pl,
                    plan: plan.clone(),
                    predictions,
                    poses,
                    true_poses,
                });
            }
        }
    }
    None
}

/// Run the benchmark of `exp` with a learned model; `progress` gets the
/// cases done so far (of [`total_work`]).
pub fn benchmark(
    exp: &Single,
    l: &Learned,
    mut progress: impl FnMut(u64),
) -> Result<Benchmark, String> {
    let started = Instant::now();
    let mut sim = super::pipeline::simulator(exp).map_err(|e| e.to_string())?;
    let (canon, comm) = canon_of(exp, l);
    let cfg = &exp.planning;
    let mut rows: Vec<PlannerRow> = Vec::new();
    let mut done = 0u64;
    let mut work = None;
    let mut records = Vec::new();
    for &len in &cfg.lengths {
        let cases = draw_all(exp, &mut sim, &l.encoding, 1, len, cfg.cases)?;
        let graded = plan_length(exp, &mut sim, l, &canon, &cases);
        for (k, &pl) in cfg.planners.iter().enumerate() {
            let col: Vec<&Graded> = graded.iter().map(|g| &g[k]).collect();
            rows.push(PlannerRow::of(pl, len, &col));
        }
        records.extend(records_of(exp, len, &cases, &graded));
        if work.is_none() && len >= 3.min(*cfg.lengths.last().expect("non-empty")) {
            work = worked(exp, &mut sim, l, &canon, &cases, &graded);
        }
        done += cases.len() as u64;
        progress(done);
    }
    let mut servo_rows = Vec::new();
    for &len in &cfg.servo_lengths {
        let cases = draw_all(exp, &mut sim, &l.encoding, 2, len, cfg.cases)?;
        servo_rows.push(servo_length(exp, &mut sim, l, &cases, len));
        done += cases.len() as u64;
        progress(done);
    }
    let half = cases::half_step(exp);
    Ok(Benchmark {
        file: PlanFile {
            experiment: exp.name.clone(),
            seed: exp.seed,
            half_step: [half.0, half.1],
            commuting_pairs: comm.pairs.clone(),
            planners: rows,
            servo: servo_rows,
            model: None,
            cases: records,
        },
        commutation: comm,
        worked: work,
        seconds: started.elapsed().as_secs_f64(),
    })
}
