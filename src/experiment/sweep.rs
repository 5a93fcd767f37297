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
//! nuisance (for commands, through `f`; otherwise unchanged). Its tables
//! are compared with the base run's by Spearman rank correlation of the
//! off-diagonal entries, aligned through `f`.

use super::pipeline::{self, Outcome, RunError};
use crate::config::file::{SweepFile, VariantSection};
use crate::config::{ConfigError, Experiment, Single, check_name, invalid, popcode_centres};
use crate::encoding::Encoding;
use crate::nuisance::{
    AxisMap, CommandMap, DomainMap, Kind, Nuisance, ObservationMap, Relabeling, aligned_upper,
    random_permutation, spearman,
};
use crate::sim::{Frame, derive_seed, purpose};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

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

fn exactly_one(
    p: &Path,
    key: &str,
    given: &[(&str, bool)],
    what: &str,
) -> Result<usize, ConfigError> {
    let n = given.iter().filter(|(_, g)| *g).count();
    if n == 1 {
        return Ok(given.iter().position(|(_, g)| *g).expect("one given"));
    }
    let names: Vec<&str> = given.iter().map(|(k, _)| *k).collect();
    Err(invalid(
        p,
        key,
        if n == 0 { "(none)" } else { "(several)" },
        format!("give exactly one {what}: {}", names.join(", ")),
    ))
}

fn random_keyword(p: &Path, key: &str, v: &str) -> Result<(), ConfigError> {
    if v == "random" {
        Ok(())
    } else {
        Err(invalid(
            p,
            key,
            format!("\"{v}\""),
            "must be \"random\" (a permutation drawn from the sweep's seed)",
        ))
    }
}

/// Load and check a sweep; `seed` overrides the file's (and the base's).
pub fn load_sweep(path: &Path, seed: Option<u64>) -> Result<Sweep, ConfigError> {
    load_sweep_set(path, seed, &[])
}

/// Load and check a sweep with `--set` overrides of its base experiment.
/// A base on a real log is measured here (the sweep's checks need it).
pub fn load_sweep_set(
    path: &Path,
    seed: Option<u64>,
    set: &[String],
) -> Result<Sweep, ConfigError> {
    let text = crate::bounded::read_text(path, crate::bounded::MAX_CONFIG_BYTES).map_err(|e| {
        ConfigError::Parse {
            file: path.to_path_buf(),
            message: format!("cannot read: {e}"),
        }
    })?;
    let f: SweepFile = toml::from_str(&text).map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    check_name(path, &f.name)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let base = crate::config::load_experiment_set(&dir.join(&f.experiment), None, set)?;
    let mut base = match super::real::measure(base)? {
        Experiment::Single(s) => *s,
        Experiment::Combined { .. } => {
            return Err(invalid(
                path,
                "experiment",
                format!("\"{}\"", f.experiment),
                "must be a single-robot experiment, not a combined one (with `runs`)",
            ));
        }
    };
    if let Some(s) = f.seed {
        if s < 0 {
            return Err(invalid(path, "seed", s, "must be an integer ≥ 0"));
        }
        base.seed = s as u64;
    }
    if let Some(s) = seed {
        base.seed = s;
    }
    base.prediction = None;
    match &f.popcode_centres {
        Some(c) => {
            if base.popcode().is_none() {
                return Err(invalid(
                    path,
                    "popcode_centres",
                    format!("\"{c}\""),
                    "applies to a range-finder experiment (population code); the base has none",
                ));
            }
            base.calibration_frames = popcode_centres(
                path,
                "popcode_centres",
                c,
                "calibration_s",
                f.calibration_s,
                base.scenario.rate_hz,
            )?;
        }
        None if f.calibration_s.is_some() => {
            return Err(invalid(
                path,
                "calibration_s",
                "(given)",
                "applies with popcode_centres = \"quantiles\" only",
            ));
        }
        None => {}
    }
    if f.variant.is_empty() {
        return Err(invalid(
            path,
            "variant",
            "(none)",
            "list at least one [[variant]] with a name and one of commands, observations, domain",
        ));
    }
    let variants = check_variants(path, &f.variant, &base)?;
    Ok(Sweep {
        name: f.name.clone(),
        description: f.description.clone().unwrap_or_default(),
        path: path.to_path_buf(),
        base,
        variants,
    })
}

