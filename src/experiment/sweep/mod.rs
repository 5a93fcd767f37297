//! Invariance sweeps (paper Section VI): one base experiment rerun under
//! reparametrisations of its commands, observations and sensel domain
//! ([`crate::nuisance`]), and under negative controls.
//!
//! A sweep file names the base experiment and lists `[[variant]]`s, each
//! with exactly one nuisance:
//!
//! ```toml
//! name = "invariance-unicycle"
//! experiment = "unicycle.toml"
//! seed = 1                                  # optional: the base's seed
//! popcode_centres = "quantiles"             # optional: override the base's popcode.centres
//!
//! [[variant]]
//! name = "commands-permuted"
//! commands = { permute = "random" }         # or per_axis = ["exp", "quadratic"],
//!                                           # or linear = [[1, -1], [1, 1]]
//! [[variant]]
//! name = "range-log"
//! observations = { map = "log" }            # sqrt, square, nearness,
//!                                           # affine (scale, offset), fold (at), sine (period)
//! [[variant]]
//! name = "beams-warped"
//! domain = { beam_warp = 0.15 }             # or permute = "random"
//! ```
//!
//! Every variant learns from the same robot trajectory as the base (the
//! base's frames, transformed; a beam warp re-simulates the same seed with
//! the warped sensor). A variant is **preserved** when the structure it
//! finds equals the base experiment's expected structure mapped through the
//! nuisance (for commands, through `f`; otherwise unchanged) — or, when the
//! base run itself does not find its expected structure, the structure the
//! base run found, mapped the same way. Its tables
//! are compared with the base run's by Spearman rank correlation of the
//! off-diagonal entries, aligned through `f`.

use super::pipeline::{self, Outcome, RunError};
use crate::config::Single;
use crate::encoding::Encoding;
use crate::nuisance::{DomainMap, Kind, Nuisance, Relabeling, aligned_upper, spearman};
use crate::sim::Frame;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod check;
pub mod shard;
pub use check::{MAX_COEFFICIENT, MIN_SCALE, load_sweep, load_sweep_set};

/// One checked variant.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Name.
    pub name: String,
    /// Its nuisance (random ones already drawn from the sweep's seed).
    pub nuisance: Nuisance,
    /// Nuisance or negative control.
    pub kind: Kind,
    /// A one-line description.
    pub description: String,
}

/// A checked sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The sweep file.
    pub path: PathBuf,
    /// The base experiment (seed set; prediction off: a sweep compares
    /// structure).
    pub base: Single,
    /// The variants, in file order.
    pub variants: Vec<Variant>,
}

/// Whether a TOML file looks like a sweep file (it has `[[variant]]`), so
/// the CLI can point to `sweep` when it is given to `run`.
pub fn is_sweep_file(path: &Path) -> bool {
    crate::bounded::read_text(path, crate::bounded::MAX_CONFIG_BYTES)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| t.contains_key("variant"))
}

/// The experiment a variant runs, the relabelling of its commands (the
/// identity unless the nuisance acts on commands), and whether it needs a
/// simulation of its own (a changed sensor).
pub fn variant_experiment(base: &Single, v: &Variant) -> (Single, Relabeling, bool) {
    let mut exp = base.clone();
    exp.name = format!("{}:{}", base.name, v.name);
    let mut relabel = Relabeling {
        alphabet: base.alphabet.clone(),
        index: (0..base.alphabet.len()).collect(),
    };
    let mut own_simulation = false;
    match &v.nuisance {
        Nuisance::Commands(f) => {
            relabel = Relabeling::new(f, &base.alphabet).expect("injective, checked at load time");
            exp.alphabet = relabel.alphabet.clone();
            exp.expected = relabel.structure(&base.expected);
        }
        Nuisance::Observations(g) => {
            if let (Encoding::PopCode(pc), Some(rf)) =
                (&mut exp.encoding, base.scenario.sensor.range_finder())
            {
                let fraction = pc.sigma / (pc.hi - pc.lo);
                let [lo, hi] = g.range(rf.min_range, rf.max_range);
                pc.lo = lo;
                pc.hi = hi;
                pc.sigma = fraction * (hi - lo);
            }
        }
        Nuisance::Domain(DomainMap::BeamWarp(w)) => {
            if let crate::config::SensorSpec::RangeFinder(rf) = &mut exp.scenario.sensor {
                rf.beam_warp = *w;
            }
            own_simulation = true;
        }
        Nuisance::Domain(DomainMap::Permute(_)) => {}
    }
    (exp, relabel, own_simulation)
}

