//! `report.md` of one run, section by section. Every section but the
//! timings is reproducible byte for byte from the seed.

use super::{fmt_structure, label, list_or_none, params, plots};
use crate::config::Single;
use crate::experiment::pipeline::Outcome;
use crate::experiment::stages::Timings;
use crate::structure::Method;
use std::fmt::Write as _;

/// The report of one run.
pub fn report(exp: &Single, o: &Outcome, source: &str, t: &Timings) -> String {
    let labels: Vec<String> = exp.alphabet.iter().map(label).collect();
    let mut s = String::new();
    header(&mut s, exp, o, source);
    structure_table(&mut s, exp, o);
    methods_table(&mut s, exp, o);
    super::why::section(&mut s, &crate::experiment::detection::summary(exp, o));
    paper_section(&mut s, exp, o);
    window_section(&mut s, exp, o);
    command_tables(&mut s, exp, o, &labels);
    identity_table(&mut s, exp, o, &labels);
    commutation_section(&mut s, exp, o, &labels);
    prediction_section(&mut s, exp, o, &labels);
    let _ = writeln!(s, "\n## Parameters\n");
    params::parameters(&mut s, exp, o);
    plots_and_timings(&mut s, exp, o, t);
    s
}

/// "Against the paper": our structure beside the paper's (`[paper]`), what
/// differs, what the paper says, and the settings chosen here; written from
/// the same [`PaperSummary`] as `summary.json` → `paper`.
///
/// [`PaperSummary`]: crate::experiment::summary::PaperSummary
fn paper_section(s: &mut String, exp: &Single, o: &Outcome) {
    let Some(p) = &exp.paper else { return };
    let a = &exp.alphabet;
    let sum = crate::experiment::summary::PaperSummary::new(p, &o.structure, a);
    let [on, og, op] = fmt_structure(&o.structure, a);
    let [pn, pg, pp] = fmt_structure(&p.structure, a);
    let _ = writeln!(
        s,
        "## Against the paper

| | This run | The paper (Table {}) |
|---|---|---|
| Null commands | {on} | {pn} |
| Redundant groups | {og} | {pg} |
| Reversible pairs | {op} | {pp} |
",
        p.table
    );
    if sum.differences.is_empty() {
        let _ = writeln!(
            s,
            "This run finds the paper's structure.
"
        );
    } else {
        let _ = writeln!(
            s,
            "What differs:
"
        );
        for d in &sum.differences {
            let _ = writeln!(s, "- {d}");
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "**The paper.** {}\n\n**Settings chosen so that the expected structure comes out.** {}\n",
        p.found, p.chosen
    );
}

/// "Search window": shown when the interval was adapted or the motion
/// leaves the window ([`crate::experiment::scale::advice`]).
fn window_section(s: &mut String, exp: &Single, o: &Outcome) {
    if let Some(a) = crate::experiment::scale::advice(exp, o) {
        let mut a = a;
        if let Some(c) = a.get(..1) {
            a = c.to_uppercase() + &a[1..];
        }
        let _ = writeln!(s, "## Search window\n\n{a}.\n");
    }
}

/// The paper's layout: the upper triangle with the diagonal (the tables
/// are symmetric), values to 2 decimals of those in the CSV files.
fn md_table(labels: &[String], m: &[Vec<f64>]) -> String {
    let mut s = String::from("| |");
    for l in labels {
        let _ = write!(s, " {l} |");
    }
    s.push_str("\n|---|");
    for _ in labels {
        s.push_str("---:|");
    }
    s.push('\n');
    for (j, l) in labels.iter().enumerate() {
        let _ = write!(s, "| **{l}** |");
        for (k, v) in m[j].iter().enumerate().take(labels.len()) {
            if k < j {
                s.push_str(" |");
            } else {
                let _ = write!(s, " {v:.2} |");
            }
        }
        s.push('\n');
    }
    s
}

/// Title, description, data source, robot, seed, overrides and the verdict.
fn header(s: &mut String, exp: &Single, o: &Outcome, source: &str) {
    let robot = exp.scenario.robot.dynamics();
    let _ = writeln!(s, "# {}\n\n{}\n", exp.name, exp.description);
    let _ = writeln!(
        s,
        "Data: {source}. Robot: {} (u = ({}, {})). Seed {}.\n",
        robot.name(),
        robot.command_names()[0],
        robot.command_names()[1],
        exp.seed
    );
    let overrides: &[String] = &exp.overrides;
    if !overrides.is_empty() {
        let set: Vec<String> = overrides.iter().map(|o| format!("`--set {o}`")).collect();
        let _ = writeln!(s, "Overrides: {}.\n", set.join(", "));
    }
    let _ = writeln!(
        s,
        "**Structure {} the expected one.**\n",
        if o.matches_expected {
            "matches"
        } else {
            "does NOT match"
        }
    );
}

/// The structure detected beside the expected one, and the method used.
fn structure_table(s: &mut String, exp: &Single, o: &Outcome) {
    let a = &exp.alphabet;
    let found = fmt_structure(&o.structure, a);
    let want = fmt_structure(&exp.expected, a);
    let _ = writeln!(s, "| | detected | expected |\n|---|---|---|");
    for (k, name) in ["null commands", "redundant groups", "reversible pairs"]
        .iter()
        .enumerate()
    {
        let _ = writeln!(s, "| {name} | {} | {} |", found[k], want[k]);
    }
    let _ = writeln!(
        s,
        "\nMethod: `{}`. The detection uses the tables below only (rule: `structure` module docs; contrast c = {}); the expected structure is used for grading only.\n",
        exp.method.name(),
        exp.contrast
    );
    if let Some(d) = dropped_expected(exp) {
        let _ = writeln!(s, "{d}\n");
    }
}

/// On a real log: the expected commands left out of the grading for too
/// few training pairs, each with its count, and the keys that would keep it.
pub fn dropped_expected(exp: &Single) -> Option<String> {
    let real = exp.real.as_ref()?;
    if exp.expected_dropped.is_empty() {
        return None;
    }
    let st = &real.stats;
    let pairs = |u: &[f64; 2]| {
        st.pairs_per_command
            .iter()
            .find(|(c, _, _)| c == u)
            .map_or(0, |(_, n, _)| *n)
    };
    let each: Vec<String> = exp
        .expected_dropped
        .iter()
        .map(|u| format!("{} ({} training pairs)", label(u), pairs(u)))
        .collect();
    let most = exp.expected_dropped.iter().map(pairs).max().unwrap_or(0);
    let keep = if most > 0 {
        format!(
            "`odometry.min_pairs = {most}` (now {}) would keep them, and",
            st.min_pairs
        )
    } else {
        "No `odometry.min_pairs` keeps a command with no training pair at all; but".to_string()
    };
    Some(format!(
        "**Expected commands dropped for too few pairs.** The log has fewer than `odometry.min_pairs` = {} training pairs of {}, so they are not learned and every expected null, group and pair naming them is left out of the \"expected\" column (not graded). {keep} a smaller `odometry.settle_pairs` (now {}) keeps more of the pairs next to command changes.",
        st.min_pairs,
        each.join(", "),
        st.settle_pairs
    ))
}

/// The structure every method finds on the same learned maps.
fn methods_table(s: &mut String, exp: &Single, o: &Outcome) {
    let a = &exp.alphabet;
    let _ = writeln!(
        s,
        "Every method on the same learned maps:\n\n| method | null | redundant | reversible pairs | matches expected |\n|---|---|---|---|---|"
    );
    for an in &o.analyses {
        let f = fmt_structure(&an.structure, a);
        let _ = writeln!(
            s,
            "| `{}`{} | {} | {} | {} | {} |",
            an.method.name(),
            if an.method == exp.method {
                " (used)"
            } else {
                ""
            },
            f[0],
            f[1],
            f[2],
            if an.matches_expected { "yes" } else { "no" }
        );
    }
    let _ = writeln!(s);
}

/// What the tables hold, as in the README.
const DEFINITIONS: &str = "## Tables\n\nD(φ_j, φ_k) is the mean distance, in cells, between the sources the two maps give each cell (eq. 3; the weighted methods weight cells by the maps' certainty). **D_cmd** = D(φ_j, φ_k) divided by its *normaliser*, the mean of D over all n² entries, the zero diagonal included, as in the paper: a D_cmd of 1 is an average entry; its diagonal is 0. **A_cmd** = ½ (D(φ_j, φ_k⁻¹) + D(φ_j⁻¹, φ_k)) divided by its own mean over all n² entries: small when k undoes j. Its diagonal is D(φ_j, φ_j⁻¹), normalised: not zero, about twice the motion for a translation (0 only for a map that is its own inverse). Both tables are symmetric, so the lower triangle is left blank; the values are those of `distance.csv`, `anti_distance.csv` and `summary.json`, to 2 decimals. **D(φ, Id) / normaliser** is a command's distance from the identity (its mean motion in cells) divided by the D_cmd normaliser.\n";

/// D_cmd and A_cmd of the method used, and of the paper's method when
/// another one is used.
fn command_tables(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let paper = o.analyses.iter().find(|an| an.method == Method::Paper);
    let mut sections = vec![(exp.method, &o.tables)];
    if let Some(p) = paper.filter(|_| exp.method != Method::Paper) {
        sections.push((Method::Paper, &p.tables));
    }
    let _ = writeln!(s, "{DEFINITIONS}");
    if exp.real.is_none() && exp.scenario.robot.dynamics().name() == "unicycle" {
        let _ = writeln!(
            s,
            "Commands are (v, ω), linear velocity first; the paper's Table II lists the unicycle's as (ω, v), so its rows and columns are in another order.\n"
        );
    }
    for (m, t) in sections {
        let _ = writeln!(
            s,
            "## Command distance D_cmd (`{}`)\n\n{}",
            m.name(),
            md_table(labels, &t.distance)
        );
        let _ = writeln!(
            s,
            "## Anti-distance A_cmd (`{}`)\n\n{}",
            m.name(),
            md_table(labels, &t.anti_distance)
        );
    }
}

/// D(φ, Id) and the tuples of every command.
fn identity_table(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let _ = writeln!(
        s,
        "## Distance from the identity\n\n| command | D(φ, Id) / normaliser | D(φ, Id), cells | tuples |\n|---|---:|---:|---:|"
    );
    for j in 0..exp.alphabet.len() {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {} |",
            labels[j], o.tables.identity[j], o.tables.identity_raw[j], o.counts[j]
        );
    }
}

