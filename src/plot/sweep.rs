//! A sweep at a glance: rank correlations per variant.

use super::{PlotError, canvas, init_font, perr};
use plotters::prelude::*;
use std::path::Path;

/// One variant of [`sweep_bars`].
pub struct SweepRow {
    /// Variant name.
    pub label: String,
    /// Rank correlation of D_cmd with the base run's.
    pub rank_distance: Option<f64>,
    /// Rank correlation of A_cmd with the base run's.
    pub rank_anti_distance: Option<f64>,
    /// Whether the structure was preserved.
    pub preserved: bool,
    /// Whether the variant is a negative control.
    pub control: bool,
}

/// A sweep at a glance: per variant, the rank correlations of its D_cmd and
/// A_cmd with the base run's, and whether the structure was preserved.
pub fn sweep_bars(path: &Path, title: &str, rows: &[SweepRow]) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let n = rows.len().max(1);
    let (w, h) = (900u32, 110 + 34 * n as u32);
    let root = BitMapBackend::new(path, canvas(path, (w) as i64, (h) as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (names, right) = root.split_horizontally(230);
    let mut chart = ChartBuilder::on(&right)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(0)
        .build_cartesian_2d(-1.0f64..1.0f64, 0.0f64..n as f64)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_y_axis()
        .x_desc("Spearman rank correlation with the base run")
        .draw()
        .map_err(&e)?;
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(255, 127, 14);
    let y_of = |i: usize| (n - 1 - i) as f64;
    for (k, (color, name)) in [(blue, "D_cmd"), (orange, "A_cmd")].into_iter().enumerate() {
        let bars = rows.iter().enumerate().filter_map(|(i, r)| {
            let v = if k == 0 {
                r.rank_distance
            } else {
                r.rank_anti_distance
            }?;
            let y0 = y_of(i) + 0.12 + 0.38 * (1 - k) as f64;
            Some(Rectangle::new([(0.0, y0), (v, y0 + 0.36)], color.filled()))
        });
        chart
            .draw_series(bars)
            .map_err(&e)?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (0.0, n as f64)],
            BLACK.stroke_width(1),
        )))
        .map_err(&e)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(&e)?;
    let green = RGBColor(0, 130, 60);
    let red = RGBColor(200, 30, 30);
    for (i, r) in rows.iter().enumerate() {
        let (_, py) = chart.backend_coord(&(-1.0, y_of(i) + 0.5));
        let status = match (r.preserved, r.control) {
            (true, false) => ("preserved", green),
            (false, false) => ("BROKEN", red),
            (true, true) => ("control: preserved", RGBColor(150, 100, 0)),
            (false, true) => ("control: broken", RGBColor(90, 90, 90)),
        };
        names
            .draw_text(
                &r.label,
                &("sans-serif", 15).into_font().color(&BLACK),
                (8, py - 16),
            )
            .map_err(&e)?;
        names
            .draw_text(
                status.0,
                &("sans-serif", 13).into_font().color(&status.1),
                (8, py + 1),
            )
            .map_err(&e)?;
    }
    root.present().map_err(&e)?;
    Ok(())
}
