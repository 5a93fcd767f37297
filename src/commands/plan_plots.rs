//! The plots of `plan`: success and true success against L per planner,
//! expanded nodes against L (log scale), and one worked case (its
//! observations and predictions; its trajectories in the world).

use anyhow::Result;
use diffeolab::config::Single;
use diffeolab::experiment::output::label;
use diffeolab::experiment::pipeline;
use diffeolab::experiment::plan::Benchmark;
use diffeolab::plot::{self, PredictionRow, Series};
use std::path::Path;

/// Every plot into `plots` (which must exist).
pub fn write(plots: &Path, exp: &Single, b: &Benchmark) -> Result<()> {
    let f = &b.file;
    let mut success = Vec::new();
    let mut nodes = Vec::new();
    for pl in &exp.planning.planners {
        let rows: Vec<_> = f.planners.iter().filter(|r| r.name == pl.name()).collect();
        let pts = |g: &dyn Fn(&&diffeolab::experiment::plan::report::PlannerRow) -> f64| {
            rows.iter().map(|r| (r.length, g(r))).collect::<Vec<_>>()
        };
        success.push(Series {
            label: format!("{} (goal test)", pl.name()),
            points: pts(&|r| r.success_rate),
            dashed: true,
        });
        success.push(Series {
            label: format!("{} (true)", pl.name()),
            points: pts(&|r| r.true_success_rate),
            dashed: false,
        });
        nodes.push(Series {
            label: pl.name().to_string(),
            points: pts(&|r| r.mean_nodes),
            dashed: false,
        });
    }
    plot::against_length(
        &plots.join("success.png"),
        &format!(
            "{}: planning success against L (dashed: goal test; solid: true)",
            exp.name
        ),
        "fraction of cases",
        false,
        &success,
    )?;
    plot::against_length(
        &plots.join("nodes.png"),
        &format!("{}: predicted images evaluated per search", exp.name),
        "mean nodes (log)",
        true,
        &nodes,
    )?;
    if let Some(w) = &b.worked {
        worked(plots, exp, w)?;
    }
    Ok(())
}

/// The worked case: y0, the predictions along the plan, y1; the executed
/// and the true trajectories in the world.
fn worked(plots: &Path, exp: &Single, w: &diffeolab::experiment::plan::Worked) -> Result<()> {
    let n = w.predictions.len();
    let row = PredictionRow {
        label: w
            .plan
            .iter()
            .map(|&c| label(&exp.alphabet[c]))
            .collect::<Vec<_>>()
            .join(" "),
        start: w.case.y0.clone(),
        steps: w
            .predictions
            .iter()
            .enumerate()
            .map(|(k, im)| (k + 1, im.y.clone(), im.gamma.clone()))
            .collect(),
        truth: (0..n)
            .map(|k| (k + 1 == n).then(|| w.case.y1.clone()))
            .collect(),
    };
    let kps = exp
        .prediction
        .as_ref()
        .map_or(diffeolab::config::defaults::KNOWN_PER_STEP as f32, |p| {
            p.known_per_step
        });
    let truth: Vec<String> = w
        .case
        .truth
        .iter()
        .map(|&c| label(&exp.alphabet[c]))
        .collect();
    plot::prediction_grid(
        &plots.join("worked_case.png"),
        &format!(
            "{}: a worked case, plan of {} found by {}",
            exp.name,
            n,
            w.planner.name()
        ),
        &[row],
        exp.encoding.domain(),
        kps,
        &[format!(
            "y0 at the start, the predictions along the plan, y1 (the simulated observation after the true plan {})",
            truth.join(" ")
        )],
    )?;
    let world = pipeline::world_of(exp);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    // the true plan's trajectory, then the executed plan's (drawn as one
    // path: true start → goal, back to start, executed)
    let mut path: Vec<[f32; 2]> = w
        .true_poses
        .iter()
        .map(|p| [p.x as f32, p.y as f32])
        .collect();
    path.extend(w.poses.iter().map(|p| [p.x as f32, p.y as f32]));
    plot::world_trajectory(
        &plots.join("worked_case_world.png"),
        &format!(
            "{}: worked case, true plan then the executed plan from the same start",
            exp.name
        ),
        world.params().arena,
        &obstacles,
        &path,
    )?;
    Ok(())
}
