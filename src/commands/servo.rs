//! `diffeolab servo`: drive the observation to a goal the user gives, with
//! the benchmark's lookahead, in closed loop (the simulator for poses, the
//! model's predictions for `.npy` observations, the recorded scans for a
//! log): servo.json and servo.md.

use super::args::ServoArgs;
use super::plan::{from_model, learn, model_record};
use super::plan_goal::{check_inputs, check_log_sensor, endpoints};
use super::{load_with, single};
use anyhow::{Context, Result, anyhow, bail};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::plan::log_scans;
use diffeolab::experiment::plan::servo_goal::{
    ServoRun, ServoSettings, log_scans as walk, markdown, servo as servo_loop, servo_log,
};
use std::path::PathBuf;

/// Servo to the goal; always `true` (convergence is reported, not an
/// exit status).
pub fn servo(a: ServoArgs) -> Result<bool> {
    let mut exp = single(
        load_with(
            &a.experiment,
            a.seed,
            a.ends.log.as_deref(),
            &a.overrides.set,
        )?,
        &a.experiment,
    )?;
    if !a.ends.given() {
        bail!(
            "give --start and --goal, --start-pose and --goal-pose, or --start-scan and --goal-scan"
        );
    }
    check_inputs(&a.ends, &exp)?;
    if !(1..=2).contains(&a.lookahead) {
        bail!(
            "--lookahead {}: give 1 or 2 (commands predicted before choosing)",
            a.lookahead
        );
    }
    let budget = a.budget.or(exp.planning.servo_budget).unwrap_or(16);
    if !(1..=1000).contains(&budget) {
        bail!("--budget {budget}: give a number of steps from 1 to 1000");
    }
    if let (Some(i), Some(j)) = (a.ends.start_scan, a.ends.goal_scan)
        && j <= i
    {
        bail!(
            "--goal-scan {j}: a servo on a log walks its recorded scans forward from --start-scan {i}; give a goal scan after the start scan"
        );
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{}-servo", exp.name)));
    let mut inputs = vec![("the experiment file", a.experiment.as_path())];
    inputs.extend(exp.real.as_ref().map(|r| ("the log", r.path.as_path())));
    inputs.extend(a.ends.log.as_deref().map(|l| ("--log", l)));
    inputs.extend(a.model.as_deref().map(|m| ("--model", m)));
    inputs.extend(a.ends.start.as_deref().map(|m| ("--start", m)));
    inputs.extend(a.ends.goal.as_deref().map(|m| ("--goal", m)));
    let outdir = OutDir::prepare_apart(&dir, Kind::Servo, &inputs)?;
    let (learned, u8_model, model) = match &a.model {
        Some(m) => {
            check_log_sensor(m, &exp)?;
            let (learned, interval, u8_model) = from_model(m, &exp)?;
            exp.interval_frames = interval;
            let r = model_record(m)?;
            (
                learned,
                u8_model,
                format!("{} (SHA-256 {})", r.path, r.sha256),
            )
        }
        None => (
            learn(&exp, a.quiet)?,
            false,
            "learned by this run".to_string(),
        ),
    };
    let s = ServoSettings {
        budget,
        lookahead: a.lookahead,
    };
    let (run, source): (ServoRun, String) = match (a.ends.start_scan, a.ends.goal_scan) {
        (Some(i), Some(j)) => {
            let real = exp.real.as_ref().expect("checked: a real log");
            let scans = walk(i, j, exp.interval_frames, budget);
            let mut wanted = scans.clone();
            wanted.push(j);
            let (track, obs) =
                log_scans::read(real, &learned.encoding, &wanted).map_err(|e| anyhow!(e))?;
            let recorded: Vec<usize> = scans
                .iter()
                .map(|&k| run_command(&track.commands, k as usize, exp.interval_frames))
                .collect();
            let run = servo_log(&exp, &learned, s, &scans, &obs, &recorded, j);
            (run, format!("scans {i} and {j} of {}", real.path.display()))
        }
        _ => {
            let (ends, mut sim, source) = endpoints(&a.ends, &exp, &learned, u8_model)?;
            (servo_loop(&exp, &learned, &ends, s, sim.as_mut()), source)
        }
    };
    let tmp = outdir.path();
    let json = serde_json::json!({
        "experiment": exp.name,
        "model": model,
        "source": source,
        "servo": run,
    });
    let put = |name: &str, text: String| {
        let p = tmp.join(name);
        std::fs::write(&p, text).with_context(|| p.display().to_string())
    };
    put(
        "servo.json",
        serde_json::to_string_pretty(&json).expect("plain data") + "\n",
    )?;
    put("servo.md", markdown(&exp, &run, &source, &model))?;
    outdir.commit()?;
    eprintln!(
        "{}: servo {} after {} steps; distance {:.4} → {:.4}{} ({})",
        exp.name,
        if run.converged {
            "converged"
        } else {
            "did NOT converge"
        },
        run.steps,
        run.distance.first().copied().unwrap_or(0.0),
        run.final_distance,
        match run.true_success {
            Some(true) => "; the end pose reaches the goal pose",
            Some(false) => "; the end pose does NOT reach the goal pose",
            None => "",
        },
        dir.join("servo.md").display()
    );
    Ok(true)
}

/// The command of the `interval` pairs from scan `k` when they all carry
/// the same one, else none.
fn run_command(commands: &[usize], k: usize, interval: usize) -> usize {
    let run = commands.get(k..k + interval).unwrap_or(&[]);
    match run.first() {
        Some(&c) if run.iter().all(|&x| x == c) && run.len() == interval => c,
        _ => dds::tuples::NO_COMMAND,
    }
}
