//! `diffeolab predict`: learn, then predict ahead from a held-out frame
//! under a command sequence, with uncertainty (Fig. 3).

use super::args::PredictArgs;
use super::{bar, load_with, single};
use anyhow::{Context, Result, anyhow, bail};
use diffeolab::command::Command;
use diffeolab::config::{Prediction, Single};
use diffeolab::encoding::Encoding;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output::{decode_known, row_angles, sig};
use diffeolab::experiment::summary::{
    DomainSummary, PredictionFile, PredictionStep, Ranges, Shapes, r6,
};
use diffeolab::experiment::{pipeline, real};
use diffeolab::model_file::ModelFile;
use diffeolab::popcode::PopCode;
use diffeolab::sim::Frame;
use diffeolab::{diffeo::Diffeo, flow::Flow, plot, predict};
use std::path::{Path, PathBuf};

/// Predict from held-out frame `--frame` of the experiment under
/// `--commands` ("a,b a,b …"), into `--out` [default: results/<experiment
/// name>/predict/]: prediction.json (with the true held-out observations
/// beside the predictions) and prediction.png.
pub fn predict(a: &PredictArgs) -> Result<bool> {
    let mut exp = single(
        load_with(&a.experiment, a.seed, a.log.as_deref(), &a.overrides.set)?,
        &a.experiment,
    )?;
    let seq = parse_sequence(&a.commands, &exp.alphabet)?;
    let Some(pcfg) = exp.prediction.clone() else {
        bail!(
            "{}: prediction is disabled ([prediction] enabled = false); predict needs held-out data",
            a.experiment.display()
        );
    };
    let frame = a.frame;
    if frame >= pcfg.holdout_frames {
        bail!(
            "--frame {frame}: the experiment has {} held-out frames",
            pcfg.holdout_frames
        );
    }
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&exp.name).join("predict"));
    let mut inputs = vec![("the experiment file", a.experiment.as_path())];
    inputs.extend(exp.real.as_ref().map(|r| ("the log", r.path.as_path())));
    inputs.extend(a.log.as_deref().map(|l| ("--log", l)));
    inputs.extend(a.model.as_deref().map(|m| ("--model", m)));
    let outdir = OutDir::prepare_apart(&dir, Kind::Predict, &inputs)?;
    let learned = match &a.model {
        Some(m) => {
            let (learned, interval) = from_model(m, &exp)?;
            exp.interval_frames = interval;
            learned
        }
        None => learn(&exp, a.quiet)?,
    };
    let span = seq.len() * exp.interval_frames + 1;
    let window = held_out(&exp, exp.frames + frame, span)?;
    let file = prediction_file(&exp, &pcfg, &learned, &seq, (exp.frames + frame, &window));
    if let Some(w) = sequence_warning(&file) {
        eprintln!("warning: {w}");
    }
    let tmp = outdir.path();
    let jp = tmp.join("prediction.json");
    std::fs::write(&jp, file.to_json()).with_context(|| jp.display().to_string())?;
    plot_file(&tmp.join("prediction.png"), &exp, &file, frame)?;
    outdir.commit()?;
    eprintln!("prediction of {} steps in {}", seq.len(), dir.display());
    Ok(true)
}

/// A warning when the held-out data did not hold the sequence: from that
/// step on `truth` is what the data did instead, and the errors do not
/// measure the sequence's prediction (`truth_follows_sequence` false).
fn sequence_warning(f: &PredictionFile) -> Option<String> {
    let s = f
        .steps
        .iter()
        .find(|s| s.truth_frame.is_some() && !s.truth_follows_sequence)?;
    Some(format!(
        "from step {} on, the held-out data did not hold the commands of the sequence (`truth_follows_sequence` is false in prediction.json): the truth and the errors there show what the data did instead, not where the sequence leads; choose a --frame where the data holds them (see `prediction.json` → `steps`)",
        s.step
    ))
}

/// Learn the experiment: simulate it, or read its real log.
fn learn(exp: &Single, quiet: bool) -> Result<Learned> {
    let pb = bar(pipeline::total_frames(exp), quiet, "learning");
    let o = match &exp.real {
        Some(real) => pipeline::learn(exp, real::frames(real)?, Some(real.holdout_from), |k| {
            pb.set_position(k)
        })?,
        None => pipeline::run(exp, |k| pb.set_position(k))?,
    };
    pb.finish_and_clear();
    // as the held-out evaluation predicts (`prediction.null_identity`)
    let maps = pipeline::prediction_maps(exp, &o.maps, &o.structure.null_commands);
    Ok(Learned {
        encoding: o.encoding,
        maps,
        flows: o.flows,
    })
}

