//! One module per subcommand (`run`, `simulate`, `learn`, `predict`,
//! `sweep`, `bench`), each with the function `main.rs` dispatches to, and
//! what they share: the kernel check, the progress bar, loading an
//! experiment and finishing one run.

pub mod analyse;
mod analyse_why;
pub mod args;
pub mod bench;
pub mod config;
pub mod curve;
pub mod fit;
pub mod learn;
pub mod merge;
pub mod plan;
mod plan_goal;
mod plan_plots;
pub mod predict;
pub mod run;
pub mod servo;
pub mod simulate;
pub mod sweep;

use anyhow::{Result, bail};
use dds::learn::kernel::KernelPath;
use diffeolab::experiment::check::{self, Experiment, Single};
use diffeolab::experiment::output::{self, WorldView};
use diffeolab::experiment::pipeline::Outcome;
use diffeolab::experiment::stages::{self, Stage};
use diffeolab::experiment::summary::Summary;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;

/// `DIFFEOLAB_KERNEL`, if set, must name a path this CPU has (checked
/// before any subcommand starts; otherwise the learners would fall back
/// silently or fail midway).
pub fn check_kernel() -> Result<()> {
    KernelPath::from_env()?;
    Ok(())
}

/// A progress bar of `total` frames, hidden when `quiet` or stderr is not
/// a terminal.
pub fn bar(total: u64, quiet: bool, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb.set_style(
        ProgressStyle::with_template("{prefix:>20} [{bar:40}] {pos}/{len} frames ({eta})")
            .expect("template")
            .progress_chars("=> "),
    );
    pb.set_prefix(what.to_string());
    pb
}

/// Load and check an experiment, with its seed overridden by `seed`.
pub fn load(path: &Path, seed: Option<u64>, set: &[String]) -> Result<Experiment> {
    load_with(path, seed, None, set)
}

/// As [`load`], for a real-log experiment with its log at `log`.
pub fn load_with(
    path: &Path,
    seed: Option<u64>,
    log: Option<&Path>,
    set: &[String],
) -> Result<Experiment> {
    diffeolab::config::kind::expect_experiment(path)?;
    let loaded = check::load_experiment_set(path, log, set)?;
    let mut e = diffeolab::experiment::real::measure(loaded)?;
    if let Some(s) = seed {
        e.set_seed(s);
    }
    Ok(e)
}

/// The single experiment, or an error for a combined one.
pub fn single(e: Experiment, path: &Path) -> Result<Single> {
    match e {
        Experiment::Single(s) => Ok(*s),
        Experiment::Combined { .. } => bail!(
            "{}: a combined experiment (with `runs`) cannot be used here; give one of its parts",
            path.display()
        ),
    }
}

/// Write every result of one run `o` into `dir` (report.md, summary.json,
/// tables, plots), with the wall time per stage since `start`, and say
/// whether it found the expected structure.
pub fn finish_single(
    exp: &Single,
    o: &Outcome,
    view: Option<&WorldView>,
    source: &str,
    dir: &Path,
    start: &stages::Snapshot,
) -> Result<Summary> {
    let sum = output::write_single(dir, exp, o, view)?;
    stages::time(Stage::Files, || {
        output::model_file(exp, o).write(&dir.join("model.npz"))
    })?;
    let timings = stages::since(start);
    output::write_summary(dir, &sum, Some(&timings))?;
    output::write_text(
        &dir.join("report.md"),
        &output::report(exp, o, source, &timings),
    )?;
    eprintln!(
        "{}: {} (learning {:.1} s)",
        exp.name,
        if o.matches_expected {
            "structure matches the expected one"
        } else {
            "structure does NOT match the expected one"
        },
        o.learn_seconds
    );
    Ok(sum)
}

/// What an experiment reads, with how the user named it: its file and the
/// real logs of its runs (an output must lie apart from them).
pub fn inputs_of<'a>(file: &'a Path, exp: &'a Experiment) -> Vec<(&'static str, &'a Path)> {
    let runs: Vec<&Single> = match exp {
        Experiment::Single(s) => vec![&**s],
        Experiment::Combined { runs, .. } => runs.iter().collect(),
    };
    let mut v = vec![("the experiment file", file)];
    v.extend(
        runs.into_iter()
            .filter_map(|r| r.real.as_ref())
            .map(|r| ("the log", r.path.as_path())),
    );
    v
}

/// Write a learner state to its checked place (beside it, then renamed).
pub fn write_state(
    f: &diffeolab::experiment::outdir::OutFile,
    state: &diffeolab::state_file::StateFile,
) -> Result<()> {
    f.write_with(|tmp| state.write(tmp))?;
    eprintln!("learner state in {}", f.path().display());
    Ok(())
}
