//! A sample observation: a range scan beside its population code, or any
//! observation as an image.

use super::{PlotError, axis, canvas, init_font, perr, viridis};
use crate::domain::Domain;
use plotters::prelude::*;
use std::path::Path;

/// A range scan drawn in the plane beside its population code.
pub fn scan_and_popcode(
    path: &Path,
    title: &str,
    readings: &[f32],
    angles: &[f32],
    image: &[f32],
    domain: Domain,
    range: [f32; 2],
    scan_max: f32,
    code_axis: &str,
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let m = scan_max as f64;
    let xy = axis(path, "scan", -m, m)?;
    let code = axis(path, "code", range[0] as f64, range[1] as f64)?;
    let root = BitMapBackend::new(path, (980, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (l, r) = root.split_horizontally(470);
    let mut chart = ChartBuilder::on(&l)
        .caption(format!("{title}: scan (robot frame)"), ("sans-serif", 18))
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
    chart
        .draw_series(readings.iter().zip(angles).map(|(&rho, &a)| {
            Circle::new(
                ((rho * a.cos()) as f64, (rho * a.sin()) as f64),
                2,
                BLUE.filled(),
            )
        }))
        .map_err(&e)?
        .label("range readings")
        .legend(|(x, y)| Circle::new((x, y), 3, BLUE.filled()));
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (0.0, 0.0),
            6,
            RED.filled(),
        )))
        .map_err(&e)?
        .label("robot")
        .legend(|(x, y)| TriangleMarker::new((x, y), 4, RED.filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(&e)?;

    let (rows, cols) = (domain.rows.len, domain.cols.len);
    let mut chart = ChartBuilder::on(&r)
        .caption("population code", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(46)
        .build_cartesian_2d(code, 0.0..rows as f64)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(code_axis)
        .y_desc("row (sensel)")
        .draw()
        .map_err(&e)?;
    let w = (range[1] - range[0]) as f64 / cols as f64;
    let hi = image.iter().cloned().fold(0.0f32, f32::max).max(1e-12) as f64;
    chart
        .draw_series((0..domain.len()).map(|i| {
            let (rr, c) = domain.coords(i);
            let x = range[0] as f64 + c as f64 * w;
            Rectangle::new(
                [(x, rr as f64), (x + w, rr as f64 + 1.0)],
                viridis(image[i] as f64, 0.0, hi).filled(),
            )
        }))
        .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// An observation on its domain as an image (a 1D domain as a strip).
pub fn observation(
    path: &Path,
    title: &str,
    image: &[f32],
    domain: Domain,
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let (rows, cols) = (domain.rows.len, domain.cols.len);
    let sx = (480 / cols).max(1) as i32;
    let sy = if rows == 1 {
        60
    } else {
        (480 / rows).max(1) as i32
    };
    let (w, h) = (cols as i32 * sx + 40, rows as i32 * sy + 80);
    let root = BitMapBackend::new(path, canvas(path, (w.max(360)) as i64, (h) as i64)?)
        .into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    root.draw_text(
        title,
        &("sans-serif", 14).into_font().color(&BLACK),
        (10, 10),
    )
    .map_err(&e)?;
    let lo = image.iter().cloned().fold(f32::INFINITY, f32::min) as f64;
    let hi = image.iter().cloned().fold(f32::NEG_INFINITY, f32::max) as f64;
    for i in 0..domain.len() {
        let (r, c) = domain.coords(i);
        let (x, y) = (20 + c as i32 * sx, 40 + r as i32 * sy);
        root.draw(&Rectangle::new(
            [(x, y), (x + sx, y + sy)],
            viridis(image[i] as f64, lo, hi).filled(),
        ))
        .map_err(&e)?;
    }
    root.draw_text(
        &format!("colour: value, {lo:.2} (dark) to {hi:.2} (yellow)"),
        &("sans-serif", 12).into_font().color(&BLACK),
        (20, h - 24),
    )
    .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}