/// Up to `n` frames from frame `start` on (simulated again, or read again
/// from the real log).
fn held_out(exp: &Single, start: u64, n: usize) -> Result<Vec<Frame>> {
    Ok(match &exp.real {
        Some(real) => real::frames(real)?
            .skip(start as usize)
            .take(n)
            .collect::<Result<_, _>>()?,
        None => pipeline::simulated_frames(exp)?
            .skip(start as usize)
            .take(n)
            .collect(),
    })
}

/// The prediction of `seq` from `window[0]`, with the truth of `window`.
fn prediction_file(
    exp: &Single,
    pcfg: &Prediction,
    learned: &Learned,
    seq: &[usize],
    (start_frame, window): (u64, &[Frame]),
) -> PredictionFile {
    let enc = |f: &Frame| {
        let mut y = Vec::new();
        learned.encoding.encode(&f.readings, &mut y);
        y
    };
    let y0 = enc(&window[0]);
    let maps: Vec<&Diffeo> = seq.iter().map(|&j| &learned.maps[j]).collect();
    let steps = if learned.flows.is_empty() {
        predict::predict(&y0, &maps)
    } else {
        let flows: Vec<&Flow> = seq.iter().map(|&j| &learned.flows[j]).collect();
        predict::predict_with_flows(&y0, &maps, &flows)
    };
    let k = exp.interval_frames;
    let truth: Vec<Vec<f32>> = (1..=seq.len())
        .map_while(|h| window.get(h * k).map(enc))
        .collect();
    let follows = |h: usize| {
        (0..h * k).all(|f| window.get(f).is_some_and(|w| w.command == seq[f / k]))
            && (1..=h * k).all(|f| window.get(f).is_some_and(|w| !w.contact))
    };
    let command = |j: usize| Command(exp.alphabet[j]);
    let d = learned.encoding.domain();
    let (hh, ww) = (d.rows.len, d.cols.len);
    PredictionFile {
        experiment: exp.name.clone(),
        seed: exp.seed,
        start_frame,
        commands: seq.iter().map(|&j| command(j)).collect(),
        known_per_step: pcfg.known_per_step,
        subcell: pcfg.subcell,
        steps: steps
            .iter()
            .enumerate()
            .map(|(i, (y, g))| {
                let h = i + 1;
                let t = truth.get(i);
                let (err, base) = t.map_or((None, None), |t| {
                    errors(&y0, y, g, t, h, pcfg.known_per_step)
                });
                PredictionStep {
                    step: h,
                    command: command(seq[i]),
                    certain_fraction: predict::certain_fraction(g, h, pcfg.known_per_step),
                    mean_gamma: g.iter().map(|&x| x.min(1e6) as f64).sum::<f64>() / g.len() as f64,
                    truth_frame: t.map(|_| start_frame + (h * k) as u64),
                    truth_follows_sequence: t.is_some() && follows(h),
                    error: err,
                    baseline_error: base,
                }
            })
            .collect(),
        start: y0.clone(),
        predicted: steps.iter().map(|(y, _)| y.clone()).collect(),
        gamma: steps.iter().map(|(_, g)| g.clone()).collect(),
        domain: Some(DomainSummary::new(d)),
        shapes: Shapes {
            start: vec![hh, ww],
            predicted: vec![steps.len(), hh, ww],
            gamma: vec![steps.len(), hh, ww],
            truth: vec![truth.len(), hh, ww],
        },
        step_frames: k,
        step_s: r6(k as f64 / exp.scenario.rate_hz),
        ranges: ranges(exp, learned, &y0, &steps, &truth, pcfg.known_per_step),
        truth,
    }
}

/// Mean |prediction − truth| and |start − truth| on the cells known after
/// `h` steps (`None` when none is).
fn errors(
    y0: &[f32],
    y: &[f32],
    g: &[f32],
    t: &[f32],
    h: usize,
    kps: f32,
) -> (Option<f64>, Option<f64>) {
    let known: Vec<usize> = (0..y.len())
        .filter(|&i| predict::is_known(g[i], h, kps))
        .collect();
    if known.is_empty() {
        return (None, None);
    }
    let mean = |a: &[f32]| {
        r6(known
            .iter()
            .map(|&i| (a[i] - t[i]).abs() as f64)
            .sum::<f64>()
            / known.len() as f64)
    };
    (Some(mean(y)), Some(mean(y0)))
}

/// For a range-finder in a population code, the scans in metres.
fn ranges(
    exp: &Single,
    learned: &Learned,
    y0: &[f32],
    steps: &[(Vec<f32>, Vec<f32>)],
    truth: &[Vec<f32>],
    kps: f32,
) -> Option<Ranges> {
    let (Encoding::PopCode(pc), Some(rf)) = (&learned.encoding, exp.scenario.sensor.range_finder())
    else {
        return None;
    };
    let metres = |v: Vec<Option<f32>>| -> Vec<Option<f64>> {
        v.into_iter().map(|r| r.map(|r| r6(r as f64))).collect()
    };
    Some(Ranges {
        angles_rad: row_angles(pc, rf).iter().map(|&a| r6(a as f64)).collect(),
        start_m: metres(pc.decode(y0)),
        predicted_m: steps
            .iter()
            .enumerate()
            .map(|(i, (y, g))| metres(decode_known(pc, y, g, i + 1, kps)))
            .collect(),
        truth_m: truth.iter().map(|t| metres(pc.decode(t))).collect(),
    })
}

