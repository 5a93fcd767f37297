//! `diffeolab learn`: learn from a log written by `simulate`.

use super::args::LearnArgs;
use super::{bar, finish_single, load, single, write_state};
use anyhow::{Context, Result, bail};
use diffeolab::config::Shard;
use diffeolab::experiment::check::Single;
use diffeolab::experiment::continuous;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::WorldView;
use diffeolab::experiment::pipeline;
use diffeolab::experiment::shards;
use diffeolab::experiment::stages::{self, Stage};
use diffeolab::logfile::{Header, LogReader};
use std::path::{Path, PathBuf};

/// Learn the log `--log` with the settings of the experiment file, into
/// `--out` [default: results/<experiment name>/] (and the state into
/// `--state`); false when `--check` and the structure found is not the
/// expected one.
pub fn learn(a: LearnArgs) -> Result<bool> {
    let (experiment, set, log) = (&a.experiment, &a.overrides.set, &a.log);
    let (out, quiet, check) = (a.results.out, a.results.quiet, a.results.check);
    refuse_real_log_experiment(experiment)?;
    refuse_scenario_overrides(set, log)?;
    let start = stages::snapshot();
    let reader = stages::time(Stage::Log, || LogReader::open(log))?;
    let h = reader.header().clone();
    let mut exp = single(load(experiment, None, set)?, experiment)?;
    check_log_matches(log, &h, &exp, experiment)?;
    if h.alphabet != exp.alphabet {
        bail!(
            "{}: the log's command alphabet {:?} differs from the experiment's {:?}",
            log.display(),
            h.alphabet,
            exp.alphabet
        );
    }
    if h.readings != exp.scenario.sensor.readings() {
        bail!(
            "{}: the log has {} readings per frame; the experiment's sensor has {}",
            log.display(),
            h.readings,
            exp.scenario.sensor.readings()
        );
    }
    let period = 1.0 / exp.scenario.rate_hz;
    if (h.frame_period_s - period).abs() > 1e-9 {
        bail!(
            "{}: the log's frame period is {} s; the experiment expects {} s",
            log.display(),
            h.frame_period_s,
            period
        );
    }
    exp.seed = h.seed;
    if let Some([index, count]) = h.shard {
        exp = exp.shard_part(Shard { index, count });
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&exp.name));
    let inputs = [
        ("the experiment file", experiment.as_path()),
        ("--log", log.as_path()),
    ];
    let (outdir, state) = OutDir::prepare_with_state(&dir, Kind::Run, a.state.as_deref(), &inputs)?;
    let tmp = outdir.path().to_path_buf();
    let pb = bar(pipeline::total_frames(&exp), quiet, "learning");
    let calibrated = pipeline::shard_encoding(&exp)?;
    if exp.continuous.is_some() {
        let frames = stages::timed(Stage::Log, reader.into_iter());
        let holdout = h.holdout_from.unwrap_or(u64::MAX);
        let source = format!("log `{}`", log.display());
        let o = learn_continuous(&exp, frames, holdout, calibrated, state.as_ref(), &pb);
        pb.finish_and_clear();
        let Some(o) = o? else { return Ok(true) };
        continuous::output::write_all(&exp, &o, &source, &tmp, &start)?;
        outdir.commit()?;
        eprintln!("results in {}", dir.display());
        return Ok(o.matches_expected || !check);
    }
    let keep = state.is_some();
    let frames = stages::timed(Stage::Log, reader.into_iter());
    let kept = pipeline::learn_keeping(&exp, frames, h.holdout_from, calibrated, keep, |k| {
        pb.set_position(k)
    })?;
    pb.finish_and_clear();
    if let (Some(f), Some(part)) = (&state, kept.part) {
        write_state(f, &shards::part_file(&exp, part)?)?;
    }
    let o = match kept.outcome {
        Ok(o) => o,
        Err(e @ pipeline::RunError::NoTuples { .. }) if state.is_some() => {
            eprintln!(
                "note: {}: {e}; no model of this log alone (nothing written to {}); merge its state with the others",
                log.display(),
                dir.display()
            );
            return Ok(true);
        }
        Err(e) => return Err(e.into()),
    };
    exp.frames = o.tuple_stats.frames;
    let view = WorldView {
        arena: h.arena,
        obstacles: &h.obstacles,
    };
    let sum = finish_single(
        &exp,
        &o,
        Some(&view),
        &format!("log `{}`", log.display()),
        &tmp,
        &start,
    )?;
    outdir.commit()?;
    eprintln!("results in {}", dir.display());
    Ok(sum.matches_expected || !check)
}

