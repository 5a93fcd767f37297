//! `fit --frames FRAMES.npy --commands COMMANDS.csv`: learn from any data,
//! with no simulator and no experiment file.

use super::analyse::write_analysis;
use super::args::FitArgs;
use super::write_state;
use anyhow::{Context, Result, anyhow, bail};
use dds::learn::LearnerParams;
use diffeolab::experiment::fit::{self, Frames};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::state_file::StateFile;
use diffeolab::structure::Method;
use serde_json::Value;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The search radius: the flag, else 7 cells on each axis longer than 1.
fn radius(a: &FitArgs, frames: &Frames) -> Result<[usize; 2]> {
    let d = frames.domain;
    let r = match &a.search_radius {
        Some(s) => {
            let v: Vec<usize> = s
                .split(',')
                .map(|x| x.trim().parse::<usize>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    anyhow::anyhow!("--search-radius {s}: give R,C, two whole numbers of cells")
                })?;
            if v.len() != 2 {
                bail!("--search-radius {s}: give R,C, two whole numbers of cells");
            }
            [v[0], v[1]]
        }
        None => dds::fit::default_radius(d),
    };
    Ok(r)
}

/// What must agree between fit states to merge them, and what writes the
/// outputs: the settings of one `fit`.
fn settings(a: &FitArgs, radius: [usize; 2], u8: bool) -> Value {
    dds_io::fit_file::FitSettings {
        search_radius: radius,
        interval: a.interval,
        u8,
        wrap: a.wrap,
        min_tuples: a.min_tuples,
        method: a.method.clone(),
        contrast: a.contrast,
        aggregation: dds::learn::Aggregation::None,
    }
    .json()
}

/// The method and contrast of `settings`, checked.
fn method_of(settings: &Value) -> Result<(Method, f64)> {
    let name = settings["method"].as_str().unwrap_or_default();
    let Some(method) = Method::from_name(name) else {
        bail!(
            "--method {name}: must be paper, learned-inverse, weighted or weighted-learned-inverse"
        );
    };
    // a non-finite value is JSON null: `fit` checks the flag itself first
    let contrast = settings["contrast"].as_f64().unwrap_or(f64::NAN);
    Ok((method, checked_contrast(contrast)?))
}

/// `--contrast`, in (1, 1e6].
fn checked_contrast(contrast: f64) -> Result<f64> {
    if !(contrast.is_finite() && contrast > 1.0 && contrast <= 1e6) {
        bail!("--contrast {contrast}: must be a finite number in (1, 1e6]");
    }
    Ok(contrast)
}

/// `diffeolab fit`.
pub fn fit(a: FitArgs) -> Result<bool> {
    let dir = a.out.clone().unwrap_or_else(|| "results/fit".into());
    let inputs = [
        ("--frames", a.frames.as_path()),
        ("--commands", a.commands.as_path()),
    ];
    checked_contrast(a.contrast)?;
    let (outdir, state_out) =
        OutDir::prepare_with_state(&dir, Kind::Fit, a.state.as_deref(), &inputs)?;
    let frames = fit::read_frames(&a.frames, a.wrap)?;
    let (commands, header) = fit::read_commands_with_header(&a.commands)?;
    if let Some(h) = &header {
        eprintln!(
            "note: {}: line 1 (\"{h}\") is not numbers: read as a header, not as frame 0's command",
            a.commands.display()
        );
    }
    let params = LearnerParams {
        search_radius: radius(&a, &frames)?,
        // uint8 frames get the exact 8-bit learner in `fit::fit`
        ..LearnerParams::default()
    };
    let settings = settings(&a, params.search_radius, frames.u8);
    method_of(&settings)?;
    let keep = state_out.is_some();
    let fitted = fit::fit(&frames, &commands, a.interval, params, a.min_tuples, keep)?;
    let recorded = diffeolab::experiment::shards::recorded_path;
    let source = json!({"frames": recorded(&a.frames), "commands": recorded(&a.commands)});
    let stats = Stats {
        frames: frames.len() as u64,
        tuples: fitted.stats.tuples,
        dropped_command_change: fitted.stats.dropped_command_change,
    };
    if let (Some(f), Some(state)) = (&state_out, fitted.state) {
        let meta = json!({"source": {"kind": "fit", "fit": source, "settings": settings}, "tuples": stats.json()});
        let file = StateFile {
            state,
            commands: fitted.alphabet.clone(),
            trajectory: Vec::new(),
            sample_readings: Vec::new(),
            meta,
        };
        write_state(f, &file)?;
    }
    let mut described = format!(
        "frames `{}`, commands `{}`",
        a.frames.display(),
        a.commands.display()
    );
    if let Some(h) = &header {
        described += &format!(" (its line 1, `{h}`, read as a header)");
    }
    write_fit(
        outdir.path(),
        &fitted.alphabet,
        &fitted.model,
        &settings,
        (source, &described),
        &stats,
    )?;
    outdir.commit()?;
    let d = frames.domain;
    eprintln!(
        "fit {} commands on {} frames ({}×{}); model and tables in {}",
        fitted.alphabet.len(),
        frames.len(),
        d.rows.len,
        d.cols.len,
        dir.display()
    );
    Ok(true)
}

