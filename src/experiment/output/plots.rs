//! The plots of one run, in `plots/`.

use super::{OutputError, WorldView, label};
use crate::config::{Prediction, Single};
use crate::encoding::Encoding;
use crate::experiment::pipeline::{Outcome, PredictionOutcome};
use crate::plot;
use crate::popcode::{Centres, PopCode};
use std::path::Path;

/// The plot files a run of `exp` writes (with a world to draw when it is
/// simulated), each with a caption, in the order the report shows them.
pub(super) fn files(exp: &Single, o: &Outcome) -> Vec<(&'static str, &'static str)> {
    let mut v = vec![
        ("distance.png", "D_cmd"),
        ("anti_distance.png", "A_cmd"),
        ("diffeomorphisms.png", "diffeomorphisms"),
        ("uncertainty.png", "uncertainty"),
    ];
    // a learner state may hold no sample observation (`sample_readings`)
    if !o.sample_readings.is_empty() {
        v.push(if is_scan(exp, o) {
            ("scan_popcode.png", "scan")
        } else {
            ("observation.png", "observation")
        });
    }
    if exp.real.is_none() {
        v.push(("world.png", "world"));
    }
    if let Some(p) = &o.prediction {
        if p.evaluator.examples().iter().any(Option::is_some) {
            v.push(("prediction.png", "prediction"));
        }
        if is_scan(exp, o) && scan_command(o, p).is_some() {
            v.push(("scan_prediction.png", "scan prediction"));
        }
    }
    v
}

/// Whether the observations are range-finder scans in a population code.
fn is_scan(exp: &Single, o: &Outcome) -> bool {
    exp.scenario.sensor.range_finder().is_some() && o.popcode().is_some()
}

/// Fig. 4's command: the moving command with a held-out example that
/// moves most.
fn scan_command(o: &Outcome, p: &PredictionOutcome) -> Option<usize> {
    let ev = &p.evaluator;
    (0..o.maps.len())
        .filter(|&j| ev.examples()[j].is_some() && !o.structure.null_commands.contains(&j))
        .max_by(|&a, &b| o.tables.identity_raw[a].total_cmp(&o.tables.identity_raw[b]))
}

/// Every plot of one run into `plots` (which must exist).
pub(super) fn write_plots(
    plots: &Path,
    exp: &Single,
    o: &Outcome,
    labels: &[String],
    world: Option<&WorldView>,
) -> Result<(), OutputError> {
    tables(plots, exp, o, labels)?;
    maps(plots, exp, o)?;
    sample_observation(plots, exp, o)?;
    if let (Some(p), Some(cfg)) = (&o.prediction, &exp.prediction) {
        prediction(plots, exp, o, p, cfg)?;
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
    Ok(())
}

/// Heat maps of D_cmd and A_cmd.
fn tables(plots: &Path, exp: &Single, o: &Outcome, labels: &[String]) -> Result<(), OutputError> {
    plot::heatmap(
        &plots.join("distance.png"),
        &format!("{}: command distance D_cmd", exp.name),
        labels,
        &o.tables.distance,
        "D_cmd",
    )?;
    plot::heatmap(
        &plots.join("anti_distance.png"),
        &format!("{}: anti-distance A_cmd", exp.name),
        labels,
        &o.tables.anti_distance,
        "A_cmd",
    )?;
    Ok(())
}

/// The learned maps on a template, plain and with uncertain cells grayed.
fn maps(plots: &Path, exp: &Single, o: &Outcome) -> Result<(), OutputError> {
    let robot = exp.scenario.robot.dynamics();
    let axes = plot::MapAxes {
        commands: robot.command_names(),
        domain: domain_axes(o),
    };
    plot::diffeo_grid(
        &plots.join("diffeomorphisms.png"),
        &format!("{}: learned diffeomorphisms on a template", exp.name),
        &o.maps,
        &exp.alphabet,
        &axes,
        None,
    )?;
    plot::diffeo_grid(
        &plots.join("uncertainty.png"),
        &format!("{}: diffeomorphisms, uncertain cells grayed", exp.name),
        &o.maps,
        &exp.alphabet,
        &axes,
        Some(shade(exp, o)),
    )?;
    Ok(())
}

/// What a panel's rows and columns are.
fn domain_axes(o: &Outcome) -> [&'static str; 2] {
    let d = o.encoding.domain();
    if o.popcode().is_some() {
        ["direction (beam row)", "range cell, near (0) → far"]
    } else if d.rows.len == 1 {
        ["–", "sensel"]
    } else {
        ["sensel row", "sensel column"]
    }
}

/// The Γ at which a cell is uncertain: the prediction's known-cell rule
/// for one step, or the 95th percentile of Γ without prediction.
fn shade(exp: &Single, o: &Outcome) -> plot::Shade {
    if let Some(p) = &exp.prediction {
        return plot::Shade {
            gamma_ref: p.known_per_step,
            meaning: "not known after one step: prediction.known_per_step",
        };
    }
    let mut g: Vec<f32> = o
        .maps
        .iter()
        .flat_map(|m| m.gamma().iter().copied())
        .filter(|g| g.is_finite())
        .collect();
    g.sort_by(f32::total_cmp);
    let q = g.get(g.len() * 95 / 100).copied().unwrap_or(1.0);
    plot::Shade {
        gamma_ref: if q > 0.0 { q } else { 1.0 },
        meaning: "the 95th percentile of Γ",
    }
}

/// A sample scan with its population code, or a sample observation.
fn sample_observation(plots: &Path, exp: &Single, o: &Outcome) -> Result<(), OutputError> {
    if o.sample_readings.is_empty() {
        return Ok(());
    }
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
    Ok(())
}

/// The held-out prediction plots: Fig. 3's grid and Fig. 4's scan.
fn prediction(
    plots: &Path,
    exp: &Single,
    o: &Outcome,
    p: &PredictionOutcome,
    cfg: &Prediction,
) -> Result<(), OutputError> {
    let ev = &p.evaluator;
    let d = exp.encoding.domain();
    let zeros = vec![0.0f32; d.len()];
    let mut rows = Vec::new();
    let mut left_out = Vec::new();
    for (j, ex) in ev.examples().iter().enumerate() {
        let Some(ex) = ex else {
            left_out.push(label(&exp.alphabet[j]));
            continue;
        };
        let steps: Vec<_> = ev
            .horizons()
            .iter()
            .zip(&ev.powers()[j])
            .map(|(&h, m)| {
                let (y, g) = m.apply_uncertain(&ex.start, &zeros);
                (h, y, g)
            })
            .collect();
        let mut truth = vec![None; steps.len()];
        if let Some(t) = truth.last_mut() {
            *t = Some(ex.truth.clone());
        }
        rows.push(plot::PredictionRow {
            label: label(&exp.alphabet[j]),
            start: ex.start.clone(),
            steps,
            truth,
        });
    }
    let notes: Vec<String> = if left_out.is_empty() {
        vec![]
    } else {
        let h = ev.horizons().iter().max().copied().unwrap_or(0);
        vec![format!(
            "not shown: {} (no held-out stretch holds the command for {h} steps{})",
            left_out.join(", "),
            if exp.real.is_some() {
                ""
            } else {
                " without a contact"
            }
        )]
    };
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
        &notes,
    )?;
    // Fig. 4: the moving command that moves most, predicted over the
    // longest horizon, back to ranges.
    if let (Some(j), Some(pc)) = (scan_command(o, p), o.popcode()) {
        scan_prediction(plots, exp, p, cfg, j, pc, &zeros)?;
    }
    Ok(())
}

