//! Heat maps of the command tables (D_cmd, A_cmd).

use super::{PlotError, canvas, draw_title, init_font, perr, viridis};
use plotters::prelude::*;
use std::path::Path;

/// A labelled heat map of a square table, with the value in every cell
/// and a colour bar; the diagonal is gray (outside the colour scale) with
/// its value, as in the CSV files.
pub fn heatmap(
    path: &Path,
    title: &str,
    labels: &[String],
    m: &[Vec<f64>],
    legend: &str,
) -> Result<(), PlotError> {
    init_font();
    let n = labels.len();
    let e = perr(path);
    let cell = 64u32;
    let (left, top) = (110u32, 60u32);
    let bar = 90u32;
    let w = (left + cell * n as u32 + bar + 20).max(super::text_width(title, 22) as u32 + 20);
    let h = top + cell * n as u32 + 90;
    let root = BitMapBackend::new(path, canvas(path, (w) as i64, (h) as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let vals: Vec<f64> = (0..n)
        .flat_map(|j| (0..n).filter(move |&k| k != j).map(move |k| (j, k)))
        .map(|(j, k)| m[j][k])
        .collect();
    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min).min(0.0);
    let hi = vals.iter().cloned().fold(0.0, f64::max);
    draw_title(&root, title, 22, (10, 12)).map_err(&e)?;
    let small = ("sans-serif", 14).into_font();
    for j in 0..n {
        for k in 0..n {
            let x0 = (left + cell * k as u32) as i32;
            let y0 = (top + cell * j as u32) as i32;
            let rect = [(x0, y0), (x0 + cell as i32 - 1, y0 + cell as i32 - 1)];
            if j == k {
                root.draw(&Rectangle::new(rect, RGBColor(235, 235, 235).filled()))
                    .map_err(&e)?;
                // The diagonal is outside the colour scale (D_cmd's is 0,
                // A_cmd's the map against its own inverse), shown as a value.
                root.draw_text(
                    &format!("{:.2}", m[j][k]),
                    &small.color(&RGBColor(90, 90, 90)),
                    (x0 + 14, y0 + 24),
                )
                .map_err(&e)?;
                continue;
            }
            let c = viridis(m[j][k], lo, hi);
            root.draw(&Rectangle::new(rect, c.filled())).map_err(&e)?;
            let light = (c.0 as u32 + c.1 as u32 + c.2 as u32) > 380;
            let tc = if light { BLACK } else { WHITE };
            root.draw_text(
                &format!("{:.2}", m[j][k]),
                &small.color(&tc),
                (x0 + 14, y0 + 24),
            )
            .map_err(&e)?;
        }
        let y = (top + cell * j as u32 + 24) as i32;
        root.draw_text(&labels[j], &small.color(&BLACK), (10, y))
            .map_err(&e)?;
    }
    for (k, l) in labels.iter().enumerate() {
        let x = (left + cell * k as u32 + 4) as i32;
        root.draw_text(
            l,
            &small.color(&BLACK),
            (x, (top + cell * n as u32 + 8) as i32),
        )
        .map_err(&e)?;
    }
    root.draw_text(
        "command u_k",
        &small.color(&BLACK),
        (
            (left + cell * n as u32 / 2 - 40) as i32,
            (top + cell * n as u32 + 34) as i32,
        ),
    )
    .map_err(&e)?;
    root.draw_text("command u_j", &small.color(&BLACK), (10, top as i32 - 22))
        .map_err(&e)?;
    let bx = (left + cell * n as u32 + 20) as i32;
    colour_bar(
        path,
        &root,
        (bx, top as i32),
        cell as i32 * n as i32,
        [lo, hi],
        legend,
    )?;
    root.present().map_err(&e)?;
    Ok(())
}

/// The colour bar of a heat map: `bh` pixels high at `(bx, top)`, from
/// `hi` (top) to `lo`, with its legend below.
pub(super) fn colour_bar(
    path: &Path,
    root: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    (bx, top): (i32, i32),
    bh: i32,
    [lo, hi]: [f64; 2],
    legend: &str,
) -> Result<(), PlotError> {
    let e = perr(path);
    let small = ("sans-serif", 14).into_font();
    for y in 0..bh {
        let v = hi - (hi - lo) * y as f64 / bh as f64;
        root.draw(&Rectangle::new(
            [(bx, top + y), (bx + 18, top + y + 1)],
            viridis(v, lo, hi).filled(),
        ))
        .map_err(&e)?;
    }
    root.draw_text(&format!("{hi:.2}"), &small.color(&BLACK), (bx + 22, top))
        .map_err(&e)?;
    root.draw_text(
        &format!("{lo:.2}"),
        &small.color(&BLACK),
        (bx + 22, top + bh - 14),
    )
    .map_err(&e)?;
    root.draw_text(legend, &small.color(&BLACK), (bx - 10, top + bh + 8))
        .map_err(&e)?;
    Ok(())
}
