//! `diffeolab servo`: drive the observation to a goal the user gives with
//! the benchmark's one- or two-command lookahead ([`super::servo::lookahead`]
//! by [`dds::plan::gain`]: from the current observation, predict every
//! sequence of one or two commands with the learned maps, execute the first
//! command of the one that gains most on the goal, repeat; stop when none
//! gains: converged). Three ways to close the loop:
//! * **simulator** (poses): observe in the simulated world, execute,
//!   observe again, until converged or the budget is spent; graded by the
//!   end pose against the goal pose (within half a step);
//! * **predictions** (`.npy` observations, no world to act in): the loop is
//!   closed on the model's own prediction of the observation after each
//!   command (the servo's plan as the model sees it);
//! * **log** (scans of a real log): the servo is put at each recorded scan
//!   from the start scan on, one tuple interval apart, and chooses a
//!   command there; graded against the log's recorded next scans: the
//!   command the log recorded, whether the recorded next scan is nearer the
//!   goal, and whether the servo stops (converges) at the goal scan.

use super::Learned;
use super::cases::{half_step, observe, pose_error};
use super::goal::Endpoints;
use super::servo::lookahead;
use crate::config::Single;
use crate::sim::Simulator;
use dds::plan::{Image, distance, gain};
use dds::tuples::NO_COMMAND;
use serde::Serialize;
use std::collections::BTreeMap;

/// How to servo.
#[derive(Clone, Copy, Debug)]
pub struct ServoSettings {
    /// Most steps.
    pub budget: usize,
    /// 1 or 2 commands of lookahead.
    pub lookahead: usize,
}

/// servo.json.
#[derive(Clone, Debug, Serialize)]
pub struct ServoRun {
    /// "simulator", "predictions" or "log".
    pub mode: String,
    /// Lookahead depth.
    pub lookahead: usize,
    /// Step budget.
    pub budget: usize,
    /// The servo stopped because no command sequence gains on the goal
    /// (for a log: it stopped at the goal scan).
    pub converged: bool,
    /// Commands executed (for a log: scans the servo was put at).
    pub steps: usize,
    /// The command chosen at each step (for a log, `null` where the servo
    /// would stop before the goal scan).
    pub commands: Vec<Option<Vec<f64>>>,
    /// Distance of the observation to the goal at each step, the start
    /// first, the end last (steps + 1 values).
    pub distance: Vec<f64>,
    /// The last of `distance`.
    pub final_distance: f64,
    /// Start pose, goal pose, end pose (simulator only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_pose: Option<[f64; 3]>,
    /// Goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_pose: Option<[f64; 3]>,
    /// The simulator's pose when the servo stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub executed_pose: Option<[f64; 3]>,
    /// Translation (m) and rotation (rad) of the end pose from the goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_pose_error: Option<[f64; 2]>,
    /// Half a command step (m, rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half_step: Option<[f64; 2]>,
    /// The end pose within half a step of the goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_success: Option<bool>,
    /// Log: the scans the servo was put at (the goal scan last).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scans: Option<Vec<u64>>,
    /// Log: the command the log recorded after each of those scans
    /// (`null` where the pairs of the interval carry no single command).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recorded_commands: Option<Vec<Option<Vec<f64>>>>,
    /// Log: the fraction of steps with a recorded command where the servo
    /// chose that command.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agreement: Option<f64>,
    /// Log: the fraction of steps whose recorded next scan is nearer the
    /// goal than the scan before it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recorded_nearer: Option<f64>,
}

fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

impl ServoRun {
    fn new(mode: &str, s: ServoSettings) -> ServoRun {
        ServoRun {
            mode: mode.into(),
            lookahead: s.lookahead,
            budget: s.budget,
            converged: false,
            steps: 0,
            commands: Vec::new(),
            distance: Vec::new(),
            final_distance: 0.0,
            start_pose: None,
            goal_pose: None,
            executed_pose: None,
            final_pose_error: None,
            half_step: None,
            true_success: None,
            scans: None,
            recorded_commands: None,
            agreement: None,
            recorded_nearer: None,
        }
    }

