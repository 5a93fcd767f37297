//! A plan to a goal the user gives (`plan --start/--goal`, or
//! `--start-pose/--goal-pose`): no true plan is known, so the goal's
//! tolerance comes from the model itself: `ε = 1.01 ×` the distance of the
//! nearest prediction among every canonical plan up to the length limit
//! ([`dds::plan::nearest`]), the benchmark's rule with "the true plan"
//! replaced by "the best plan the model knows". The chosen planner then
//! searches for a plan within ε. A plan is reported only with the
//! predictions that support it (its last predicted distance is within ε).

use super::cases::{execute, half_step, observe, pose_error};
use super::log_scans::Motions;
use super::{Learned, canon_of};
use crate::config::Single;
use crate::dynamics::Pose;
use crate::sim::Simulator;
use dds::plan::{Image, Limits, Planner, Problem, Stop, nearest};
use serde::Serialize;

/// The start and goal, as observations, and the poses they were observed
/// at (simulated experiments only).
pub struct Endpoints {
    /// Start observation.
    pub start: Vec<f32>,
    /// Goal observation.
    pub goal: Vec<f32>,
    /// Start and goal poses, when observed in the simulator.
    pub poses: Option<(Pose, Pose)>,
    /// The scans, when read from a real log.
    pub log: Option<LogEnds>,
}

/// Start and goal scans of a real log, and what grades a plan between
/// them.
pub struct LogEnds {
    /// Start scan index.
    pub start_scan: u64,
    /// Goal scan index.
    pub goal_scan: u64,
    /// The true relative pose of the goal scan seen from the start scan
    /// (odometry), when the log has poses.
    pub truth: Option<[f64; 3]>,
    /// The commands' mean motions.
    pub motions: Motions,
}

/// How to plan.
#[derive(Clone, Copy, Debug)]
pub struct GoalSettings {
    /// The planner.
    pub planner: Planner,
    /// Longest plan, commands.
    pub max_length: usize,
    /// Node and time limits (the experiment's `[planning]`).
    pub limits: Limits,
}

/// What plan.json → `goal_plan` holds.
#[derive(Clone, Debug, Serialize)]
pub struct GoalPlan {
    /// Planner name.
    pub planner: String,
    /// The plan: command values, first command first (empty when none
    /// was found, or the start already is within ε of the goal).
    pub commands: Vec<Vec<f64>>,
    /// The plan as alphabet indices.
    pub command_indices: Vec<usize>,
    /// The distance of the prediction to the goal after each command.
    pub predicted_distance: Vec<f64>,
    /// The mean Γ of the prediction after each command.
    pub uncertainty: Vec<f64>,
    /// Nodes (predicted images) the planner evaluated.
    pub nodes: usize,
    /// Why the search ended: found, depth, nodes or time.
    pub stop: String,
    /// Whether a plan within the tolerance was found.
    pub found: bool,
    /// The distance of the start observation to the goal.
    pub start_distance: f64,
    /// ε: 1.01 × the nearest prediction's distance (module docs).
    pub tolerance: f64,
    /// The nearest plan's length and the nodes of the sweep that found it.
    pub tolerance_plan_length: usize,
    /// Nodes of that sweep.
    pub tolerance_nodes: usize,
    /// Longest plan considered.
    pub max_length: usize,
    /// Start pose (x, y, θ), when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_pose: Option<[f64; 3]>,
    /// Goal pose, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_pose: Option<[f64; 3]>,
    /// The simulator's end pose after executing the plan.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub executed_pose: Option<[f64; 3]>,
    /// Translation (m) and rotation (rad) error of the executed pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub executed_error: Option<[f64; 2]>,
    /// Half a command step (m, rad): the true-success radius.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half_step: Option<[f64; 2]>,
    /// The executed pose within half a step of the goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_success: Option<bool>,
    /// Whether the execution touched an obstacle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<bool>,
    /// Start scan of the log, when planning between a log's scans.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_scan: Option<u64>,
    /// Goal scan of the log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_scan: Option<u64>,
    /// The log's odometry: the goal scan's pose seen from the start
    /// scan's (x forward, y left, θ; m, m, rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_relative_pose: Option<[f64; 3]>,
    /// The motion the plan's commands would produce: each command's mean
    /// motion over one tuple interval of the log's training part, composed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan_motion: Option<[f64; 3]>,
    /// Translation (m) and rotation (rad) between the two.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion_error: Option<[f64; 2]>,
    /// A plan was found and its motion is within half a step of the log's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion_agrees: Option<bool>,
}

