//! Experiment checks: a combined experiment's parts, and a single
//! experiment step by step (run length, policy, encoding, learner,
//! structure, prediction, size, expected structure).

use super::checked::*;
use super::defaults as default;
use super::error::{ConfigError, invalid, num};
use super::file::*;
use super::held_out::{RunLength, prediction};
use super::learner::*;
use super::overrides::{self, Override, Target};
use super::read::{parse_toml, parse_toml_with, read_config_text};
use super::rules::*;
use crate::encoding::Encoding;
use crate::structure::{Method, Structure};
use std::path::{Path, PathBuf};

/// What loading carries to every file it reads.
pub(crate) struct Ctx<'a> {
    /// `--log`: the log of a `[log]` experiment.
    pub log: Option<&'a Path>,
    /// `--set` overrides.
    pub overrides: &'a [Override],
    /// The canonical paths of the combined experiments being loaded
    /// around this one, so a file that includes itself (directly or
    /// through others) is an error, not an endless recursion.
    pub chain: Vec<PathBuf>,
}

/// Load an experiment file: its overrides apply to a single experiment,
/// not to a combined one (they apply to each of its parts).
pub(crate) fn load_in(path: &Path, ctx: &mut Ctx) -> Result<Loaded, ConfigError> {
    let text = read_config_text(path)?;
    check_text(path, &text, ctx)
}

/// Check an experiment given as text (`path` names it).
pub(crate) fn check_text(path: &Path, text: &str, ctx: &mut Ctx) -> Result<Loaded, ConfigError> {
    let own = overrides::of(ctx.overrides, Target::Experiment);
    let own = if own.is_empty() || is_combined(path, text)? {
        Vec::new()
    } else {
        own
    };
    let f: ExperimentFile = parse_toml_with(path, text, &own)?;
    check_experiment(path, f, ctx)
}

/// Whether the file lists `runs`.
fn is_combined(path: &Path, text: &str) -> Result<bool, ConfigError> {
    let t: toml::Table = parse_toml(path, text)?;
    Ok(t.contains_key("runs"))
}

fn check_experiment(path: &Path, f: ExperimentFile, ctx: &mut Ctx) -> Result<Loaded, ConfigError> {
    check_name(path, &f.name)?;
    if let Some(runs) = &f.runs {
        return combined(path, &f, runs, ctx);
    }
    let run = single_run(path, &f, ctx)?;
    Ok(Loaded {
        name: f.name.clone(),
        description: f.description.clone().unwrap_or_default(),
        combined: false,
        runs: vec![run],
    })
}

