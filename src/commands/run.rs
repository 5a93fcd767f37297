//! `diffeolab run`: simulate (or read a real log) and learn an experiment,
//! or each part of a combined one.

use super::args::RunArgs;
use super::{bar, finish_single, inputs_of, load_with, write_state};
use anyhow::{Context, Result, bail};
use diffeolab::experiment::check::{Experiment, Single};
use diffeolab::experiment::outdir::OutFile;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::{self, WorldView};
use diffeolab::experiment::pipeline::Outcome;
use diffeolab::experiment::shards;
use diffeolab::experiment::stages::{self, Stage};
use diffeolab::experiment::summary::{CombinedSummary, Summary};
use diffeolab::experiment::{pipeline, real, scale, sweep};
use std::path::{Path, PathBuf};

/// How one run learns: whole, or in shards; and where its state goes.
#[derive(Clone, Copy)]
struct How<'a> {
    shards: Option<u64>,
    state: Option<&'a OutFile>,
    quiet: bool,
}

/// Run the experiment file of `a` into `--out` [default:
/// results/<experiment name>/]; false when `--check` and a structure found
/// is not the expected one.
pub fn run(a: RunArgs) -> Result<bool> {
    let (experiment, set, seed, log) = (&a.experiment, &a.overrides.set, a.seed, a.log.as_deref());
    let (out, quiet, check) = (a.results.out, a.results.quiet, a.results.check);
    if sweep::is_sweep_file(experiment) {
        bail!(
            "{} is a sweep file (it has [[variant]]s); run it with `diffeolab sweep {}`",
            experiment.display(),
            experiment.display()
        );
    }
    let exp = load_with(experiment, seed, log, set)?;
    if let (Experiment::Combined { .. }, Some(s)) = (&exp, &a.state) {
        bail!(
            "--state {}: {} is a combined experiment; save the state of one of its parts",
            s.display(),
            experiment.display()
        );
    }
    if let Some(n) = a.shards {
        check_shards(&exp, n)?;
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(exp.name()));
    let mut inputs = inputs_of(experiment, &exp);
    inputs.extend(log.map(|l| ("--log", l)));
    let (outdir, state) = OutDir::prepare_with_state(&dir, Kind::Run, a.state.as_deref(), &inputs)?;
    let tmp = outdir.path().to_path_buf();
    let how = How {
        shards: a.shards,
        state: state.as_ref(),
        quiet,
    };
    let ok = match exp {
        Experiment::Single(s) if s.continuous.is_some() => run_continuous(&s, &tmp, how)?,
        Experiment::Single(s) => run_single(&s, &tmp, how)?.matches_expected,
        Experiment::Combined {
            name,
            description,
            runs,
        } => run_combined(name, &description, &runs, &tmp, how)?.matches_expected,
    };
    outdir.commit()?;
    eprintln!("results in {}", dir.display());
    Ok(ok || !check)
}

/// `--shards N` fits every simulated run of `exp`, checked before
/// anything is simulated.
fn check_shards(exp: &Experiment, n: u64) -> Result<()> {
    let runs = match exp {
        Experiment::Single(s) => std::slice::from_ref(&**s),
        Experiment::Combined { runs, .. } => runs.as_slice(),
    };
    for s in runs.iter().filter(|s| s.real.is_none()) {
        s.check_shards(n)
            .map_err(|m| anyhow::anyhow!("--shards {n}: {m}"))?;
    }
    Ok(())
}