/// The plan with the images behind it (for the plot).
pub struct GoalOutcome {
    /// What plan.json holds.
    pub plan: GoalPlan,
    /// The prediction after each command.
    pub predictions: Vec<Image>,
}

/// The name of a stop in reports.
pub fn stop_name(s: Stop) -> &'static str {
    match s {
        Stop::Found => "found",
        Stop::Depth => "depth",
        Stop::Nodes => "nodes",
        Stop::Time => "time",
    }
}

fn pose3(p: &Pose) -> [f64; 3] {
    [p.x, p.y, p.theta]
}

fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// Plan from `ends.start` to `ends.goal`; with poses, execute the plan in
/// `sim` and grade it.
pub fn plan_to_goal(
    exp: &Single,
    l: &Learned,
    ends: &Endpoints,
    s: GoalSettings,
    sim: Option<&mut Simulator>,
) -> GoalOutcome {
    let (canon, _) = canon_of(exp, l);
    let mut p = Problem {
        maps: &l.maps,
        inverses: &l.inverses,
        start: Image::certain(ends.start.clone()),
        goal: Image::certain(ends.goal.clone()),
        eps: 0.0,
        tau: l.tau,
    };
    let limits = Limits {
        max_depth: s.max_length,
        ..s.limits
    };
    let best = nearest(&p, &canon, limits);
    p.eps = 1.01 * best.distance;
    let search = dds::plan::plan(s.planner, &p, &canon, limits);
    // a plan is reported only when its own prediction supports it
    let plan = search.plan.filter(|pl| p.reaches(pl)).unwrap_or_default();
    let found = search.stop == Stop::Found && (p.reaches(&plan));
    let predictions: Vec<Image> = (1..=plan.len()).map(|k| p.predict(&plan[..k])).collect();
    let mut g = GoalPlan {
        planner: s.planner.name().to_string(),
        commands: plan.iter().map(|&c| exp.alphabet[c].to_vec()).collect(),
        command_indices: plan.clone(),
        predicted_distance: predictions.iter().map(|im| r6(p.to_goal(im))).collect(),
        uncertainty: predictions
            .iter()
            .map(|im| {
                r6(im.gamma.iter().map(|&x| x as f64).sum::<f64>() / im.gamma.len().max(1) as f64)
            })
            .collect(),
        nodes: search.nodes,
        stop: stop_name(search.stop).to_string(),
        found,
        start_distance: r6(p.to_goal(&p.start)),
        tolerance: r6(p.eps),
        tolerance_plan_length: best.plan.len(),
        tolerance_nodes: best.nodes,
        max_length: s.max_length,
        start_pose: None,
        goal_pose: None,
        executed_pose: None,
        executed_error: None,
        half_step: None,
        true_success: None,
        contact: None,
        start_scan: None,
        goal_scan: None,
        log_relative_pose: None,
        plan_motion: None,
        motion_error: None,
        motion_agrees: None,
    };
    if let Some(le) = &ends.log {
        grade_log(&mut g, le, &plan);
    }
    if let (Some((a, b)), Some(sim)) = (ends.poses, sim) {
        let half = half_step(exp);
        let (contact, poses) = execute(sim, a, &plan, exp.interval_frames);
        let end = *poses.last().expect("start included");
        let (t, r) = pose_error(&end, &b);
        g.start_pose = Some(pose3(&a));
        g.goal_pose = Some(pose3(&b));
        g.executed_pose = Some(pose3(&end).map(r6));
        g.executed_error = Some([r6(t), r6(r)]);
        g.half_step = Some([half.0, half.1]);
        g.true_success = Some(found && t <= half.0 && r <= half.1);
        g.contact = Some(contact);
    }
    GoalOutcome {
        plan: g,
        predictions,
    }
}

