//! `report.md` of one run, section by section. Every section but the
//! timings is reproducible byte for byte from the seed.

use super::{Timings, fmt_structure, label};
use crate::config::Single;
use crate::experiment::pipeline::Outcome;
use crate::popcode::Centres;
use crate::structure::Method;
use std::fmt::Write as _;

/// The report of one run.
pub fn report(exp: &Single, o: &Outcome, source: &str, t: &Timings) -> String {
    let labels: Vec<String> = exp.alphabet.iter().map(label).collect();
    let mut s = String::new();
    header(&mut s, exp, o, source);
    structure_table(&mut s, exp, o);
    methods_table(&mut s, exp, o);
    command_tables(&mut s, exp, o, &labels);
    identity_table(&mut s, exp, o, &labels);
    prediction_section(&mut s, exp, o, &labels);
    let _ = writeln!(s, "\n## Parameters\n");
    run_parameters(&mut s, exp, o);
    log_parameters(&mut s, exp);
    encoding_parameters(&mut s, exp, o);
    learner_parameters(&mut s, exp, o);
    plots_and_timings(&mut s, t);
    s
}

/// The paper's layout: upper triangle, "–" on the diagonal.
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
        for k in 0..labels.len() {
            if k < j {
                s.push_str(" |");
            } else if k == j {
                s.push_str(" – |");
            } else {
                let _ = write!(s, " {:.2} |", m[j][k]);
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

/// D_cmd and A_cmd of the method used, and of the paper's method when
/// another one is used.
fn command_tables(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let paper = o.analyses.iter().find(|an| an.method == Method::Paper);
    let mut sections = vec![(exp.method, &o.tables)];
    if let Some(p) = paper.filter(|_| exp.method != Method::Paper) {
        sections.push((Method::Paper, &p.tables));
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

/// Held-out prediction (when enabled).
fn prediction_section(s: &mut String, exp: &Single, o: &Outcome, labels: &[String]) {
    let (Some(p), Some(cfg)) = (&o.prediction, &exp.prediction) else {
        return;
    };
    let _ = writeln!(
        s,
        "\n## Held-out prediction\n\n{} held-out frames, never learned; each command held in turn. A cell is known after h steps when its predicted Γ ≤ h × {}. Error: mean |prediction − truth| on known cells; baseline: \"nothing changes\" on the same cells.\n\n| command | horizon | error | baseline error | known fraction | samples |\n|---|---:|---:|---:|---:|---:|",
        p.frames, cfg.known_per_step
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
    let _ = writeln!(
        s,
        "\n![prediction](plots/prediction.png)\n\n![scan prediction](plots/scan_prediction.png)"
    );
}

/// Scenario, duration and tuples, sensor.
fn run_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    let sc = &exp.scenario;
    let _ = writeln!(s, "- scenario: `{}`", sc.path.display());
    let _ = writeln!(
        s,
        "- duration: {} s at {} Hz = {} frames; {} tuples used, {} dropped (command change), {} dropped (contact){}; {} frames with a contact",
        exp.duration_s,
        sc.rate_hz,
        o.tuple_stats.frames,
        o.tuple_stats.tuples,
        o.tuple_stats.dropped_command_change,
        o.tuple_stats.dropped_contact,
        match o.tuple_stats.dropped_no_command {
            0 => String::new(),
            n => format!(", {n} dropped (no command: a dropped pair)"),
        },
        o.contacts
    );
    let _ = writeln!(s, "- sensor: {}", sc.sensor.describe());
}

/// The real log and how it became tuples (real-log experiments only).
fn log_parameters(s: &mut String, exp: &Single) {
    let Some(real) = &exp.real else {
        return;
    };
    let st = &real.stats;
    let _ = writeln!(
        s,
        "- log: {} scans of {} beams over {:.0} s (median period {:.3} s), {:.1} % invalid readings; held out from scan {}",
        st.scans,
        st.beams,
        st.duration_s,
        st.median_period_s,
        100.0 * st.invalid_fraction,
        real.holdout_from
    );
    let _ = writeln!(
        s,
        "- odometry → commands: deadbands |v| < {:.4} m/s, |ω| < {:.4} rad/s ({}); pairs dropped: {} for a time gap > {:.2} s, {} next to a command change (settle_pairs = {}), {} with a command below min_pairs = {}",
        real.deadband[0],
        real.deadband[1],
        if real.deadband_from_data {
            "from the data: a tenth of the 90th percentile of the training |v| and |ω|"
        } else {
            "from the experiment file"
        },
        st.dropped_gap,
        real.max_gap_s,
        st.dropped_unsettled,
        st.settle_pairs,
        st.dropped_rare_command,
        st.min_pairs
    );
    let seen: Vec<String> = st
        .pairs_per_command
        .iter()
        .filter(|(_, tr, ho)| tr + ho > 0)
        .map(|(u, tr, ho)| {
            format!(
                "{} {tr} + {ho}{}",
                label(u),
                if exp.alphabet.contains(u) {
                    ""
                } else {
                    " (not learned)"
                }
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "- commands seen (training + held-out pairs): {}",
        seen.join(", ")
    );
}

/// The population code, or the raw domain.
fn encoding_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    match o.popcode() {
        Some(pc) => {
            let centres = match &pc.centres {
                Centres::Uniform => format!("σ = {:.3} m", pc.sigma),
                Centres::Quantiles(q) => format!(
                    "centres at the quantiles of the readings ({} knots from {} to {} m), σ = {:.3} of the distribution",
                    q.len(),
                    q[0],
                    q[q.len() - 1],
                    pc.sigma
                ),
            };
            let _ = writeln!(
                s,
                "- population code: {} rows × {} cells, {centres}; rows wrap: {}",
                pc.rows(),
                pc.cells,
                pc.wraps
            );
        }
        None => {
            let d = exp.encoding.domain();
            let _ = writeln!(
                s,
                "- learned on the raw readings: {}×{} domain",
                d.rows.len, d.cols.len
            );
        }
    }
}

/// The learner and the policy.
fn learner_parameters(s: &mut String, exp: &Single, o: &Outcome) {
    let _ = writeln!(
        s,
        "- learner: {} images, tuple interval {} frames, search radius {}×{} cells, skip contacts: {}; estimator memory {:.1} MiB",
        if exp.images_u8 {
            "8-bit (exact 8-bit learner)"
        } else {
            "f32"
        },
        exp.interval_frames,
        exp.window.rows,
        exp.window.cols,
        exp.skip_contacts,
        o.estimator_bytes as f64 / (1 << 20) as f64
    );
    let _ = writeln!(
        s,
        "- policy: holds of {}–{} frames",
        exp.hold_frames.0, exp.hold_frames.1
    );
}

/// The plots, then the timings (the one part that is not reproducible).
fn plots_and_timings(s: &mut String, t: &Timings) {
    let _ = writeln!(
        s,
        "\n## Plots\n\n![D_cmd](plots/distance.png) ![A_cmd](plots/anti_distance.png)\n\n![diffeomorphisms](plots/diffeomorphisms.png)\n\n![uncertainty](plots/uncertainty.png)\n\n![scan](plots/scan_popcode.png)\n\n![world](plots/world.png)\n"
    );
    let _ = writeln!(
        s,
        "## Timings (this machine; not reproducible)\n\n- simulation + learning: {:.2} s\n- tables + structure: {:.3} s\n- results + plots: {:.2} s",
        t.learn_s, t.structure_s, t.output_s
    );
}
