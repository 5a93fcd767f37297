//! plan.json, plan.md and the acceptance rule of `plan --check`.

use super::Graded;
use dds::plan::{Planner, Stop};
use serde::Serialize;

/// One planner at one true plan length.
#[derive(Clone, Debug, Serialize)]
pub struct PlannerRow {
    /// Planner name.
    pub name: String,
    /// True plan length L.
    pub length: usize,
    /// Cases.
    pub cases: usize,
    /// Fraction of cases with a plan that passes the goal test.
    pub success_rate: f64,
    /// Fraction whose executed plan ends within half a step of the goal pose.
    pub true_success_rate: f64,
    /// Mean nodes (predicted images) evaluated.
    pub mean_nodes: f64,
    /// Mean seconds per search (a timing: not reproducible).
    pub mean_time_s: f64,
    /// Mean length of the plans found (over cases with a plan; 0 if none).
    pub mean_plan_length: f64,
    /// Searches stopped by the node or time limit.
    pub limit_hits: usize,
    /// Of those, stopped by the time limit (a timing: not reproducible).
    pub time_limit_hits: usize,
    /// Searches that exhausted the depth limit without a plan.
    pub depth_exhausted: usize,
    /// Mean final translation error of executed plans, m.
    pub mean_translation_error_m: Option<f64>,
    /// Mean final rotation error of executed plans, rad.
    pub mean_rotation_error_rad: Option<f64>,
    /// Mean uncertainty-weighted distance of the real final observation to y1.
    pub mean_real_distance: Option<f64>,
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

impl PlannerRow {
    /// The row of `planner` at length `len` from its graded searches.
    pub fn of(planner: Planner, len: usize, g: &[&Graded]) -> PlannerRow {
        let n = g.len().max(1) as f64;
        let found = || g.iter().filter_map(|x| x.search.plan.as_ref());
        PlannerRow {
            name: planner.name().to_string(),
            length: len,
            cases: g.len(),
            success_rate: r6(found().count() as f64 / n),
            true_success_rate: r6(g.iter().filter(|x| x.true_success).count() as f64 / n),
            mean_nodes: r6(g.iter().map(|x| x.search.nodes as f64).sum::<f64>() / n),
            mean_time_s: r6(g.iter().map(|x| x.seconds).sum::<f64>() / n),
            mean_plan_length: r6(mean(found().map(|p| p.len() as f64)).unwrap_or(0.0)),
            limit_hits: g.iter().filter(|x| x.search.stop.limit_hit()).count(),
            time_limit_hits: g.iter().filter(|x| x.search.stop == Stop::Time).count(),
            depth_exhausted: g.iter().filter(|x| x.search.stop == Stop::Depth).count(),
            mean_translation_error_m: mean(g.iter().filter_map(|x| x.pose_error.map(|e| e.0)))
                .map(r6),
            mean_rotation_error_rad: mean(g.iter().filter_map(|x| x.pose_error.map(|e| e.1)))
                .map(r6),
            mean_real_distance: mean(g.iter().filter_map(|x| x.real_distance)).map(r6),
        }
    }
}

/// Servoing at one displacement length.
#[derive(Clone, Debug, Serialize)]
pub struct ServoRow {
    /// Displacement length L.
    pub length: usize,
    /// Cases.
    pub cases: usize,
    /// Model servo: fraction ending within half a step of the goal pose.
    pub success_rate: f64,
    /// The random policy's.
    pub random_success_rate: f64,
    /// The oracle's.
    pub oracle_success_rate: f64,
    /// Mean steps the model servo took.
    pub mean_steps: f64,
    /// Step budget.
    pub budget: usize,
}

/// One planner's plan of one case.
#[derive(Clone, Debug, Serialize)]
pub struct CasePlan {
    /// Planner name.
    pub planner: String,
    /// The plan found (command values, first command first), or none.
    pub commands: Option<Vec<Vec<f64>>>,
    /// Whether, executed, it ends within half a step of the goal pose.
    pub true_success: bool,
}

/// One planning case: where it starts and ends, and every plan.
#[derive(Clone, Debug, Serialize)]
pub struct CaseRecord {
    /// True plan length L.
    pub length: usize,
    /// Start pose (x, y, θ).
    pub start_pose: [f64; 3],
    /// Goal pose: the pose after the true plan.
    pub goal_pose: [f64; 3],
    /// The true plan (command values).
    pub true_plan: Vec<Vec<f64>>,
    /// Each planner's plan, in the order of `[planning] planners`.
    pub plans: Vec<CasePlan>,
}

/// The model file a benchmark used.
#[derive(Clone, Debug, Serialize)]
pub struct ModelRecord {
    /// Its path, as given to `--model`.
    pub path: String,
    /// The SHA-256 of its bytes (what `sha256sum` prints).
    pub sha256: String,
}

/// One clause of the acceptance rule, with its numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Clause {
    /// What is required and what was measured.
    pub text: String,
    /// Whether it holds.
    pub passes: bool,
}