/// A combined experiment: name, description and its parts.
fn combined(
    path: &Path,
    f: &ExperimentFile,
    runs: &[String],
    ctx: &mut Ctx,
) -> Result<Loaded, ConfigError> {
    let extra = [
        ("scenario", f.scenario.is_some()),
        ("seed", f.seed.is_some()),
        ("duration_s", f.duration_s.is_some()),
        ("policy", f.policy.is_some()),
        ("popcode", f.popcode.is_some()),
        ("learner", f.learner.is_some()),
        ("structure", f.structure.is_some()),
        ("expected", f.expected.is_some()),
        ("paper", f.paper.is_some()),
    ];
    if let Some((k, _)) = extra.iter().find(|(_, g)| *g) {
        return Err(invalid(
            path,
            k,
            "(given)",
            "a combined experiment (with `runs`) takes only name, description and runs",
        ));
    }
    if runs.is_empty() {
        return Err(invalid(
            path,
            "runs",
            "[]",
            "list at least one experiment file",
        ));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    ctx.chain.push(canonical(path));
    let mut parts = Vec::new();
    let mut names: Vec<(String, &String)> = Vec::new();
    for r in runs {
        let run = dir.join(r);
        let c = canonical(&run);
        if let Some(k) = ctx.chain.iter().position(|q| *q == c) {
            let names: Vec<String> = ctx.chain[k..]
                .iter()
                .chain(std::iter::once(&c))
                .map(|q| q.display().to_string())
                .collect();
            return Err(invalid(
                path,
                "runs",
                format!("\"{r}\""),
                format!(
                    "includes itself: {}; a combined experiment lists single experiments",
                    names.join(" → ")
                ),
            ));
        }
        let mut inner = Ctx {
            log: None,
            overrides: ctx.overrides,
            chain: std::mem::take(&mut ctx.chain),
        };
        let part = load_in(&run, &mut inner);
        ctx.chain = inner.chain;
        let mut part = part?;
        if part.combined {
            return Err(invalid(
                path,
                "runs",
                format!("\"{r}\""),
                "a combined experiment cannot include another",
            ));
        }
        // Each run is written to its own directory, named after it.
        if let Some((_, first)) = names.iter().find(|(n, _)| *n == part.name) {
            return Err(invalid(
                path,
                "runs",
                format!("\"{r}\""),
                format!(
                    "names its experiment `{}`, as \"{first}\" does; each run is written to a directory of its name, so give the runs different names",
                    part.name
                ),
            ));
        }
        names.push((part.name.clone(), r));
        parts.push(part.runs.pop().expect("one run"));
    }
    ctx.chain.pop();
    Ok(Loaded {
        name: f.name.clone(),
        description: f.description.clone().unwrap_or_default(),
        combined: true,
        runs: parts,
    })
}

/// A single experiment: simulated (its scenario loaded, everything
/// checked) or on a real log (its log checked, not read).
fn single_run(path: &Path, f: &ExperimentFile, ctx: &Ctx) -> Result<Run, ConfigError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let own = overrides::of(ctx.overrides, Target::Experiment);
    let for_scenario = overrides::of(ctx.overrides, Target::Scenario);
    if f.log.is_some() {
        if f.scenario.is_some() {
            return Err(invalid(
                path,
                "scenario",
                "(given)",
                "an experiment has either a scenario or a [log], not both",
            ));
        }
        if let Some(o) = for_scenario.first() {
            return Err(ConfigError::Flag {
                flag: o.flag.clone(),
                message: format!(
                    "{} learns from a [log]; it has no scenario file to override",
                    path.display()
                ),
            });
        }
        let spec = super::log::check_log(path, f, ctx.log)
            .map_err(|e| overrides::attribute(e, path, &own))?;
        return Ok(Run::Log(Box::new(LogRun {
            path: path.to_path_buf(),
            file: f.clone(),
            spec,
            overrides: ctx.overrides.to_vec(),
        })));
    }
    if ctx.log.is_some() {
        return Err(invalid(
            path,
            "log",
            "(missing)",
            "--log applies to experiments with a [log] section",
        ));
    }
    let scenario_rel = f.scenario.as_ref().ok_or_else(|| {
        invalid(
            path,
            "scenario",
            "(missing)",
            "give the scenario file, relative to this file",
        )
    })?;
    let scenario_path = dir.join(scenario_rel);
    let scenario = super::scenario::load_scenario_with(&scenario_path, &for_scenario)?;
    if let Some(w) = super::preset::preset_warning(&scenario_path, &for_scenario) {
        eprintln!("warning: {w}");
    }
    let mut s =
        check_single(path, f, scenario, None).map_err(|e| overrides::attribute(e, path, &own))?;
    s.overrides = overrides::flags(ctx.overrides);
    Ok(Run::Simulated(Box::new(s)))
}

/// A single simulated experiment from the texts of its experiment file
/// (named `path`) and scenario file (named `scenario_path`), with `set`
/// overrides: how a saved learner state names the experiment it came from.
pub fn single_from_texts(
    path: &Path,
    text: &str,
    scenario_path: &Path,
    scenario_text: &str,
    set: &[String],
) -> Result<Single, ConfigError> {
    let overrides = Override::parse_all(set)?;
    let own = overrides::of(&overrides, Target::Experiment);
    let for_scenario = overrides::of(&overrides, Target::Scenario);
    let f: ExperimentFile = parse_toml_with(path, text, &own)?;
    if f.runs.is_some() || f.log.is_some() {
        return Err(invalid(
            path,
            if f.runs.is_some() { "runs" } else { "log" },
            "(given)",
            "a saved state names one simulated experiment",
        ));
    }
    let scenario =
        super::scenario::check_scenario_text(scenario_text, scenario_path, &for_scenario)?;
    let mut s =
        check_single(path, &f, scenario, None).map_err(|e| overrides::attribute(e, path, &own))?;
    s.overrides = overrides::flags(&overrides);
    Ok(s)
}

