//! The learned diffeomorphisms shown by their effect on a template image
//! (the paper's Figs. 5–7), optionally with uncertain cells grayed.

use super::{PlotError, canvas, draw_title_fit, init_font, panel_axes, perr, text_width};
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

/// Where each command's panel goes in the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct GridLayout {
    /// Rows of panels.
    pub rows: usize,
    /// Columns of panels.
    pub cols: usize,
    /// Per command, its (row, column) of panels.
    pub cell: Vec<(usize, usize)>,
    /// Whether panels are placed by value: rows by `u[0]` (largest on
    /// top), columns by `u[1]` (smallest on the left); otherwise in
    /// alphabet order, row by row.
    pub by_value: bool,
}

/// The layout of any alphabet: by value when the distinct values of
/// `u[0]` × `u[1]` make a grid that is at least half full (and at most 8
/// columns), otherwise in alphabet order on a near-square grid. Distinct
/// commands never share a cell.
pub fn grid_layout(alphabet: &[[f64; 2]]) -> GridLayout {
    let distinct = |k: usize, desc: bool| {
        let mut v: Vec<f64> = alphabet.iter().map(|u| u[k]).collect();
        v.sort_by(|a, b| if desc { b.total_cmp(a) } else { a.total_cmp(b) });
        v.dedup();
        v
    };
    let (rv, cv) = (distinct(0, true), distinct(1, false));
    let n = alphabet.len();
    let unique = {
        let mut u: Vec<[u64; 2]> = alphabet.iter().map(|u| u.map(f64::to_bits)).collect();
        u.sort_unstable();
        u.dedup();
        u.len() == n
    };
    if unique && cv.len() <= 8 && rv.len() * cv.len() <= 2 * n {
        let pos = |v: &[f64], x: f64| v.iter().position(|&y| y == x).unwrap_or(0);
        return GridLayout {
            rows: rv.len(),
            cols: cv.len(),
            cell: alphabet
                .iter()
                .map(|u| (pos(&rv, u[0]), pos(&cv, u[1])))
                .collect(),
            by_value: true,
        };
    }
    let cols = (n as f64).sqrt().ceil().max(1.0) as usize;
    GridLayout {
        rows: n.div_ceil(cols),
        cols,
        cell: (0..n).map(|j| (j / cols, j % cols)).collect(),
        by_value: false,
    }
}

/// The pixel box `[x0, y0, x1, y1]` of every command's panel with its
/// label below (`label_h` pixels), for panels `pw × ph` and labels at most
/// `label_w` wide, `gap` apart, starting at `(left, top)`.
pub fn panel_boxes(
    layout: &GridLayout,
    (pw, ph): (i32, i32),
    (label_w, label_h): (i32, i32),
    (left, top, gap): (i32, i32, i32),
) -> Vec<[i32; 4]> {
    let (sx, sy) = (pw.max(label_w) + gap, ph + label_h + gap);
    layout
        .cell
        .iter()
        .map(|&(r, c)| {
            let (x, y) = (left + c as i32 * sx, top + r as i32 * sy);
            [x, y, x + pw.max(label_w), y + ph + label_h]
        })
        .collect()
}

/// How uncertain cells are shown: blended toward gray in proportion to Γ
/// up to `gamma_ref`, and at or beyond it fully gray and hatched.
#[derive(Clone, Copy, Debug)]
pub struct Shade {
    /// The Γ at which a cell counts as uncertain.
    pub gamma_ref: f32,
    /// What `gamma_ref` is, for the legend.
    pub meaning: &'static str,
}

