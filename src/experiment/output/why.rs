//! The report's "Why this structure" section: the comparisons of the
//! decision rule with their numbers, from the same [`DetectionSummary`]
//! as `detection` in `summary.json`.

use crate::experiment::summary::{Cmd, DetectionSummary, ReverserValue};
use std::fmt::Write as _;

/// The section, for detection `d`.
pub fn section(s: &mut String, d: &DetectionSummary) {
    let _ = writeln!(
        s,
        "## Why this structure\n\nThe rule (`structure` module docs) compares the tables only, with the contrast c = {}. Values as in `summary.json` → `detection`.\n",
        d.contrast
    );
    nulls(s, d);
    reversers(s, d);
    redundancy(s, d);
    mismatches(s, d);
}

/// Rule 1: the sorted identity distances and the break.
fn nulls(s: &mut String, d: &DetectionSummary) {
    let sorted: Vec<String> = d
        .identity_sorted
        .iter()
        .map(|e| format!("{} {:.3} ({:.3})", e.command, e.known_cells, e.cells))
        .collect();
    let _ = writeln!(
        s,
        "**Null commands.** D(φ, Id) where φ is known (cells weighted by the map's certainty), in cells, sorted, with the unweighted D(φ, Id) in parentheses: {}.",
        sorted.join(" < ")
    );
    match &d.null_break {
        Some(b) => {
            let ratio = b.ratio.map_or("∞".to_string(), |r| format!("{r:.2}"));
            let below: Vec<String> = d.identity_sorted[..b.index]
                .iter()
                .map(|e| e.command.to_string())
                .collect();
            let _ = writeln!(
                s,
                "The largest ratio break in the lower half is {ratio}, after {} ({}); {}\n",
                below.join(", "),
                if b.accepted {
                    format!("≥ c = {}, so these are null", b.contrast)
                } else {
                    format!("< c = {}", b.contrast)
                },
                if b.accepted {
                    "every other command moves."
                } else {
                    "no command is null."
                }
            );
        }
        None => {
            let _ = writeln!(s, "Too few commands for a break: none is null.\n");
        }
    }
}

fn reverser(r: &ReverserValue) -> String {
    r.command
        .as_ref()
        .map_or("nothing (identity)".to_string(), Cmd::to_string)
}

/// Rule 3: per moving command, its best and runner-up reverser.
fn reversers(s: &mut String, d: &DetectionSummary) {
    if d.reversers.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "**Reversible pairs.** A pair is two moving commands that are each other's best reverser (smallest A_cmd), beating \"doing nothing\" and every other command:\n\n| command | best reverser | A_cmd | runner-up | A_cmd | margin |\n|---|---|---:|---|---:|---:|"
    );
    for r in &d.reversers {
        let (ru, ra) = r
            .runner_up
            .as_ref()
            .map_or(("–".to_string(), "–".to_string()), |u| {
                (reverser(u), format!("{:.3}", u.a))
            });
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {ru} | {ra} | {:.3} |",
            r.command,
            reverser(&r.best),
            r.best.a,
            r.margin
        );
    }
    let _ = writeln!(s);
}

/// Rule 2: per moving command, its nearest other moving command.
fn redundancy(s: &mut String, d: &DetectionSummary) {
    if d.redundancy.is_empty() {
        return;
    }
    let _ = writeln!(
        s,
        "**Redundant commands.** Two moving commands are redundant when D_cmd between them is at most min(D(φ, Id) / normaliser)/c of the two:\n\n| command | nearest | D_cmd | threshold | redundant |\n|---|---|---:|---:|---|"
    );
    for r in &d.redundancy {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.3} | {} |",
            r.command,
            r.nearest,
            r.distance,
            r.threshold,
            if r.redundant { "yes" } else { "no" }
        );
    }
    let _ = writeln!(s);
}

/// What differs from the expected structure, with hints.
fn mismatches(s: &mut String, d: &DetectionSummary) {
    if d.mismatches.is_empty() {
        let _ = writeln!(s, "Every criterion agrees with the expected structure.\n");
        return;
    }
    let _ = writeln!(s, "**What differs from the expected structure:**\n");
    for m in &d.mismatches {
        let _ = writeln!(s, "- {} (rule: {})", m.message, m.criterion);
        if let Some(h) = &m.hint {
            let _ = writeln!(s, "  - hint — {h}");
        }
    }
    let _ = writeln!(s);
}
