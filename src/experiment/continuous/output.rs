//! The outputs of a continuous run: `summary.json` (the contract fields
//! `commands_kind`, `pairs_used_fraction`, `null_directions`,
//! `reversible_directions`, `prediction_by_speed`, `prediction_moving`,
//! `discrete_comparison`, `matches_expected`), `report.md`, `model.npz`
//! (the kept bins as a model of their mean commands, readable by every
//! command that reads a model) and `fields.npz` (the generator fields).

use super::{ContinuousOutcome, Scored};
use crate::config::Single;
use crate::encoding::Encoding;
use crate::experiment::stages;
use crate::model_file::ModelFile;
use dds::continuous::evaluate::{Summary, TupleScore};
use serde::Serialize;
use serde_json::json;
use std::path::Path;

/// One quartile of forward speed.
#[derive(Serialize, Clone, Debug)]
pub struct SpeedQuartile {
    /// 1 (slowest) to 4 (fastest), of |forward speed|.
    pub quartile: u8,
    /// Tuple intervals ahead.
    pub horizon: u32,
    /// The |forward speed| range of the quartile.
    pub speed_range: [f64; 2],
    /// Held-out tuples.
    pub samples: u64,
    /// Mean |prediction − truth| per scored cell.
    pub error: f64,
    /// "Nothing changes" on the same cells.
    pub baseline_error: f64,
    /// The geometric reference on the same cells (real logs).
    pub reference_error: Option<f64>,
}

/// Moving held-out tuples one step ahead.
#[derive(Serialize, Clone, Debug)]
pub struct Moving {
    /// Tuple intervals ahead (1).
    pub horizon: u32,
    /// Held-out tuples.
    pub samples: u64,
    /// The continuous model.
    pub error: f64,
    /// "Nothing changes".
    pub baseline_error: f64,
    /// The geometric reference (real logs).
    pub reference_error: Option<f64>,
    /// `1 − error / baseline_error`.
    pub gain: f64,
    /// The reference's gain (real logs).
    pub reference_gain: Option<f64>,
}

/// The continuous model against the discrete sign model on the same tuples.
#[derive(Serialize, Clone, Debug)]
pub struct DiscreteComparison {
    /// Tuple intervals ahead (1).
    pub horizon: u32,
    /// Held-out tuples both predict.
    pub samples: u64,
    /// The continuous model.
    pub error: f64,
    /// The sign model (3 × 3 sign bins, one map each).
    pub discrete_error: f64,
    /// `error / discrete_error`.
    pub ratio: f64,
    /// The sign deadband per axis.
    pub deadband: [f64; 2],
}

fn moving(scores: &[&Scored]) -> Moving {
    let s = Summary::of(scores.iter().map(|s| &s.vs_reference));
    Moving {
        horizon: 1,
        samples: s.samples,
        error: s.error,
        baseline_error: s.baseline_error,
        reference_error: s.other_error,
        gain: s.gain(),
        reference_gain: s.other_error.map(|o| 1.0 - o / s.baseline_error),
    }
}

/// Quartiles of |forward speed| over the held-out tuples.
fn by_speed(scored: &[Scored]) -> Vec<SpeedQuartile> {
    let mut sorted: Vec<&Scored> = scored.iter().collect();
    sorted.sort_by(|a, b| a.speed.abs().total_cmp(&b.speed.abs()));
    let n = sorted.len();
    let mut q: [Vec<&Scored>; 4] = Default::default();
    for (k, s) in sorted.into_iter().enumerate() {
        q[(k * 4 / n.max(1)).min(3)].push(s);
    }
    q.iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(k, v)| {
            let s = Summary::of(v.iter().map(|s| &s.vs_reference));
            SpeedQuartile {
                quartile: k as u8 + 1,
                horizon: 1,
                speed_range: [v[0].speed.abs(), v[v.len() - 1].speed.abs()],
                samples: s.samples,
                error: s.error,
                baseline_error: s.baseline_error,
                reference_error: s.other_error,
            }
        })
        .collect()
}

