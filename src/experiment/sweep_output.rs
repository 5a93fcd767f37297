//! The results of a sweep: `sweep.md` (the table, for people), `sweep.csv`
//! (the same table), `sweep.json` (machine-readable) and `sweep.png`. Every
//! file is reproducible byte for byte (no timings).

use super::output::{OutputError, io, list_or_none, structure_items};
use super::summary::SweepSummary;
use super::sweep::{Sweep, SweepOutcome, VariantResult};
use crate::command::Command;
use crate::nuisance::Kind;
use crate::plot;
use crate::structure::Structure;
use std::fmt::Write as _;
use std::path::Path;

/// A command for tables: `(a, b)`, values to 3 decimals (trailing zeros
/// dropped, integers as integers).
pub fn short(u: &[f64; 2]) -> String {
    format!("{:.3}", Command(*u))
}

fn items(s: &Structure, a: &[[f64; 2]]) -> [Vec<String>; 3] {
    structure_items(s, a, short, " ")
}

/// A structure on one line.
pub fn one_line(s: &Structure, a: &[[f64; 2]]) -> String {
    let [n, g, p] = items(s, a);
    format!(
        "null {}; redundant {}; reversible {}",
        list_or_none(&n, " "),
        list_or_none(&g, " "),
        list_or_none(&p, " ")
    )
}

/// How `found` differs from `expected`: "as expected", or what is missing
/// and what is extra.
pub fn difference(found: &Structure, expected: &Structure, a: &[[f64; 2]]) -> String {
    if found == expected {
        return "as expected".into();
    }
    let mut out = Vec::new();
    for (what, f, e) in ["null", "group", "pair"]
        .into_iter()
        .zip(items(found, a))
        .zip(items(expected, a))
        .map(|((w, f), e)| (w, f, e))
    {
        let missing: Vec<&str> = e
            .iter()
            .filter(|x| !f.contains(x))
            .map(|x| x.as_str())
            .collect();
        let extra: Vec<&str> = f
            .iter()
            .filter(|x| !e.contains(x))
            .map(|x| x.as_str())
            .collect();
        if !missing.is_empty() {
            out.push(format!("missing {what} {}", missing.join(" ")));
        }
        if !extra.is_empty() {
            out.push(format!("extra {what} {}", extra.join(" ")));
        }
    }
    out.join("; ")
}

fn rho(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.2}"))
}

fn verdict(r: &VariantResult) -> &'static str {
    if r.judged_against_base {
        return match (r.variant.kind, r.preserved) {
            (Kind::Control, true) => "same as base (control did not change it)",
            (Kind::Control, false) => "changed from base (control, as it should)",
            (_, true) => "same as base",
            (_, false) => "CHANGED from base",
        };
    }
    match (r.variant.kind, r.preserved) {
        (Kind::Control, true) => "preserved (control did not break)",
        (Kind::Control, false) => "broken (control, as it should)",
        (_, true) => "preserved",
        (_, false) => "BROKEN",
    }
}

/// Whether every nuisance (not the controls) preserved the structure.
pub fn all_nuisances_preserved(o: &SweepOutcome) -> bool {
    o.all_nuisances_preserved()
}

/// The machine-readable summary (`sweep.json`).
pub fn summary(s: &Sweep, o: &SweepOutcome) -> SweepSummary {
    SweepSummary::new(s, o)
}

/// The Markdown report: the table, how to read it, and the details.
pub fn report(s: &Sweep, o: &SweepOutcome) -> String {
    let mut m = String::new();
    report_base(&mut m, s, o);
    report_table(&mut m, o);
    report_reading(&mut m, o);
    report_variants(&mut m, s, o);
    m
}

/// The title, the description and the base run.
fn report_base(m: &mut String, s: &Sweep, o: &SweepOutcome) {
    let b = &s.base;
    let _ = writeln!(m, "# Sweep `{}`\n", s.name);
    if !s.description.is_empty() {
        let _ = writeln!(m, "{}\n", s.description);
    }
    let _ = writeln!(
        m,
        "Base experiment `{}` (seed {}, {} frames, tables by the `{}` method): structure found {} the expected one.\n\n- found: {}\n- expected: {}\n",
        b.name,
        b.seed,
        b.frames,
        b.method.name(),
        if o.base.matches_expected {
            "matches"
        } else {
            "does NOT match"
        },
        one_line(&o.base.structure, &b.alphabet),
        one_line(&b.expected, &b.alphabet),
    );
    if let Some(c) = centres_note(b) {
        let _ = writeln!(m, "{c}\n");
    }
    if !o.base.matches_expected {
        let _ = writeln!(
            m,
            "**The base run does not find its expected structure** ({}). Every variant is therefore judged against what the base run found, mapped through its change (*same as base*), not against the expected structure; *found vs expected* is shown for reference only.\n",
            difference(&o.base.structure, &b.expected, &b.alphabet)
        );
    }
}