/// The commutation table and the commuting pairs.
fn commutation_section(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let c = crate::experiment::summary::CommutationSummary::new(exp, o);
    let pairs: Vec<String> = c
        .commuting_pairs
        .iter()
        .map(|(a, b)| format!("({}, {})", label(&a.values()), label(&b.values())))
        .collect();
    let _ = writeln!(
        s,
        "\n## Commuting commands\n\nC(j,k) = D(φ_j then φ_k, φ_k then φ_j), normalised like D_cmd: 0 when the order of two commands does not matter. Two moving commands commute when c · C(j,k) ≤ min(d_j, d_k) (d = D(φ, Id) in cells, c = the contrast; the redundancy rule's form) and, unless every moving pair passes that, C(j,k) lies below the largest ratio break (≥ c) of the sorted C of the moving pairs (the null rule's form): commuting pairs must stand apart from the rest. The planner `structure` searches commuting commands in one order only.\n\n{}\nCommuting pairs: {}\n",
        md_table(labels, &c.table),
        list_or_none(&pairs, ", ")
    );
}

/// The commands with no held-out stretch long enough for the longest
/// horizon, as a sentence (empty when there are none).
fn without_example(exp: &Single, p: &crate::experiment::pipeline::PredictionOutcome) -> String {
    let missing: Vec<String> = p
        .evaluator
        .examples()
        .iter()
        .enumerate()
        .filter(|(_, ex)| ex.is_none())
        .map(|(j, _)| label(&exp.alphabet[j]))
        .collect();
    if missing.is_empty() {
        String::new()
    } else {
        let h = p.evaluator.horizons().iter().max().copied().unwrap_or(0);
        format!(
            " No held-out stretch holds {} for the longest horizon ({h} steps){}: left out of `plots/prediction.png`.",
            missing.join(", "),
            if exp.real.is_some() {
                ""
            } else {
                " without a contact"
            }
        )
    }
}