/// The `[[variant]]`s: unique names, one nuisance each (random ones drawn
/// from the base's seed).
fn check_variants(
    path: &Path,
    given: &[VariantSection],
    base: &Single,
) -> Result<Vec<Variant>, ConfigError> {
    let mut variants: Vec<Variant> = Vec::new();
    for (i, v) in given.iter().enumerate() {
        let key = format!("variant[{i}]");
        if v.name.is_empty() || v.name == "base" || v.name.contains(['/', '\\', ',']) {
            return Err(invalid(
                path,
                &format!("{key}.name"),
                format!("\"{}\"", v.name),
                "must be a non-empty name other than \"base\", without slashes or commas",
            ));
        }
        if variants.iter().any(|w| w.name == v.name) {
            return Err(invalid(
                path,
                &format!("{key}.name"),
                format!("\"{}\"", v.name),
                "is already the name of an earlier variant; names must be unique",
            ));
        }
        let seed = derive_seed(derive_seed(base.seed, purpose::NUISANCE), i as u64);
        let nuisance = check_variant(path, &key, v, base, seed)?;
        let (lo, hi) = base
            .scenario
            .sensor
            .range_finder()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |r| {
                (r.min_range as f64, r.max_range as f64)
            });
        variants.push(Variant {
            name: v.name.clone(),
            kind: nuisance.kind(lo, hi),
            description: nuisance.describe(&base.alphabet),
            nuisance,
        });
    }
    Ok(variants)
}

/// The largest magnitude of a sweep coefficient (linear mixing entries,
/// observation-map scale, offset, fold point and period).
pub const MAX_COEFFICIENT: f64 = 1e6;
/// The smallest magnitude of a scale or period (and of the mixing
/// determinant): smaller ones squash the values into rounding noise.
pub const MIN_SCALE: f64 = 1e-6;

fn coefficient(p: &Path, key: &str, name: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() && v.abs() <= MAX_COEFFICIENT {
        Ok(v)
    } else {
        Err(invalid(
            p,
            key,
            crate::config::num(v),
            format!(
                "variant \"{name}\": must be a finite number in [-{MAX_COEFFICIENT:e}, {MAX_COEFFICIENT:e}]"
            ),
        ))
    }
}

fn check_variant(
    p: &Path,
    key: &str,
    v: &VariantSection,
    base: &Single,
    seed: u64,
) -> Result<Nuisance, ConfigError> {
    let which = exactly_one(
        p,
        key,
        &[
            ("commands", v.commands.is_some()),
            ("observations", v.observations.is_some()),
            ("domain", v.domain.is_some()),
        ],
        "nuisance",
    )?;
    match which {
        0 => commands_nuisance(p, key, v, base, seed),
        1 => observations_nuisance(p, key, v, base),
        _ => domain_nuisance(p, key, v, base, seed),
    }
}

