//! `diffeolab sweep`: an experiment under nuisances.

use super::bar;
use anyhow::Result;
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::{sweep, sweep_output};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Run the sweep file `path` into `out` [default: results/<sweep name>/];
/// false when `check` and some nuisance broke the structure.
pub fn sweep(
    path: &Path,
    set: &[String],
    out: Option<PathBuf>,
    seed: Option<u64>,
    quiet: bool,
    check: bool,
) -> Result<bool> {
    let sw = sweep::load_sweep_set(path, seed, set)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&sw.name));
    let outdir = OutDir::prepare(&dir, Kind::Sweep)?;
    let pb = bar(sweep::total_frames(&sw), quiet, &sw.name);
    let t = Instant::now();
    let o = sweep::run(&sw, &|k| pb.inc(k))?;
    pb.finish_and_clear();
    let summary = sweep_output::write(outdir.path(), &sw, &o)?;
    outdir.commit()?;
    let ok = summary.all_nuisances_preserved;
    for v in &summary.variants {
        eprintln!("  {:<24} {:<12} preserved: {}", v.name, v.kind, v.preserved);
    }
    eprintln!(
        "{}: {} ({} variants, {:.1} s); results in {}",
        sw.name,
        if ok {
            "every nuisance preserves the structure"
        } else {
            "some nuisance does NOT preserve the structure"
        },
        summary.variants.len(),
        t.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(ok || !check)
}
