//! The results of `diffeolab curve`: `curve.json` (machine-readable),
//! `curve.csv` (one row per cell), `curve.md` (for people) and `curve.png`
//! (a line plot against the axis; a heat map of the match fraction for
//! two axes). Every file is reproducible byte for byte (no timings).

use super::curve::{Axis, CellResult, Grid};
use super::output::{OutputError, io};
use crate::plot;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// `curve.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveSummary {
    /// Experiment name.
    pub experiment: String,
    /// The experiment file, as given.
    pub file: String,
    /// The `--set` overrides applied to every run (before the axes').
    pub set: Vec<String>,
    /// The axes, first outer.
    pub axes: Vec<Axis>,
    /// The seeds of every cell.
    pub seeds: Vec<u64>,
    /// What `relative_error` means.
    pub relative_error_is: String,
    /// Every cell, first axis outer.
    pub cells: Vec<CellResult>,
}

impl CurveSummary {
    /// The summary of a grid run.
    pub fn new(name: &str, file: &str, set: &[String], g: &Grid, cells: Vec<CellResult>) -> Self {
        CurveSummary {
            experiment: name.to_string(),
            file: file.to_string(),
            set: set.to_vec(),
            axes: g.axes.clone(),
            seeds: g.seeds.clone(),
            relative_error_is: "held-out one-step prediction error / error of \"nothing changes\", samples-weighted over every command at horizon 1 (1 = no better; lower is better)".into(),
            cells,
        }
    }

    /// The text of `curve.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a curve serialises") + "\n"
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.4}"))
}

fn csv_table(path: &Path, s: &CurveSummary) -> Result<(), OutputError> {
    let cerr = |e: csv::Error| OutputError::Csv {
        file: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(cerr)?;
    let mut head: Vec<String> = s.axes.iter().map(|a| a.key.clone()).collect();
    head.extend(
        [
            "seeds",
            "matched",
            "fraction",
            "relative_error_mean",
            "failed_runs",
        ]
        .map(String::from),
    );
    w.write_record(&head).map_err(cerr)?;
    for c in &s.cells {
        let mut row = c.values.clone();
        row.push(c.seeds.len().to_string());
        row.push(c.matched.to_string());
        row.push(format!("{:.4}", c.fraction));
        row.push(opt(c.relative_error_mean));
        row.push(
            c.runs
                .iter()
                .filter(|r| r.error.is_some())
                .count()
                .to_string(),
        );
        w.write_record(&row).map_err(cerr)?;
    }
    w.flush().map_err(|e| io(path)(e))?;
    Ok(())
}

/// `curve.md`.
pub fn report(s: &CurveSummary) -> String {
    let mut m = String::new();
    let keys: Vec<String> = s.axes.iter().map(|a| format!("`{}`", a.key)).collect();
    let _ = writeln!(
        m,
        "# Curve of `{}` against {}\n\nExperiment file `{}`{}; seeds {}.\n\n*matched*: seeds whose structure equals the expected one. *relative error*: {}; mean over the seeds.\n",
        s.experiment,
        keys.join(" × "),
        s.file,
        if s.set.is_empty() {
            String::new()
        } else {
            format!(" with `--set {}`", s.set.join(" --set "))
        },
        seed_list(&s.seeds),
        s.relative_error_is
    );
    let head: Vec<&str> = s.axes.iter().map(|a| a.key.as_str()).collect();
    let _ = writeln!(
        m,
        "| {} | matched | relative error (mean) | per seed (seed: relative error, ✗ = structure missed) |\n|{}---:|---:|---|",
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for c in &s.cells {
        let per: Vec<String> = c
            .runs
            .iter()
            .map(|r| {
                let e = r.relative_error.map_or("–".into(), |x| format!("{x:.3}"));
                format!("{}: {e}{}", r.seed, if r.matched { "" } else { " ✗" })
            })
            .collect();
        let _ = writeln!(
            m,
            "| {} | {}/{} | {} | {} |",
            c.values.join(" | "),
            c.matched,
            c.seeds.len(),
            c.relative_error_mean
                .map_or("–".into(), |x| format!("{x:.3}")),
            per.join(", ")
        );
    }
    if s.axes.len() == 2 {
        grid_table(&mut m, s);
    }
    misses(&mut m, s);
    m
}

fn seed_list(seeds: &[u64]) -> String {
    let contiguous = seeds.windows(2).all(|w| w[1] == w[0] + 1);
    match (seeds.first(), seeds.last()) {
        (Some(a), Some(b)) if contiguous && seeds.len() > 2 => format!("{a}–{b}"),
        _ => seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// Two axes: matched seeds as a grid (rows the first axis).
fn grid_table(m: &mut String, s: &CurveSummary) {
    let (a, b) = (&s.axes[0], &s.axes[1]);
    let _ = writeln!(
        m,
        "\n## Matched seeds, `{}` (rows) × `{}` (columns)\n\n| | {} |\n|---|{}",
        a.key,
        b.key,
        b.values.join(" | "),
        "---:|".repeat(b.values.len())
    );
    for (i, v) in a.values.iter().enumerate() {
        let row: Vec<String> = s.cells[i * b.values.len()..(i + 1) * b.values.len()]
            .iter()
            .map(|c| format!("{}/{}", c.matched, c.seeds.len()))
            .collect();
        let _ = writeln!(m, "| {v} | {} |", row.join(" | "));
    }
}

/// What each missed seed got wrong.
fn misses(m: &mut String, s: &CurveSummary) {
    let _ = writeln!(m, "\n## Missed structures\n");
    let mut any = false;
    for c in &s.cells {
        for r in c.runs.iter().filter(|r| !r.matched) {
            any = true;
            let _ = writeln!(
                m,
                "- {} seed {}: {}",
                c.values.join(", "),
                r.seed,
                r.difference
            );
        }
    }
    if !any {
        let _ = writeln!(m, "None: every run found the expected structure.");
    }
}

/// Write every result file of a curve into `dir` (which must exist).
pub fn write(dir: &Path, s: &CurveSummary) -> Result<(), OutputError> {
    csv_table(&dir.join("curve.csv"), s)?;
    let md = dir.join("curve.md");
    std::fs::write(&md, report(s)).map_err(io(&md))?;
    let png = dir.join("curve.png");
    if s.axes.len() == 1 {
        let a = &s.axes[0];
        let points: Vec<plot::CurvePoint> = s
            .cells
            .iter()
            .map(|c| plot::CurvePoint {
                fraction: c.fraction,
                relative_error: c.relative_error_mean,
            })
            .collect();
        plot::curve_lines(
            &png,
            &format!(
                "{}: structure and prediction against {}",
                s.experiment, a.key
            ),
            &axis_label(&a.key),
            &a.values,
            a.numbers().as_deref(),
            &points,
        )?;
    } else {
        let fractions: Vec<f64> = s.cells.iter().map(|c| c.fraction).collect();
        let counts: Vec<String> = s
            .cells
            .iter()
            .map(|c| format!("{}/{}", c.matched, c.seeds.len()))
            .collect();
        plot::curve_grid(
            &png,
            &format!(
                "{}: fraction of seeds whose structure matches",
                s.experiment
            ),
            [&s.axes[0], &s.axes[1]].map(|a| (axis_label(&a.key), a.values.as_slice())),
            &fractions,
            &counts,
        )?;
    }
    let js = dir.join("curve.json");
    std::fs::write(&js, s.to_json()).map_err(io(&js))?;
    Ok(())
}

fn axis_label(key: &str) -> String {
    match key {
        "duration_s" => "training duration (s)".into(),
        k => k.to_string(),
    }
}