/// prediction.png: the start, the predicted steps and the truth under them.
fn plot_file(path: &Path, exp: &Single, f: &PredictionFile, frame: u64) -> Result<()> {
    let shown = shown_steps(f.steps.len());
    let row = plot::PredictionRow {
        label: sequence_label(&f.commands),
        start: f.start.clone(),
        steps: shown
            .iter()
            .map(|&h| (h, f.predicted[h - 1].clone(), f.gamma[h - 1].clone()))
            .collect(),
        truth: shown.iter().map(|&h| f.truth.get(h - 1).cloned()).collect(),
    };
    let mut notes = vec![format!(
        "one step = one tuple interval = {} frames = {} s; the truth is the held-out data {} steps on",
        f.step_frames,
        sig(f.step_s, 4),
        "h"
    )];
    if let Some(s) = f.steps.iter().find(|s| !s.truth_follows_sequence) {
        notes.push(format!(
            "from step {} on the held-out data did not hold this sequence: its truth shows what it did instead",
            s.step
        ));
    }
    let domain = f
        .domain
        .as_ref()
        .map_or(exp.encoding.domain(), DomainSummary::domain);
    plot::prediction_grid(
        path,
        &format!("{}: prediction from held-out frame {frame}", exp.name),
        std::slice::from_ref(&row),
        domain,
        f.known_per_step,
        &notes,
    )?;
    Ok(())
}

/// A command sequence, runs collapsed ("(0, 1) ×3, (1, 0)"), at most 6
/// runs shown.
fn sequence_label(commands: &[Command]) -> String {
    let mut runs: Vec<(Command, usize)> = Vec::new();
    for &c in commands {
        match runs.last_mut() {
            Some((last, n)) if *last == c => *n += 1,
            _ => runs.push((c, 1)),
        }
    }
    let mut parts: Vec<String> = runs
        .iter()
        .take(6)
        .map(|(c, n)| {
            if *n == 1 {
                c.to_string()
            } else {
                format!("{c} ×{n}")
            }
        })
        .collect();
    if runs.len() > 6 {
        parts.push("…".into());
    }
    parts.join(", ")
}

/// What prediction needs of a learned model.
struct Learned {
    encoding: Encoding,
    maps: Vec<Diffeo>,
    flows: Vec<Flow>,
}

/// A model file and the experiment's encoding, checked against the
/// experiment: same experiment name, alphabet and domain (`plan` uses it
/// too).
pub(super) fn checked_model(path: &Path, exp: &Single) -> Result<(ModelFile, Encoding)> {
    let m = ModelFile::read(path)?;
    let name = m.meta.get("experiment").and_then(|v| v.as_str());
    if name != Some(exp.name.as_str()) {
        bail!(
            "--model {}: learned by experiment {:?}, not \"{}\"; give that experiment's model",
            path.display(),
            name.unwrap_or("(none: a fit model)"),
            exp.name
        );
    }
    let alphabet: Vec<Vec<f64>> = exp.alphabet.iter().map(|u| u.to_vec()).collect();
    if m.commands != alphabet {
        bail!(
            "--model {}: its commands {:?} are not the experiment's {:?}",
            path.display(),
            m.commands,
            exp.alphabet
        );
    }
    let encoding = match (&exp.encoding, m.meta.pointer("/encoding/popcode")) {
        (Encoding::PopCode(_), Some(p)) => Encoding::PopCode(
            serde_json::from_value::<PopCode>(p.clone())
                .with_context(|| format!("--model {}: meta.encoding.popcode", path.display()))?,
        ),
        (e, _) => e.clone(),
    };
    if let (Encoding::PopCode(own), Encoding::PopCode(exp_pc)) = (&encoding, &exp.encoding)
        && let Some(d) = popcode_difference(own, exp_pc)
    {
        bail!(
            "--model {}: it was learned with a population code of {d}; predict with the settings it was learned with (drop the --set that changes [popcode])",
            path.display()
        );
    }
    if encoding.domain() != m.domain() {
        bail!(
            "--model {}: its domain is {}×{}, the experiment's {}×{}",
            path.display(),
            m.domain().rows.len,
            m.domain().cols.len,
            encoding.domain().rows.len,
            encoding.domain().cols.len
        );
    }
    Ok((m, encoding))
}