/// Held-out prediction (when enabled).
fn prediction_section(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let (Some(p), Some(cfg)) = (&o.prediction, &exp.prediction) else {
        return;
    };
    let step_s = exp.interval_frames as f64 / exp.scenario.rate_hz;
    let source = if exp.real.is_some() {
        format!(
            "{} held-out scans (the end of the log), never learned; a prediction h steps ahead starts wherever the log's own command stays the same for h steps",
            p.frames
        )
    } else {
        format!(
            "{} held-out frames, simulated after training and never learned; each command held in turn",
            p.frames
        )
    };
    let _ = writeln!(
        s,
        "\n## Held-out prediction\n\n{source}. One step (horizon 1) is one tuple interval: {} {}{} = {} s. A cell is known after h steps when its predicted Γ ≤ h × {}. Error: mean |prediction − truth| on known cells; baseline: \"nothing changes\" on the same cells.{}\n\n| command | horizon | error | baseline error | known fraction | samples |\n|---|---:|---:|---:|---:|---:|",
        exp.interval_frames,
        if exp.real.is_some() { "scan" } else { "frame" },
        if exp.interval_frames == 1 { "" } else { "s" },
        params::sig(step_s, 4),
        cfg.known_per_step,
        without_example(exp, p)
    );
    for st in &p.stats {
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {:.4} | {:.3} | {} |",
            labels[st.command],
            st.horizon,
            st.error,
            st.baseline_error,
            st.certain_fraction,
            st.samples
        );
    }
    let _ = writeln!(s);
    for (f, caption) in plots::files(exp, o) {
        if f.contains("prediction") {
            let _ = writeln!(s, "![{caption}](plots/{f})\n");
        }
    }
}

/// The plots, then the timings (the one part that is not reproducible).
fn plots_and_timings(s: &mut String, exp: &Single, o: &Outcome, t: &Timings) {
    let _ = writeln!(s, "\n## Plots\n");
    for (f, caption) in plots::files(exp, o) {
        if !f.contains("prediction") {
            let _ = writeln!(s, "![{caption}](plots/{f})\n");
        }
    }
    let _ = write!(
        s,
        "## Timings (this machine; not reproducible)\n\nWall time per stage (summary.json `timings`; the report and summary.json themselves are written after it).\n\n{}",
        t.table()
    );
}
