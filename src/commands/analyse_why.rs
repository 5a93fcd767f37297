//! The "Why this structure" section of an `analyse` or `fit` report: the
//! comparisons of the decision rule with their numbers, from the same
//! [`explain`] that decides the structure (so the two cannot disagree).
//! Commands of any dimension, labelled as in the tables.

use diffeolab::structure::{Detection, Tables, explain};
use std::fmt::Write as _;

/// The section, for tables `t` at contrast `contrast`, commands `a`
/// labelled by `label`.
pub fn section(
    t: &Tables,
    contrast: f64,
    a: &[Vec<f64>],
    label: impl Fn(&[f64]) -> String,
) -> String {
    let d: Detection = explain(t, contrast);
    let name = |j: usize| label(&a[j]);
    let mut s = format!(
        "\n## Why this structure\n\nThe rule compares the tables only, with the contrast c = {contrast} (`dds::structure` module docs).\n\n"
    );
    let sorted: Vec<String> = d
        .identity_sorted
        .iter()
        .map(|e| format!("{} {:.3}", name(e.command), e.known_cells))
        .collect();
    let _ = write!(
        s,
        "**Null commands.** D(φ, Id) where φ is known, in cells, sorted: {}. ",
        sorted.join(" < ")
    );
    let _ = match &d.null_break {
        Some(b) => writeln!(
            s,
            "The largest ratio break is {} above the first {} command(s), {} the contrast: {}.\n",
            if b.ratio.is_finite() {
                format!("{:.2}", b.ratio)
            } else {
                "∞".into()
            },
            b.index,
            if b.accepted { "at least" } else { "below" },
            if b.accepted {
                "those are null"
            } else {
                "no command is null"
            }
        ),
        None => writeln!(s, "Too few commands for a break: none is null.\n"),
    };
    let _ = writeln!(
        s,
        "**Reversible pairs.** Per moving command, its best reverser (least A_cmd; \"nothing\" is doing nothing) and the margin to the runner-up; mutual best reversers pair.\n"
    );
    for r in &d.reversers {
        let best = r.best.command.map_or("nothing".to_string(), name);
        let _ = writeln!(
            s,
            "- {}: best {best} (A = {:.3}), margin {:.3}",
            name(r.command),
            r.best.a,
            r.margin
        );
    }
    let _ = writeln!(
        s,
        "\n**Redundancy.** Per moving command, its nearest other moving command; redundant when D_cmd is below min(D(φ, Id))/c.\n"
    );
    for r in &d.redundancy {
        let _ = writeln!(
            s,
            "- {}: nearest {}, D_cmd {:.3} vs threshold {:.3}: {}",
            name(r.command),
            name(r.nearest),
            r.distance,
            r.threshold,
            if r.redundant { "redundant" } else { "distinct" }
        );
    }
    s
}