/// The observations at two poses of the simulator.
pub fn observe_poses(sim: &mut Simulator, l: &Learned, a: Pose, b: Pose) -> Endpoints {
    sim.place(a);
    let start = observe(sim, &l.encoding);
    sim.place(b);
    let goal = observe(sim, &l.encoding);
    Endpoints {
        start,
        goal,
        poses: Some((a, b)),
        log: None,
    }
}

/// Grade a plan between a log's scans by the log's odometry.
fn grade_log(g: &mut GoalPlan, le: &LogEnds, plan: &[usize]) {
    g.start_scan = Some(le.start_scan);
    g.goal_scan = Some(le.goal_scan);
    let Some(truth) = le.truth else { return };
    let graded = le.motions.grade(plan, truth);
    let h = le.motions.half_step;
    g.log_relative_pose = Some(truth.map(r6));
    g.plan_motion = graded.motion.map(|m| m.map(r6));
    g.motion_error = graded.error.map(|(t, r)| [r6(t), r6(r)]);
    g.half_step = Some([r6(h.0), r6(h.1)]);
    g.motion_agrees = Some(g.found && graded.agrees);
}

/// plan.md of a plan to a goal; `source` says where start and goal came
/// from, `model` the model file (path and hash) if one was given.
pub fn markdown(exp: &Single, g: &GoalPlan, source: &str, model: &str) -> String {
    let mut s = format!(
        "# Plan to a goal: {}\n\nStart and goal: {source}. Model: {model}.\n\n\
         Planner `{}`, plans of at most {} commands. Tolerance ε = {:.6} (1.01 × the distance of the nearest prediction among every canonical plan up to {} commands, a plan of {}; {} nodes). \
         The start is {:.6} from the goal.\n\n",
        exp.name,
        g.planner,
        g.max_length,
        g.tolerance,
        g.max_length,
        g.tolerance_plan_length,
        g.tolerance_nodes,
        g.start_distance
    );
    if g.found {
        s += &format!(
            "Plan found ({} nodes, stop: {}):\n\n| step | command | predicted distance | mean Γ |\n|---|---|---|---|\n",
            g.nodes, g.stop
        );
        for (k, c) in g.commands.iter().enumerate() {
            s += &format!(
                "| {} | {:?} | {:.6} | {:.4} |\n",
                k + 1,
                c,
                g.predicted_distance[k],
                g.uncertainty[k]
            );
        }
        if g.commands.is_empty() {
            s += "| – | (none: the start is within ε of the goal) | – | – |\n";
        }
    } else {
        s += &format!(
            "No plan found: the search stopped ({}) after {} nodes.\n",
            g.stop, g.nodes
        );
    }
    if let (Some(t), Some(m), Some(e), Some(h), Some(ok)) = (
        g.log_relative_pose,
        g.plan_motion,
        g.motion_error,
        g.half_step,
        g.motion_agrees,
    ) {
        s += &format!(
            "\nGraded by the log's odometry: the goal scan lies at {t:?} (x forward, y left, θ; m, m, rad) from the start scan; the plan's commands would move the robot by {m:?} (each command's mean motion over one tuple interval of the log's training part). Error {:.3} m, {:.3} rad (half a step: {:.3} m, {:.3} rad): {}.\n",
            e[0],
            e[1],
            h[0],
            h[1],
            if ok { "agrees" } else { "does NOT agree" }
        );
    }
    if let (Some(e), Some(h), Some(ok)) = (g.executed_error, g.half_step, g.true_success) {
        s += &format!(
            "\nExecuted in the simulator: end pose {:?}, {:.3} m and {:.3} rad from the goal pose {:?} (half a step: {:.3} m, {:.3} rad): {}{}.\n",
            g.executed_pose.unwrap_or_default(),
            e[0],
            e[1],
            g.goal_pose.unwrap_or_default(),
            h[0],
            h[1],
            if ok {
                "reaches the goal"
            } else {
                "does NOT reach the goal"
            },
            if g.contact == Some(true) {
                " (touched an obstacle)"
            } else {
                ""
            }
        );
    }
    s
}
