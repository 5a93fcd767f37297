//! The planning benchmark against the true plan length L: one line per
//! series (a planner's success, its node count, …).

use super::{PlotError, canvas, init_font, perr};
use plotters::prelude::*;
use std::path::Path;

/// One line of [`against_length`]: a label and `(L, value)` points.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points, by increasing L.
    pub points: Vec<(usize, f64)>,
    /// Dashed (a second quantity of the same planner).
    pub dashed: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Lines against L; `log` draws the values on a log axis (values ≤ 0 are
/// drawn at the axis' bottom). Series with the same `label` prefix before
/// " (" share a colour.
pub fn against_length(
    path: &Path,
    title: &str,
    y_desc: &str,
    log: bool,
    series: &[Series],
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let root = BitMapBackend::new(path, canvas(path, 800, 500)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let lmax = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .max()
        .unwrap_or(1)
        .max(1);
    let vals = series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let vmax = vals.clone().fold(1.0f64, f64::max);
    let vmin = vals.filter(|&v| v > 0.0).fold(vmax, f64::min);
    let mut builder = ChartBuilder::on(&root);
    let chart = builder
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    let colour_of = |label: &str| {
        let key = label.split(" (").next().unwrap_or(label);
        let mut keys: Vec<&str> = series
            .iter()
            .map(|s| s.label.split(" (").next().unwrap_or(&s.label))
            .collect();
        keys.dedup();
        PALETTE[keys.iter().position(|k| *k == key).unwrap_or(0) % PALETTE.len()]
    };
    macro_rules! draw {
        ($chart:expr, $fix:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc("true plan length L")
                .y_desc(y_desc)
                .draw()
                .map_err(&e)?;
            for s in series {
                let c = colour_of(&s.label);
                let pts: Vec<(f64, f64)> =
                    s.points.iter().map(|&(l, v)| (l as f64, $fix(v))).collect();
                let style = if s.dashed {
                    c.stroke_width(2)
                } else {
                    c.stroke_width(3)
                };
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                        .map_err(&e)?
                        .label(&s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), style))
                        .map_err(&e)?
                        .label(&s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                        });
                }
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                    .map_err(&e)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .draw()
                .map_err(&e)?;
        }};
    }
    let xr = 0.5f64..lmax as f64 + 0.5;
    if log {
        let lo = (vmin / 2.0).max(1e-3);
        let c = chart
            .build_cartesian_2d(xr, (lo..vmax * 2.0).log_scale())
            .map_err(&e)?;
        draw!(c, |v: f64| v.max(lo));
    } else {
        let c = chart
            .build_cartesian_2d(xr, 0.0f64..1.05f64.max(vmax * 1.05))
            .map_err(&e)?;
        draw!(c, |v: f64| v);
    }
    root.present().map_err(&e)?;
    Ok(())
}
