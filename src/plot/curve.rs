//! Learning curves and grids (`diffeolab curve`): the fraction of seeds
//! whose structure matches and the relative prediction error against one
//! axis, or the match fraction as a heat map over two axes.

use super::heatmap::colour_bar;
use super::{PlotError, axis, canvas, draw_title_fit, init_font, perr, text_width, viridis};
use plotters::prelude::*;
use std::path::Path;

/// One cell of [`curve_lines`].
pub struct CurvePoint {
    /// Fraction of seeds whose structure matches.
    pub fraction: f64,
    /// Mean relative one-step prediction error, if measured.
    pub relative_error: Option<f64>,
}

/// Where each value goes on the x axis: its logarithm when the values are
/// positive numbers spanning a factor of 10 or more, the number itself
/// when they are numbers, its index otherwise; and whether it is a log.
fn positions(n: usize, numbers: Option<&[f64]>) -> (Vec<f64>, bool) {
    match numbers {
        Some(v) if !v.is_empty() => {
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            if lo > 0.0 && hi / lo >= 10.0 {
                (v.iter().map(|x| x.log10()).collect(), true)
            } else {
                (v.to_vec(), false)
            }
        }
        _ => ((0..n).map(|i| i as f64).collect(), false),
    }
}

/// The match fraction and the relative error against one axis, with a
/// tick labelled by each value (`labels`, placed at `numbers` when the
/// values are numbers).
pub fn curve_lines(
    path: &Path,
    title: &str,
    x_desc: &str,
    labels: &[String],
    numbers: Option<&[f64]>,
    points: &[CurvePoint],
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let (pos, log) = positions(labels.len(), numbers);
    let lo = pos.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = pos.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = if hi > lo { (hi - lo) * 0.06 } else { 1.0 };
    let ymax = points
        .iter()
        .filter_map(|p| p.relative_error)
        .fold(1.1f64, |m, v| m.max(v * 1.08))
        .min(super::MAX_AXIS);
    let (w, h) = (880, 540);
    let root = BitMapBackend::new(path, canvas(path, w, h)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title_fit(&root, title, 18, (12, 10), w as i32 - 24).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(14)
        .margin_top(40)
        .x_label_area_size(52)
        .y_label_area_size(60)
        .build_cartesian_2d(
            axis(path, "x", lo - pad, hi + pad)?,
            axis(path, "y", 0.0, ymax)?,
        )
        .map_err(&e)?;
    let desc = if log {
        format!("{x_desc} (log scale)")
    } else {
        x_desc.to_string()
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .x_desc(desc)
        .y_desc("fraction / ratio")
        .draw()
        .map_err(&e)?;
    let blue = RGBColor(31, 119, 180);
    let orange = RGBColor(255, 127, 14);
    let gray = RGBColor(120, 120, 120);
    let ones = [(lo - pad, 1.0), (hi + pad, 1.0)];
    chart
        .draw_series(DashedLineSeries::new(ones, 6, 5, gray.stroke_width(1)))
        .map_err(&e)?
        .label("1 = all seeds / no better than \"nothing changes\"")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], gray));
    let frac: Vec<(f64, f64)> = pos
        .iter()
        .zip(points)
        .map(|(&x, p)| (x, p.fraction))
        .collect();
    chart
        .draw_series(LineSeries::new(frac.clone(), blue.stroke_width(3)))
        .map_err(&e)?
        .label("structure matches (fraction of seeds)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(3)));
    chart
        .draw_series(frac.iter().map(|&p| Circle::new(p, 4, blue.filled())))
        .map_err(&e)?;
    let rel: Vec<(f64, f64)> = (pos.iter().zip(points))
        .filter_map(|(&x, p)| p.relative_error.map(|r| (x, r)))
        .collect();
    chart
        .draw_series(LineSeries::new(rel.clone(), orange.stroke_width(3)))
        .map_err(&e)?
        .label("one-step error / \"nothing changes\" (mean over seeds)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], orange.stroke_width(3)));
    chart
        .draw_series(
            rel.iter()
                .map(|&p| TriangleMarker::new(p, 5, orange.filled())),
        )
        .map_err(&e)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(&e)?;
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    for (&x, l) in pos.iter().zip(labels) {
        let (px, py) = chart.backend_coord(&(x, 0.0));
        root.draw(&PathElement::new([(px, py), (px, py + 5)], BLACK))
            .map_err(&e)?;
        root.draw_text(l, &font, (px - text_width(l, 13) / 2, py + 8))
            .map_err(&e)?;
    }
    root.present().map_err(&e)?;
    Ok(())
}

/// The match fraction over two axes: rows the first axis' values, columns
/// the second's; each cell coloured by its fraction (0 to 1) and labelled
/// with `counts` (matched/seeds).
pub fn curve_grid(
    path: &Path,
    title: &str,
    [(rows_desc, rows), (cols_desc, cols)]: [(String, &[String]); 2],
    fractions: &[f64],
    counts: &[String],
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let (cw, ch) = (90i64, 56i64);
    let row_w = rows.iter().map(|r| text_width(r, 14)).max().unwrap_or(0) as i64;
    let left = 30 + row_w.max(text_width(&rows_desc, 14) as i64 - 10);
    let top = 70i64;
    let n = [rows.len() as i64, cols.len() as i64];
    let w = (left + cw * n[1] + 150).max(text_width(title, 20) as i64 + 30);
    let h = top + ch * n[0] + 80;
    let root = BitMapBackend::new(path, canvas(path, w, h)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title_fit(&root, title, 20, (12, 10), w as i32 - 24).map_err(&e)?;
    let small = ("sans-serif", 14).into_font();
    root.draw_text(&rows_desc, &small.color(&BLACK), (10, top as i32 - 24))
        .map_err(&e)?;
    for (i, r) in rows.iter().enumerate() {
        let y = (top + ch * i as i64 + ch / 2 - 7) as i32;
        root.draw_text(r, &small.color(&BLACK), (10, y))
            .map_err(&e)?;
        for (j, c) in cols.iter().enumerate() {
            let k = i * cols.len() + j;
            let (x0, y0) = ((left + cw * j as i64) as i32, (top + ch * i as i64) as i32);
            let colour = viridis(fractions[k], 0.0, 1.0);
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cw as i32 - 2, y0 + ch as i32 - 2)],
                colour.filled(),
            ))
            .map_err(&e)?;
            let light = (colour.0 as u32 + colour.1 as u32 + colour.2 as u32) > 380;
            let tc = if light { BLACK } else { WHITE };
            let t = &counts[k];
            let tx = x0 + (cw as i32 - text_width(t, 14)) / 2;
            root.draw_text(t, &small.color(&tc), (tx, y0 + ch as i32 / 2 - 8))
                .map_err(&e)?;
            if i + 1 == rows.len() {
                let cx = x0 + (cw as i32 - text_width(c, 14)) / 2;
                root.draw_text(c, &small.color(&BLACK), (cx, y0 + ch as i32 + 6))
                    .map_err(&e)?;
            }
        }
    }
    let gx = (left + cw * n[1] / 2) as i32 - text_width(&cols_desc, 14) / 2;
    root.draw_text(
        &cols_desc,
        &small.color(&BLACK),
        (gx, (top + ch * n[0] + 32) as i32),
    )
    .map_err(&e)?;
    let bx = (left + cw * n[1] + 24) as i32;
    colour_bar(
        path,
        &root,
        (bx, top as i32),
        (ch * n[0]) as i32,
        [0.0, 1.0],
        "matched fraction",
    )?;
    root.present().map_err(&e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_go_on_a_log_axis_and_words_by_index() {
        let (p, log) = positions(3, Some(&[60.0, 300.0, 1200.0]));
        assert!(log);
        assert!((p[1] - 300f64.log10()).abs() < 1e-12);
        assert_eq!(positions(2, Some(&[0.0, 2.0])), (vec![0.0, 2.0], false));
        assert_eq!(positions(2, None), (vec![0.0, 1.0], false));
    }

    #[test]
    fn both_plots_are_written() {
        let d = tempfile::tempdir().unwrap();
        let pts = [
            CurvePoint {
                fraction: 0.2,
                relative_error: Some(0.9),
            },
            CurvePoint {
                fraction: 1.0,
                relative_error: None,
            },
        ];
        let labels = ["60".to_string(), "1200".to_string()];
        let p = d.path().join("l.png");
        curve_lines(&p, "t", "x", &labels, Some(&[60.0, 1200.0]), &pts).unwrap();
        assert!(p.metadata().unwrap().len() > 1000);
        let g = d.path().join("g.png");
        let cols = ["a".to_string(), "b".to_string()];
        curve_grid(
            &g,
            "t",
            [("rows".into(), &labels), ("cols".into(), &cols)],
            &[0.0, 0.5, 1.0, 0.25],
            &["0/4", "2/4", "4/4", "1/4"].map(String::from),
        )
        .unwrap();
        assert!(g.metadata().unwrap().len() > 1000);
    }
}
