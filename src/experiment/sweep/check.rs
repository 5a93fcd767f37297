//! Checking a sweep file: its base experiment and every variant's
//! nuisance, each rule with an error naming the file, the variant and the
//! key.

use super::{Sweep, Variant};
use crate::config::file::{SweepFile, VariantSection};
use crate::config::{ConfigError, Experiment, Single, check_name, invalid, popcode_centres};
use crate::encoding::Encoding;
use crate::nuisance::{
    AxisMap, CommandMap, DomainMap, Nuisance, ObservationMap, Relabeling, random_permutation,
};
use crate::sim::{derive_seed, purpose};
use std::path::Path;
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
    let mut base = match crate::experiment::real::measure(base)? {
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

/// A `linear` command map as a 2×2 matrix: commands are 2-D, so any
/// other size is refused (naming both dimensions), not cut to fit.
fn linear_2x2(
    p: &Path,
    key: &str,
    variant: &str,
    m: &[Vec<f64>],
) -> Result<[[f64; 2]; 2], ConfigError> {
    let cols: Vec<usize> = m.iter().map(Vec::len).collect();
    if m.len() != 2 || cols.iter().any(|&c| c != 2) {
        let shape = match cols
            .iter()
            .all(|&c| c == cols.first().copied().unwrap_or(0))
        {
            true => format!("{}×{}", m.len(), cols.first().copied().unwrap_or(0)),
            false => format!("{} rows of {cols:?} entries", m.len()),
        };
        return Err(invalid(
            p,
            &format!("{key}.linear"),
            format!("{m:?}"),
            format!(
                "variant \"{variant}\": a {shape} map for 2-D commands ([a, b]); give a 2×2 matrix, one row and one column per command component"
            ),
        ));
    }
    Ok([[m[0][0], m[0][1]], [m[1][0], m[1][1]]])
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
            let m = linear_2x2(p, &k, &v.name, c.linear.as_ref().expect("given"))?;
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
