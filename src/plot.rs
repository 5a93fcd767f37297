//! Plots for people: heat maps of the tables, the learned diffeomorphisms
//! shown by their effect on a template image (the paper's Figs. 5–7), a
//! scan with its population code, and the world with the trajectory.
//!
//! Text is rendered from the DejaVu Sans font shipped in `assets/fonts/`,
//! so no system font library is needed.

use crate::command::Command;
use crate::diffeo::Diffeo;
use crate::domain::Domain;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;
use std::sync::Once;

/// A plotting error, with the file.
#[derive(Debug, thiserror::Error)]
#[error("plot {file}: {message}")]
pub struct PlotError {
    file: String,
    message: String,
}

static FONT: Once = Once::new();

fn init_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The shipped font is valid; a failure here is a build defect.
            plotters::style::register_font("sans-serif", style, bytes)
                .unwrap_or_else(|_| panic!("the bundled DejaVuSans.ttf is not a valid font"));
        }
    });
}

fn perr<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The largest axis extent plotted (metres or any unit): beyond it tick
/// computation and pixel conversion stop being meaningful.
pub const MAX_AXIS: f64 = 1e6;

/// An axis range `lo..hi`: finite, `lo < hi`, both within ±[`MAX_AXIS`];
/// anything else is an error, never a panic or an endless tick search.
fn axis(path: &Path, name: &str, lo: f64, hi: f64) -> Result<std::ops::Range<f64>, PlotError> {
    if lo.is_finite() && hi.is_finite() && lo < hi && lo >= -MAX_AXIS && hi <= MAX_AXIS {
        Ok(lo..hi)
    } else {
        Err(PlotError {
            file: path.display().to_string(),
            message: format!(
                "{name} axis [{lo}, {hi}] is not a finite increasing range within ±{MAX_AXIS:e}"
            ),
        })
    }
}

/// The largest image side drawn, pixels.
pub const MAX_PIXELS: i64 = 16_384;

/// An image size within [`MAX_PIXELS`] a side (a huge domain or arena is
/// an error, not a huge allocation).
fn canvas(path: &Path, w: i64, h: i64) -> Result<(u32, u32), PlotError> {
    if (1..=MAX_PIXELS).contains(&w) && (1..=MAX_PIXELS).contains(&h) {
        Ok((w as u32, h as u32))
    } else {
        Err(PlotError {
            file: path.display().to_string(),
            message: format!("a {w}×{h} pixel image is larger than {MAX_PIXELS} pixels a side"),
        })
    }
}

/// A bold title at `pos`.
fn draw_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    size: u32,
    pos: (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.draw_text(
        title,
        &("sans-serif", size)
            .into_font()
            .style(FontStyle::Bold)
            .color(&BLACK),
        pos,
    )
}

fn viridis(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    ViridisRGB::get_color_normalized(t as f32, 0.0, 1.0)
}

/// A labelled heat map of a square table, with the value in every cell
/// and a colour bar.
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
    let w = left + cell * n as u32 + bar + 20;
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
                root.draw_text("–", &small.color(&BLACK), (x0 + 26, y0 + 24))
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
    // colour bar
    let bx = (left + cell * n as u32 + 20) as i32;
    let bh = cell as i32 * n as i32;
    for y in 0..bh {
        let v = hi - (hi - lo) * y as f64 / bh as f64;
        root.draw(&Rectangle::new(
            [(bx, top as i32 + y), (bx + 18, top as i32 + y + 1)],
            viridis(v, lo, hi).filled(),
        ))
        .map_err(&e)?;
    }
    root.draw_text(
        &format!("{hi:.2}"),
        &small.color(&BLACK),
        (bx + 22, top as i32),
    )
    .map_err(&e)?;
    root.draw_text(
        &format!("{lo:.2}"),
        &small.color(&BLACK),
        (bx + 22, top as i32 + bh - 14),
    )
    .map_err(&e)?;
    root.draw_text(legend, &small.color(&BLACK), (bx - 10, top as i32 + bh + 8))
        .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// A template image on a domain, for showing a map by its effect: hue by
/// row, brightness by column, and a checker pattern (the paper uses Lena).
pub fn template(domain: Domain) -> Vec<[u8; 3]> {
    let (rows, cols) = (domain.rows.len, domain.cols.len);
    (0..domain.len())
        .map(|i| {
            let (r, c) = domain.coords(i);
            let h = r as f64 / rows as f64;
            let v = 0.35 + 0.65 * c as f64 / cols.max(1) as f64;
            let checker = ((r * 8 / rows.max(1)) + (c * 8 / cols.max(1))) % 2 == 0;
            let (cr, cg, cb) = hsv(h, if checker { 0.85 } else { 0.45 }, v);
            [cr, cg, cb]
        })
        .collect()
}