/// Check a `[log]` run on its measured log.
pub fn finish_log_run(
    run: LogRun,
    scenario: Scenario,
    real: RealLog,
) -> Result<Single, ConfigError> {
    let own = overrides::of(&run.overrides, Target::Experiment);
    let mut s = check_single(&run.path, &run.file, scenario, Some(real))
        .map_err(|e| overrides::attribute(e, &run.path, &own))?;
    s.overrides = overrides::flags(&run.overrides);
    Ok(s)
}

/// Check a single experiment on its scenario (or measured log).
pub fn check_single(
    p: &Path,
    f: &ExperimentFile,
    scenario: Scenario,
    real: Option<RealLog>,
) -> Result<Single, ConfigError> {
    let simulated = real.is_none();
    keys_of_kind(p, f, simulated)?;
    let (seed, duration_s, frames) = run_length(p, f, &scenario, real.as_ref())?;
    let (min_hold, max_hold) = policy(p, f, duration_s, simulated)?;
    let to_frames = |s: f64| ((s * scenario.rate_hz).round() as usize).max(1);
    let (encoding, calibration_frames) = encoding(p, f, &scenario, simulated)?;
    let domain = encoding.domain();
    let l = f.learner.clone().unwrap_or_default();
    let given = Upto {
        duration_s,
        simulated,
    };
    let (interval_s, interval_frames) = tuple_interval(p, &l, &scenario, given)?;
    let window = window(p, &l, &domain)?;
    let alphabet = alphabet(p, &l, real.as_ref())?;
    let (contrast, method) = structure(p, f)?;
    let run = RunLength {
        duration_s,
        frames,
        interval_s,
        simulated,
    };
    let prediction = prediction(p, f, &scenario, run, &alphabet)?;
    let images_u8 = images(p, &l)?;
    if simulated {
        total_steps(p, &scenario, duration_s, frames, prediction.as_ref())?;
    }
    let learner = LearnerSize {
        window: &window,
        n_commands: alphabet.len(),
        images_u8,
        interval_frames,
        frames,
        calibration_frames: calibration_frames.unwrap_or(0),
        readings: scenario.sensor.readings(),
    };
    check_size(p, &l, &domain, &learner, prediction.as_ref())?;
    let mut expected_dropped = Vec::new();
    let expected = expected(p, f, &alphabet, simulated, &mut expected_dropped)?;
    let paper = super::paper::paper(p, f.paper.as_ref(), &alphabet)?;
    let still_preference = still_preference(p, &l)?;
    let (still_gate, aggregation) = (still_gate(p, &l)?, aggregation(p, &l)?);
    let continuous = super::continuous::continuous(p, f)?;
    let balanced_policy = policy_kind(p, f, continuous.as_ref())?;
    Ok(Single {
        continuous,
        name: f.name.clone(),
        description: {
            let d = f.description.clone().unwrap_or_default();
            real.as_ref().map_or(d.clone(), |r| fill_from_log(&d, r))
        },
        path: p.to_path_buf(),
        seed,
        duration_s,
        frames,
        hold_frames: (to_frames(min_hold), to_frames(max_hold)),
        encoding,
        calibration_frames,
        window,
        interval_frames,
        adapt_interval: l.adapt_interval.unwrap_or(default::ADAPT_INTERVAL),
        skip_contacts: l.skip_contacts.unwrap_or(default::SKIP_CONTACTS),
        still_gate,
        aggregation,
        balanced_policy,
        still_preference,
        images_u8,
        alphabet,
        contrast,
        method,
        prediction: match (prediction, &real) {
            (Some(mut pr), Some(r)) => {
                pr.holdout_frames = r.stats.scans - r.holdout_from;
                Some(pr)
            }
            (pr, _) => pr,
        },
        real,
        expected,
        expected_dropped,
        paper,
        planning: super::planning::planning(p, f.planning.as_ref())?,
        scenario,
        overrides: Vec::new(),
        shard: None,
    })
}

