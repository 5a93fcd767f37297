//! `diffeolab plan --start/--goal` (observation files) or
//! `--start-pose/--goal-pose` (poses in the simulated world): one plan to a
//! goal the user gives, written as plan.json → `goal_plan`, plan.md and
//! plots/goal_plan.png.

use super::args::{GoalArgs, GoalInputs};
use anyhow::{Context, Result, anyhow};
use dds::plan::Planner;
use diffeolab::config::Single;
use diffeolab::experiment::outdir::OutDir;
use diffeolab::experiment::output::label;
use diffeolab::experiment::pipeline;
use diffeolab::experiment::plan::Learned;
use diffeolab::experiment::plan::goal::LogEnds;
use diffeolab::experiment::plan::goal::{
    Endpoints, GoalOutcome, GoalSettings, markdown, observe_poses, plan_to_goal,
};
use diffeolab::experiment::plan::goal_input::{check_pose, parse_pose, read_observation};
use diffeolab::experiment::plan::log_scans::{self, Motions, check_scan};
use diffeolab::plot::{self, PredictionRow};
use std::path::Path;

/// The checked planner and length limit.
pub(super) fn settings(g: &GoalArgs, exp: &Single) -> Result<GoalSettings> {
    let planner = Planner::from_name(&g.planner).ok_or_else(|| {
        let names: Vec<&str> = Planner::ALL.iter().map(|p| p.name()).collect();
        anyhow!(
            "--planner \"{}\": not a planner; give one of {}",
            g.planner,
            names.join(", ")
        )
    })?;
    if !(1..=8).contains(&g.max_length) {
        anyhow::bail!(
            "--max-length {}: give a plan length from 1 to 8 commands",
            g.max_length
        );
    }
    Ok(GoalSettings {
        planner,
        max_length: g.max_length,
        limits: exp.planning.limits,
    })
}

/// Plan to the goal of `g` and write the results into the prepared
/// `outdir`; `model` names the model file used (or that it was learned).
pub fn run(
    g: &GoalArgs,
    exp: &Single,
    learned: &Learned,
    u8_model: bool,
    outdir: OutDir,
    model: &str,
) -> Result<bool> {
    let s = settings(g, exp)?;
    let (ends, mut sim, source) = endpoints(&g.ends, exp, learned, u8_model)?;
    let out = plan_to_goal(exp, learned, &ends, s, sim.as_mut());
    let tmp = outdir.path();
    let json = serde_json::json!({
        "experiment": exp.name,
        "model": model,
        "goal_plan": out.plan,
    });
    let put = |name: &str, text: String| {
        let p = tmp.join(name);
        std::fs::write(&p, text).with_context(|| p.display().to_string())
    };
    put(
        "plan.json",
        serde_json::to_string_pretty(&json).expect("plain data") + "\n",
    )?;
    put("plan.md", markdown(exp, &out.plan, &source, model))?;
    let plots = tmp.join("plots");
    std::fs::create_dir_all(&plots).with_context(|| plots.display().to_string())?;
    plot_goal(&plots.join("goal_plan.png"), exp, &ends, &out)?;
    outdir.commit()?;
    let p = &out.plan;
    eprintln!(
        "{}: {} ({} nodes, stop: {}){}",
        exp.name,
        if p.found {
            format!("plan of {} commands found", p.commands.len())
        } else {
            "no plan found".into()
        },
        p.nodes,
        p.stop,
        match p.true_success {
            Some(true) => "; executed, it reaches the goal pose",
            Some(false) => "; executed, it does NOT reach the goal pose",
            None => "",
        }
    );
    Ok(true)
}

/// The start and goal of `g` as observations (with the simulator they
/// were observed in, for poses) and a sentence saying where they came
/// from.
pub(super) fn endpoints(
    g: &GoalInputs,
    exp: &Single,
    learned: &Learned,
    u8_model: bool,
) -> Result<(Endpoints, Option<diffeolab::sim::Simulator>, String)> {
    let domain = learned.encoding.domain();
    Ok(match (&g.start, &g.goal, &g.start_pose, &g.goal_pose) {
        (Some(a), Some(b), _, _) => {
            let start = read_observation("--start", a, domain, u8_model).map_err(|e| anyhow!(e))?;
            let goal = read_observation("--goal", b, domain, u8_model).map_err(|e| anyhow!(e))?;
            let source = format!("observations {} and {}", a.display(), b.display());
            let ends = Endpoints {
                start,
                goal,
                poses: None,
                log: None,
            };
            (ends, None, source)
        }
        (_, _, Some(a), Some(b)) => {
            let (pa, pb) = (
                parse_pose("--start-pose", a).map_err(|e| anyhow!(e))?,
                parse_pose("--goal-pose", b).map_err(|e| anyhow!(e))?,
            );
            let mut sim = pipeline::simulator(exp)?;
            check_pose("--start-pose", &pa, &sim).map_err(|e| anyhow!(e))?;
            check_pose("--goal-pose", &pb, &sim).map_err(|e| anyhow!(e))?;
            let ends = observe_poses(&mut sim, learned, pa, pb);
            let source = format!("observed at the poses {a} and {b} of the simulated world");
            (ends, Some(sim), source)
        }
        _ => match (g.start_scan, g.goal_scan) {
            (Some(i), Some(j)) => scan_ends(exp, learned, i, j)?,
            _ => anyhow::bail!(
                "give --start and --goal, --start-pose and --goal-pose, or --start-scan and --goal-scan"
            ),
        },
    })
}

