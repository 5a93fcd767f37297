//! Writing results: `distance.csv`, `anti_distance.csv`, `summary.json`,
//! `report.md` and plots. A run writes into `<dir>.partial/` and renames it
//! to `<dir>` only when everything is written, so an interrupted run never
//! leaves a directory that looks whole. Everything but the timings section
//! of `report.md` is byte-for-byte reproducible from the seed.

pub(crate) mod geometry;
mod params;
mod plots;
mod report;
mod why;

pub use params::sig;
pub use plots::{decode_known, row_angles};
pub use report::report;

use super::pipeline::Outcome;
use super::stages::{self, Stage};
use super::summary::Summary;
use crate::command::Command;
use crate::config::Single;
use crate::encoding::Encoding;
use crate::model_file::ModelFile;
use crate::plot;
use crate::structure::Structure;
use std::path::{Path, PathBuf};

/// An output error, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O.
    #[error("{file}: {cause}")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        cause: std::io::Error,
    },
    /// A plot failed.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    /// CSV.
    #[error("{file}: {message}")]
    Csv {
        /// File.
        file: PathBuf,
        /// Cause.
        message: String,
    },
}

pub(super) fn io(file: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |cause| OutputError::Io {
        file: file.to_path_buf(),
        cause,
    }
}

/// A command as its values, `(a, b)` for reports.
pub fn label(u: &[f64; 2]) -> String {
    Command(*u).to_string()
}

/// The machine-readable summary of one run (`summary.json`).
pub fn summary(exp: &Single, o: &Outcome) -> Summary {
    Summary::new(exp, o)
}

/// A table as CSV: a `command` column of labels, then one column per label,
/// values to 6 decimals.
pub fn write_matrix_csv(path: &Path, labels: &[String], m: &[Vec<f64>]) -> Result<(), OutputError> {
    let cerr = |e: csv::Error| OutputError::Csv {
        file: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(cerr)?;
    let mut head = vec!["command".to_string()];
    head.extend(labels.iter().cloned());
    w.write_record(&head).map_err(cerr)?;
    for (l, row) in labels.iter().zip(m) {
        let mut rec = vec![l.clone()];
        rec.extend(row.iter().map(|v| format!("{v:.6}")));
        w.write_record(&rec).map_err(cerr)?;
    }
    w.flush().map_err(|e| io(path)(e))?;
    Ok(())
}

/// The items of a structure as text: null commands, redundant groups
/// `{a, b}`, reversible pairs `⟨a, b⟩`, each command by `label` and the
/// commands inside an item joined by `sep`.
pub(super) fn structure_items(
    s: &Structure,
    a: &[[f64; 2]],
    label: impl Fn(&[f64; 2]) -> String,
    sep: &str,
) -> [Vec<String>; 3] {
    [
        s.null_commands.iter().map(|&j| label(&a[j])).collect(),
        s.redundant_groups
            .iter()
            .map(|g| {
                let names: Vec<String> = g.iter().map(|&j| label(&a[j])).collect();
                format!("{{{}}}", names.join(sep))
            })
            .collect(),
        s.reversible_pairs
            .iter()
            .map(|&(j, k)| format!("⟨{}{sep}{}⟩", label(&a[j]), label(&a[k])))
            .collect(),
    ]
}

/// A list of items, or "none".
pub(super) fn list_or_none(v: &[String], sep: &str) -> String {
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(sep)
    }
}

pub(super) fn fmt_structure(s: &Structure, a: &[[f64; 2]]) -> [String; 3] {
    structure_items(s, a, label, ", ").map(|v| list_or_none(&v, ", "))
}

/// What to draw the world from.
pub struct WorldView<'a> {
    /// Arena size.
    pub arena: [f32; 2],
    /// Obstacles' convex parts.
    pub obstacles: &'a [Vec<Vec<[f32; 2]>>],
}

/// Write the tables and plots of one run into `dir` (which must exist) and
/// return its summary ([`write_summary`] writes it, with the timings known
/// only at the end).
pub fn write_single(
    dir: &Path,
    exp: &Single,
    o: &Outcome,
    world: Option<&WorldView>,
) -> Result<Summary, OutputError> {
    let labels: Vec<String> = exp.alphabet.iter().map(label).collect();
    stages::time(Stage::Files, || {
        write_matrix_csv(&dir.join("distance.csv"), &labels, &o.tables.distance)?;
        write_matrix_csv(
            &dir.join("anti_distance.csv"),
            &labels,
            &o.tables.anti_distance,
        )
    })?;
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(io(&plots))?;
    stages::time(Stage::Plots, || {
        plots::write_plots(&plots, exp, o, &labels, world)
    })?;
    Ok(summary(exp, o))
}

/// Write `summary.json` of one run into `dir`, with `timings` when given
/// (its one line that is not reproducible: [`stages::Timings::insert_into`]).
pub fn write_summary(
    dir: &Path,
    sum: &Summary,
    timings: Option<&stages::Timings>,
) -> Result<(), OutputError> {
    let json = sum.to_json();
    let text = timings.map_or_else(|| json.clone(), |t| t.insert_into(&json));
    let sp = dir.join("summary.json");
    std::fs::write(&sp, text).map_err(io(&sp))
}
/// Write a report file.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    std::fs::write(path, text).map_err(io(path))
}

/// The model a run learned, with its experiment's settings as `meta`.
pub fn model_file(exp: &Single, o: &Outcome) -> ModelFile {
    let encoding = match &o.encoding {
        Encoding::PopCode(p) => serde_json::json!({"kind": "popcode", "popcode": p}),
        Encoding::Raw(d) => serde_json::json!({"kind": "raw", "domain": d}),
    };
    let meta = serde_json::json!({
        "format": "diffeolab-model",
        "experiment": exp.name,
        "seed": exp.seed,
        "robot": exp.scenario.robot.dynamics().name(),
        "encoding": encoding,
        "learner": {
            "search_radius_cells": [exp.window.rows, exp.window.cols],
            "tuple_interval_frames": exp.interval_frames,
            "still_preference": exp.still_preference,
            "images": if exp.images_u8 { "u8" } else { "f32" },
            "skip_contacts": exp.skip_contacts,
            "still_gate": exp.still_gate,
            "aggregation": exp.aggregation.name(),
            "aggregation_radius_cells": match exp.aggregation {
                dds::learn::Aggregation::None => [0, 0],
                dds::learn::Aggregation::Box { radius }
                | dds::learn::Aggregation::Gaussian { radius } => radius,
            },
        },
        "structure": {"method": exp.method.name(), "contrast": exp.contrast},
        "tau": o.tau,
        "layout": crate::model_file::LAYOUT,
    });
    ModelFile {
        commands: exp.alphabet.iter().map(|u| u.to_vec()).collect(),
        maps: o.maps.clone(),
        certainty: o.certainty.clone(),
        inverses: Some((o.inverses.clone(), o.inverse_certainty.clone())),
        flows: (!o.flows.is_empty()).then(|| o.flows.clone()),
        counts: o.counts.clone(),
        meta,
        geometry: geometry::geometry(&exp.scenario.sensor, &o.encoding),
    }
}