/// `seed`, `duration_s` and the frames they give (a real log's: its
/// training part).
fn run_length(
    p: &Path,
    f: &ExperimentFile,
    scenario: &Scenario,
    real: Option<&RealLog>,
) -> Result<(u64, f64, u64), ConfigError> {
    let seed = f.seed.unwrap_or(default::SEED);
    if seed < 0 {
        return Err(invalid(p, "seed", seed, "must be an integer ≥ 0"));
    }
    if real.is_some() && f.duration_s.is_some() {
        return Err(invalid(
            p,
            "duration_s",
            "(given)",
            "a real log's duration is the log's; hold out a part with log.holdout_fraction",
        ));
    }
    let duration_s = match real {
        Some(r) => (r.holdout_from as f64 / scenario.rate_hz).max(1.0),
        None => f.duration_s.unwrap_or(default::DURATION_S),
    };
    if !(duration_s.is_finite() && duration_s > 0.0 && duration_s <= MAX_DURATION_S) {
        return Err(invalid(
            p,
            "duration_s",
            num(duration_s),
            format!("must be a positive number of seconds, at most {MAX_DURATION_S:e}"),
        ));
    }
    let frames = match real {
        Some(r) => r.holdout_from,
        None => frames_of(p, "duration_s", duration_s, scenario.rate_hz, MAX_FRAMES)?,
    };
    if frames < 2 {
        return Err(invalid(
            p,
            "duration_s",
            duration_s,
            "gives fewer than 2 frames at the sensor rate",
        ));
    }
    Ok((seed as u64, duration_s, frames))
}

/// `policy.min_hold_s` and `policy.max_hold_s`.
fn policy(
    p: &Path,
    f: &ExperimentFile,
    duration_s: f64,
    simulated: bool,
) -> Result<(f64, f64), ConfigError> {
    let policy = f.policy.clone().unwrap_or_default();
    let upto = Upto {
        duration_s,
        simulated,
    };
    let (hold_max, hold_unit) = upto.bound(policy.min_hold_s.is_some());
    let min_hold = pos_max(
        p,
        "policy.min_hold_s",
        policy.min_hold_s.unwrap_or(default::MIN_HOLD_S),
        hold_max,
        hold_unit,
    )?;
    let (hold_max, hold_unit) = upto.bound(policy.max_hold_s.is_some());
    let max_hold = pos_max(
        p,
        "policy.max_hold_s",
        policy.max_hold_s.unwrap_or(default::MAX_HOLD_S),
        hold_max,
        hold_unit,
    )?;
    if max_hold < min_hold {
        return Err(invalid(
            p,
            "policy.max_hold_s",
            max_hold,
            format!("must be ≥ policy.min_hold_s ({min_hold})"),
        ));
    }
    Ok((min_hold, max_hold))
}

/// `policy.kind`: whether the policy is balanced.
fn policy_kind(
    p: &Path,
    f: &ExperimentFile,
    continuous: Option<&super::continuous::Continuous>,
) -> Result<bool, ConfigError> {
    let kind = f.policy.as_ref().and_then(|x| x.kind.clone());
    match kind.as_deref().unwrap_or(default::POLICY_KIND) {
        "balanced" => Ok(true),
        "random" => Ok(false),
        "continuous" if continuous.is_some() => Ok(false),
        other => Err(invalid(
            p,
            "policy.kind",
            format!("\"{other}\""),
            "must be \"random\" (each command uniformly), \"balanced\" (the command held least so far) or, with learner.commands = \"continuous\", \"continuous\" (values over the robot's limits)",
        )),
    }
}