/// Refuse, before anything is learned, inputs the experiment cannot take:
/// poses on a real log, scans on a simulation, scans the log lacks.
pub(super) fn check_inputs(g: &GoalInputs, exp: &Single) -> Result<()> {
    match (
        &exp.real,
        g.start_pose.is_some(),
        g.start_scan.zip(g.goal_scan),
    ) {
        (Some(_), true, _) => anyhow::bail!(
            "--start-pose/--goal-pose: {} learns from a real log, which has no world to observe a pose in; give --start-scan/--goal-scan (scans of the log) or --start/--goal (.npy observations)",
            exp.path.display()
        ),
        (None, _, Some(_)) => anyhow::bail!(
            "--start-scan/--goal-scan: {} is a simulated experiment; scans come from a real-log experiment's log (its [log], or --log with it)",
            exp.path.display()
        ),
        (Some(real), _, Some((i, j))) => {
            check_scan("--start-scan", i, real).map_err(|e| anyhow!(e))?;
            check_scan("--goal-scan", j, real).map_err(|e| anyhow!(e))
        }
        _ => Ok(()),
    }
}

/// Start and goal read from scans `i` and `j` of a real-log experiment's
/// log, with what grades a plan between them.
pub(super) fn scan_ends(
    exp: &Single,
    learned: &Learned,
    i: u64,
    j: u64,
) -> Result<(Endpoints, Option<diffeolab::sim::Simulator>, String)> {
    check_inputs(
        &GoalInputs {
            start_scan: Some(i),
            goal_scan: Some(j),
            ..GoalInputs::default()
        },
        exp,
    )?;
    let real = exp.real.as_ref().expect("checked: a real log");
    let (track, mut obs) =
        log_scans::read(real, &learned.encoding, &[i, j]).map_err(|e| anyhow!(e))?;
    let motions = Motions::of(&track, exp.alphabet.len(), exp.interval_frames);
    let truth = track
        .has_poses
        .then(|| log_scans::relative(&track.poses[i as usize], &track.poses[j as usize]));
    let ends = Endpoints {
        start: obs.get(&i).cloned().expect("read"),
        goal: obs.remove(&j).expect("read"),
        poses: None,
        log: Some(LogEnds {
            start_scan: i,
            goal_scan: j,
            truth,
            motions,
        }),
    };
    let source = format!("scans {i} and {j} of {}", real.path.display());
    Ok((ends, None, source))
}

/// Refuse a log of another sensor than the model at `path` was learned
/// from (before the model is checked against the experiment, whose
/// population code follows the log).
pub(super) fn check_log_sensor(path: &Path, exp: &Single) -> Result<()> {
    let (Some(real), Some(sensor)) = (&exp.real, exp.scenario.sensor.range_finder()) else {
        return Ok(());
    };
    let m = diffeolab::model_file::ModelFile::read(path)?;
    let Some(p) = m.meta.pointer("/encoding/popcode") else {
        return Ok(());
    };
    let pc: diffeolab::popcode::PopCode = serde_json::from_value(p.clone())
        .with_context(|| format!("--model {}: meta.encoding.popcode", path.display()))?;
    let angles = m
        .geometry
        .iter()
        .find(|a| a.name == diffeolab::model_file::ROW_ANGLE);
    let angles = angles.and_then(|a| match &a.values {
        dds_io::npz::Values::F64(v) => Some(v.as_slice()),
        _ => None,
    });
    let name = format!("--model {}", path.display());
    log_scans::check_sensor(&name, &pc, angles, real, sensor).map_err(|e| anyhow!(e))
}

/// Start, the prediction after each command, and the goal.
fn plot_goal(path: &Path, exp: &Single, ends: &Endpoints, out: &GoalOutcome) -> Result<()> {
    let plan = &out.plan.command_indices;
    let mut steps: Vec<(usize, Vec<f32>, Vec<f32>)> = out
        .predictions
        .iter()
        .enumerate()
        .map(|(k, im)| (k + 1, im.y.clone(), im.gamma.clone()))
        .collect();
    if steps.is_empty() {
        steps.push((0, ends.start.clone(), vec![0.0; ends.start.len()]));
    }
    let n = steps.len();
    let row = PredictionRow {
        label: if plan.is_empty() {
            "(no command)".into()
        } else {
            plan.iter()
                .map(|&c| label(&exp.alphabet[c]))
                .collect::<Vec<_>>()
                .join(" ")
        },
        start: ends.start.clone(),
        steps,
        truth: (0..n)
            .map(|k| (k + 1 == n).then(|| ends.goal.clone()))
            .collect(),
    };
    let kps = exp
        .prediction
        .as_ref()
        .map_or(diffeolab::config::defaults::KNOWN_PER_STEP as f32, |p| {
            p.known_per_step
        });
    plot::prediction_grid(
        path,
        &format!(
            "{}: plan to a goal by {} ({})",
            exp.name,
            out.plan.planner,
            if out.plan.found { "found" } else { "none found" }
        ),
        &[row],
        exp.encoding.domain(),
        kps,
        &["the start, the prediction after each command of the plan (gray: uncertain), and the goal (last panel, \"true\")".to_string()],
    )?;
    Ok(())
}
