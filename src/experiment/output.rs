//! Writing results: `distance.csv`, `anti_distance.csv`, `summary.json`,
//! `report.md` and plots. A run writes into `<dir>.partial/` and renames it
//! to `<dir>` only when everything is written, so an interrupted run never
//! leaves a directory that looks whole. Everything but the timings section
//! of `report.md` is byte-for-byte reproducible from the seed.

use super::pipeline::Outcome;
use super::summary::Summary;
use crate::command::Command;
use crate::config::Single;
use crate::encoding::Encoding;
use crate::plot;
use crate::popcode::Centres;
use crate::structure::{Method, Structure};
use std::fmt::Write as _;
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

/// Round for reports: 6 significant decimals keep files readable and stable.
pub(super) fn r6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// The machine-readable summary of one run (`summary.json`).
pub fn summary(exp: &Single, o: &Outcome) -> Summary {
    Summary::new(exp, o)
}

fn write_matrix_csv(path: &Path, labels: &[String], m: &[Vec<f64>]) -> Result<(), OutputError> {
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

/// Timings of a run (not reproducible; only in report.md).
pub struct Timings {
    /// Simulation and learning (interleaved), seconds.
    pub learn_s: f64,
    /// Tables and structure, seconds.
    pub structure_s: f64,
    /// Writing results and plots, seconds.
    pub output_s: f64,
}

/// What to draw the world from.
pub struct WorldView<'a> {
    /// Arena size.
    pub arena: [f32; 2],
    /// Obstacles' convex parts.
    pub obstacles: &'a [Vec<Vec<[f32; 2]>>],
}

/// Write every result file of one run into `dir` (which must exist).
pub fn write_single(
    dir: &Path,
    exp: &Single,
    o: &Outcome,
    world: Option<&WorldView>,
) -> Result<Summary, OutputError> {
    let labels: Vec<String> = exp.alphabet.iter().map(label).collect();
    write_matrix_csv(&dir.join("distance.csv"), &labels, &o.tables.distance)?;
    write_matrix_csv(
        &dir.join("anti_distance.csv"),
        &labels,
        &o.tables.anti_distance,
    )?;
    let sum = summary(exp, o);
    let sp = dir.join("summary.json");
    std::fs::write(&sp, sum.to_json()).map_err(io(&sp))?;

    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(io(&plots))?;
    let robot = exp.scenario.robot.dynamics();
    plot::heatmap(
        &plots.join("distance.png"),
        &format!("{}: command distance D_cmd", exp.name),
        &labels,
        &o.tables.distance,
        "D_cmd",
    )?;
    plot::heatmap(
        &plots.join("anti_distance.png"),
        &format!("{}: anti-distance A_cmd", exp.name),
        &labels,
        &o.tables.anti_distance,
        "A_cmd",
    )?;
    let names = robot.command_names();
    plot::diffeo_grid(
        &plots.join("diffeomorphisms.png"),
        &format!("{}: learned diffeomorphisms on a template", exp.name),
        &o.maps,
        &exp.alphabet,
        names,
        false,
    )?;
    plot::diffeo_grid(
        &plots.join("uncertainty.png"),
        &format!("{}: diffeomorphisms, uncertain cells grayed", exp.name),
        &o.maps,
        &exp.alphabet,
        names,
        true,
    )?;
    let mut img = Vec::new();
    o.encoding.encode(&o.sample_readings, &mut img);
    if let (Some(rf), Encoding::PopCode(pc)) = (exp.scenario.sensor.range_finder(), &o.encoding) {
        let angles: Vec<f32> = (0..rf.rays)
            .map(|i| rf.ray_angle(i) + rf.mount[2])
            .collect();
        plot::scan_and_popcode(
            &plots.join("scan_popcode.png"),
            &exp.name,
            &o.sample_readings,
            &angles,
            &img,
            pc.domain(),
            [pc.lo, pc.hi],
            rf.max_range,
            match pc.centres {
                Centres::Uniform => "range cell centre (m)",
                Centres::Quantiles(_) => "range cell centre (quantile of the readings)",
            },
        )?;
    } else {
        plot::observation(
            &plots.join("observation.png"),
            &format!(
                "{}: a sample observation ({})",
                exp.name,
                exp.scenario.sensor.describe()
            ),
            &img,
            exp.encoding.domain(),
        )?;
    }
    if let (Some(p), Some(cfg)) = (&o.prediction, &exp.prediction) {
        write_prediction_plots(&plots, exp, o, p, cfg)?;
    }
    if let Some(world) = world {
        plot::world_trajectory(
            &plots.join("world.png"),
            &format!(
                "{}: world and trajectory ({} frames)",
                exp.name, o.tuple_stats.frames
            ),
            world.arena,
            world.obstacles,
            &o.trajectory,
        )?;
    }
    Ok(sum)
}

