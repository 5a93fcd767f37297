//! `diffeolab predict`: learn, then predict ahead from a held-out frame
//! under a command sequence, with uncertainty (Fig. 3).

use super::{bar, load, single};
use anyhow::{Context, Result, anyhow, bail};
use diffeolab::command::Command;
use diffeolab::config::Single;
use diffeolab::encoding::Encoding;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::pipeline;
use diffeolab::experiment::summary::{PredictionFile, PredictionStep};
use diffeolab::model_file::ModelFile;
use diffeolab::popcode::PopCode;
use diffeolab::{diffeo::Diffeo, flow::Flow, plot, predict};
use std::path::{Path, PathBuf};

/// Predict from held-out frame `frame` of the experiment file `experiment`
/// under `commands` ("a,b a,b …"), into `out` [default:
/// results/<experiment name>/predict/]: prediction.json and prediction.png.
#[allow(clippy::too_many_arguments)]
pub fn predict(
    experiment: &Path,
    set: &[String],
    model: Option<&Path>,
    commands: &str,
    frame: u64,
    seed: Option<u64>,
    out: Option<PathBuf>,
    quiet: bool,
) -> Result<bool> {
    let exp = single(load(experiment, seed, set)?, experiment)?;
    let seq = parse_sequence(commands, &exp.alphabet)?;
    let Some(pcfg) = exp.prediction.clone() else {
        bail!(
            "{}: prediction is disabled ([prediction] enabled = false); predict needs held-out data",
            experiment.display()
        );
    };
    if frame >= pcfg.holdout_frames {
        bail!(
            "--frame {frame}: the experiment has {} held-out frames",
            pcfg.holdout_frames
        );
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&exp.name).join("predict"));
    let outdir = OutDir::prepare(&dir, Kind::Predict)?;
    let learned = match model {
        Some(m) => from_model(m, &exp)?,
        None => {
            let pb = bar(pipeline::total_frames(&exp), quiet, "learning");
            let o = pipeline::run(&exp, |k| pb.set_position(k))?;
            pb.finish_and_clear();
            Learned {
                encoding: o.encoding,
                maps: o.maps,
                flows: o.flows,
            }
        }
    };
    let start = pipeline::simulated_frames(&exp)?
        .nth((exp.frames + frame) as usize)
        .expect("frame checked against the held-out length");
    let mut y0 = Vec::new();
    learned.encoding.encode(&start.readings, &mut y0);
    let maps: Vec<&Diffeo> = seq.iter().map(|&j| &learned.maps[j]).collect();
    let steps = if learned.flows.is_empty() {
        predict::predict(&y0, &maps)
    } else {
        let flows: Vec<&Flow> = seq.iter().map(|&j| &learned.flows[j]).collect();
        predict::predict_with_flows(&y0, &maps, &flows)
    };
    let tmp = outdir.path();
    let command = |j: usize| Command(exp.alphabet[j]);
    let file = PredictionFile {
        experiment: exp.name.clone(),
        seed: exp.seed,
        start_frame: exp.frames + frame,
        commands: seq.iter().map(|&j| command(j)).collect(),
        known_per_step: pcfg.known_per_step,
        subcell: pcfg.subcell,
        steps: steps
            .iter()
            .enumerate()
            .map(|(h, (_, g))| PredictionStep {
                step: h + 1,
                command: command(seq[h]),
                certain_fraction: predict::certain_fraction(g, h + 1, pcfg.known_per_step),
                mean_gamma: g.iter().map(|&x| x.min(1e6) as f64).sum::<f64>() / g.len() as f64,
            })
            .collect(),
        start: y0.clone(),
        predicted: steps.iter().map(|(y, _)| y.clone()).collect(),
        gamma: steps.iter().map(|(_, g)| g.clone()).collect(),
    };
    let jp = tmp.join("prediction.json");
    std::fs::write(&jp, file.to_json()).with_context(|| jp.display().to_string())?;
    let row = plot::PredictionRow {
        label: seq
            .iter()
            .map(|&j| command(j).to_string())
            .collect::<Vec<_>>()
            .join(" "),
        start: y0,
        steps: shown_steps(steps.len())
            .into_iter()
            .map(|h| (h, steps[h - 1].0.clone(), steps[h - 1].1.clone()))
            .collect(),
    };
    plot::prediction_grid(
        &tmp.join("prediction.png"),
        &format!("{}: prediction from held-out frame {frame}", exp.name),
        std::slice::from_ref(&row),
        exp.encoding.domain(),
        pcfg.known_per_step,
    )?;
    outdir.commit()?;
    eprintln!("prediction of {} steps in {}", seq.len(), dir.display());
    Ok(true)
}

/// What prediction needs of a learned model.
struct Learned {
    encoding: Encoding,
    maps: Vec<Diffeo>,
    flows: Vec<Flow>,
}

/// The maps, flows and encoding of a model file, checked against the
/// experiment: same experiment name, alphabet and domain.
fn from_model(path: &Path, exp: &Single) -> Result<Learned> {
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
    let subcell = exp.prediction.as_ref().is_some_and(|p| p.subcell);
    let flows = if subcell {
        m.flows.unwrap_or_default()
    } else {
        Vec::new()
    };
    Ok(Learned {
        encoding,
        maps: m.maps,
        flows,
    })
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