    fn finish(&mut self) {
        self.steps = self.commands.len();
        self.final_distance = self.distance.last().copied().unwrap_or(0.0);
    }
}

/// The lookahead's choice at `y` for `goal`.
fn choose(l: &Learned, s: ServoSettings, y: &Image, goal: &Image) -> Option<usize> {
    lookahead(
        s.lookahead,
        l.maps.len(),
        y,
        |im, c| im.after(&l.maps[c]),
        |im| gain(y, im, goal, l.tau),
    )
}

/// Servo in closed loop: in `sim` from the start pose when given, else on
/// the model's own predictions.
pub fn servo(
    exp: &Single,
    l: &Learned,
    ends: &Endpoints,
    s: ServoSettings,
    sim: Option<&mut Simulator>,
) -> ServoRun {
    let goal = Image::certain(ends.goal.clone());
    match (ends.poses, sim) {
        (Some((a, b)), Some(sim)) => {
            let mut run = ServoRun::new("simulator", s);
            sim.place(a);
            for _ in 0..s.budget {
                let y = Image::certain(observe(sim, &l.encoding));
                run.distance.push(r6(distance(&y, &goal, l.tau)));
                let Some(c) = choose(l, s, &y, &goal) else {
                    run.converged = true;
                    break;
                };
                sim.hold(c, exp.interval_frames);
                run.commands.push(Some(exp.alphabet[c].to_vec()));
            }
            if !run.converged {
                let y = Image::certain(observe(sim, &l.encoding));
                run.distance.push(r6(distance(&y, &goal, l.tau)));
            }
            let end = sim.pose();
            let (t, r) = pose_error(&end, &b);
            let half = half_step(exp);
            run.start_pose = Some([a.x, a.y, a.theta]);
            run.goal_pose = Some([b.x, b.y, b.theta]);
            run.executed_pose = Some([end.x, end.y, end.theta].map(r6));
            run.final_pose_error = Some([r6(t), r6(r)]);
            run.half_step = Some([half.0, half.1]);
            run.true_success = Some(t <= half.0 && r <= half.1);
            run.finish();
            run
        }
        _ => {
            let mut run = ServoRun::new("predictions", s);
            let mut y = Image::certain(ends.start.clone());
            for _ in 0..s.budget {
                run.distance.push(r6(distance(&y, &goal, l.tau)));
                let Some(c) = choose(l, s, &y, &goal) else {
                    run.converged = true;
                    break;
                };
                y = y.after(&l.maps[c]);
                run.commands.push(Some(exp.alphabet[c].to_vec()));
            }
            if !run.converged {
                run.distance.push(r6(distance(&y, &goal, l.tau)));
            }
            run.finish();
            run
        }
    }
}

/// The scans a log servo visits from `start` towards `goal` (after it),
/// one `interval` apart, at most `budget` steps, the goal last when
/// reached.
pub fn log_scans(start: u64, goal: u64, interval: usize, budget: usize) -> Vec<u64> {
    let mut v: Vec<u64> = (0..=budget as u64)
        .map(|k| start + k * interval as u64)
        .take_while(|&k| k < goal)
        .collect();
    if v.len() <= budget {
        v.push(goal);
    }
    v
}