/// A variant's `commands = { ... }`.
fn commands_nuisance(
    p: &Path,
    key: &str,
    v: &VariantSection,
    base: &Single,
    seed: u64,
) -> Result<Nuisance, ConfigError> {
    let c = v.commands.as_ref().expect("given");
    let k = format!("{key}.commands");
    let f = match exactly_one(
        p,
        &k,
        &[
            ("permute", c.permute.is_some()),
            ("per_axis", c.per_axis.is_some()),
            ("linear", c.linear.is_some()),
        ],
        "command map",
    )? {
        0 => {
            random_keyword(
                p,
                &format!("{k}.permute"),
                c.permute.as_deref().expect("given"),
            )?;
            CommandMap::Permute(random_permutation(base.alphabet.len(), seed))
        }
        1 => {
            let names = c.per_axis.as_ref().expect("given");
            let valid: Vec<&str> = AxisMap::ALL.iter().map(|m| m.name()).collect();
            if names.len() != 2 {
                return Err(invalid(
                    p,
                    &format!("{k}.per_axis"),
                    format!("{names:?}"),
                    format!(
                        "must list two axis maps, one per command axis, from {}",
                        valid.join(", ")
                    ),
                ));
            }
            let mut m = [AxisMap::Identity; 2];
            for (a, n) in names.iter().enumerate() {
                m[a] = AxisMap::from_name(n).ok_or_else(|| {
                    invalid(
                        p,
                        &format!("{k}.per_axis[{a}]"),
                        format!("\"{n}\""),
                        format!("must be one of {}", valid.join(", ")),
                    )
                })?;
            }
            CommandMap::PerAxis(m)
        }
        _ => {
            let m = c.linear.expect("given");
            for (r, row) in m.iter().enumerate() {
                for (c, x) in row.iter().enumerate() {
                    coefficient(p, &format!("{k}.linear[{r}][{c}]"), &v.name, *x)?;
                }
            }
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if !m.iter().flatten().all(|x| x.is_finite()) || det.abs() < 1e-9 {
                return Err(invalid(
                    p,
                    &format!("{k}.linear"),
                    format!("{m:?}"),
                    "must be an invertible 2×2 matrix of finite numbers (nonzero determinant)",
                ));
            }
            CommandMap::Linear(m)
        }
    };
    for j in 0..base.alphabet.len() {
        let u = f.apply(&base.alphabet, j);
        if !u
            .iter()
            .all(|x| x.is_finite() && x.abs() <= MAX_COEFFICIENT)
        {
            return Err(invalid(
                p,
                &k,
                format!("{u:?}"),
                format!(
                    "variant \"{}\": command {:?} maps to {u:?}; mapped command values must be finite, at most {MAX_COEFFICIENT:e} in magnitude",
                    v.name, base.alphabet[j]
                ),
            ));
        }
    }
    if let Err(e) = Relabeling::new(&f, &base.alphabet) {
        return Err(invalid(p, &k, "(given)", e.to_string()));
    }
    Ok(Nuisance::Commands(f))
}

/// A variant's `observations = { ... }`.
fn observations_nuisance(
    p: &Path,
    key: &str,
    v: &VariantSection,
    base: &Single,
) -> Result<Nuisance, ConfigError> {
    let o = v.observations.as_ref().expect("given");
    let k = format!("{key}.observations");
    let Encoding::PopCode(_) = &base.encoding else {
        return Err(invalid(
            p,
            &k,
            "(given)",
            "observation maps apply to range-finder experiments (population code)",
        ));
    };
    let rf = base
        .scenario
        .sensor
        .range_finder()
        .expect("a population code has a range-finder");
    let given = [
        ("scale", o.scale.is_some()),
        ("offset", o.offset.is_some()),
        ("at", o.at.is_some()),
        ("period", o.period.is_some()),
    ];
    let need = |name: &str, x: Option<f64>| {
        let x = x.filter(|x| x.is_finite()).ok_or_else(|| {
            invalid(
                p,
                &format!("{k}.{name}"),
                x.map_or("(missing)".to_string(), |x| x.to_string()),
                format!("map \"{}\" needs a finite {name}", o.map),
            )
        })?;
        coefficient(p, &format!("{k}.{name}"), &v.name, x)
    };
    let (g, allowed): (ObservationMap, &[&str]) = match o.map.as_str() {
        "log" => (ObservationMap::Log, &[]),
        "sqrt" => (ObservationMap::Sqrt, &[]),
        "square" => (ObservationMap::Square, &[]),
        "nearness" => (ObservationMap::Nearness, &[]),
        "affine" => {
            let scale = need("scale", o.scale)?;
            if scale.abs() < MIN_SCALE {
                return Err(invalid(
                    p,
                    &format!("{k}.scale"),
                    scale,
                    format!(
                        "variant \"{}\": must be nonzero, at least {MIN_SCALE:e} in magnitude",
                        v.name
                    ),
                ));
            }
            (
                ObservationMap::Affine {
                    scale,
                    offset: o.offset.map_or(Ok(0.0), |x| need("offset", Some(x)))?,
                },
                &["scale", "offset"],
            )
        }
        "fold" => (
            ObservationMap::Fold {
                at: need("at", o.at)?,
            },
            &["at"],
        ),
        "sine" => {
            let period = need("period", o.period)?;
            if period < MIN_SCALE {
                return Err(invalid(
                    p,
                    &format!("{k}.period"),
                    period,
                    format!(
                        "variant \"{}\": must be positive, at least {MIN_SCALE:e}",
                        v.name
                    ),
                ));
            }
            (ObservationMap::Sine { period }, &["period"])
        }
        other => {
            return Err(invalid(
                p,
                &format!("{k}.map"),
                format!("\"{other}\""),
                "must be one of log, sqrt, square, nearness, affine, fold, sine",
            ));
        }
    };
    crate::config::only_keys_of(p, &k, &format!("map \"{}\"", o.map), &given, allowed)?;
    mapped_range_is_finite(p, &k, v, &g, rf)?;
    Ok(Nuisance::Observations(g))
}

