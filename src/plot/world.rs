//! The world (obstacles, arena) and the robot's trajectory.

use super::{PlotError, axis, canvas, init_font, perr};
use plotters::prelude::*;
use std::path::Path;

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
