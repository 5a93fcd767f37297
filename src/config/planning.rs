//! `[planning]`: the planning and servoing benchmark of `diffeolab plan`.

use super::error::{ConfigError, invalid};
use super::keys::{Key, experiment as keys};
use dds::plan::{Limits, Planner};
use serde::Deserialize;
use std::path::Path;

/// `[planning]` as written.
#[derive(Debug, Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct PlanningSection {
    /// True plan lengths L, increasing, each in [1, 12] (default 1 … 8).
    pub lengths: Option<Vec<i64>>,
    /// Cases per length, in [1, 1000] (default 20).
    pub cases: Option<i64>,
    /// Planners, any of "bfs", "bidirectional", "structure",
    /// "structure-bfs", "greedy" (default all five).
    pub planners: Option<Vec<String>>,
    /// Longest plan searched, in [1, 16] (default: the longest L).
    pub max_depth: Option<i64>,
    /// Most predicted images a search evaluates, in [1, 10⁷] (default 5000).
    pub max_nodes: Option<i64>,
    /// Wall-clock budget of one search, seconds, in (0, 3600] (default 10).
    pub max_seconds: Option<f64>,
    /// Servoing: true displacement lengths, increasing, in [1, 12]
    /// (default 1 … 4).
    pub servo_lengths: Option<Vec<i64>>,
    /// Servoing: most steps before giving up, in [1, 1000] (default 3 × L + 4).
    pub servo_budget: Option<i64>,
}

/// Checked `[planning]`.
#[derive(Clone, Debug)]
pub struct Planning {
    /// True plan lengths.
    pub lengths: Vec<usize>,
    /// Cases per length.
    pub cases: usize,
    /// Planners, in the order given.
    pub planners: Vec<Planner>,
    /// Search limits.
    pub limits: Limits,
    /// Servoing displacement lengths.
    pub servo_lengths: Vec<usize>,
    /// Servoing step budget (`None`: 3 × L + 4).
    pub servo_budget: Option<usize>,
}

fn lengths(p: &Path, key: &Key, v: &[i64]) -> Result<Vec<usize>, ConfigError> {
    let mut out = Vec::new();
    for (k, &l) in v.iter().enumerate() {
        out.push(key.int_at(p, k, l)?);
    }
    if out.is_empty() || out.windows(2).any(|w| w[0] >= w[1]) {
        return Err(invalid(
            p,
            key.name,
            format!("{out:?}"),
            "give increasing lengths in [1, 12], e.g. [1, 2, 3, 4]",
        ));
    }
    Ok(out)
}

/// Check `[planning]` (absent: the defaults).
pub fn planning(p: &Path, s: Option<&PlanningSection>) -> Result<Planning, ConfigError> {
    let s = s.cloned().unwrap_or_default();
    let lens = lengths(
        p,
        &keys::PLANNING_LENGTHS,
        &s.lengths.unwrap_or((1..=8).collect()),
    )?;
    let cases = keys::PLANNING_CASES.int(p, s.cases.unwrap_or(20))?;
    let names = s
        .planners
        .unwrap_or_else(|| Planner::ALL.iter().map(|p| p.name().to_string()).collect());
    let mut planners = Vec::new();
    for (k, n) in names.iter().enumerate() {
        let valid: Vec<&str> = Planner::ALL.iter().map(|p| p.name()).collect();
        let pl = Planner::from_name(n).ok_or_else(|| {
            invalid(
                p,
                &format!("planning.planners[{k}]"),
                format!("\"{n}\""),
                format!("valid planners are {}", valid.join(", ")),
            )
        })?;
        if planners.contains(&pl) {
            return Err(invalid(
                p,
                &format!("planning.planners[{k}]"),
                format!("\"{n}\""),
                "is given twice",
            ));
        }
        planners.push(pl);
    }
    if planners.is_empty() {
        return Err(invalid(
            p,
            "planning.planners",
            "[]",
            "give at least one planner",
        ));
    }
    let longest = *lens.last().expect("checked non-empty") as i64;
    let max_depth = keys::PLANNING_MAX_DEPTH.int(p, s.max_depth.unwrap_or(longest))?;
    let max_nodes = keys::PLANNING_MAX_NODES.int(p, s.max_nodes.unwrap_or(5000))?;
    let max_seconds = keys::PLANNING_MAX_SECONDS.real(p, s.max_seconds.unwrap_or(10.0))?;
    let servo_lengths = lengths(
        p,
        &keys::PLANNING_SERVO_LENGTHS,
        &s.servo_lengths.unwrap_or((1..=4).collect()),
    )?;
    let servo_budget = s
        .servo_budget
        .map(|b| keys::PLANNING_SERVO_BUDGET.int(p, b))
        .transpose()?;
    Ok(Planning {
        lengths: lens,
        cases,
        planners,
        limits: Limits {
            max_depth,
            max_nodes,
            max_seconds,
        },
        servo_lengths,
        servo_budget,
    })
}