/// An observation map defined on the sensor's range, with finite values.
fn mapped_range_is_finite(
    p: &Path,
    k: &str,
    v: &VariantSection,
    g: &ObservationMap,
    rf: &crate::sensor::RangeFinder,
) -> Result<(), ConfigError> {
    let o = v.observations.as_ref().expect("given");
    let (lo, hi) = (rf.min_range as f64, rf.max_range as f64);
    if !g.is_defined_from(lo) {
        return Err(invalid(
            p,
            &format!("{k}.map"),
            format!("\"{}\"", o.map),
            format!(
                "is not defined on the sensor's range [{lo}, {hi}] m; give the scenario a positive sensor.min_range"
            ),
        ));
    }
    let [a, b] = g.range(rf.min_range, rf.max_range);
    if !(a.is_finite() && b.is_finite()) {
        return Err(invalid(
            p,
            &k,
            format!("\"{}\"", o.map),
            format!(
                "variant \"{}\": {} maps the sensor's range [{lo}, {hi}] m to [{a}, {b}]; the mapped readings must be finite",
                v.name,
                g.formula()
            ),
        ));
    }
    Ok(())
}

/// A variant's `domain = { ... }`.
fn domain_nuisance(
    p: &Path,
    key: &str,
    v: &VariantSection,
    base: &Single,
    seed: u64,
) -> Result<Nuisance, ConfigError> {
    let d = v.domain.as_ref().expect("given");
    let k = format!("{key}.domain");
    match exactly_one(
        p,
        &k,
        &[
            ("beam_warp", d.beam_warp.is_some()),
            ("permute", d.permute.is_some()),
        ],
        "domain map",
    )? {
        0 => {
            let w = d.beam_warp.expect("given");
            if !(w.is_finite() && w.abs() < 1.0) {
                return Err(invalid(
                    p,
                    &format!("{k}.beam_warp"),
                    w,
                    "must be in (-1, 1) so the warp stays monotone",
                ));
            }
            if base.real.is_some() || base.scenario.sensor.range_finder().is_none() {
                return Err(invalid(
                    p,
                    &format!("{k}.beam_warp"),
                    w,
                    "warps the beams of a simulated range-finder; the base experiment has none",
                ));
            }
            Ok(Nuisance::Domain(DomainMap::BeamWarp(w as f32)))
        }
        _ => {
            random_keyword(
                p,
                &format!("{k}.permute"),
                d.permute.as_deref().expect("given"),
            )?;
            Ok(Nuisance::Domain(DomainMap::Permute(random_permutation(
                base.scenario.sensor.readings(),
                seed,
            ))))
        }
    }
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
        command: relabel.index[f.command],
        readings,
        ..f.clone()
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
    pub outcome: Outcome,
    /// Found = expected mapped through the nuisance.
    pub preserved: bool,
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
    pub base: Outcome,
    /// Every variant, in file order.
    pub variants: Vec<VariantResult>,
    /// Wall time, seconds (not reproducible).
    pub seconds: f64,
}

/// Frames a sweep learns from in all (for a progress bar).
pub fn total_frames(s: &Sweep) -> u64 {
    s.base.frames * (1 + s.variants.len() as u64)
}

