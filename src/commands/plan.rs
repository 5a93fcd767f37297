//! `diffeolab plan`: learn an experiment (or load its model), then plan
//! and servo with the learned maps in the simulator and grade the results
//! against its ground truth: plan.json, plan.md and plots.

use super::args::PlanArgs;
use super::{load_with, single};
use anyhow::{Context, Result, anyhow};
use diffeolab::config::Single;
use diffeolab::diffeo::Diffeo;
use diffeolab::experiment::analyse::model_of;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::label;
use diffeolab::experiment::pipeline;
use diffeolab::experiment::plan::{Benchmark, Learned, benchmark, report, total_work};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Run the benchmark; `false` when `--check` is given and it fails.
pub fn plan(a: PlanArgs) -> Result<bool> {
    let mut exp = single(
        load_with(
            &a.experiment,
            a.seed,
            a.goal.ends.log.as_deref(),
            &a.overrides.set,
        )?,
        &a.experiment,
    )?;
    let goal = a.goal.ends.given();
    super::plan_goal::check_inputs(&a.goal.ends, &exp)?;
    let dir = a.out.clone().unwrap_or_else(|| {
        let name = if goal {
            format!("{}-goal", exp.name)
        } else if exp.real.is_some() {
            format!("plan-{}", exp.name)
        } else {
            exp.name.clone()
        };
        PathBuf::from("results").join(name)
    });
    let mut inputs = vec![("the experiment file", a.experiment.as_path())];
    inputs.extend(exp.real.as_ref().map(|r| ("the log", r.path.as_path())));
    inputs.extend(a.goal.ends.log.as_deref().map(|l| ("--log", l)));
    inputs.extend(a.model.as_deref().map(|m| ("--model", m)));
    inputs.extend(a.goal.ends.start.as_deref().map(|m| ("--start", m)));
    inputs.extend(a.goal.ends.goal.as_deref().map(|m| ("--goal", m)));
    let outdir = OutDir::prepare_apart(&dir, Kind::Plan, &inputs)?;
    let (learned, u8_model) = match &a.model {
        Some(m) => {
            super::plan_goal::check_log_sensor(m, &exp)?;
            let (learned, interval, u8_model) = from_model(m, &exp)?;
            // the maps move the robot by what one such interval does
            exp.interval_frames = interval;
            (learned, u8_model)
        }
        None => (learn(&exp, a.quiet)?, false),
    };
    if goal {
        let model = match &a.model {
            Some(m) => {
                let r = model_record(m)?;
                format!("{} (SHA-256 {})", r.path, r.sha256)
            }
            None => "learned by this run".to_string(),
        };
        return super::plan_goal::run(&a.goal, &exp, &learned, u8_model, outdir, &model);
    }
    if exp.real.is_some() {
        let model = match &a.model {
            Some(m) => {
                let r = model_record(m)?;
                format!("{} (SHA-256 {})", r.path, r.sha256)
            }
            None => "learned by this run from the log's training part".to_string(),
        };
        return real_benchmark(&a, &exp, &learned, outdir, &model, &dir);
    }
    let pb = cases_bar(total_work(&exp), a.quiet);
    let mut b = benchmark(&exp, &learned, |k| pb.set_position(k)).map_err(|e| anyhow!(e))?;
    if let Some(m) = &a.model {
        b.file.model = Some(model_record(m)?);
    }
    pb.finish_and_clear();
    let tmp = outdir.path();
    write(tmp, &exp, &b)?;
    outdir.commit()?;
    let fails = b.file.failures();
    eprintln!(
        "{}: planning benchmark in {:.1} s; acceptance {} ({})",
        exp.name,
        b.seconds,
        if fails.is_empty() { "passes" } else { "FAILS" },
        dir.join("plan.md").display()
    );
    for f in &fails {
        eprintln!("  fails: {f}");
    }
    Ok(!a.check || fails.is_empty())
}

/// The model file's path and the SHA-256 of its bytes.
pub(super) fn model_record(path: &Path) -> Result<report::ModelRecord> {
    let bytes = std::fs::read(path).with_context(|| format!("--model {}", path.display()))?;
    Ok(report::ModelRecord {
        path: path.display().to_string(),
        sha256: diffeolab::sha256::hex(&bytes),
    })
}