/// `structure.contrast` and `structure.method`.
fn structure(p: &Path, f: &ExperimentFile) -> Result<(f64, Method), ConfigError> {
    let contrast = f
        .structure
        .as_ref()
        .and_then(|s| s.contrast)
        .unwrap_or(default::CONTRAST);
    if !(contrast.is_finite() && contrast > 1.0 && contrast <= 1e6) {
        return Err(invalid(
            p,
            "structure.contrast",
            num(contrast),
            "must be a number > 1, at most 1e6",
        ));
    }
    let method = match f.structure.as_ref().and_then(|s| s.method.as_deref()) {
        None => Method::Paper,
        Some(m) => Method::from_name(m).ok_or_else(|| {
            let names: Vec<_> = Method::ALL
                .iter()
                .map(|m| format!("\"{}\"", m.name()))
                .collect();
            invalid(
                p,
                "structure.method",
                format!("\"{m}\""),
                format!("valid methods are {}", names.join(", ")),
            )
        })?,
    };
    Ok((contrast, method))
}

/// Refuse a key that has no effect for this kind of experiment (given in
/// the file or by `--set`): it would be listed as applied yet change
/// nothing.
fn keys_of_kind(p: &Path, f: &ExperimentFile, simulated: bool) -> Result<(), ConfigError> {
    let pc = f.popcode.as_ref();
    let pr = f.prediction.as_ref();
    let no_effect: &[(&str, Option<String>, &str)] = if simulated {
        &[
            (
                "popcode.max_range",
                pc.and_then(|x| x.max_range).map(num),
                "has no effect on a simulated experiment: its code spans the range-finder's sensor.min_range to sensor.max_range (set scenario.sensor.max_range); popcode.max_range applies to real logs",
            ),
            (
                "odometry",
                f.odometry.as_ref().map(|_| "(given)".to_string()),
                "has no effect on a simulated experiment: its commands are the alphabet's (learner.commands); [odometry] applies to real logs",
            ),
        ]
    } else {
        &[
            (
                "prediction.holdout_s",
                pr.and_then(|x| x.holdout_s).map(num),
                "has no effect on a real log: its held-out part is log.holdout_fraction of the log",
            ),
            (
                "learner.skip_contacts",
                f.learner
                    .as_ref()
                    .and_then(|l| l.skip_contacts)
                    .map(|b| b.to_string()),
                "has no effect on a real log: it records no contacts (a gap in the log already drops its tuples)",
            ),
            (
                "policy",
                f.policy.as_ref().map(|_| "(given)".to_string()),
                "has no effect on a real log: its commands are what the robot did (from [odometry]); [policy] applies to simulated experiments",
            ),
        ]
    };
    match no_effect.iter().find(|(_, v, _)| v.is_some()) {
        Some((key, Some(value), why)) => Err(invalid(p, key, value, *why)),
        _ => Ok(()),
    }
}

/// A simulation's integration steps, training and held-out, at most
/// [`MAX_STEPS`].
fn total_steps(
    p: &Path,
    scenario: &Scenario,
    duration_s: f64,
    frames: u64,
    prediction: Option<&Prediction>,
) -> Result<(), ConfigError> {
    let total = frames + prediction.map_or(0, |p| p.holdout_frames);
    let steps = total as f64 * scenario.steps_per_frame as f64;
    if steps > MAX_STEPS {
        return Err(invalid(
            p,
            "duration_s",
            duration_s,
            format!(
                "{total} frames of {} integration steps each (robot.dt = {} s in {}) make {steps:e} steps; at most {MAX_STEPS:e}",
                scenario.steps_per_frame,
                scenario.dt,
                scenario.path.display()
            ),
        ));
    }
    Ok(())
}

