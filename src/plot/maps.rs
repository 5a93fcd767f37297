//! The learned diffeomorphisms shown by their effect on a template image
//! (the paper's Figs. 5–7), optionally with uncertain cells grayed.

use super::{PlotError, canvas, draw_title, init_font, perr};
use crate::command::Command;
use crate::diffeo::Diffeo;
use crate::domain::Domain;
use plotters::prelude::*;
use std::path::Path;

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