fn comparison(o: &ContinuousOutcome) -> DiscreteComparison {
    let both: Vec<&TupleScore> = o
        .held_out
        .scored
        .iter()
        .filter_map(|s| s.vs_discrete.as_ref())
        .collect();
    let s = Summary::of(both);
    DiscreteComparison {
        horizon: 1,
        samples: s.samples,
        error: s.error,
        discrete_error: s.other_error.unwrap_or(f64::NAN),
        ratio: s.error / s.other_error.unwrap_or(f64::NAN),
        deadband: o.deadband,
    }
}

/// The fraction of the log's scan pairs (a simulation's frame pairs one
/// interval apart) that became a tuple, learned or scored.
fn pairs_used(exp: &Single, o: &ContinuousOutcome) -> f64 {
    let tuples = o.training.tuples + o.held_out.tuples.tuples;
    let pairs = match &exp.real {
        Some(r) => r.stats.scans.saturating_sub(1),
        None => (o.training.frames + o.held_out.tuples.frames)
            .saturating_sub(exp.interval_frames as u64),
    };
    tuples as f64 / pairs.max(1) as f64
}

/// `summary.json`.
pub fn summary(exp: &Single, o: &ContinuousOutcome, source: &str) -> serde_json::Value {
    let st = o.structure.as_ref();
    let c = exp.continuous.as_ref().expect("a continuous run");
    let moving_scores: Vec<&Scored> = o.held_out.scored.iter().filter(|s| s.moving).collect();
    let space = o.model.space();
    json!({
        "experiment": exp.name,
        "description": exp.description,
        "source": source,
        "seed": exp.seed,
        "commands_kind": "continuous",
        "matches_expected": o.matches_expected,
        "expected": {"null": c.null, "reversible": c.reversible},
        "null_directions": st.map(|s| s.null_directions()).unwrap_or_default(),
        "reversible_directions": st.map(|s| s.reversible_directions()).unwrap_or_default(),
        "redundant_directions": st.map(|s| s.redundant_directions()).unwrap_or_default(),
        "probes": st.map(|s| json!({
            "directions": s.directions,
            "commands": s.commands,
            "skipped": s.skipped.iter().map(|(d, why)| json!({"direction": d, "why": why})).collect::<Vec<_>>(),
            "detection": crate::structure::explain(&s.tables, exp.contrast),
        })),
        "pairs_used_fraction": pairs_used(exp, o),
        "prediction_moving": moving(&moving_scores),
        "prediction_by_speed": by_speed(&o.held_out.scored),
        "discrete_comparison": comparison(o),
        "reference": match &o.held_out.reference { Ok(()) => json!("geometric: the previous scan's returns moved by the log's odometry, re-projected into the beams"), Err(why) => json!(format!("none: {why}")) },
        "tuples": {
            "interval_frames": exp.interval_frames,
            "training": o.training,
            "training_outside_space": o.outside_space,
            "held_out": o.held_out.tuples,
            "held_out_scored": o.held_out.scored.len(),
            "held_out_outside_range": o.held_out.outside_range,
        },
        "command_space": {
            "edges": space.axes().iter().map(|a| a.edges().to_vec()).collect::<Vec<_>>(),
            "bins": space.len(),
            "kept_bins": o.model.bins().len(),
            "sign_bins_kept": o.signs.bins().len(),
        },
        "log": exp.real.as_ref().map(|r| &r.stats),
        "learner_bytes": o.learner_bytes,
    })
}

/// Write every output of a continuous run `o` into `dir`: summary.json
/// (with the wall times since `start`), report.md, model.npz, fields.npz.
pub fn write_all(
    exp: &Single,
    o: &ContinuousOutcome,
    source: &str,
    dir: &Path,
    start: &stages::Snapshot,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let sum = summary(exp, o, source);
    let sp = dir.join("summary.json");
    let text = summary_text(&sum, &stages::since(start), o.learn_seconds);
    std::fs::write(&sp, text).with_context(|| sp.display().to_string())?;
    crate::experiment::output::write_text(&dir.join("report.md"), &report(exp, o, &sum))?;
    model_file(exp, o).write(&dir.join("model.npz"))?;
    let fp = dir.join("fields.npz");
    write_fields(&fp, o).with_context(|| fp.display().to_string())?;
    Ok(())
}