/// What the base's population code is and what it implies for the
/// observation nuisances (`None` without a population code).
pub fn centres_note(b: &crate::config::Single) -> Option<String> {
    b.popcode()?;
    Some(match b.calibration_frames {
        Some(n) => format!(
            "Population code: `popcode_centres = \"quantiles\"` (the cells sit at the quantiles of the readings of the first {n} training frames, not uniformly in metres). A monotone change of the readings ρ' = g(ρ) moves the cells with it, so the observation variants test the learner with a code that follows the readings; with the Section V code (`popcode_centres = \"uniform\"`, cells uniform in the readings' units) the same change also changes where the code resolves ranges, and the result can differ (the `invariance-unicycle-uniform-code` sweep runs the variants with it)."
        ),
        None => "Population code: `popcode_centres = \"uniform\"` (the Section V code: cells uniform in the readings' units). A monotone change of the readings ρ' = g(ρ) (nearness 1/ρ, a logarithm) also changes where the code resolves ranges, so an observation variant can lose structure through the code alone; `popcode_centres = \"quantiles\"` puts the cells at the readings' quantiles instead.".to_string(),
    })
}

/// One row per variant.
fn report_table(m: &mut String, o: &SweepOutcome) {
    let _ = writeln!(
        m,
        "| variant | kind | nuisance | verdict | found vs expected | ρ(D_cmd) | ρ(A_cmd) | same as base |\n|---|---|---|---|---|---|---|---|"
    );
    let cell = |t: &str| t.replace('|', "\\|");
    for r in &o.variants {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.variant.name,
            r.variant.kind.name(),
            cell(&r.variant.description),
            verdict(r),
            difference(&r.outcome.structure, &r.exp.expected, &r.exp.alphabet),
            rho(r.rank_distance),
            rho(r.rank_anti_distance),
            if r.same_as_base { "yes" } else { "no" },
        );
    }
}

/// How to read the table, and the verdict.
fn report_reading(m: &mut String, o: &SweepOutcome) {
    let _ = writeln!(
        m,
        "\n**Reading the table.** Each variant reruns the base experiment on the same trajectory with one change of representation. *found vs expected* compares the structure the learner found with the base's expected structure mapped through the change (a command nuisance relabels it; the others leave it as is). ρ are Spearman rank correlations of the variant's D_cmd and A_cmd entries with the base run's, command pairs matched through the change: 1 means the same ordering of distances. *same as base* says whether the variant found exactly what the base run found. Rows of kind `control` are negative controls, changes the model class is not invariant to; a control that does not break is reported as such.\n"
    );
    let _ = writeln!(
        m,
        "\nAll nuisances preserved{}: **{}**.\n",
        if o.base.matches_expected {
            ""
        } else {
            " (judged against the base run)"
        },
        all_nuisances_preserved(o)
    );
}

/// Each variant in detail.
fn report_variants(m: &mut String, s: &Sweep, o: &SweepOutcome) {
    let b = &s.base;
    let _ = writeln!(m, "## Variants\n");
    for r in &o.variants {
        let a = &r.exp.alphabet;
        let _ = writeln!(
            m,
            "### {}\n\n{} ({}), {} tuples.\n\n- found: {}\n- expected: {}",
            r.variant.name,
            r.variant.description,
            r.variant.kind.name(),
            r.outcome.tuples,
            one_line(&r.outcome.structure, a),
            one_line(&r.exp.expected, a),
        );
        if matches!(r.variant.nuisance, crate::nuisance::Nuisance::Commands(_)) {
            let map: Vec<String> = b
                .alphabet
                .iter()
                .enumerate()
                .map(|(j, u)| format!("{} → {}", short(u), short(&a[r.relabel.index[j]])))
                .collect();
            let _ = writeln!(m, "- commands: {}", map.join(", "));
        }
        let _ = writeln!(m);
    }
}

fn csv_table(path: &Path, o: &SweepOutcome) -> Result<(), OutputError> {
    let cerr = |e: csv::Error| OutputError::Csv {
        file: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(cerr)?;
    w.write_record([
        "variant",
        "kind",
        "nuisance",
        "structure_found",
        "structure_expected",
        "preserved",
        "same_as_base",
        "rank_correlation_distance",
        "rank_correlation_anti_distance",
    ])
    .map_err(cerr)?;
    for r in &o.variants {
        let a = &r.exp.alphabet;
        w.write_record([
            r.variant.name.clone(),
            r.variant.kind.name().to_string(),
            r.variant.description.clone(),
            one_line(&r.outcome.structure, a),
            one_line(&r.exp.expected, a),
            r.preserved.to_string(),
            r.same_as_base.to_string(),
            r.rank_distance.map_or(String::new(), |x| format!("{x:.6}")),
            r.rank_anti_distance
                .map_or(String::new(), |x| format!("{x:.6}")),
        ])
        .map_err(cerr)?;
    }
    w.flush().map_err(|e| io(path)(e))?;
    Ok(())
}

/// Write every result file of a sweep into `dir` (which must exist).
pub fn write(dir: &Path, s: &Sweep, o: &SweepOutcome) -> Result<SweepSummary, OutputError> {
    csv_table(&dir.join("sweep.csv"), o)?;
    let md = dir.join("sweep.md");
    std::fs::write(&md, report(s, o)).map_err(io(&md))?;
    let rows: Vec<plot::SweepRow> = o
        .variants
        .iter()
        .map(|r| plot::SweepRow {
            label: r.variant.name.clone(),
            rank_distance: r.rank_distance,
            rank_anti_distance: r.rank_anti_distance,
            preserved: r.preserved,
            control: r.variant.kind == Kind::Control,
        })
        .collect();
    plot::sweep_bars(
        &dir.join("sweep.png"),
        &format!("{}: tables vs the base run (Spearman ρ)", s.name),
        &rows,
    )?;
    let v = summary(s, o);
    let js = dir.join("sweep.json");
    std::fs::write(&js, v.to_json()).map_err(io(&js))?;
    Ok(v)
}
