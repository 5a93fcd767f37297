//! Held-out prediction: the paper's Fig. 3 grid and Fig. 4 scan.

use super::{PlotError, axis, canvas, draw_title, init_font, perr, viridis};
use crate::domain::Domain;
use plotters::prelude::*;
use std::path::Path;

/// One row of [`prediction_grid`]: a label, the start image, and per
/// horizon the predicted image with its Γ.
pub struct PredictionRow {
    /// Row label (the command).
    pub label: String,
    /// Start observation.
    pub start: Vec<f32>,
    /// (horizon, predicted image, Γ).
    pub steps: Vec<(usize, Vec<f32>, Vec<f32>)>,
}

/// The layout of the paper's Fig. 3: for each command, the start and the
/// prediction after each horizon `h`; cells whose Γ exceeds
/// `h · known_per_step` are drawn gray.
pub fn prediction_grid(
    path: &Path,
    title: &str,
    rows: &[PredictionRow],
    domain: Domain,
    known_per_step: f32,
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
    let ncol = 1 + rows.first().map_or(0, |r| r.steps.len()) as i32;
    let (left, top, gap) = (90, 60, 24);
    let w = left + ncol * (pw + gap) + 10;
    let h = top + rows.len() as i32 * (ph + gap) + 30;
    let root = BitMapBackend::new(path, canvas(path, (w) as i64, (h) as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title(&root, title, 18, (10, 8)).map_err(&e)?;
    let small = ("sans-serif", 13).into_font();
    root.draw_text(
        &format!(
            "gray: uncertain (predicted Γ > h × {known_per_step}); columns: start, then after h steps"
        ),
        &small.color(&BLACK),
        (10, 30),
    )
    .map_err(&e)?;
    let hi = rows
        .iter()
        .flat_map(|r| r.start.iter().copied())
        .fold(0.0f32, f32::max)
        .max(1e-12) as f64;
    for (ri, row) in rows.iter().enumerate() {
        let y0 = top + ri as i32 * (ph + gap);
        root.draw_text(&row.label, &small.color(&BLACK), (8, y0 + ph / 2))
            .map_err(&e)?;
        let mut panels: Vec<(String, &Vec<f32>, Option<(&Vec<f32>, f32)>)> =
            vec![("start".into(), &row.start, None)];
        for (hh, img, g) in &row.steps {
            panels.push((
                format!("h = {hh}"),
                img,
                Some((g, *hh as f32 * known_per_step)),
            ));
        }
        for (ci, (name, img, g)) in panels.iter().enumerate() {
            let x0 = left + ci as i32 * (pw + gap);
            for i in 0..domain.len() {
                let (r, c) = domain.coords(i);
                let mut col = viridis(img[i] as f64, 0.0, hi);
                if let Some((g, known_below)) = g {
                    let t = if g[i].is_finite() {
                        ((g[i] / known_below - 1.0).clamp(0.0, 1.0)) as f64
                    } else {
                        1.0
                    };
                    let t = if g[i] > *known_below { t.max(0.6) } else { 0.0 };
                    let mix = |a: u8| ((a as f64) * (1.0 - t) + 150.0 * t) as u8;
                    col = RGBColor(mix(col.0), mix(col.1), mix(col.2));
                }
                let (x, y) = (x0 + c as i32 * sx, y0 + r as i32 * sy);
                root.draw(&Rectangle::new([(x, y), (x + sx, y + sy)], col.filled()))
                    .map_err(&e)?;
            }
            if ri == 0 {
                root.draw_text(name, &small.color(&BLACK), (x0, top - 16))
                    .map_err(&e)?;
            }
        }
    }
    root.present().map_err(&e)?;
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
    let root = BitMapBackend::new(path, (560, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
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
        .map_err(&e)?
        .label("start scan")
        .legend(move |(x, y)| Circle::new((x, y), 3, gray.filled()));
    chart
        .draw_series(
            pts(truth)
                .into_iter()
                .map(|p| Circle::new(p, 3, RED.filled())),
        )
        .map_err(&e)?
        .label("true scan after the commands")
        .legend(|(x, y)| Circle::new((x, y), 3, RED.filled()));
    chart
        .draw_series(
            pts(predicted)
                .into_iter()
                .map(|p| Cross::new(p, 4, BLUE.stroke_width(2))),
        )
        .map_err(&e)?
        .label("predicted (certain rows only)")
        .legend(|(x, y)| Cross::new((x, y), 4, BLUE.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}
