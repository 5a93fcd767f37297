//! `analyse MODEL.npz`: tables, structure and summary.json from a model
//! file alone; also what `fit` writes beside its model.

use anyhow::{Context, Result, bail};
use diffeolab::experiment::analyse::analyse as analyse_model;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::output;
use diffeolab::experiment::pipeline::Analysis;
use diffeolab::experiment::summary::r6;
use diffeolab::model_file::ModelFile;
use diffeolab::plot;
use diffeolab::structure::{Method, Structure};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A command as "(a, b, …)", as the run's tables label them.
fn label(u: &[f64]) -> String {
    let v: Vec<String> = u.iter().map(|x| x.to_string()).collect();
    format!("({})", v.join(", "))
}

fn r6m(m: &[Vec<f64>]) -> Vec<Vec<f64>> {
    m.iter()
        .map(|r| r.iter().map(|&x| r6(x)).collect())
        .collect()
}

/// Command values, whole numbers as integers (as the run's summary.json).
fn cmd(u: &[f64]) -> Value {
    Value::Array(
        u.iter()
            .map(|&x| {
                if x.fract() == 0.0 && x.abs() < 1e15 {
                    json!(x as i64)
                } else {
                    json!(x)
                }
            })
            .collect(),
    )
}

fn structure_json(s: &Structure, a: &[Vec<f64>]) -> Value {
    json!({
        "null_commands": s.null_commands.iter().map(|&j| cmd(&a[j])).collect::<Vec<_>>(),
        "redundant_groups": s.redundant_groups.iter()
            .map(|g| g.iter().map(|&j| cmd(&a[j])).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "reversible_pairs": s.reversible_pairs.iter().map(|&(j, k)| [cmd(&a[j]), cmd(&a[k])]).collect::<Vec<_>>(),
    })
}

fn method_json(an: &Analysis, a: &[Vec<f64>]) -> Value {
    let mut v = structure_json(&an.structure, a);
    let id: Vec<Value> = a
        .iter()
        .zip(&an.tables.identity)
        .map(|(u, &x)| json!({"command": cmd(u), "value": r6(x)}))
        .collect();
    v["identity_distance"] = json!(id);
    v["distance"] = json!(r6m(&an.tables.distance));
    v["anti_distance"] = json!(r6m(&an.tables.anti_distance));
    v
}

/// Write the analysis of model `m` into `dir`: distance.csv,
/// anti_distance.csv, summary.json, report.md and the tables' plots.
/// `extra` is merged into summary.json.
pub fn write_analysis(
    dir: &Path,
    m: &ModelFile,
    method: Method,
    contrast: f64,
    source: &str,
    extra: Value,
) -> Result<Value> {
    let analyses = analyse_model(m, contrast, None);
    let Some(chosen) = analyses.iter().find(|a| a.method == method) else {
        bail!(
            "--method {}: the model has no learned inverses; use paper or weighted",
            method.name()
        );
    };
    let a = &m.commands;
    let labels: Vec<String> = a.iter().map(|u| label(u)).collect();
    output::write_matrix_csv(&dir.join("distance.csv"), &labels, &chosen.tables.distance)?;
    output::write_matrix_csv(
        &dir.join("anti_distance.csv"),
        &labels,
        &chosen.tables.anti_distance,
    )?;
    let mut sum = json!({
        "source": source,
        "method": method.name(),
        "contrast": contrast,
        "commands": a.iter().map(|u| cmd(u)).collect::<Vec<_>>(),
        "counts": m.counts,
    });
    let s = structure_json(&chosen.structure, a);
    for k in ["null_commands", "redundant_groups", "reversible_pairs"] {
        sum[k] = s[k].clone();
    }
    let methods: serde_json::Map<String, Value> = analyses
        .iter()
        .map(|an| (an.method.name().to_string(), method_json(an, a)))
        .collect();
    sum["methods"] = Value::Object(methods);
    if let (Value::Object(o), Value::Object(e)) = (&mut sum, extra) {
        o.extend(e);
    }
    let sp = dir.join("summary.json");
    std::fs::write(&sp, serde_json::to_string_pretty(&sum)? + "\n")
        .with_context(|| sp.display().to_string())?;
    std::fs::create_dir_all(dir.join("plots"))?;
    let t = &chosen.tables;
    plot::heatmap(
        &dir.join("plots/distance.png"),
        "Command distance D_cmd",
        &labels,
        &t.distance,
        "D_cmd",
    )?;
    plot::heatmap(
        &dir.join("plots/anti_distance.png"),
        "Anti-distance A_cmd",
        &labels,
        &t.anti_distance,
        "A_cmd",
    )?;
    std::fs::write(
        dir.join("report.md"),
        report(source, method, contrast, &chosen.structure, a, &m.counts)
            + &super::analyse_why::section(&chosen.tables, contrast, a, label),
    )?;
    Ok(sum)
}

fn report(
    source: &str,
    method: Method,
    contrast: f64,
    s: &Structure,
    a: &[Vec<f64>],
    counts: &[u64],
) -> String {
    let list = |v: Vec<String>| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let null = list(s.null_commands.iter().map(|&j| label(&a[j])).collect());
    let red = list(
        s.redundant_groups
            .iter()
            .map(|g| {
                format!(
                    "{{{}}}",
                    g.iter()
                        .map(|&j| label(&a[j]))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect(),
    );
    let rev = list(
        s.reversible_pairs
            .iter()
            .map(|&(j, k)| format!("⟨{}, {}⟩", label(&a[j]), label(&a[k])))
            .collect(),
    );
    let mut r = format!(
        "# Analysis of {source}\n\nMethod `{}`, contrast c = {contrast}; tables in distance.csv and anti_distance.csv, every method in summary.json.\n\n| | found |\n|---|---|\n| null commands | {null} |\n| redundant groups | {red} |\n| reversible pairs | {rev} |\n\n| command | tuples |\n|---|---:|\n",
        method.name()
    );
    for (u, c) in a.iter().zip(counts) {
        r.push_str(&format!("| {} | {c} |\n", label(u)));
    }
    r
}

/// The method and contrast to use: the flags, else the model's own.
pub fn method_and_contrast(
    m: &ModelFile,
    method: Option<&str>,
    contrast: Option<f64>,
) -> Result<(Method, f64)> {
    let st = m.meta.get("structure");
    let name = method
        .map(str::to_string)
        .or_else(|| {
            st.and_then(|s| s.get("method"))
                .and_then(|v| v.as_str())
                .map(str::to_string)
        })
        .unwrap_or_else(|| "paper".into());
    let Some(method) = Method::from_name(&name) else {
        bail!(
            "--method {name}: must be paper, learned-inverse, weighted or weighted-learned-inverse"
        );
    };
    let contrast = contrast
        .or_else(|| st.and_then(|s| s.get("contrast")).and_then(|v| v.as_f64()))
        .unwrap_or(4.0);
    if !(contrast.is_finite() && contrast > 1.0 && contrast <= 1e6) {
        bail!("--contrast {contrast}: must be a number in (1, 1e6]");
    }
    Ok((method, contrast))
}

/// `diffeolab analyse`.
pub fn analyse(
    model: &Path,
    out: Option<PathBuf>,
    method: Option<&str>,
    contrast: Option<f64>,
) -> Result<bool> {
    let dir = out.unwrap_or_else(|| model.with_file_name("analyse"));
    let outdir = OutDir::prepare_apart(&dir, Kind::Analyse, &[("the model", model)])?;
    let m = ModelFile::read(model)?;
    let (method, contrast) = method_and_contrast(&m, method, contrast)?;
    let source = format!("model `{}`", model.display());
    let extra =
        json!({"model": model.display().to_string(), "experiment": m.meta.get("experiment")});
    write_analysis(outdir.path(), &m, method, contrast, &source, extra)?;
    outdir.commit()?;
    eprintln!("analysis of {} in {}", model.display(), dir.display());
    Ok(true)
}