/// Servo along a log's recorded scans `scans` ([`log_scans`]), observed in
/// `obs`; `recorded[k]` is the command the log recorded after `scans[k]`.
pub fn servo_log(
    exp: &Single,
    l: &Learned,
    s: ServoSettings,
    scans: &[u64],
    obs: &BTreeMap<u64, Vec<f32>>,
    recorded: &[usize],
    goal_scan: u64,
) -> ServoRun {
    let mut run = ServoRun::new("log", s);
    let goal = Image::certain(obs[&goal_scan].clone());
    let (mut agree, mut with_record, mut nearer) = (0usize, 0usize, 0usize);
    let mut recorded_values = Vec::new();
    for (k, &scan) in scans.iter().enumerate() {
        let y = Image::certain(obs[&scan].clone());
        let d = r6(distance(&y, &goal, l.tau));
        if let Some(&prev) = run.distance.last() {
            nearer += (d < prev) as usize;
        }
        run.distance.push(d);
        if k + 1 == scans.len() && scan != goal_scan {
            break; // the budget is spent
        }
        let chosen = choose(l, s, &y, &goal);
        if scan == goal_scan {
            run.converged = chosen.is_none();
            break;
        }
        let rec = recorded.get(k).copied().filter(|&c| c != NO_COMMAND);
        if let Some(rc) = rec {
            with_record += 1;
            agree += (chosen == Some(rc)) as usize;
        }
        recorded_values.push(rec.map(|c| exp.alphabet[c].to_vec()));
        run.commands.push(chosen.map(|c| exp.alphabet[c].to_vec()));
    }
    run.finish();
    run.scans = Some(scans.to_vec());
    run.recorded_commands = Some(recorded_values);
    run.agreement = Some(r6(agree as f64 / with_record.max(1) as f64));
    run.recorded_nearer = Some(r6(nearer as f64 / run.steps.max(1) as f64));
    run
}

/// servo.md.
pub fn markdown(exp: &Single, r: &ServoRun, source: &str, model: &str) -> String {
    let mut s = format!(
        "# Servo to a goal: {}\n\nStart and goal: {source}. Model: {model}.\n\n\
         Loop closed on: {} ({}-command lookahead, at most {} steps). {} after {} steps; distance to the goal {:.6} at the start, {:.6} at the end.\n\n",
        exp.name,
        match r.mode.as_str() {
            "simulator" => "the simulated world (observe, execute, observe again)",
            "predictions" => "the model's own predictions (no world to act in)",
            _ =>
                "the log's recorded scans (the servo chooses at each; the log moves on as recorded)",
        },
        r.lookahead,
        r.budget,
        if r.converged {
            "Converged (no command sequence gains on the goal)"
        } else {
            "Not converged"
        },
        r.steps,
        r.distance.first().copied().unwrap_or(0.0),
        r.final_distance
    );
    s += "| step | command | distance before |\n|---|---|---|\n";
    for (k, c) in r.commands.iter().enumerate() {
        let c = c
            .as_ref()
            .map_or("(stop)".to_string(), |c| format!("{c:?}"));
        s += &format!("| {} | {c} | {:.6} |\n", k + 1, r.distance[k]);
    }
    if let (Some(p), Some(e), Some(h), Some(ok)) = (
        r.executed_pose,
        r.final_pose_error,
        r.half_step,
        r.true_success,
    ) {
        s += &format!(
            "\nEnd pose {p:?}, {:.3} m and {:.3} rad from the goal pose {:?} (half a step: {:.3} m, {:.3} rad): {}.\n",
            e[0],
            e[1],
            r.goal_pose.unwrap_or_default(),
            h[0],
            h[1],
            if ok {
                "reaches the goal"
            } else {
                "does NOT reach the goal"
            }
        );
    }
    if let (Some(a), Some(n)) = (r.agreement, r.recorded_nearer) {
        s += &format!(
            "\nAgainst the log: the servo chose the recorded command at {:.1} % of the scans that have one; the recorded next scan was nearer the goal at {:.1} % of the steps; at the goal scan the servo {}.\n",
            100.0 * a,
            100.0 * n,
            if r.converged {
                "stops (converged)"
            } else {
                "does not stop"
            }
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scans_walk_to_the_goal_within_the_budget() {
        assert_eq!(log_scans(10, 13, 1, 8), vec![10, 11, 12, 13]);
        assert_eq!(log_scans(10, 15, 2, 8), vec![10, 12, 14, 15]);
        // the budget cuts the walk before the goal
        assert_eq!(log_scans(10, 20, 1, 3), vec![10, 11, 12, 13]);
    }
}
