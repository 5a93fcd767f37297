//! Held-out prediction: the paper's Fig. 3 grid and Fig. 4 scan.

use super::{
    PlotError, axis, canvas, draw_title_fit, init_font, panel_axes, perr, text_width, viridis,
};
use crate::domain::Domain;
use plotters::prelude::*;
use std::path::Path;

/// One row of [`prediction_grid`]: a label, the start image, per horizon
/// the predicted image with its Γ, and the true image where it is known.
pub struct PredictionRow {
    /// Row label (the command).
    pub label: String,
    /// Start observation.
    pub start: Vec<f32>,
    /// (horizon, predicted image, Γ).
    pub steps: Vec<(usize, Vec<f32>, Vec<f32>)>,
    /// The true observation after each step (aligned with `steps`), where
    /// known.
    pub truth: Vec<Option<Vec<f32>>>,
}

/// A panel: its heading, image and, for a prediction, (Γ, the Γ above
/// which a cell is uncertain).
type Panel<'a> = (String, &'a [f32], Option<(&'a [f32], f32)>);

/// The panels of one row: start and predictions, then either the truth of
/// the last step as one more column (`Some` only there) or, in a second
/// line, the truth under each step.
fn row_panels(
    row: &PredictionRow,
    known_per_step: f32,
) -> (Vec<Panel<'_>>, Option<Vec<Option<Panel<'_>>>>) {
    let mut top: Vec<Panel> = vec![("start".into(), &row.start, None)];
    for (h, img, g) in &row.steps {
        top.push((
            format!("h = {h}"),
            img,
            Some((g, *h as f32 * known_per_step)),
        ));
    }
    let known: Vec<usize> = (0..row.truth.len())
        .filter(|&k| row.truth[k].is_some())
        .collect();
    if known.len() == 1 && known[0] + 1 == row.steps.len() {
        let h = row.steps[known[0]].0;
        top.push((
            format!("true, h = {h}"),
            row.truth[known[0]].as_deref().unwrap_or(&[]),
            None,
        ));
        return (top, None);
    }
    if known.is_empty() {
        return (top, None);
    }
    let mut bottom = vec![None];
    for (k, t) in row.truth.iter().enumerate() {
        bottom.push(
            t.as_deref()
                .map(|t| (format!("true, h = {}", row.steps[k].0), t, None)),
        );
    }
    (top, Some(bottom))
}

/// The layout of the paper's Fig. 3: for each command, the start and the
/// prediction after each horizon `h`, with the true observation (a column
/// or a line of its own); cells whose Γ exceeds `h · known_per_step` are
/// gray. `notes` are printed under the title (e.g. rows left out, and why).
pub fn prediction_grid(
    path: &Path,
    title: &str,
    rows: &[PredictionRow],
    domain: Domain,
    known_per_step: f32,
    notes: &[String],
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let (dr, dc) = (domain.rows.len, domain.cols.len);
    // a 1D domain is drawn as a strip 28 pixels high
    let (sx, sy) = if dr == 1 {
        ((240 / dc).max(1) as i32, 28)
    } else {
        let s = (160 / dr.max(dc)).max(1) as i32;
        (s, s)
    };
    let (pw, ph) = (dc as i32 * sx, dr as i32 * sy);
    let panels: Vec<_> = rows.iter().map(|r| row_panels(r, known_per_step)).collect();
    let ncol = panels.iter().map(|(t, _)| t.len()).max().unwrap_or(1) as i32;
    let lines: Vec<i32> = panels.iter().map(|(_, b)| 1 + b.is_some() as i32).collect();
    let label_w = rows
        .iter()
        .map(|r| text_width(&r.label, 13))
        .max()
        .unwrap_or(0);
    let mut head = vec![format!(
        "columns: start, the prediction h steps ahead, the truth; gray: uncertain (predicted Γ > h × {known_per_step}); rows: index at the left, columns below"
    )];
    head.extend(notes.iter().cloned());
    let top = 40 + 17 * head.len() as i32 + 20;
    let (left, gap) = (label_w + 34, 28);
    let colw = pw.max(text_width("true, h = 88", 13)) + gap;
    let lineh = ph + 18 + 20;
    let content_w = left + ncol * colw + 10;
    let text_w = head.iter().map(|n| text_width(n, 13)).max().unwrap_or(0) + 20;
    let w = content_w.max(text_w).max(text_width(title, 18) + 20);
    let legend_h = 44;
    let h = top + lines.iter().sum::<i32>() * lineh + legend_h;
    let root = BitMapBackend::new(path, canvas(path, w as i64, h as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title_fit(&root, title, 18, (10, 8), w - 20).map_err(&e)?;
    let small = ("sans-serif", 13).into_font();
    for (k, n) in head.iter().enumerate() {
        root.draw_text(n, &small.color(&BLACK), (10, 34 + 17 * k as i32))
            .map_err(&e)?;
    }
    let hi = rows
        .iter()
        .flat_map(|r| r.start.iter().copied())
        .fold(0.0f32, f32::max)
        .max(1e-12) as f64;
    let mut y0 = top;
    for (row, (line, below)) in rows.iter().zip(&panels) {
        root.draw_text(&row.label, &small.color(&BLACK), (8, y0 + ph / 2 - 6))
            .map_err(&e)?;
        let mut all: Vec<(i32, Option<&Panel>)> = line.iter().map(|p| (y0, Some(p))).collect();
        if let Some(b) = below {
            all.extend(b.iter().map(|p| (y0 + lineh, p.as_ref())));
        }
        let per_line = line.len();
        for (k, (y, p)) in all.iter().enumerate() {
            let Some(p) = p else { continue };
            let x0 = left + (k % per_line.max(1)) as i32 * colw;
            draw_panel(&root, p, (x0, *y), (sx, sy), domain, hi).map_err(&e)?;
            panel_axes(&root, (x0, *y), (pw, ph), (dr, dc)).map_err(&e)?;
            root.draw_text(&p.0, &small.color(&BLACK), (x0, y - 16))
                .map_err(&e)?;
        }
        y0 += (1 + below.is_some() as i32) * lineh;
    }
    legend(&root, (10, h - legend_h + 10), hi).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// One panel's cells, grayed where a prediction is uncertain.
fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    (_, img, g): &Panel,
    (x0, y0): (i32, i32),
    (sx, sy): (i32, i32),
    domain: Domain,
    hi: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for i in 0..domain.len() {
        let (r, c) = domain.coords(i);
        let mut col = viridis(img[i] as f64, 0.0, hi);
        if let Some((g, known_below)) = g
            && !(g[i] <= *known_below)
        {
            let mix = |a: u8| ((a as f64) * 0.3 + 175.0 * 0.7) as u8;
            col = RGBColor(mix(col.0), mix(col.1), mix(col.2));
        }
        let (x, y) = (x0 + c as i32 * sx, y0 + r as i32 * sy);
        root.draw(&Rectangle::new([(x, y), (x + sx, y + sy)], col.filled()))?;
    }
    Ok(())
}

/// The colour scale and the uncertain swatch, below the panels.
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    (x, y): (i32, i32),
    hi: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let small = ("sans-serif", 13).into_font().color(&BLACK);
    root.draw_text("0", &small, (x, y + 2))?;
    for k in 0..160 {
        let c = viridis(k as f64 / 159.0 * hi, 0.0, hi);
        root.draw(&Rectangle::new(
            [(x + 14 + k, y), (x + 15 + k, y + 18)],
            c.filled(),
        ))?;
    }
    let t = format!("{} observation value", super::sig3(hi as f32));
    root.draw_text(&t, &small, (x + 180, y + 2))?;
    let gx = x + 190 + text_width(&t, 13) + 20;
    root.draw(&Rectangle::new(
        [(gx, y), (gx + 28, y + 18)],
        RGBColor(190, 190, 190).filled(),
    ))?;
    root.draw_text(
        "uncertain: predicted Γ above the rule",
        &small,
        (gx + 34, y + 2),
    )?;
    Ok(())
}

/// The layout of the paper's Fig. 4e–f: a scan predicted several steps
/// ahead (converted back to ranges) drawn beside the true scan.
pub fn scan_prediction(
    path: &Path,
    title: &str,
    angles: &[f32],
    start: &[Option<f32>],
    predicted: &[Option<f32>],
    truth: &[Option<f32>],
    max_range: f32,
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let m = max_range as f64;
    let xy = axis(path, "scan", -m, m)?;
    let w = 560.max(super::text_width(title, 17) as u32 + 30);
    let root = BitMapBackend::new(path, (w, 630)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (upper, lower) = root.split_vertically(560);
    let mut chart = ChartBuilder::on(&upper)
        .caption(title, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(46)
        .build_cartesian_2d(xy.clone(), xy)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("x (m), forward")
        .y_desc("y (m), left")
        .draw()
        .map_err(&e)?;
    let pts = |v: &[Option<f32>]| -> Vec<(f64, f64)> {
        v.iter()
            .zip(angles)
            .filter_map(|(r, &a)| r.map(|r| ((r * a.cos()) as f64, (r * a.sin()) as f64)))
            .collect()
    };
    let gray = RGBColor(170, 170, 170);
    chart
        .draw_series(
            pts(start)
                .into_iter()
                .map(|p| Circle::new(p, 2, gray.filled())),
        )
        .map_err(&e)?;
    chart
        .draw_series(
            pts(truth)
                .into_iter()
                .map(|p| Circle::new(p, 3, RED.filled())),
        )
        .map_err(&e)?;
    chart
        .draw_series(
            pts(predicted)
                .into_iter()
                .map(|p| Cross::new(p, 4, BLUE.stroke_width(2))),
        )
        .map_err(&e)?;
    // The legend below the chart, never over the data.
    let small = ("sans-serif", 13).into_font().color(&BLACK);
    for (k, text) in [
        "start scan",
        "true scan after the commands",
        "predicted (rows whose peak is known)",
    ]
    .iter()
    .enumerate()
    {
        let (x, y) = (60, 8 + 20 * k as i32);
        let c = (x + 6, y + 7);
        match k {
            0 => lower.draw(&Circle::new(c, 3, gray.filled())),
            1 => lower.draw(&Circle::new(c, 3, RED.filled())),
            _ => lower.draw(&Cross::new(c, 4, BLUE.stroke_width(2))),
        }
        .map_err(&e)?;
        lower.draw_text(text, &small, (x + 16, y)).map_err(&e)?;
    }
    root.present().map_err(&e)?;
    Ok(())
}