fn cases_bar(total: u64, quiet: bool) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    pb.set_style(
        ProgressStyle::with_template("{prefix:>20} [{bar:40}] {pos}/{len} cases ({eta})")
            .expect("template")
            .progress_chars("=> "),
    );
    pb.set_prefix("planning");
    pb
}

/// Learn the experiment: simulate it, or read its real log's training part.
pub(super) fn learn(exp: &Single, quiet: bool) -> Result<Learned> {
    let pb = super::bar(pipeline::total_frames(exp), quiet, "learning");
    let o = match &exp.real {
        Some(real) => pipeline::learn(
            exp,
            diffeolab::experiment::real::frames(real)?,
            Some(real.holdout_from),
            |k| pb.set_position(k),
        )?,
        None => pipeline::run(exp, |k| pb.set_position(k))?,
    };
    pb.finish_and_clear();
    Ok(Learned {
        encoding: o.encoding,
        maps: o.maps,
        inverses: o.inverses,
        tau: o.tau,
        tables: o.tables,
        structure: o.structure,
    })
}

/// A model file, checked against the experiment, with the tables and
/// structure of the experiment's method, and the interval it was learned
/// at, and whether it was learned from 8-bit images.
pub(super) fn from_model(path: &Path, exp: &Single) -> Result<(Learned, usize, bool)> {
    let (m, encoding) = super::predict::checked_model(path, exp)?;
    let u8_model = m.meta.pointer("/learner/images").and_then(|v| v.as_str()) == Some("u8");
    let interval = super::predict::model_interval(&m, path, exp)?;
    let model = model_of(&m);
    let tables = model.tables(exp.method).ok_or_else(|| {
        anyhow!(
            "--model {}: structure.method = \"{}\" needs learned inverses, which the model lacks",
            path.display(),
            exp.method.name()
        )
    })?;
    let structure = dds::structure::detect(&tables, exp.contrast);
    let inverses = match &m.inverses {
        Some((i, _)) => i.clone(),
        None => m.maps.iter().map(Diffeo::inverse).collect(),
    };
    let learned = Learned {
        encoding,
        tau: model.tau(),
        maps: m.maps,
        inverses,
        tables,
        structure,
    };
    Ok((learned, interval, u8_model))
}

/// plan.json, plan.md and the plots into `dir`.
fn write(dir: &Path, exp: &Single, b: &Benchmark) -> Result<()> {
    let labels: Vec<String> = exp.alphabet.iter().map(label).collect();
    let put = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| p.display().to_string())
    };
    put("plan.json", b.file.to_json())?;
    put("plan.md", report::markdown(b, &labels))?;
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).with_context(|| plots.display().to_string())?;
    super::plan_plots::write(&plots, exp, b)?;
    Ok(())
}

/// The benchmark of a real-log experiment (plans between held-out scans,
/// graded by the log's odometry) into `outdir`.
fn real_benchmark(
    a: &PlanArgs,
    exp: &Single,
    learned: &Learned,
    outdir: OutDir,
    model: &str,
    dir: &Path,
) -> Result<bool> {
    use diffeolab::experiment::plan::real_bench;
    let s = super::plan_goal::settings(&a.goal, exp)?;
    let total = (real_bench::APART.len() * exp.planning.cases) as u64;
    let pb = cases_bar(total, a.quiet);
    let f =
        real_bench::benchmark(exp, learned, s, |k| pb.set_position(k)).map_err(|e| anyhow!(e))?;
    pb.finish_and_clear();
    let tmp = outdir.path();
    let put = |name: &str, text: String| {
        let p = tmp.join(name);
        std::fs::write(&p, text).with_context(|| p.display().to_string())
    };
    let json = serde_json::json!({ "model": model, "real_log": f });
    put(
        "plan.json",
        serde_json::to_string_pretty(&json).expect("plain data") + "\n",
    )?;
    put("plan.md", real_bench::markdown(&f, model))?;
    outdir.commit()?;
    eprintln!(
        "{}: plans between held-out scans: {:.1} % agree with the odometry, random plans {:.1} %; acceptance {} ({})",
        exp.name,
        100.0 * f.agreement,
        100.0 * f.random_agreement,
        if f.passes { "passes" } else { "FAILS" },
        dir.join("plan.md").display()
    );
    Ok(!a.check || f.passes)
}