fn hsv(h: f64, s: f64, v: f64) -> (u8, u8, u8) {
    let i = (h * 6.0).floor();
    let f = h * 6.0 - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - f * s), v * (1.0 - (1.0 - f) * s));
    let (r, g, b) = match (i as i64).rem_euclid(6) {
        0 => (v, t, p),
        1 => (q, v, p),
        2 => (p, v, t),
        3 => (p, q, v),
        4 => (t, p, v),
        _ => (v, p, q),
    };
    ((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// The learned maps of a 3×3 alphabet, each shown by its effect on the
/// template (`out[i] = template[φ(i)]`), laid out by command: rows from
/// `u[0] = +1` (top) to `-1`, columns from `u[1] = -1` to `+1`. With
/// `shade_uncertain`, cells are blended toward gray by their Γ.
pub fn diffeo_grid(
    path: &Path,
    title: &str,
    maps: &[Diffeo],
    alphabet: &[[f64; 2]],
    axis_names: [&str; 2],
    shade_uncertain: bool,
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let Some(first) = maps.first() else {
        return Ok(());
    };
    let d = first.domain();
    let (rows, cols) = (d.rows.len, d.cols.len);
    let scale = (240 / rows.max(cols)).max(1) as i32;
    let (pw, ph) = (cols as i32 * scale, rows as i32 * scale);
    let (left, top, gap) = (70, 70, 36);
    let w = left + 3 * (pw + gap) + 10;
    let h = top + 3 * (ph + gap) + 50;
    let root = BitMapBackend::new(path, canvas(path, (w) as i64, (h) as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title(&root, title, 20, (10, 10)).map_err(&e)?;
    let small = ("sans-serif", 13).into_font();
    root.draw_text(
        &format!(
            "rows: u[0] = {} (+1 top);  columns: u[1] = {} (-1 left)",
            axis_names[0], axis_names[1]
        ),
        &small.color(&BLACK),
        (10, 36),
    )
    .map_err(&e)?;
    let tpl = template(d);
    let gmax = maps
        .iter()
        .flat_map(|m| m.gamma().iter().copied())
        .filter(|g| g.is_finite())
        .fold(0.0f32, f32::max)
        .max(1e-12);
    for (m, u) in maps.iter().zip(alphabet) {
        let gi = (1.0 - u[0]).round() as i32; // +1 → 0
        let gj = (u[1] + 1.0).round() as i32; // -1 → 0
        if !(0..3).contains(&gi) || !(0..3).contains(&gj) {
            continue;
        }
        let x0 = left + gj * (pw + gap);
        let y0 = top + gi * (ph + gap);
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            let src = tpl[m.map()[i] as usize];
            let mut col = RGBColor(src[0], src[1], src[2]);
            if shade_uncertain {
                let g = m.gamma()[i];
                let t = if g.is_finite() {
                    (g / gmax).clamp(0.0, 1.0) as f64
                } else {
                    1.0
                };
                let mix = |a: u8| ((a as f64) * (1.0 - t) + 128.0 * t) as u8;
                col = RGBColor(mix(col.0), mix(col.1), mix(col.2));
            }
            let x = x0 + c as i32 * scale;
            let y = y0 + r as i32 * scale;
            root.draw(&Rectangle::new(
                [(x, y), (x + scale, y + scale)],
                col.filled(),
            ))
            .map_err(&e)?;
        }
        root.draw_text(
            &Command(*u).to_string(),
            &small.color(&BLACK),
            (x0, y0 + ph + 4),
        )
        .map_err(&e)?;
    }
    root.draw_text(
        "each panel: rows = sensel (direction), columns = range",
        &small.color(&BLACK),
        (10, h - 24),
    )
    .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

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

/// The world (obstacles, arena) and the robot's trajectory.
pub fn world_trajectory(
    path: &Path,
    title: &str,
    arena: [f32; 2],
    obstacles: &[Vec<Vec<[f32; 2]>>],
    trajectory: &[[f32; 2]],
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let xs = axis(path, "x", 0.0, arena[0] as f64)?;
    let ys = axis(path, "y", 0.0, arena[1] as f64)?;
    let scale = 600.0 / arena[0].max(arena[1]) as f64;
    let w = (arena[0] as f64 * scale) as u32 + 90;
    let h = (arena[1] as f64 * scale) as u32 + 90;
    let root = BitMapBackend::new(path, canvas(path, (w) as i64, (h) as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(46)
        .build_cartesian_2d(xs, ys)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(&e)?;
    let gray = RGBColor(120, 120, 120);
    for (k, o) in obstacles.iter().enumerate() {
        let s = chart
            .draw_series(o.iter().map(|part| {
                Polygon::new(
                    part.iter()
                        .map(|p| (p[0] as f64, p[1] as f64))
                        .collect::<Vec<_>>(),
                    gray.filled(),
                )
            }))
            .map_err(&e)?;
        if k == 0 {
            s.label("obstacles")
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 10, y + 4)], gray.filled()));
        }
    }
    let step = (trajectory.len() / 4000).max(1);
    chart
        .draw_series(LineSeries::new(
            trajectory
                .iter()
                .step_by(step)
                .map(|p| (p[0] as f64, p[1] as f64)),
            BLUE.mix(0.6).stroke_width(1),
        ))
        .map_err(&e)?
        .label("trajectory")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLUE));
    if let Some(p) = trajectory.first() {
        chart
            .draw_series(std::iter::once(Circle::new(
                (p[0] as f64, p[1] as f64),
                5,
                GREEN.filled(),
            )))
            .map_err(&e)?
            .label("start")
            .legend(|(x, y)| Circle::new((x, y), 4, GREEN.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_axes_and_images_are_errors() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.png");
        let e = world_trajectory(&p, "w", [f32::INFINITY, 1.0], &[], &[]).unwrap_err();
        assert!(e.to_string().contains("x axis [0, inf]"), "{e}");
        let e = scan_prediction(&p, "s", &[0.0], &[None], &[None], &[None], 1e30).unwrap_err();
        assert!(e.to_string().contains("scan axis"), "{e}");
        let e = scan_prediction(&p, "s", &[0.0], &[None], &[None], &[None], f32::NAN).unwrap_err();
        assert!(e.to_string().contains("scan axis"), "{e}");
        assert!(canvas(&p, 100_000, 10).is_err());
        assert_eq!(canvas(&p, 640, 480).unwrap(), (640, 480));
        assert!(!p.exists(), "nothing is written on an error");
    }
}