/// A frame as the variant's learner sees it.
pub fn variant_frame(n: &Nuisance, relabel: &Relabeling, f: &Frame) -> Frame {
    let readings = match n {
        Nuisance::Observations(g) => f.readings.iter().map(|&r| g.apply(r)).collect(),
        Nuisance::Domain(d) => d.apply(&f.readings),
        Nuisance::Commands(_) => f.readings.clone(),
    };
    Frame {
        command: relabel.index.get(f.command).copied().unwrap_or(f.command),
        readings,
        ..f.clone()
    }
}

/// What the sweep's outputs keep of one run: enough to compare runs, and
/// small enough to save for merging shards of a sweep.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    /// The structure found.
    pub structure: crate::structure::Structure,
    /// Whether it equals the run's expected structure.
    pub matches_expected: bool,
    /// Tuples learned from.
    pub tuples: u64,
    /// D_cmd.
    pub distance: Vec<Vec<f64>>,
    /// A_cmd.
    pub anti_distance: Vec<Vec<f64>>,
}

impl RunResult {
    /// What a sweep keeps of `o`.
    pub fn of(o: &Outcome) -> RunResult {
        RunResult {
            structure: o.structure.clone(),
            matches_expected: o.matches_expected,
            tuples: o.tuple_stats.tuples,
            distance: o.tables.distance.clone(),
            anti_distance: o.tables.anti_distance.clone(),
        }
    }
}

/// What one variant found.
pub struct VariantResult {
    /// The variant.
    pub variant: Variant,
    /// The experiment it ran (relabelled alphabet, expected structure).
    pub exp: Single,
    /// Where each base command went.
    pub relabel: Relabeling,
    /// The run.
    pub outcome: RunResult,
    /// Found = expected mapped through the nuisance; when the base run
    /// itself misses its expected structure, found = the base run's
    /// structure mapped through the nuisance (`judged_against_base`).
    pub preserved: bool,
    /// Whether `preserved` compares with the base run's structure (the base
    /// did not find its expected one) rather than the expected structure.
    pub judged_against_base: bool,
    /// Found = the base run's structure mapped through the nuisance.
    pub same_as_base: bool,
    /// Spearman correlation of D_cmd with the base run's.
    pub rank_distance: Option<f64>,
    /// Spearman correlation of A_cmd with the base run's.
    pub rank_anti_distance: Option<f64>,
}

/// What a sweep found.
pub struct SweepOutcome {
    /// The base run.
    pub base: RunResult,
    /// Every variant run, in file order (with `--shard`, only the shard's).
    pub variants: Vec<VariantResult>,
    /// Wall time, seconds (not reproducible).
    pub seconds: f64,
}

impl SweepOutcome {
    /// Whether every nuisance (controls aside) preserves the structure.
    pub fn all_nuisances_preserved(&self) -> bool {
        self.variants
            .iter()
            .filter(|r| r.variant.kind != Kind::Control)
            .all(|r| r.preserved)
    }
}

/// Frames a sweep learns from in all (for a progress bar).
pub fn total_frames(s: &Sweep) -> u64 {
    s.base.frames * (1 + s.variants.len() as u64)
}

/// Run the base and every variant, in parallel where cores allow.
/// `progress` gets increments of frames learned. The results do not depend
/// on the number of threads.
pub fn run(s: &Sweep, progress: &(dyn Fn(u64) + Sync)) -> Result<SweepOutcome, RunError> {
    run_some(s, None, progress)
}