/// The colour of pixel `(x, y)` of a cell of colour `c` with uncertainty
/// `g` under `shade`: a desaturated blend below the reference, a gray
/// hatch at or beyond it.
fn shaded(c: RGBColor, g: f32, shade: Shade, (x, y): (i32, i32)) -> RGBColor {
    let t = if g.is_finite() {
        g / shade.gamma_ref
    } else {
        1.0
    };
    if t >= 1.0 {
        return if (x + y).rem_euclid(4) == 0 {
            RGBColor(80, 80, 80)
        } else {
            RGBColor(200, 200, 200)
        };
    }
    let t = 0.85 * t.max(0.0) as f64;
    let lum = 0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64;
    let mix = |a: u8| ((a as f64) * (1.0 - t) + (0.5 * lum + 100.0) * t) as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// What a map figure shows besides the maps.
pub struct MapAxes<'a> {
    /// The command axes' names, `u[0]` and `u[1]`.
    pub commands: [&'a str; 2],
    /// What a panel's rows and columns are (e.g. "direction", "range cell,
    /// near → far").
    pub domain: [&'a str; 2],
}

/// The learned maps of any alphabet, each shown by its effect on the
/// template (`out[i] = template[φ(i)]`) and laid out by [`grid_layout`].
/// With `shade`, uncertain cells are grayed and hatched (see [`Shade`]),
/// a legend says how, and each label gives the uncertain fraction.
pub fn diffeo_grid(
    path: &Path,
    title: &str,
    maps: &[Diffeo],
    alphabet: &[[f64; 2]],
    axes: &MapAxes,
    shade: Option<Shade>,
) -> Result<(), PlotError> {
    init_font();
    let e = perr(path);
    let Some(first) = maps.first() else {
        return Ok(());
    };
    let d = first.domain();
    let (rows, cols) = (d.rows.len, d.cols.len);
    let (sx, sy) = if rows == 1 {
        ((240 / cols).max(1) as i32, 28)
    } else {
        let s = (240 / rows.max(cols)).max(1) as i32;
        (s, s)
    };
    let (pw, ph) = (cols as i32 * sx, rows as i32 * sy);
    let labels: Vec<String> = maps
        .iter()
        .zip(alphabet)
        .map(|(m, u)| panel_label(m, u, shade))
        .collect();
    let label_w = labels.iter().map(|l| text_width(l, 13)).max().unwrap_or(0);
    let layout = grid_layout(alphabet);
    let (left, top, gap) = (40, 96, 30);
    let boxes = panel_boxes(&layout, (pw, ph), (label_w, 30), (left, top, gap));
    let notes = notes(&layout, axes, shade);
    let content_w = boxes.iter().map(|b| b[2]).max().unwrap_or(left) + 20;
    let text_w = notes.iter().map(|n| text_width(n, 13)).max().unwrap_or(0) + 20;
    let w = content_w.max(text_w).max(text_width(title, 18) + 20);
    let legend_h = if shade.is_some() { 40 } else { 0 };
    let h = boxes.iter().map(|b| b[3]).max().unwrap_or(top) + 20 + legend_h;
    let root = BitMapBackend::new(path, canvas(path, w as i64, h as i64)?).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    draw_title_fit(&root, title, 18, (10, 10), w - 20).map_err(&e)?;
    let small = ("sans-serif", 13).into_font();
    for (k, n) in notes.iter().enumerate() {
        root.draw_text(n, &small.color(&BLACK), (10, 36 + 17 * k as i32))
            .map_err(&e)?;
    }
    let tpl = template(d);
    for ((m, b), l) in maps.iter().zip(&boxes).zip(&labels) {
        let (x0, y0) = (b[0], b[1]);
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            let src = tpl[m.map()[i] as usize];
            let col = RGBColor(src[0], src[1], src[2]);
            let (x, y) = (x0 + c as i32 * sx, y0 + r as i32 * sy);
            match shade {
                None => root
                    .draw(&Rectangle::new([(x, y), (x + sx, y + sy)], col.filled()))
                    .map_err(&e)?,
                Some(sh) => {
                    for py in y..y + sy {
                        for px in x..x + sx {
                            root.draw_pixel((px, py), &shaded(col, m.gamma()[i], sh, (px, py)))
                                .map_err(&e)?;
                        }
                    }
                }
            }
        }
        panel_axes(&root, (x0, y0), (pw, ph), (rows, cols)).map_err(&e)?;
        root.draw_text(l, &small.color(&BLACK), (x0, y0 + ph + 16))
            .map_err(&e)?;
    }
    if let Some(sh) = shade {
        shade_legend(&root, sh, (10, h - legend_h)).map_err(&e)?;
    }
    root.present().map_err(&e)?;
    Ok(())
}

/// A panel's label: the command, and with `shade` its uncertain fraction.
fn panel_label(m: &Diffeo, u: &[f64; 2], shade: Option<Shade>) -> String {
    let name = Command(*u).to_string();
    match shade {
        None => name,
        Some(sh) => {
            let g = m.gamma();
            let n = g.iter().filter(|&&x| !(x < sh.gamma_ref)).count();
            format!(
                "{name}: {:.0} % uncertain",
                100.0 * n as f64 / g.len().max(1) as f64
            )
        }
    }
}

/// The lines under the title: how panels are placed and read.
fn notes(layout: &GridLayout, axes: &MapAxes, shade: Option<Shade>) -> Vec<String> {
    let mut v = vec![if layout.by_value {
        format!(
            "panel rows: u[0] = {}, largest on top; panel columns: u[1] = {}, smallest on the left",
            axes.commands[0], axes.commands[1]
        )
    } else {
        "panels in the order of the command alphabet".to_string()
    }];
    v.push(if axes.domain[0] == "–" {
        format!(
            "each panel: the template pulled back by φ, one strip of {}s (index below)",
            axes.domain[1]
        )
    } else {
        format!(
            "each panel: the template pulled back by φ; rows = {} (index at the left), columns = {} (index below)",
            axes.domain[0], axes.domain[1]
        )
    });
    if let Some(sh) = shade {
        v.push(format!(
            "uncertainty: grayer with larger Γ; hatched where Γ ≥ {} ({})",
            super::sig3(sh.gamma_ref),
            sh.meaning
        ));
    }
    v
}

/// Swatches: certain, half the reference Γ, uncertain.
fn shade_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    sh: Shade,
    (x, y): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let small = ("sans-serif", 13).into_font().color(&BLACK);
    let base = RGBColor(40, 170, 90);
    let mut cx = x;
    for (g, text) in [
        (0.0, "Γ = 0: certain".to_string()),
        (
            0.5 * sh.gamma_ref,
            format!("Γ = {}", super::sig3(0.5 * sh.gamma_ref)),
        ),
        (
            sh.gamma_ref,
            format!("Γ ≥ {}: uncertain", super::sig3(sh.gamma_ref)),
        ),
    ] {
        for py in y..y + 18 {
            for px in cx..cx + 28 {
                root.draw_pixel((px, py), &shaded(base, g, sh, (px, py)))?;
            }
        }
        root.draw(&Rectangle::new([(cx, y), (cx + 28, y + 18)], BLACK))?;
        root.draw_text(&text, &small, (cx + 34, y + 2))?;
        cx += 40 + text_width(&text, 13) + 20;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn overlap(a: &[i32; 4], b: &[i32; 4]) -> bool {
        a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
    }

    #[test]
    fn a_half_unit_alphabet_gets_a_panel_of_its_own_per_command() {
        let a = [[0.5, 0.0], [0.0, 0.0], [-0.5, 0.0], [0.0, 0.5], [0.0, -0.5]];
        let l = grid_layout(&a);
        assert!(l.by_value);
        assert_eq!((l.rows, l.cols), (3, 3));
        assert_eq!(l.cell[0], (0, 1)); // u[0] = +0.5 on top
        assert_eq!(l.cell[3], (1, 2)); // u[1] = +0.5 on the right
        let label_w = text_width("(-0.5, 0): 100 % uncertain", 13);
        let b = panel_boxes(&l, (60, 80), (label_w, 30), (40, 96, 30));
        for i in 0..b.len() {
            for j in i + 1..b.len() {
                assert!(!overlap(&b[i], &b[j]), "{i} {j}: {:?} {:?}", b[i], b[j]);
            }
        }
    }

    #[test]
    fn any_alphabet_is_laid_out_without_sharing_cells() {
        let canonical: Vec<[f64; 2]> = (-1..=1)
            .flat_map(|a| (-1..=1).map(move |b| [a as f64, b as f64]))
            .collect();
        let scattered: Vec<[f64; 2]> = (0..11).map(|k| [k as f64 * 0.3, -(k as f64)]).collect();
        for a in [canonical, scattered, vec![[1.0, 0.0]]] {
            let l = grid_layout(&a);
            let mut cells = l.cell.clone();
            cells.sort_unstable();
            cells.dedup();
            assert_eq!(cells.len(), a.len());
            assert!(cells.iter().all(|&(r, c)| r < l.rows && c < l.cols));
        }
        assert!(
            !grid_layout(&(0..11).map(|k| [k as f64, -(k as f64)]).collect::<Vec<_>>()).by_value
        );
    }
}
