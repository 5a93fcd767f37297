//! A sweep in shards: `sweep FILE --shard I/N` runs the base and every
//! N-th variant from the I-th and saves what the outputs need
//! (`sweep-shard.json`); `sweep --merge DIR…` checks the shards against
//! the sweep file and writes the outputs of the whole sweep.

use super::{
    RunResult, Sweep, SweepOutcome, compare, in_shard, load_sweep_set, variant_experiment,
};
use crate::config::Shard;
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file a sweep shard writes into its directory.
pub const SHARD_FILE: &str = "sweep-shard.json";

/// What one shard of a sweep found.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// Always "diffeolab-sweep-shard".
    pub format: String,
    /// The sweep's name.
    pub sweep: String,
    /// The sweep file (absolute), read again by `--merge`.
    pub sweep_file: PathBuf,
    /// FNV-1a of the sweep, base experiment and scenario files' texts.
    pub digest: String,
    /// The base seed.
    pub seed: u64,
    /// The `--set` overrides.
    pub overrides: Vec<String>,
    /// Which shard.
    pub shard: Shard,
    /// Variants in the sweep.
    pub variants_total: usize,
    /// The base run.
    pub base: RunResult,
    /// The shard's variants: (index in the file, result).
    pub variants: Vec<(usize, RunResult)>,
}

/// FNV-1a of the texts a sweep was loaded from.
fn digest(s: &Sweep) -> Result<String> {
    let mut h = crate::npz::FNV_START;
    for p in [&s.path, &s.base.path, &s.base.scenario.path] {
        let text = crate::bounded::read_text(p, crate::bounded::MAX_CONFIG_BYTES)
            .with_context(|| p.display().to_string())?;
        h = crate::npz::fnv1a(h, text.as_bytes());
        h = crate::npz::fnv1a(h, &[0]);
    }
    Ok(format!("{h:016x}"))
}

/// The shard file of `o`, run as shard `shard` of sweep `s`.
pub fn shard_file(s: &Sweep, shard: Shard, o: &SweepOutcome) -> Result<ShardFile> {
    let indices = (0..s.variants.len()).filter(|&i| in_shard(Some(shard), i));
    Ok(ShardFile {
        format: "diffeolab-sweep-shard".into(),
        sweep: s.name.clone(),
        sweep_file: std::fs::canonicalize(&s.path).with_context(|| s.path.display().to_string())?,
        digest: digest(s)?,
        seed: s.base.seed,
        overrides: s.base.overrides.clone(),
        shard,
        variants_total: s.variants.len(),
        base: o.base.clone(),
        variants: indices
            .zip(o.variants.iter().map(|r| r.outcome.clone()))
            .collect(),
    })
}

fn read_shard(dir: &Path) -> Result<ShardFile> {
    let p = dir.join(SHARD_FILE);
    let text = crate::bounded::read_text(&p, 64 << 20)
        .with_context(|| format!("{}: not the output of `sweep --shard`", p.display()))?;
    let f: ShardFile = serde_json::from_str(&text).with_context(|| p.display().to_string())?;
    if f.format != "diffeolab-sweep-shard" {
        bail!("{}: format {:?}, not a sweep shard", p.display(), f.format);
    }
    let s = f.shard;
    if s.index >= s.count || s.count > crate::config::MAX_SHARDS {
        bail!(
            "{}: shard {s}: must be I/N with 0 ≤ I < N ≤ {}",
            p.display(),
            crate::config::MAX_SHARDS
        );
    }
    Ok(f)
}

/// Check the shards in `dirs` (one sweep, each shard once, none missing,
/// the sweep file unchanged) and assemble the whole sweep's outcome.
pub fn merge(dirs: &[PathBuf]) -> Result<(Sweep, SweepOutcome)> {
    let shards: Vec<ShardFile> = dirs.iter().map(|d| read_shard(d)).collect::<Result<_>>()?;
    let first = shards[0].clone();
    let s = load_sweep_set(&first.sweep_file, Some(first.seed), &first.overrides)
        .with_context(|| format!("the sweep file of {}", dirs[0].display()))?;
    check_shards(&shards, dirs, &digest(&s)?)?;
    assemble(s, &first, shards)
}

/// Every shard of one sweep (the first's), with the sweep file's current
/// `digest`, each once, none missing.
fn check_shards(shards: &[ShardFile], dirs: &[PathBuf], d: &str) -> Result<()> {
    let first = &shards[0];
    let mut seen = vec![None; first.shard.count as usize];
    for (f, dir) in shards.iter().zip(dirs) {
        let what = |w: &str| {
            format!(
                "{} and {}: other {w}; merge the shards of one sweep",
                dirs[0].display(),
                dir.display()
            )
        };
        if (&f.sweep_file, f.seed, &f.overrides, f.shard.count)
            != (
                &first.sweep_file,
                first.seed,
                &first.overrides,
                first.shard.count,
            )
        {
            bail!(what("sweep file, seed, --set or shard count"));
        }
        if f.digest != *d {
            bail!(
                "{}: the sweep file {} (or its experiment or scenario) changed since this shard ran; run the shards again",
                dir.display(),
                f.sweep_file.display()
            );
        }
        if f.base != first.base {
            bail!(what("base run results"));
        }
        if let Some(other) = seen[f.shard.index as usize].replace(dir.clone()) {
            bail!(
                "{} and {}: both hold shard {}; give each shard once",
                other.display(),
                dir.display(),
                f.shard
            );
        }
    }
    let missing: Vec<String> = (0..first.shard.count)
        .filter(|&i| seen[i as usize].is_none())
        .map(|i| format!("{i}/{}", first.shard.count))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shards {} are missing: a sweep is merged whole",
            missing.join(", ")
        );
    }
    Ok(())
}

/// The whole sweep's outcome from checked shards: variants in file order,
/// each judged against the base again.
fn assemble(s: Sweep, first: &ShardFile, shards: Vec<ShardFile>) -> Result<(Sweep, SweepOutcome)> {
    let mut results: Vec<(usize, RunResult)> =
        shards.into_iter().flat_map(|f| f.variants).collect();
    results.sort_by_key(|(i, _)| *i);
    if results.iter().map(|(i, _)| *i).ne(0..s.variants.len()) {
        bail!(
            "the shards do not hold every variant of {} once",
            first.sweep_file.display()
        );
    }
    let variants = results
        .into_iter()
        .map(|(i, r)| {
            let v = &s.variants[i];
            let (exp, relabel, _) = variant_experiment(&s.base, v);
            compare(&first.base, v, exp, relabel, r)
        })
        .collect();
    let o = SweepOutcome {
        base: first.base.clone(),
        variants,
        seconds: 0.0,
    };
    Ok((s, o))
}
