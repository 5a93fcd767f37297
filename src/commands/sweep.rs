//! `diffeolab sweep`: an experiment under nuisances.

use super::args::SweepArgs;
use super::bar;
use anyhow::{Result, bail};
use diffeolab::experiment::outdir::{Kind, OutDir};
use diffeolab::experiment::{sweep, sweep_output};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `diffeolab sweep`: run a sweep file (or one shard of it), or merge
/// shards.
pub fn sweep(a: SweepArgs) -> Result<bool> {
    if !a.merge.is_empty() {
        let Some(out) = a.out else {
            bail!("--merge needs --out DIR: where the merged sweep goes");
        };
        return merge(&a.merge, &out, a.check);
    }
    let path = a.sweep.as_deref().expect("clap requires a sweep file");
    diffeolab::config::kind::expect_sweep(path)?;
    let sw = sweep::load_sweep_set(path, a.seed, &a.overrides.set)?;
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("results").join(&sw.name));
    let outdir = OutDir::prepare_apart(&dir, Kind::Sweep, &[("the sweep file", path)])?;
    let pb = bar(sweep::total_frames(&sw), a.quiet, &sw.name);
    let t = Instant::now();
    let o = sweep::run_some(&sw, a.shard, &|k| pb.inc(k))?;
    pb.finish_and_clear();
    if let Some(shard) = a.shard {
        let f = sweep::shard::shard_file(&sw, shard, &o)?;
        let p = outdir.path().join(sweep::shard::SHARD_FILE);
        std::fs::write(&p, serde_json::to_string_pretty(&f)? + "\n")?;
        outdir.commit()?;
        eprintln!(
            "{}: shard {shard}: the base and {} of {} variants; results in {} (merge with `sweep --merge`)",
            sw.name,
            o.variants.len(),
            sw.variants.len(),
            dir.display()
        );
        return Ok(true);
    }
    report(&sw, &o, &dir, outdir, t, a.check)
}

/// Merge the shard directories `dirs` into `out`.
fn merge(dirs: &[PathBuf], out: &Path, check: bool) -> Result<bool> {
    let inputs: Vec<(&str, &Path)> = dirs.iter().map(|d| ("--merge", d.as_path())).collect();
    let outdir = OutDir::prepare_apart(out, Kind::Sweep, &inputs)?;
    let (sw, o) = sweep::shard::merge(dirs)?;
    report(&sw, &o, out, outdir, Instant::now(), check)
}

/// Write a whole sweep's outputs and say what it found.
fn report(
    sw: &sweep::Sweep,
    o: &sweep::SweepOutcome,
    dir: &Path,
    outdir: OutDir,
    t: Instant,
    check: bool,
) -> Result<bool> {
    let summary = sweep_output::write(outdir.path(), sw, o)?;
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
