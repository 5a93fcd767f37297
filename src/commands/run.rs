//! `diffeolab run`: simulate (or read a real log) and learn an experiment,
//! or each part of a combined one.

use super::{bar, finish_single, load_with};
use anyhow::{Context, Result, bail};
use diffeolab::experiment::check::{Experiment, Single};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::{self, WorldView};
use diffeolab::experiment::summary::{CombinedSummary, Summary};
use diffeolab::experiment::{pipeline, real, sweep};
use std::path::{Path, PathBuf};

/// Run the experiment file `experiment` into `out` [default:
/// results/<experiment name>/]; false when `check` and a structure found
/// is not the expected one.
pub fn run(
    experiment: &Path,
    set: &[String],
    seed: Option<u64>,
    log: Option<&Path>,
    out: Option<PathBuf>,
    quiet: bool,
    check: bool,
) -> Result<bool> {
    if sweep::is_sweep_file(experiment) {
        bail!(
            "{} is a sweep file (it has [[variant]]s); run it with `diffeolab sweep {}`",
            experiment.display(),
            experiment.display()
        );
    }
    let exp = load_with(experiment, seed, log, set)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(exp.name()));
    let outdir = OutDir::prepare(&dir, Kind::Run)?;
    let tmp = outdir.path().to_path_buf();
    let ok = match exp {
        Experiment::Single(s) => run_single(&s, &tmp, quiet)?.matches_expected,
        Experiment::Combined {
            name,
            description,
            runs,
        } => run_combined(name, &description, &runs, &tmp, quiet)?.matches_expected,
    };
    outdir.commit()?;
    eprintln!("results in {}", dir.display());
    Ok(ok || !check)
}

/// Each run in its own directory under `dir`; the combined summary.json
/// and a report.md linking the runs' reports.
fn run_combined(
    name: String,
    description: &str,
    runs: &[Single],
    dir: &Path,
    quiet: bool,
) -> Result<CombinedSummary> {
    let mut md = format!(
        "# {name}\n\n{description}\n\n| experiment | seed | matches expected | null | reversible pairs found |\n|---|---:|---|---|---:|\n"
    );
    let mut all = Vec::new();
    for s in runs {
        let sub = dir.join(&s.name);
        std::fs::create_dir_all(&sub).with_context(|| sub.display().to_string())?;
        let sum = run_single(s, &sub, quiet)?;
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
    std::fs::write(&sp, sum.to_json()).with_context(|| sp.display().to_string())?;
    output::write_text(&dir.join("report.md"), &md)?;
    Ok(sum)
}

/// One run, from its real log or simulated, into `dir`.
fn run_single(exp: &Single, dir: &Path, quiet: bool) -> Result<Summary> {
    let pb = bar(pipeline::total_frames(exp), quiet, &exp.name);
    if let Some(real) = &exp.real {
        let frames = real::frames(real)?;
        let o = pipeline::learn(exp, frames, Some(real.holdout_from), |k| pb.set_position(k))?;
        pb.finish_and_clear();
        let source = format!("real log `{}`", real.path.display());
        return finish_single(exp, &o, None, &source, dir);
    }
    let o = pipeline::run(exp, |k| pb.set_position(k))?;
    pb.finish_and_clear();
    let world = pipeline::world_of(exp);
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
        format!("simulation (placed {placed} of {requested} obstacles)")
    } else {
        "simulation".to_string()
    };
    finish_single(exp, &o, Some(&view), &source, dir)
}