/// Learn a continuous experiment's log, its state saved into `state`;
/// `None` when a shard's log alone learns no model (its state is written).
fn learn_continuous<I, E>(
    exp: &Single,
    frames: I,
    holdout: u64,
    calibrated: Option<diffeolab::encoding::Encoding>,
    state: Option<&diffeolab::experiment::outdir::OutFile>,
    pb: &indicatif::ProgressBar,
) -> Result<Option<continuous::ContinuousOutcome>>
where
    I: IntoIterator<Item = Result<diffeolab::sim::Frame, E>>,
    E: std::fmt::Display,
{
    let keep = |part: &continuous::ContinuousPart| {
        let Some(f) = state else { return Ok(()) };
        let io = |e: anyhow::Error| pipeline::RunError::Source(format!("{e:#}"));
        let (file, extra) = continuous::state::part_file(exp, part).map_err(io)?;
        f.write_with(|tmp| file.write_with(tmp, &extra))
            .map_err(|e| io(e.into()))?;
        eprintln!("learner state in {}", f.path().display());
        Ok(())
    };
    match continuous::learn_keeping(
        exp,
        frames,
        holdout,
        calibrated,
        |k| pb.set_position(k),
        keep,
    ) {
        Ok(o) => Ok(Some(o)),
        Err(e) if state.is_some() => {
            eprintln!("note: {e}; no model of this log alone; merge its state with the others");
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}

/// `learn` takes logs written by `simulate`; a real-log experiment is run
/// with `run` (checked before its log is read).
fn refuse_real_log_experiment(path: &Path) -> Result<()> {
    let text = diffeolab::bounded::read_text(path, diffeolab::bounded::MAX_CONFIG_BYTES)
        .with_context(|| path.display().to_string())?;
    if text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("log"))
    {
        bail!(
            "{}: a real-log experiment (it has a [log] section); `learn` takes logs written by `diffeolab simulate` — run it with `diffeolab run {} [--log FILE]`",
            path.display(),
            path.display()
        );
    }
    Ok(())
}
/// A log's data were simulated with the scenario `simulate` was given: a
/// `--set scenario.…` would describe other data than the log holds (the
/// report would state a noise or a speed the data do not have).
fn refuse_scenario_overrides(set: &[String], log: &Path) -> Result<()> {
    use diffeolab::config::overrides::{Override, Target};
    let overrides = Override::parse_all(set)?;
    if let Some(o) = overrides.iter().find(|o| o.target == Target::Scenario) {
        bail!(
            "--set {}: {} was simulated with the scenario it records; a scenario override would describe other data than the log holds — simulate again with `--set {}` and learn that log",
            o.flag,
            log.display(),
            o.flag
        );
    }
    Ok(())
}

/// The log must come from this experiment: name, robot, sensor, rate,
/// alphabet and (at the log's seed) world.
fn check_log_matches(log: &Path, h: &Header, exp: &Single, experiment: &Path) -> Result<()> {
    let fail = |what: &str, in_log: String, in_exp: String| {
        anyhow::anyhow!(
            "{}: the log was simulated with {what} {in_log}, but {} has {in_exp}; learn it with the experiment that wrote it",
            log.display(),
            experiment.display()
        )
    };
    if h.experiment != exp.name {
        return Err(fail(
            "experiment",
            format!("\"{}\"", h.experiment),
            format!("\"{}\"", exp.name),
        ));
    }
    let robot = exp.scenario.robot.dynamics().name();
    if h.robot != robot {
        return Err(fail("robot", h.robot.clone(), robot.to_string()));
    }
    if h.alphabet != exp.alphabet {
        return Err(fail(
            "command alphabet",
            format!("{:?}", h.alphabet),
            format!("{:?}", exp.alphabet),
        ));
    }
    if h.readings != exp.scenario.sensor.readings() {
        return Err(fail(
            "readings per frame",
            h.readings.to_string(),
            exp.scenario.sensor.readings().to_string(),
        ));
    }
    if h.range != exp.scenario.sensor.range() {
        return Err(fail(
            "sensor range",
            format!("{:?}", h.range),
            format!("{:?}", exp.scenario.sensor.range()),
        ));
    }
    let period = 1.0 / exp.scenario.rate_hz;
    if (h.frame_period_s - period).abs() > 1e-9 {
        return Err(fail(
            "frame period",
            format!("{} s", h.frame_period_s),
            format!("{period} s"),
        ));
    }
    let mut at_seed = exp.clone();
    at_seed.seed = h.seed;
    let world = pipeline::world_of(&at_seed);
    let obstacles: Vec<_> = world.obstacles().iter().map(|o| o.parts.clone()).collect();
    if h.arena != world.params().arena || h.obstacles != obstacles {
        return Err(fail(
            "a world",
            format!("(seed {})", h.seed),
            "another world at that seed".into(),
        ));
    }
    Ok(())
}
