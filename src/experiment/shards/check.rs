//! A state file checked against the experiment saved in it (its texts
//! checked again): every field the merge relies on must agree with the
//! arrays and with that experiment, so that a forged or foreign state is
//! refused by name instead of being added or tripping an assertion.

use crate::config::Single;
use crate::encoding::Encoding;
use crate::experiment::pipeline;
use crate::popcode::{Centres, PopCode};
use crate::state_file::StateFile;
use dds::learn::Images;

/// Check state `f` against `exp`: its alphabet, encoding, domain, learner
/// parameters, sample observation and tuple count.
pub fn against(exp: &Single, f: &StateFile) -> Result<(), String> {
    let alphabet: Vec<Vec<f64>> = exp.alphabet.iter().map(|u| u.to_vec()).collect();
    if f.commands != alphabet {
        return Err(format!(
            "array `commands` is {:?}; the experiment saved in the state has the alphabet {alphabet:?}",
            f.commands
        ));
    }
    encoding(exp, f)?;
    learner(exp, f)?;
    let readings = match &exp.encoding {
        Encoding::PopCode(p) => p.readings,
        Encoding::Raw(d) => d.len(),
    };
    let m = f.sample_readings.len();
    if m != 0 && m != readings {
        return Err(format!(
            "array `sample_readings` has {m} values; the experiment's sensor gives {readings} readings (or it is empty)"
        ));
    }
    let counted: u64 = f.state.forward().counts.iter().sum();
    let said = f.meta["tuples"]["tuples"].as_u64();
    if said != Some(counted) {
        return Err(format!(
            "meta.tuples.tuples is {}, but array `counts` adds up to {counted} tuples",
            f.meta["tuples"]["tuples"]
        ));
    }
    Ok(())
}

/// The encoding of the state (`meta.encoding`) is the experiment's kind,
/// on its domain, with its code (a quantile code's centres are the
/// state's own calibration).
fn encoding(exp: &Single, f: &StateFile) -> Result<(), String> {
    let kind = f.meta["encoding"]["kind"].clone();
    let (want, code) = match &exp.encoding {
        Encoding::PopCode(p) => ("popcode", Some(p)),
        Encoding::Raw(_) => ("raw", None),
    };
    if kind != want {
        return Err(format!(
            "meta.encoding.kind is {kind}; the experiment saved in the state uses \"{want}\" (a {})",
            match code {
                Some(_) => "population code",
                None => "raw observation",
            }
        ));
    }
    let (d, ours) = (exp.encoding.domain(), f.state.domain());
    if ours != d {
        return Err(format!(
            "arrays `domain_shape` and `sums` are on a {} domain; the experiment saved in the state encodes on {}",
            ours.describe(),
            d.describe()
        ));
    }
    let Some(code) = code else { return Ok(()) };
    let theirs: PopCode = serde_json::from_value(f.meta["encoding"]["popcode"].clone())
        .map_err(|e| format!("meta.encoding.popcode: {e}"))?;
    // a quantile code (calibrated on the data) sets its own centres, range
    // and width; the experiment's code is the uniform one before that
    let shape = |p: &PopCode| (p.readings, p.rows, p.cells, p.wraps);
    let same = match (&theirs.centres, exp.calibration_frames) {
        (Centres::Uniform, None) => theirs == *code,
        (Centres::Quantiles(_), Some(_)) => shape(&theirs) == shape(code),
        _ => false,
    };
    if !same {
        return Err(
            "meta.encoding.popcode: not the population code of the experiment saved in the state"
                .into(),
        );
    }
    if let Centres::Quantiles(k) = &theirs.centres
        && (k.len() < 2 || k.iter().any(|x| !x.is_finite()) || k.windows(2).any(|w| w[0] > w[1]))
    {
        return Err(
            "meta.encoding.popcode.centres: quantile knots must be at least two finite, non-decreasing values"
                .into(),
        );
    }
    Ok(())
}

/// The learner parameters of the state (`meta.learner`) are those the
/// experiment learns with.
fn learner(exp: &Single, f: &StateFile) -> Result<(), String> {
    let want = pipeline::learner_params(exp, &exp.encoding);
    let p = f.state.params();
    let differ = |key: &str, ours: String, theirs: String| {
        Err(format!(
            "meta.learner.{key} is {ours}; the experiment saved in the state learns with {theirs}"
        ))
    };
    if p.search_radius != want.search_radius {
        return differ(
            "search_radius_cells",
            format!("{:?}", p.search_radius),
            format!("{:?}", want.search_radius),
        );
    }
    let u8 = |i: &Images| matches!(i, Images::U8 { .. });
    if u8(&p.images) != u8(&want.images) {
        return differ(
            "images",
            format!("{:?}", p.images),
            format!("{:?}", want.images),
        );
    }
    // (`flows` follows whether the run predicts: shards never do)
    if p.learn_inverses != want.learn_inverses {
        return differ(
            "learn_inverses",
            p.learn_inverses.to_string(),
            want.learn_inverses.to_string(),
        );
    }
    if p.aggregation != want.aggregation {
        return differ(
            "aggregation",
            format!("{:?}", p.aggregation),
            format!("{:?}", want.aggregation),
        );
    }
    if (p.still_preference - want.still_preference).abs() > 1e-6 {
        return differ(
            "still_preference",
            p.still_preference.to_string(),
            want.still_preference.to_string(),
        );
    }
    Ok(())
}