/// Each run in its own directory under `dir`; the combined summary.json
/// and a report.md linking the runs' reports.
fn run_combined(
    name: String,
    description: &str,
    runs: &[Single],
    dir: &Path,
    how: How,
) -> Result<CombinedSummary> {
    let mut md = format!(
        "# {name}\n\n{description}\n\n| experiment | seed | matches expected | null | reversible pairs found |\n|---|---:|---|---|---:|\n"
    );
    let start = stages::snapshot();
    let mut all = Vec::new();
    if let Some(s) = runs.iter().find(|s| s.continuous.is_some()) {
        bail!(
            "{}: part {} has learner.commands = \"continuous\"; a combined experiment holds discrete runs only: run {} alone",
            name,
            s.name,
            s.path.display()
        );
    }
    for s in runs {
        let sub = dir.join(&s.name);
        std::fs::create_dir_all(&sub).with_context(|| sub.display().to_string())?;
        let sum = run_single(s, &sub, how)?;
        md.push_str(&format!(
            "| [{0}]({0}/report.md) | {1} | {2} | {3} | {4} |\n",
            s.name,
            s.seed,
            if sum.matches_expected {
                "yes"
            } else {
                "**no**"
            },
            serde_json::to_string(&sum.structure.null_commands)?,
            sum.structure.reversible_pairs.len(),
        ));
        all.push(sum);
    }
    let sum = CombinedSummary {
        experiment: name,
        matches_expected: all.iter().all(|s| s.matches_expected),
        runs: all,
    };
    let sp = dir.join("summary.json");
    let text = stages::since(&start).insert_into(&sum.to_json());
    std::fs::write(&sp, text).with_context(|| sp.display().to_string())?;
    output::write_text(&dir.join("report.md"), &md)?;
    Ok(sum)
}

/// One simulated attempt at `exp`'s tuple interval, whole or in shards:
/// the source's description, the experiment as learned (a merged one for
/// shards) and the outcome.
fn attempt(
    exp: &Single,
    how: How,
    pb: &indicatif::ProgressBar,
) -> Result<((String, Single), Outcome)> {
    match how.shards {
        Some(n) => {
            pb.set_length(exp.frames);
            let t0 = std::time::Instant::now();
            let part = shards::run_shards(exp, n, |k| pb.set_position(k))?;
            let merged = shards::merged_experiment(exp, &part);
            let mut o = pipeline::conclude_part(&merged, &part)?;
            o.learn_seconds = t0.elapsed().as_secs_f64();
            if let Some(f) = how.state {
                write_state(f, &shards::part_file(&merged, part)?)?;
            }
            Ok(((format!("simulation in {n} shards, merged"), merged), o))
        }
        None => {
            let keep = how.state.is_some();
            let frames = pipeline::simulated_frames(exp)?.map(Ok::<_, std::convert::Infallible>);
            let holdout = pipeline::holdout_from(exp);
            let kept =
                pipeline::learn_keeping(exp, frames, holdout, None, keep, |k| pb.set_position(k))?;
            if let (Some(f), Some(part)) = (how.state, kept.part) {
                write_state(f, &shards::part_file(exp, part)?)?;
            }
            Ok((("simulation".to_string(), exp.clone()), kept.outcome?))
        }
    }
}

/// One run, from its real log or simulated (whole or in shards), into
/// `dir`, at a tuple interval adapted to the motion
/// ([`scale::adapt`]; `learner.adapt_interval`).
fn run_single(exp: &Single, dir: &Path, how: How) -> Result<Summary> {
    let start = stages::snapshot();
    let pb = bar(pipeline::total_frames(exp), how.quiet, &exp.name);
    if let Some(real) = &exp.real {
        if how.shards.is_some() || how.state.is_some() {
            shards::source_meta(exp)?;
        }
        let mut fixed = exp.clone();
        fixed.adapt_interval &= how.shards.is_none() && how.state.is_none();
        let (exp, (), o) = scale::adapt(&fixed, |exp| -> Result<((), _)> {
            let frames = stages::timed(Stage::Log, real::frames(real)?);
            let o = pipeline::learn(exp, frames, Some(real.holdout_from), |k| pb.set_position(k))?;
            Ok(((), o))
        })?;
        pb.finish_and_clear();
        let source = format!("real log `{}`", real.path.display());
        return finish_single(&exp, &o, None, &source, dir, &start);
    }
    // A state (--state, --shards) must merge with states learned elsewhere
    // at the configured interval: no adaptation then (it is reported).
    let mut fixed = exp.clone();
    fixed.adapt_interval &= how.shards.is_none() && how.state.is_none();
    let (_, (source, exp), o) = scale::adapt(&fixed, |exp| attempt(exp, how, &pb))?;
    pb.finish_and_clear();
    let world = pipeline::world_of(&exp);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    let view = WorldView {
        arena: world.params().arena,
        obstacles: &obstacles,
    };
    let (placed, requested) = world.placed();
    let source = if placed < requested {
        eprintln!(
            "{}: placed {placed} of {requested} obstacles (the others found no free place)",
            exp.name
        );
        format!("{source} (placed {placed} of {requested} obstacles)")
    } else {
        source
    };
    finish_single(&exp, &o, Some(&view), &source, dir, &start)
}