/// Run the base and every variant, in parallel where cores allow.
/// `progress` gets increments of frames learned. The results do not depend
/// on the number of threads.
pub fn run(s: &Sweep, progress: &(dyn Fn(u64) + Sync)) -> Result<SweepOutcome, RunError> {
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
    let jobs: Vec<Option<&Variant>> = std::iter::once(None)
        .chain(s.variants.iter().map(Some))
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
    let mut variants = Vec::new();
    for (v, r) in s.variants.iter().zip(results) {
        let (outcome, extra) = r?;
        let (exp, relabel) = extra.expect("a variant job");
        let preserved = outcome.structure == exp.expected;
        let same_as_base = outcome.structure == relabel.structure(&base_outcome.structure);
        let rank = |a: &[Vec<f64>], b: &[Vec<f64>]| {
            let (x, y) = aligned_upper(a, b, &relabel.index);
            spearman(&x, &y)
        };
        variants.push(VariantResult {
            rank_distance: rank(&base_outcome.tables.distance, &outcome.tables.distance),
            rank_anti_distance: rank(
                &base_outcome.tables.anti_distance,
                &outcome.tables.anti_distance,
            ),
            variant: v.clone(),
            exp,
            relabel,
            outcome,
            preserved,
            same_as_base,
        });
    }
    Ok(SweepOutcome {
        base: base_outcome,
        variants,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(variant: &str) -> String {
        let d = tempfile::tempdir().unwrap();
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/unicycle.toml");
        let p = d.path().join("s.toml");
        std::fs::write(
            &p,
            format!(
                "name = \"s\"\nexperiment = \"{}\"\n[[variant]]\nname = \"v\"\n{variant}\n",
                base.display()
            ),
        )
        .unwrap();
        match load_sweep(&p, None) {
            Err(e) => e.to_string(),
            Ok(_) => "(accepted)".into(),
        }
    }

    #[test]
    fn coefficients_are_finite_and_bounded() {
        let cases = [
            (
                "commands = { linear = [[1e308, 0], [0, 1]] }",
                "variant[0].commands.linear[0][0] = 1e308: ",
            ),
            (
                "commands = { linear = [[1, 0], [0, nan]] }",
                "variant[0].commands.linear[1][1] = NaN: variant \"v\": must be a finite number",
            ),
            (
                "observations = { map = \"affine\", scale = 1e308 }",
                "variant[0].observations.scale = 1e308: ",
            ),
            (
                "observations = { map = \"affine\", scale = 1e-300 }",
                "variant[0].observations.scale = 0.000000",
            ),
            (
                "observations = { map = \"affine\", scale = 1, offset = -inf }",
                "variant[0].observations.offset = -inf",
            ),
            (
                "observations = { map = \"fold\", at = 1e300 }",
                "variant[0].observations.at",
            ),
            (
                "observations = { map = \"sine\", period = 1e-300 }",
                "variant[0].observations.period",
            ),
            (
                "domain = { beam_warp = nan }",
                "variant[0].domain.beam_warp = NaN",
            ),
        ];
        for (variant, want) in cases {
            let e = error(variant);
            assert!(e.contains("s.toml: ") && e.contains(want), "{variant}: {e}");
        }
        assert_eq!(
            error("commands = { linear = [[1, -1], [1, 1]] }"),
            "(accepted)"
        );
    }

    #[test]
    fn mapped_values_must_be_finite() {
        // a big but valid coefficient on a mixing that maps commands far
        // beyond the bound is reported with the command
        let e = error("commands = { linear = [[1e6, 1e6], [0, 1]] }");
        assert!(
            e.contains("variant[0].commands")
                && e.contains("command [-1.0, -1.0] maps to [-2000000.0, -1.0]"),
            "{e}"
        );
    }

    #[test]
    fn sweep_files_are_read_bounded() {
        let e = load_sweep(Path::new("/dev/zero"), None)
            .err()
            .unwrap()
            .to_string();
        assert_eq!(
            e,
            "/dev/zero: cannot read: not a regular file (it is a device); give a file"
        );
        assert!(!is_sweep_file(Path::new("/dev/zero")));
    }
}
