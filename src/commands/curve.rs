//! `diffeolab curve`: an experiment over a grid of up to two axes × seeds.

use super::args::CurveArgs;
use super::{bar, load, single};
use anyhow::{Result, bail};
use diffeolab::experiment::curve::{self, Axis, Grid};
use diffeolab::experiment::curve_output::{self, CurveSummary};
use diffeolab::experiment::outdir::{Kind, OutDir};
use std::path::PathBuf;
use std::time::Instant;

/// Run the grid of `a` and write curve.json, curve.csv, curve.md and
/// curve.png.
pub fn curve(a: CurveArgs) -> Result<bool> {
    let mut axes = Vec::new();
    if let Some(d) = &a.durations {
        axes.push(Axis::durations(d)?);
    }
    for given in &a.axes {
        axes.push(Axis::parse("--axis", given)?);
    }
    let grid = Grid::new(axes, curve::parse_seeds(&a.seeds)?)?;
    let set = &a.overrides.set;
    let mut jobs = Vec::new();
    let mut name = String::new();
    for cell in grid.cells() {
        let mut flags = set.clone();
        flags.extend(grid.sets(&cell));
        for &seed in &grid.seeds {
            let exp = single(load(&a.experiment, Some(seed), &flags)?, &a.experiment)?;
            if exp.real.is_some() && grid.seeds.len() > 1 {
                bail!(
                    "{}: a real log gives the same run at every seed; give one seed (--seeds 1)",
                    a.experiment.display()
                );
            }
            name.clone_from(&exp.name);
            jobs.push(exp);
        }
    }
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(format!("curve-{name}")));
    let outdir =
        OutDir::prepare_apart(&dir, Kind::Curve, &[("the experiment file", &a.experiment)])?;
    let pb = bar(curve::total_frames(&jobs), a.quiet, &name);
    let t = Instant::now();
    let records = curve::run_all(&jobs, &|k| pb.inc(k));
    pb.finish_and_clear();
    let failed = records.iter().filter(|r| r.error.is_some()).count();
    let cells = curve::cells(&grid, records);
    let file = a.experiment.display().to_string();
    let summary = CurveSummary::new(&name, &file, set, &grid, cells);
    curve_output::write(outdir.path(), &summary)?;
    outdir.commit()?;
    for c in &summary.cells {
        eprintln!(
            "  {:<28} matched {}/{}  relative error {}",
            c.values.join(", "),
            c.matched,
            c.seeds.len(),
            c.relative_error_mean
                .map_or("–".into(), |x| format!("{x:.3}"))
        );
    }
    if failed > 0 {
        eprintln!("{failed} run(s) failed (see curve.md)");
    }
    eprintln!(
        "{name}: {} runs in {:.1} s; results in {}",
        jobs.len(),
        t.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(true)
}