/// What plan.json holds.
#[derive(Clone, Debug, Serialize)]
pub struct PlanFile {
    /// Experiment name.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// Half a command step: translation (m) and rotation (rad).
    pub half_step: [f64; 2],
    /// The commuting pairs of the learned structure.
    pub commuting_pairs: Vec<(usize, usize)>,
    /// Planner rows, per length then planner.
    pub planners: Vec<PlannerRow>,
    /// Servo rows.
    pub servo: Vec<ServoRow>,
    /// The model file used (`--model`); none when this run learned it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelRecord>,
    /// Every planning case, per length.
    pub cases: Vec<CaseRecord>,
}

impl PlanFile {
    /// The JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("plain data") + "\n"
    }

    /// The row of `name` at `len`.
    pub fn row(&self, name: &str, len: usize) -> Option<&PlannerRow> {
        self.planners
            .iter()
            .find(|r| r.name == name && r.length == len)
    }

    /// Mean nodes of bfs over those of structure at `len`.
    pub fn node_ratio(&self, len: usize) -> Option<f64> {
        self.nodes_ratio("bfs", "structure", len)
    }

    /// Mean nodes of planner `a` over those of planner `b` at `len`.
    pub fn nodes_ratio(&self, a: &str, b: &str, len: usize) -> Option<f64> {
        let a = self.row(a, len)?;
        let b = self.row(b, len)?;
        (b.mean_nodes > 0.0).then(|| a.mean_nodes / b.mean_nodes)
    }

    /// The lengths present.
    pub fn lengths(&self) -> Vec<usize> {
        let mut l: Vec<usize> = self.planners.iter().map(|r| r.length).collect();
        l.dedup();
        l
    }

    /// The acceptance rule of `--check`: the failed clauses (empty = pass).
    pub fn failures(&self) -> Vec<String> {
        self.clauses()
            .into_iter()
            .filter(|c| !c.passes)
            .map(|c| c.text)
            .collect()
    }

    /// Every clause of the acceptance rule, with its numbers.
    pub fn clauses(&self) -> Vec<Clause> {
        let mut f = Vec::new();
        let mut clause = |passes: bool, text: String| f.push(Clause { text, passes });
        match (
            self.node_ratio(4),
            self.row("bfs", 4),
            self.row("structure", 4),
        ) {
            (Some(r), Some(b), Some(s)) => {
                clause(
                    r >= 10.0,
                    format!(
                        "structure expands {r:.2}× fewer nodes than bfs at L = 4 ({:.1} against {:.1}; needs ≥ 10×)",
                        s.mean_nodes, b.mean_nodes
                    ),
                );
                clause(
                    s.success_rate >= b.success_rate,
                    format!(
                        "structure succeeds at least as often as bfs at L = 4 ({} against {})",
                        s.success_rate, b.success_rate
                    ),
                );
            }
            _ => clause(false, "no bfs and structure rows at L = 4".into()),
        }
        for len in self.lengths().into_iter().filter(|&l| l <= 3) {
            let best = self
                .planners
                .iter()
                .filter(|r| r.length == len)
                .map(|r| r.true_success_rate)
                .fold(0.0, f64::max);
            clause(
                best >= 0.9,
                format!("best true success at L = {len} is {best} (needs ≥ 0.9)"),
            );
        }
        for s in &self.servo {
            if s.length <= 2 {
                clause(
                    s.success_rate >= 0.8,
                    format!(
                        "servo success at L = {} is {} (needs ≥ 0.8)",
                        s.length, s.success_rate
                    ),
                );
            }
            clause(
                s.success_rate > s.random_success_rate,
                format!(
                    "servo success at L = {} ({}) is above the random policy's ({})",
                    s.length, s.success_rate, s.random_success_rate
                ),
            );
        }
        f
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

/// plan.md: the tables, the node ratios, the commutation table, timings.
pub fn markdown(b: &super::Benchmark, labels: &[String]) -> String {
    let f = &b.file;
    let mut s = format!(
        "# Planning and servoing: {}\n\nSeed {}. Half a command step: {:.3} m, {:.3} rad. \
         A plan *succeeds* when its prediction is within ε = 1.01 × d(φ_canon·y0, y1) of y1 (the error of the true plan's canonical form: null commands dropped, …); \
         it *truly* succeeds when, executed in the simulator, it ends within half a step of the goal pose.\n\n",
        f.experiment, f.seed, f.half_step[0], f.half_step[1]
    );
    s += "## Planners\n\n| planner | L | cases | success | true success | mean nodes | mean plan length | limit hits (time) | depth exhausted | translation error (m) | rotation error (rad) | real distance | mean time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in &f.planners {
        s += &format!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.0} | {:.2} | {} ({}) | {} | {} | {} | {} | {:.3} |\n",
            r.name,
            r.length,
            r.cases,
            r.success_rate,
            r.true_success_rate,
            r.mean_nodes,
            r.mean_plan_length,
            r.limit_hits,
            r.time_limit_hits,
            r.depth_exhausted,
            opt(r.mean_translation_error_m, 3),
            opt(r.mean_rotation_error_rad, 3),
            opt(r.mean_real_distance, 4),
            r.mean_time_s
        );
    }
    s += "\n## Nodes saved\n\nMean nodes of one planner over another's: `structure` against the baseline, \
          the pruning alone (breadth-first over canonical sequences), and the pruning inside the \
          bidirectional search.\n\n| L | bfs / structure | bfs / structure-bfs | bidirectional / structure |\n|---|---|---|---|\n";
    for l in f.lengths() {
        s += &format!(
            "| {l} | {} | {} | {} |\n",
            opt(f.node_ratio(l), 2),
            opt(f.nodes_ratio("bfs", "structure-bfs", l), 2),
            opt(f.nodes_ratio("bidirectional", "structure", l), 2)
        );
    }
    s += "\n## Servoing\n\n| L | cases | model | random | oracle | mean steps | budget |\n|---|---|---|---|---|---|---|\n";
    for r in &f.servo {
        s += &format!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.1} | {} |\n",
            r.length,
            r.cases,
            r.success_rate,
            r.random_success_rate,
            r.oracle_success_rate,
            r.mean_steps,
            r.budget
        );
    }
    s += "\n## Commutation table C(j,k) = D(φ_j then φ_k, φ_k then φ_j) / mean D\n\n|   |";
    for l in labels {
        s += &format!(" {l} |");
    }
    s += "\n|---|";
    s += &"---|".repeat(labels.len());
    s += "\n";
    for (j, row) in b.commutation.normalised.iter().enumerate() {
        s += &format!("| {} |", labels[j]);
        for v in row {
            s += &format!(" {v:.2} |");
        }
        s += "\n";
    }
    let pairs: Vec<String> = f
        .commuting_pairs
        .iter()
        .map(|&(a, b)| format!("({}, {})", labels[a], labels[b]))
        .collect();
    s += &format!(
        "\nCommuting pairs (c · C(j,k) ≤ min(d_j, d_k), and below a ratio break ≥ c of the sorted C unless every moving pair passes): {}\n",
        if pairs.is_empty() {
            "none".into()
        } else {
            pairs.join(", ")
        }
    );
    let clauses = f.clauses();
    s += "\n## Acceptance\n\n";
    s += &format!(
        "Model: {}.\n\n",
        f.model
            .as_ref()
            .map_or("learned by this run".into(), |m| format!(
                "`{}` (SHA-256 {})",
                m.path, m.sha256
            ))
    );
    for c in &clauses {
        s += &format!(
            "- {}: {}\n",
            if c.passes { "passes" } else { "FAILS" },
            c.text
        );
    }
    s += if clauses.iter().all(|c| c.passes) {
        "\nAll clauses pass.\n"
    } else {
        "\nSome clauses fail.\n"
    };
    s += &format!(
        "\n## Timings\n\nBenchmark: {:.1} s (planning, execution and servoing, after learning).\n",
        b.seconds
    );
    s
}

#[cfg(test)]
#[path = "report_tests.rs"]
mod tests;
