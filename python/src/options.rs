//! The keyword options of `fit` and `Learner`, checked with the CLI's words.

use crate::arrays::err;
use dds::domain::Domain;
use dds::fit::Wrap;
use dds::learn::{Aggregation, Images, LearnerParams};
use dds::structure::Method;
use pyo3::prelude::*;

/// `window`: the search radius, one int for both axes or (R, C); `None`
/// is `fit`'s default (7 on each axis longer than one cell).
pub(crate) fn radius(window: Option<&Bound<'_, PyAny>>, d: Domain) -> PyResult<[usize; 2]> {
    let Some(w) = window else {
        return Ok(dds::fit::default_radius(d));
    };
    if let Ok(r) = w.extract::<usize>() {
        return Ok([if d.rows.len > 1 { r } else { 0 }, r]);
    }
    let v: (usize, usize) = w.extract().map_err(|_| {
        err(format!(
            "window {w}: give the search radius R or (R, C), whole numbers of cells"
        ))
    })?;
    Ok([v.0, v.1])
}

pub(crate) fn wrap(s: &str) -> PyResult<Wrap> {
    s.parse().map_err(|e: String| err(format!("wrap {e}")))
}

/// `aggregation`: "none", "box" or "gaussian", of `aggregation_radius`.
pub(crate) fn aggregation(name: &str, radius: (usize, usize)) -> PyResult<Aggregation> {
    let radius = [radius.0, radius.1];
    match name {
        "none" => Ok(Aggregation::None),
        "box" => Ok(Aggregation::Box { radius }),
        "gaussian" => Ok(Aggregation::Gaussian { radius }),
        _ => Err(err(format!(
            "aggregation \"{name}\": must be none, box or gaussian"
        ))),
    }
}

/// `images`: "f32", "u8" (the exact 8-bit learner on values 0 … 255), or
/// `None`: "u8" for uint8 frames, else "f32" (as `fit`).
pub(crate) fn images(name: Option<&str>, u8_frames: bool) -> PyResult<Images> {
    match name {
        None if u8_frames => Ok(Images::U8 {
            range: [0.0, 255.0],
        }),
        None | Some("f32") => Ok(Images::F32),
        Some("u8") => Ok(Images::U8 {
            range: [0.0, 255.0],
        }),
        Some(s) => Err(err(format!("images \"{s}\": must be \"f32\" or \"u8\""))),
    }
}

pub(crate) fn method(name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        err(format!(
            "method {name}: must be paper, learned-inverse, weighted or weighted-learned-inverse"
        ))
    })
}

pub(crate) fn contrast(c: f64) -> PyResult<f64> {
    if !(c.is_finite() && c > 1.0 && c <= 1e6) {
        return Err(err(format!(
            "contrast {c}: must be a finite number in (1, 1e6]"
        )));
    }
    Ok(c)
}

/// The learner's parameters (those `fit` sets; the rest the defaults).
pub(crate) fn params(
    radius: [usize; 2],
    images: Images,
    aggregation: Aggregation,
) -> LearnerParams {
    LearnerParams {
        search_radius: radius,
        images,
        aggregation,
        ..LearnerParams::default()
    }
}