/// Whether shard `shard` runs variant `i` (every N-th, from the I-th).
pub fn in_shard(shard: Option<crate::config::Shard>, i: usize) -> bool {
    shard.is_none_or(|s| i as u64 % s.count == s.index)
}

/// As [`run`], for the variants of `shard` only (the base always).
pub fn run_some(
    s: &Sweep,
    shard: Option<crate::config::Shard>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SweepOutcome, RunError> {
    let t0 = Instant::now();
    let base = &s.base;
    let frames: Vec<Frame> = match &base.real {
        Some(real) => super::real::frames(real)
            .map_err(|e| RunError::Source(e.to_string()))?
            .take_while(|f| f.as_ref().map_or(true, |f| f.index < real.holdout_from))
            .collect::<Result<_, _>>()
            .map_err(|e| RunError::Source(e.to_string()))?,
        None => pipeline::simulated_frames(base)?.collect(),
    };
    let holdout = base.real.as_ref().map(|r| r.holdout_from);
    let counter = |mut last: u64| {
        move |k: u64| {
            progress(k.saturating_sub(last));
            last = k;
        }
    };
    let mine: Vec<&Variant> = (s.variants.iter().enumerate())
        .filter(|(i, _)| in_shard(shard, *i))
        .map(|(_, v)| v)
        .collect();
    let jobs: Vec<Option<&Variant>> = std::iter::once(None)
        .chain(mine.iter().map(|v| Some(*v)))
        .collect();
    let results: Vec<Result<(Outcome, Option<(Single, Relabeling)>), RunError>> = jobs
        .par_iter()
        .map(|job| match job {
            None => pipeline::learn(
                base,
                frames
                    .iter()
                    .cloned()
                    .map(Ok::<_, std::convert::Infallible>),
                holdout,
                counter(0),
            )
            .map(|o| (o, None)),
            Some(v) => {
                let (exp, relabel, own) = variant_experiment(base, v);
                let o = if own {
                    let fr = pipeline::simulated_frames(&exp)?.map(|f| {
                        Ok::<_, std::convert::Infallible>(variant_frame(&v.nuisance, &relabel, &f))
                    });
                    pipeline::learn(&exp, fr, holdout, counter(0))?
                } else {
                    let fr = frames.iter().map(|f| {
                        Ok::<_, std::convert::Infallible>(variant_frame(&v.nuisance, &relabel, f))
                    });
                    pipeline::learn(&exp, fr, holdout, counter(0))?
                };
                Ok((o, Some((exp, relabel))))
            }
        })
        .collect();
    let mut results = results.into_iter();
    let (base_outcome, _) = results.next().expect("the base job")?;
    let base_result = RunResult::of(&base_outcome);
    let mut variants = Vec::new();
    for (v, r) in mine.into_iter().zip(results) {
        let (outcome, extra) = r?;
        let (exp, relabel) = extra.expect("a variant job");
        variants.push(compare(
            &base_result,
            v,
            exp,
            relabel,
            RunResult::of(&outcome),
        ));
    }
    Ok(SweepOutcome {
        base: base_result,
        variants,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Judge variant `v` (run as `exp`, relabelled by `relabel`, with result
/// `outcome`) against the base run.
pub fn compare(
    base: &RunResult,
    v: &Variant,
    exp: Single,
    relabel: Relabeling,
    outcome: RunResult,
) -> VariantResult {
    let same_as_base = outcome.structure == relabel.structure(&base.structure);
    // A base that misses its own expected structure cannot grade the
    // variants by it: then each is judged against what the base found.
    let judged_against_base = !base.matches_expected;
    let preserved = if judged_against_base {
        same_as_base
    } else {
        outcome.structure == exp.expected
    };
    let rank = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        let (x, y) = aligned_upper(a, b, &relabel.index);
        spearman(&x, &y)
    };
    VariantResult {
        rank_distance: rank(&base.distance, &outcome.distance),
        rank_anti_distance: rank(&base.anti_distance, &outcome.anti_distance),
        variant: v.clone(),
        exp,
        relabel,
        outcome,
        preserved,
        same_as_base,
        judged_against_base,
    }
}

#[cfg(test)]
mod tests;
