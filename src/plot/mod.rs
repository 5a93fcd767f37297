//! Plots for people: heat maps of the tables, the learned diffeomorphisms
//! shown by their effect on a template image (the paper's Figs. 5–7), a
//! scan with its population code, and the world with the trajectory.
//! One file per kind of plot; this module holds what they share (font,
//! titles, colour map, axis and image-size checks, [`PlotError`]).
//!
//! Text is rendered from the DejaVu Sans font shipped in `assets/fonts/`,
//! so no system font library is needed.

mod curve;
mod heatmap;
mod maps;
mod plan;
mod prediction;
mod scan;
mod sweep;
mod world;

pub use curve::{CurvePoint, curve_grid, curve_lines};
pub use heatmap::heatmap;
pub use maps::{GridLayout, MapAxes, Shade, diffeo_grid, grid_layout, panel_boxes, template};
pub use plan::{Series, against_length};
pub use prediction::{PredictionRow, prediction_grid, scan_prediction};
pub use scan::{observation, scan_and_popcode};
pub use sweep::{SweepRow, sweep_bars};
pub use world::world_trajectory;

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
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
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

/// `v` to 3 significant digits, for legends.
fn sig3(v: f32) -> String {
    crate::experiment::output::sig(v as f64, 3)
}

/// The width in pixels of `text` at font `size` (an estimate of 0.6 em a
/// character if the font cannot measure it).
fn text_width(text: &str, size: u32) -> i32 {
    init_font();
    ("sans-serif", size).into_font().box_size(text).map_or(
        (text.chars().count() as f64 * size as f64 * 0.6) as i32,
        |b| b.0 as i32,
    )
}

/// The largest font size ≤ `size` (and ≥ 10) at which `text` fits in
/// `width` pixels.
fn fit_size(text: &str, size: u32, width: i32) -> u32 {
    (10..=size)
        .rev()
        .find(|&s| text_width(text, s) <= width)
        .unwrap_or(10)
}

/// A bold title that fits `width` pixels from `pos` (the font shrinks to
/// fit; canvases are sized with [`text_width`] so that it rarely must).
fn draw_title_fit<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    size: u32,
    pos: (i32, i32),
    width: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    draw_title(root, title, fit_size(title, size, width), pos)
}

/// A thin frame around a panel at `(x0, y0)` of `pw × ph` pixels showing a
/// `rows × cols` domain, with ticks and cell indices at both ends of each
/// axis (rows on the left, columns below), so every panel can be read on
/// its own.
fn panel_axes<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    (x0, y0): (i32, i32),
    (pw, ph): (i32, i32),
    (rows, cols): (usize, usize),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 10).into_font().color(&BLACK);
    let frame = RGBColor(90, 90, 90);
    root.draw(&Rectangle::new(
        [(x0 - 1, y0 - 1), (x0 + pw, y0 + ph)],
        frame,
    ))?;
    if rows > 1 {
        for (r, y) in [(0, y0), (rows - 1, y0 + ph - 1)] {
            root.draw(&PathElement::new([(x0 - 4, y), (x0 - 1, y)], frame))?;
            let t = r.to_string();
            let tw = text_width(&t, 10);
            root.draw_text(&t, &font, (x0 - 5 - tw, y - 5))?;
        }
    }
    for (c, x) in [(0, x0), (cols - 1, x0 + pw - 1)] {
        root.draw(&PathElement::new([(x, y0 + ph), (x, y0 + ph + 3)], frame))?;
        let t = c.to_string();
        let tw = if c == 0 { 0 } else { text_width(&t, 10) };
        root.draw_text(&t, &font, (x - tw / 2, y0 + ph + 4))?;
    }
    Ok(())
}

/// The colour of `v` on [lo, hi]; grey where that has no answer (a
/// non-finite value or scale), which the colour map itself cannot take.
fn viridis(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    if t.is_nan() {
        return RGBColor(128, 128, 128);
    }
    ViridisRGB::get_color_normalized(t as f32, 0.0, 1.0)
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
        for (v, lo, hi) in [(f64::NAN, 0.0, 1.0), (f64::INFINITY, 0.0, f64::INFINITY)] {
            assert_eq!(viridis(v, lo, hi), RGBColor(128, 128, 128));
        }
        assert_eq!(viridis(f64::INFINITY, 0.0, 1.0), viridis(1.0, 0.0, 1.0));
        assert_eq!(canvas(&p, 640, 480).unwrap(), (640, 480));
        assert!(!p.exists(), "nothing is written on an error");
    }
}