fn write_prediction_plots(
    plots: &Path,
    exp: &Single,
    o: &Outcome,
    p: &super::pipeline::PredictionOutcome,
    cfg: &crate::config::Prediction,
) -> Result<(), OutputError> {
    let ev = &p.evaluator;
    let d = exp.encoding.domain();
    let zeros = vec![0.0f32; d.len()];
    let mut rows = Vec::new();
    for (j, ex) in ev.examples().iter().enumerate() {
        let Some(ex) = ex else { continue };
        let steps = ev
            .horizons()
            .iter()
            .zip(&ev.powers()[j])
            .map(|(&h, m)| {
                let (y, g) = m.apply_uncertain(&ex.start, &zeros);
                (h, y, g)
            })
            .collect();
        rows.push(plot::PredictionRow {
            label: label(&exp.alphabet[j]),
            start: ex.start.clone(),
            steps,
        });
    }
    if rows.is_empty() {
        return Ok(());
    }
    plot::prediction_grid(
        &plots.join("prediction.png"),
        &format!(
            "{}: held-out prediction with uncertainty (Fig. 3 layout)",
            exp.name
        ),
        &rows,
        d,
        cfg.known_per_step,
    )?;
    // Fig. 4: the moving command that moves most, predicted over the
    // longest horizon, back to ranges.
    let best = (0..exp.alphabet.len())
        .filter(|&j| ev.examples()[j].is_some() && !o.structure.null_commands.contains(&j))
        .max_by(|&a, &b| o.tables.identity_raw[a].total_cmp(&o.tables.identity_raw[b]));
    if let (Some(j), Some(pc), Some(sensor)) =
        (best, o.popcode(), exp.scenario.sensor.range_finder())
    {
        let ex = ev.examples()[j].as_ref().expect("filtered");
        let last = ev.powers()[j].len() - 1;
        let (y, g) = ev.powers()[j][last].apply_uncertain(&ex.start, &zeros);
        let cols = pc.cells;
        let decoded = pc.decode(&y);
        let predicted: Vec<Option<f32>> = decoded
            .iter()
            .enumerate()
            .map(|(r, v)| {
                let row_g = &g[r * cols..(r + 1) * cols];
                let row_y = &y[r * cols..(r + 1) * cols];
                let arg = (0..cols).max_by(|&a, &b| row_y[a].total_cmp(&row_y[b]))?;
                v.filter(|_| crate::predict::is_known(row_g[arg], ex.horizon, cfg.known_per_step))
            })
            .collect();
        let angles: Vec<f32> = (0..pc.rows())
            .map(|r| {
                let k = pc.readings_of(r).len();
                pc.readings_of(r).map(|i| sensor.ray_angle(i)).sum::<f32>() / k as f32
                    + sensor.mount[2]
            })
            .collect();
        plot::scan_prediction(
            &plots.join("scan_prediction.png"),
            &format!(
                "{}: {} held for {} steps, predicted vs true (Fig. 4)",
                exp.name,
                label(&exp.alphabet[j]),
                ex.horizon
            ),
            &angles,
            &pc.decode(&ex.start),
            &predicted,
            &pc.decode(&ex.truth),
            pc.reading(pc.hi),
        )?;
    }
    Ok(())
}

/// The report of one run.
pub fn report(exp: &Single, o: &Outcome, source: &str, t: &Timings) -> String {
    let a = &exp.alphabet;
    let labels: Vec<String> = a.iter().map(label).collect();
    let robot = exp.scenario.robot.dynamics();
    let mut s = String::new();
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
            md_table(&labels, &t.distance)
        );
        let _ = writeln!(
            s,
            "## Anti-distance A_cmd (`{}`)\n\n{}",
            m.name(),
            md_table(&labels, &t.anti_distance)
        );
    }
    let _ = writeln!(
        s,
        "## Distance from the identity\n\n| command | D(φ, Id) / normaliser | D(φ, Id), cells | tuples |\n|---|---:|---:|---:|"
    );
    for j in 0..a.len() {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {} |",
            labels[j], o.tables.identity[j], o.tables.identity_raw[j], o.counts[j]
        );
    }
    if let (Some(p), Some(cfg)) = (&o.prediction, &exp.prediction) {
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
    let sc = &exp.scenario;
    let _ = writeln!(s, "\n## Parameters\n");
    let _ = writeln!(s, "- scenario: `{}`", sc.path.display());
    let _ = writeln!(
        s,
        "- duration: {} s at {} Hz = {} frames; {} tuples used, {} dropped (command change), {} dropped (contact); {} frames with a contact",
        exp.duration_s,
        sc.rate_hz,
        o.tuple_stats.frames,
        o.tuple_stats.tuples,
        o.tuple_stats.dropped_command_change,
        o.tuple_stats.dropped_contact,
        o.contacts
    );
    let _ = writeln!(s, "- sensor: {}", sc.sensor.describe());
    if let Some(real) = &exp.real {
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
    let _ = writeln!(
        s,
        "\n## Plots\n\n![D_cmd](plots/distance.png) ![A_cmd](plots/anti_distance.png)\n\n![diffeomorphisms](plots/diffeomorphisms.png)\n\n![uncertainty](plots/uncertainty.png)\n\n![scan](plots/scan_popcode.png)\n\n![world](plots/world.png)\n"
    );
    let _ = writeln!(
        s,
        "## Timings (this machine; not reproducible)\n\n- simulation + learning: {:.2} s\n- tables + structure: {:.3} s\n- results + plots: {:.2} s",
        t.learn_s, t.structure_s, t.output_s
    );
    s
}

/// Write a report file.
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    std::fs::write(path, text).map_err(io(path))
}