/// A predicted population-code image `y` with Γ `g` after `steps` steps
/// decoded back to ranges, one per row; a row whose peak cell is not known
/// (see [`crate::predict::is_known`]) is `None`.
pub fn decode_known(
    pc: &PopCode,
    y: &[f32],
    g: &[f32],
    steps: usize,
    known_per_step: f32,
) -> Vec<Option<f32>> {
    let cols = pc.cells;
    pc.decode(y)
        .iter()
        .enumerate()
        .map(|(r, v)| {
            let row_g = &g[r * cols..(r + 1) * cols];
            let row_y = &y[r * cols..(r + 1) * cols];
            let arg = (0..cols).max_by(|&a, &b| row_y[a].total_cmp(&row_y[b]))?;
            v.filter(|_| crate::predict::is_known(row_g[arg], steps, known_per_step))
        })
        .collect()
}

/// The direction of each population-code row on the robot, radians: the
/// mean direction of its beams plus the sensor's mounting heading.
pub fn row_angles(pc: &PopCode, sensor: &crate::sensor::RangeFinder) -> Vec<f32> {
    (0..pc.rows())
        .map(|r| {
            let k = pc.readings_of(r).len();
            pc.readings_of(r).map(|i| sensor.ray_angle(i)).sum::<f32>() / k as f32 + sensor.mount[2]
        })
        .collect()
}

/// Fig. 4: command `j` over the longest horizon, decoded back to ranges
/// beside the true scan (range-finder experiments only).
fn scan_prediction(
    plots: &Path,
    exp: &Single,
    p: &PredictionOutcome,
    cfg: &Prediction,
    j: usize,
    pc: &PopCode,
    zeros: &[f32],
) -> Result<(), OutputError> {
    let Some(sensor) = exp.scenario.sensor.range_finder() else {
        return Ok(());
    };
    let ev = &p.evaluator;
    let ex = ev.examples()[j].as_ref().expect("filtered");
    let last = ev.powers()[j].len() - 1;
    let (y, g) = ev.powers()[j][last].apply_uncertain(&ex.start, zeros);
    let predicted = decode_known(pc, &y, &g, ex.horizon, cfg.known_per_step);
    let angles = row_angles(pc, sensor);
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
    Ok(())
}
