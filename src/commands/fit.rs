//! `fit --frames FRAMES.npy --commands COMMANDS.csv`: learn from any data,
//! with no simulator and no experiment file.

use super::analyse::write_analysis;
use super::args::FitArgs;
use anyhow::{Result, bail};
use dds::learn::LearnerParams;
use diffeolab::experiment::fit::{self, Frames};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::model_file::ModelFile;
use diffeolab::structure::Method;
use serde_json::json;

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
        None => [
            if d.rows.len > 1 {
                7.min((d.rows.len - 1) / 2)
            } else {
                0
            },
            7.min((d.cols.len.max(1) - 1) / 2),
        ],
    };
    Ok(r)
}

/// `diffeolab fit`.
pub fn fit(a: FitArgs) -> Result<bool> {
    let dir = a.out.clone().unwrap_or_else(|| "results/fit".into());
    let outdir = OutDir::prepare(&dir, Kind::Fit)?;
    let frames = fit::read_frames(&a.frames, a.wrap)?;
    let commands = fit::read_commands(&a.commands)?;
    let params = LearnerParams {
        search_radius: radius(&a, &frames)?,
        // uint8 frames get the exact 8-bit learner in `fit::fit`
        ..LearnerParams::default()
    };
    let fitted = fit::fit(&frames, &commands, a.interval, params.clone(), a.min_tuples)?;
    let d = frames.domain;
    let meta = json!({
        "format": "diffeolab-model",
        "source": {"frames": a.frames.display().to_string(), "commands": a.commands.display().to_string()},
        "encoding": {"kind": "raw", "domain": d},
        "learner": {
            "search_radius_cells": params.search_radius,
            "tuple_interval_frames": a.interval,
            "images": if frames.u8 { "u8" } else { "f32" },
        },
        "structure": {"method": a.method, "contrast": a.contrast},
        "tau": fitted.model.tau(),
        "layout": diffeolab::model_file::LAYOUT,
    });
    let (inv, inv_c) = (
        fitted.model.inverses.clone(),
        fitted.model.inverse_certainty.clone(),
    );
    let m = ModelFile {
        commands: fitted.alphabet.clone(),
        maps: fitted.model.maps.clone(),
        certainty: fitted.model.certainty.clone(),
        inverses: inv.zip(inv_c),
        flows: fitted.model.flows.clone(),
        counts: fitted.model.counts.clone(),
        meta,
    };
    m.write(&outdir.path().join("model.npz"))?;
    let Some(method) = Method::from_name(&a.method) else {
        bail!(
            "--method {}: must be paper, learned-inverse, weighted or weighted-learned-inverse",
            a.method
        );
    };
    if !(a.contrast.is_finite() && a.contrast > 1.0 && a.contrast <= 1e6) {
        bail!("--contrast {}: must be a number in (1, 1e6]", a.contrast);
    }
    let source = format!(
        "frames `{}`, commands `{}`",
        a.frames.display(),
        a.commands.display()
    );
    let s = &fitted.stats;
    let extra = json!({
        "frames": frames.len(),
        "domain": {"rows": d.rows.len, "cols": d.cols.len, "rows_wrap": d.rows.wraps, "cols_wrap": d.cols.wraps},
        "tuple_interval_frames": a.interval,
        "tuples": s.tuples,
        "dropped_command_change": s.dropped_command_change,
    });
    write_analysis(outdir.path(), &m, method, a.contrast, &source, extra)?;
    outdir.commit()?;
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