/// A continuous-command run (`learner.commands = "continuous"`) into
/// `dir`: summary.json, report.md, model.npz, fields.npz (whole or in
/// shards, with its state saved by `--state`). True when the null and
/// reversible directions are the expected ones.
fn run_continuous(exp: &Single, dir: &Path, how: How) -> Result<bool> {
    use diffeolab::experiment::continuous::{self, output as cout, state as cstate};
    let start = stages::snapshot();
    if how.shards.is_some() || how.state.is_some() {
        shards::source_meta(exp)?;
    }
    let pb = bar(pipeline::total_frames(exp), how.quiet, &exp.name);
    let (o, exp, source) = match (&exp.real, how.shards) {
        (Some(real), _) => {
            let frames = real::frames(real)?;
            let o = continuous::learn(exp, frames, real.holdout_from, |k| pb.set_position(k))?;
            (
                o,
                exp.clone(),
                format!("real log `{}`", real.path.display()),
            )
        }
        (None, Some(n)) => {
            let t0 = std::time::Instant::now();
            let mut acc = None;
            let mut done = 0;
            for index in 0..n {
                let shard = exp.shard_part(diffeolab::config::Shard { index, count: n });
                let calibrated = pipeline::shard_encoding(&shard)?;
                let frames =
                    pipeline::simulated_frames(&shard)?.map(Ok::<_, std::convert::Infallible>);
                let part = continuous::train_part(&shard, frames, calibrated, |k| {
                    pb.set_position(done + k)
                })?;
                done += shard.frames;
                let back = cstate::read_back(&shard, &part)?;
                cstate::fold(&mut acc, back, Path::new(&format!("shard {index}/{n}")))?;
            }
            let part = acc.expect("at least one shard");
            let merged = cstate::merged_experiment(exp, &part);
            if let Some(f) = how.state {
                let (file, extra) = cstate::part_file(&merged, &part)?;
                f.write_with(|tmp| file.write_with(tmp, &extra))?;
                eprintln!("learner state in {}", f.path().display());
            }
            let none = std::iter::empty::<Result<_, std::convert::Infallible>>();
            let o = continuous::conclude(&merged, part, t0, none, |_| {})?;
            (o, merged, format!("{n} learner states, merged"))
        }
        (None, None) => {
            let frames = pipeline::simulated_frames(exp)?.map(Ok::<_, std::convert::Infallible>);
            let keep = |part: &continuous::ContinuousPart| {
                let Some(f) = how.state else { return Ok(()) };
                let io = |e: anyhow::Error| pipeline::RunError::Source(format!("{e:#}"));
                let (file, extra) = cstate::part_file(exp, part).map_err(io)?;
                f.write_with(|tmp| file.write_with(tmp, &extra))
                    .map_err(|e| io(e.into()))?;
                eprintln!("learner state in {}", f.path().display());
                Ok(())
            };
            let o = continuous::learn_keeping(
                exp,
                frames,
                exp.frames,
                None,
                |k| pb.set_position(k),
                keep,
            )?;
            (o, exp.clone(), "simulation".to_string())
        }
    };
    pb.finish_and_clear();
    cout::write_all(&exp, &o, &source, dir, &start)?;
    Ok(o.matches_expected)
}