/// The text of `summary.json`: `sum` pretty-printed with the wall times
/// `t` (and `learn_s`, the seconds learning) as its first key on one line,
/// like a discrete run's ([`stages::Timings::insert_into`]), so that
/// [`stages::without_timings`] leaves the reproducible rest.
pub fn summary_text(sum: &serde_json::Value, t: &stages::Timings, learn_s: f64) -> String {
    let mut line = serde_json::to_value(t).expect("timings serialise");
    line["learn_s"] = json!(learn_s);
    let pretty = serde_json::to_string_pretty(sum).expect("a summary serialises") + "\n";
    match pretty.strip_prefix("{\n") {
        Some(rest) => format!("{{\n  \"timings\": {line},\n{rest}"),
        None => pretty,
    }
}

/// `model.npz`: the kept bins as a model of their mean commands.
pub fn model_file(exp: &Single, o: &ContinuousOutcome) -> ModelFile {
    let m = &o.model;
    let bm = m.bin_model();
    let encoding = match &o.encoding {
        Encoding::PopCode(p) => json!({"kind": "popcode", "popcode": p}),
        Encoding::Raw(d) => json!({"kind": "raw", "domain": d}),
    };
    let meta = json!({
        "format": "diffeolab-model",
        "commands_kind": "continuous",
        "experiment": exp.name,
        "seed": exp.seed,
        "robot": exp.scenario.robot.dynamics().name(),
        "encoding": encoding,
        "continuous": {
            "edges": m.space().axes().iter().map(|a| a.edges().to_vec()).collect::<Vec<_>>(),
            "bins": m.bins(),
            "bandwidths": m.bandwidths(),
        },
        "learner": {
            "search_radius_cells": [exp.window.rows, exp.window.cols],
            "tuple_interval_frames": exp.interval_frames,
            "images": if exp.images_u8 { "u8" } else { "f32" },
            "aggregation": exp.aggregation.name(),
        },
        "structure": {"method": "weighted", "contrast": exp.contrast},
        "tau": bm.tau(),
        "layout": crate::model_file::LAYOUT,
    });
    ModelFile {
        commands: m.bin_commands().to_vec(),
        maps: bm.maps.clone(),
        certainty: bm.certainty.clone(),
        inverses: None,
        flows: Some(m.bin_flows().to_vec()),
        counts: bm.counts.clone(),
        meta,
        geometry: crate::experiment::output::geometry::geometry(&exp.scenario.sensor, &o.encoding),
    }
}

/// `fields.npz`: the generator fields at the zero command, `generators`
/// (d, H, W, 2) float32 (pull-back displacement per unit of each axis),
/// and the bin edges `edges_<axis>` float64.
pub fn write_fields(path: &Path, o: &ContinuousOutcome) -> std::io::Result<()> {
    let m = &o.model;
    let d = m.domain();
    let zero = vec![0.0; m.space().dim()];
    let f = std::fs::File::create(path)?;
    let mut zip = zip::ZipWriter::new(std::io::BufWriter::new(f));
    if let Ok(g) = m.generators(&zero) {
        let (h, w) = (d.rows.len as u64, d.cols.len as u64);
        // g[cell][axis] → (axis, H, W, 2)
        let dim = m.space().dim();
        let data = (0..dim).flat_map(|a| g.iter().flat_map(move |cell| cell[a]));
        crate::npz::put(&mut zip, "generators", &[dim as u64, h, w, 2], data)?;
    }
    for (a, ax) in m.space().axes().iter().enumerate() {
        let e = ax.edges();
        crate::npz::put(
            &mut zip,
            &format!("edges_{a}"),
            &[e.len() as u64],
            e.iter().copied(),
        )?;
    }
    zip.finish().map_err(std::io::Error::other)?;
    Ok(())
}