/// The frame bookkeeping of a fit, added over merged fits.
struct Stats {
    frames: u64,
    tuples: u64,
    dropped_command_change: u64,
}

impl Stats {
    fn json(&self) -> Value {
        json!({"frames": self.frames, "tuples": self.tuples, "dropped_command_change": self.dropped_command_change})
    }
    fn of(meta: &Value, file: &Path) -> Result<Stats> {
        let c = |k: &str| {
            meta["tuples"][k]
                .as_u64()
                .ok_or_else(|| anyhow!("{}: meta.tuples.{k}: missing", file.display()))
        };
        Ok(Stats {
            frames: c("frames")?,
            tuples: c("tuples")?,
            dropped_command_change: c("dropped_command_change")?,
        })
    }
}

/// model.npz and the analysis of a fitted (or merged) model.
fn write_fit(
    dir: &Path,
    alphabet: &[Vec<f64>],
    model: &dds::learn::Model,
    settings: &Value,
    (source, described): (Value, &str),
    stats: &Stats,
) -> Result<()> {
    let d = model.domain;
    let m = dds_io::fit_file::fit_model_file(alphabet, model, settings, source);
    m.write(&dir.join("model.npz"))?;
    let (method, contrast) = method_of(settings)?;
    let extra = json!({
        "frames": stats.frames,
        "domain": {"rows": d.rows.len, "cols": d.cols.len, "rows_wrap": d.rows.wraps, "cols_wrap": d.cols.wraps},
        "tuple_interval_frames": settings["tuple_interval_frames"],
        "tuples": stats.tuples,
        "dropped_command_change": stats.dropped_command_change,
    });
    write_analysis(dir, &m, method, contrast, described, extra)?;
    Ok(())
}

/// `merge` of fit states (in their merge order): same settings and
/// alphabet, statistics added.
pub fn merge_fits(files: &[(PathBuf, Value)], dir: &Path) -> Result<bool> {
    let (first, m0) = &files[0];
    let mut acc: Option<StateFile> = None;
    let mut stats = Stats {
        frames: 0,
        tuples: 0,
        dropped_command_change: 0,
    };
    let mut sources = Vec::new();
    let mut seen = diffeolab::experiment::shards::Seen::default();
    for (p, m) in files {
        if m["source"]["kind"] != "fit" {
            bail!(
                "{}: not a `fit` state (source kind {}); merge states of one kind",
                p.display(),
                m["source"]["kind"]
            );
        }
        if m["source"]["settings"] != m0["source"]["settings"] {
            bail!(
                "{} and {}: fitted with other settings ({} vs {}); merge fits of the same flags",
                first.display(),
                p.display(),
                m0["source"]["settings"],
                m["source"]["settings"]
            );
        }
        let f = StateFile::read(p)?;
        seen.once(&f, p)?;
        let s = Stats::of(&f.meta, p)?;
        stats.frames += s.frames;
        stats.tuples += s.tuples;
        stats.dropped_command_change += s.dropped_command_change;
        sources.push(f.meta["source"]["fit"].clone());
        match &mut acc {
            None => acc = Some(f),
            Some(a) => {
                if a.commands != f.commands {
                    bail!(
                        "{} and {}: other command alphabets ({:?} vs {:?}); merge fits of the same commands",
                        first.display(),
                        p.display(),
                        a.commands,
                        f.commands
                    );
                }
                a.state
                    .add(&f.state)
                    .with_context(|| format!("{} and {}", first.display(), p.display()))?;
            }
        }
    }
    let mut merged = acc.expect("at least one state");
    let settings = m0["source"]["settings"].clone();
    merged.meta = json!({"source": {"kind": "fit", "fit": sources, "settings": settings}, "tuples": stats.json()});
    merged.write(&dir.join("state.npz"))?;
    let model = merged
        .state
        .learner()
        .finish()
        .map_err(|e| anyhow!("{e}"))?;
    let described = format!("{} fit states, merged", files.len());
    let source = merged.meta["source"]["fit"].clone();
    write_fit(
        dir,
        &merged.commands,
        &model,
        &settings,
        (source, &described),
        &stats,
    )?;
    Ok(true)
}