/// `[expected]` as indices into the alphabet. On a real log, an expected
/// command that was not seen often enough drops out of the grading (the
/// report lists the commands learned).
fn expected(
    p: &Path,
    f: &ExperimentFile,
    alphabet: &[[f64; 2]],
    simulated: bool,
    dropped: &mut Vec<[f64; 2]>,
) -> Result<Structure, ConfigError> {
    let mut e = f.expected.clone().unwrap_or_default();
    if !simulated {
        let seen = |u: &[f64; 2]| alphabet.contains(u);
        dropped.extend(expected_commands(&e).into_iter().filter(|u| !seen(u)));
        e.null_commands.retain(seen);
        e.redundant_groups.iter_mut().for_each(|g| g.retain(seen));
        e.redundant_groups.retain(|g| g.len() >= 2);
        e.reversible_pairs.retain(|[a, b]| seen(a) && seen(b));
    }
    structure_of(p, "expected", &e, alphabet)
}

/// Every command `e` names, once each, in the order first named.
fn expected_commands(e: &ExpectedSection) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let all = e
        .null_commands
        .iter()
        .chain(e.redundant_groups.iter().flatten())
        .chain(e.reversible_pairs.iter().flatten());
    for u in all {
        if !out.contains(u) {
            out.push(*u);
        }
    }
    out
}

/// A real log's description with `{log_file}`, `{beams}` and `{fov_deg}`
/// filled in from the log itself (a generic template's title and
/// description then say which log ran).
pub fn fill_from_log(text: &str, real: &RealLog) -> String {
    let file = real
        .path
        .file_name()
        .map_or(real.path.display().to_string(), |n| {
            n.to_string_lossy().to_string()
        });
    text.replace("{log_file}", &file)
        .replace("{beams}", &real.stats.beams.to_string())
        .replace(
            "{fov_deg}",
            &format!("{}", (real.fov_deg * 100.0).round() / 100.0),
        )
}

/// The structure `e` (commands by value) as indices into `alphabet`, each
/// command checked to be in it (`section`: the key prefix for errors).
pub(super) fn structure_of(
    p: &Path,
    section: &str,
    e: &ExpectedSection,
    alphabet: &[[f64; 2]],
) -> Result<Structure, ConfigError> {
    let index = |key: String, u: &[f64; 2]| {
        alphabet
            .iter()
            .position(|a| a == u)
            .ok_or_else(|| invalid(p, &key, fmt_cmd(u), "is not in the command alphabet"))
    };
    let mut expected = Structure::default();
    for (k, u) in e.null_commands.iter().enumerate() {
        expected
            .null_commands
            .push(index(format!("{section}.null_commands[{k}]"), u)?);
    }
    for (k, g) in e.redundant_groups.iter().enumerate() {
        let mut v = Vec::new();
        for (m, u) in g.iter().enumerate() {
            v.push(index(format!("{section}.redundant_groups[{k}][{m}]"), u)?);
        }
        if v.len() < 2 {
            return Err(invalid(
                p,
                &format!("{section}.redundant_groups[{k}]"),
                v.len(),
                "a group has at least 2 commands",
            ));
        }
        expected.redundant_groups.push(v);
    }
    for (k, [a, b]) in e.reversible_pairs.iter().enumerate() {
        let x = index(format!("{section}.reversible_pairs[{k}][0]"), a)?;
        let y = index(format!("{section}.reversible_pairs[{k}][1]"), b)?;
        expected.reversible_pairs.push((x, y));
    }
    Ok(expected.canonical())
}

/// A range-finder experiment's `[popcode]`, or the readings themselves.
fn encoding(
    p: &Path,
    f: &ExperimentFile,
    scenario: &Scenario,
    simulated: bool,
) -> Result<(Encoding, Option<u64>), ConfigError> {
    match scenario.sensor.range_finder() {
        Some(rf) => {
            let pc = f.popcode.clone().unwrap_or_default();
            popcode(p, &pc, rf, scenario.rate_hz, simulated)
        }
        None => {
            if f.popcode.is_some() {
                return Err(invalid(
                    p,
                    "popcode",
                    "(given)",
                    "the population code applies to range-finders only; a camera or field sampler is learned on its own readings",
                ));
            }
            Ok((Encoding::Raw(scenario.sensor.domain()), None))
        }
    }
}