/// `report.md`.
pub fn report(exp: &Single, o: &ContinuousOutcome, sum: &serde_json::Value) -> String {
    let f = |v: &serde_json::Value| v.as_f64().map_or("–".to_string(), |x| format!("{x:.4}"));
    let pm = &sum["prediction_moving"];
    let dc = &sum["discrete_comparison"];
    let mut md = format!(
        "# {} (continuous commands)\n\n{}\n\nSource: {}. Seed {}.\n\n",
        exp.name,
        exp.description,
        sum["source"].as_str().unwrap_or(""),
        exp.seed
    );
    md += &format!(
        "## Structure\n\nMatches expected: **{}**.\n\n- null directions: {} (expected {})\n- reversible directions: {} (expected {})\n- redundant directions: {}\n\n",
        if o.matches_expected { "yes" } else { "no" },
        sum["null_directions"],
        sum["expected"]["null"],
        sum["reversible_directions"],
        sum["expected"]["reversible"],
        sum["redundant_directions"],
    );
    if let Some(st) = &o.structure {
        md += &format!(
            "Decided by the discrete rules (contrast {}) on the model evaluated at the probe commands {} (directions {:?}); skipped: {:?}. `summary.json` → `probes.detection` has every comparison.\n\n",
            exp.contrast,
            st.commands
                .iter()
                .map(|u| rounded(u))
                .collect::<Vec<_>>()
                .join(", "),
            st.directions,
            st.skipped
        );
    } else {
        md += "Fewer than two probe commands are covered by the data: no structure.\n\n";
    }
    md += &format!(
        "## Prediction, one step ahead on held-out data\n\nMoving tuples ({} samples): error {}, nothing changes {}, reference {} (gain {}, reference gain {}).\n\nAgainst the discrete 3 × 3 sign model learned from the same tuples ({} samples): continuous {}, discrete {}, ratio {}.\n\n| quartile of forward speed (absolute) | speeds | samples | error | nothing changes | reference |\n|---:|---|---:|---:|---:|---:|\n",
        pm["samples"],
        f(&pm["error"]),
        f(&pm["baseline_error"]),
        f(&pm["reference_error"]),
        f(&pm["gain"]),
        f(&pm["reference_gain"]),
        dc["samples"],
        f(&dc["error"]),
        f(&dc["discrete_error"]),
        f(&dc["ratio"]),
    );
    for q in sum["prediction_by_speed"].as_array().into_iter().flatten() {
        md += &format!(
            "| {} | {:.3}–{:.3} | {} | {} | {} | {} |\n",
            q["quartile"],
            q["speed_range"][0].as_f64().unwrap_or(0.0),
            q["speed_range"][1].as_f64().unwrap_or(0.0),
            q["samples"],
            f(&q["error"]),
            f(&q["baseline_error"]),
            f(&q["reference_error"])
        );
    }
    md += &format!(
        "\nReference: {}.\n\n## Data\n\nPairs used: {:.1} %. Training tuples {}, held-out tuples {} ({} scored). Command space: {} bins ({} kept), edges per axis {}; sign deadband {}.\n",
        sum["reference"].as_str().unwrap_or(""),
        100.0 * sum["pairs_used_fraction"].as_f64().unwrap_or(0.0),
        o.training.tuples,
        o.held_out.tuples.tuples,
        o.held_out.scored.len(),
        sum["command_space"]["bins"],
        sum["command_space"]["kept_bins"],
        o.model
            .space()
            .axes()
            .iter()
            .map(|a| rounded(a.edges()))
            .collect::<Vec<_>>()
            .join(" and "),
        rounded(&o.deadband),
    );
    md
}

/// Values to 3 decimals, as `[a, b, …]`.
fn rounded(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.3}")).collect();
    format!("[{}]", parts.join(", "))
}