/// The tuple interval a model was learned at (`meta.learner.
/// tuple_interval_frames`, which an adapted interval changed), else the
/// experiment's: one prediction step is one such interval. Said on
/// stderr when it is not the experiment file's.
pub(super) fn model_interval(m: &ModelFile, path: &Path, exp: &Single) -> Result<usize> {
    let key = m.meta.pointer("/learner/tuple_interval_frames");
    let Some(v) = key else {
        return Ok(exp.interval_frames);
    };
    let most = exp.frames.max(1);
    let k = v
        .as_u64()
        .filter(|k| (1..=most).contains(k))
        .ok_or_else(|| {
            anyhow!(
                "--model {}: meta.learner.tuple_interval_frames is {v}; must be a whole number of frames in [1, {most}] (the experiment's training frames)",
                path.display()
            )
        })? as usize;
    if k != exp.interval_frames {
        eprintln!(
            "note: --model {} was learned at a tuple interval of {k} frames (the experiment file says {}): one step is {k} frames",
            path.display(),
            exp.interval_frames
        );
    }
    Ok(k)
}

/// How the population code a model was learned with differs from the
/// experiment's ("48 cells where the experiment has 32"), if it does. The
/// centres' knots are the model's own (calibrated on its data): only
/// their kind must agree.
fn popcode_difference(model: &PopCode, exp: &PopCode) -> Option<String> {
    let near = |a: f32, b: f32| (a - b).abs() <= 1e-6 * a.abs().max(b.abs());
    let kind = |c: &diffeolab::popcode::Centres| match c {
        diffeolab::popcode::Centres::Uniform => "uniform",
        diffeolab::popcode::Centres::Quantiles(_) => "quantiles",
    };
    let what = [
        (
            "readings",
            model.readings.to_string(),
            exp.readings.to_string(),
        ),
        ("rows", model.rows.to_string(), exp.rows.to_string()),
        ("cells", model.cells.to_string(), exp.cells.to_string()),
        (
            "centres",
            kind(&model.centres).into(),
            kind(&exp.centres).into(),
        ),
    ];
    if let Some((name, m, e)) = what.iter().find(|(_, m, e)| m != e) {
        return Some(format!("{m} {name} where the experiment has {e}"));
    }
    let floats = [
        ("lower end (m)", model.lo, exp.lo),
        ("upper end (m)", model.hi, exp.hi),
        ("kernel σ (m)", model.sigma, exp.sigma),
    ];
    floats
        .iter()
        .find(|(_, m, e)| !near(*m, *e))
        .map(|(name, m, e)| format!("{name} {m} where the experiment has {e}"))
}

/// The maps, flows and encoding of a model file, checked against the
/// experiment: same experiment name, alphabet and domain; and the tuple
/// interval it was learned at.
fn from_model(path: &Path, exp: &Single) -> Result<(Learned, usize)> {
    let (m, encoding) = checked_model(path, exp)?;
    let interval = model_interval(&m, path, exp)?;
    let subcell = exp.prediction.as_ref().is_some_and(|p| p.subcell);
    let flows = if subcell {
        m.flows.unwrap_or_default()
    } else {
        Vec::new()
    };
    let learned = Learned {
        encoding,
        maps: m.maps,
        flows,
    };
    Ok((learned, interval))
}

/// The `--commands` sequence as indices into `alphabet`.
fn parse_sequence(commands: &str, alphabet: &[[f64; 2]]) -> Result<Vec<usize>> {
    let mut seq = Vec::new();
    for tok in commands.split_whitespace() {
        let vals: Vec<f64> = tok
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()
            .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                anyhow!(
                    "--commands: \"{tok}\" is not a command \"a,b\" of two numbers; write commands as \"a,b a,b ...\", e.g. \"0,1 -1,0\""
                )
            })?;
        let u = Command([vals[0], vals[1]]);
        let j = alphabet
            .iter()
            .position(|&a| Command(a) == u)
            .ok_or_else(|| {
                anyhow!("--commands: \"{tok}\" is not in the command alphabet {alphabet:?}")
            })?;
        seq.push(j);
    }
    if seq.is_empty() {
        bail!("--commands: give at least one command, e.g. --commands \"0,1 0,1\"");
    }
    if seq.len() > predict::MAX_PREDICT_STEPS {
        bail!(
            "--commands: {} commands; at most {} (the cost grows with the square of the length)",
            seq.len(),
            predict::MAX_PREDICT_STEPS
        );
    }
    Ok(seq)
}

/// The steps a prediction plot shows: all of up to 12, else 1, 2, 4, 8, …
/// and the last.
fn shown_steps(n: usize) -> Vec<usize> {
    if n <= 12 {
        return (1..=n).collect();
    }
    let mut v: Vec<usize> = std::iter::successors(Some(1usize), |h| Some(h * 2))
        .take_while(|&h| h < n)
        .collect();
    v.push(n);
    v
}
