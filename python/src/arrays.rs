//! NumPy arrays in: frames of float32 (read in place when C-contiguous),
//! float64 or uint8, commands as float64 rows; checked with the CLI's words.

use crate::DiffeolabError;
use dds::domain::Domain;
use dds::fit::Wrap;
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use std::borrow::Cow;

/// The most values a frames array may have (as `fit --frames`).
const MAX_VALUES: usize = 1 << 31;

pub(crate) fn err(message: impl Into<String>) -> PyErr {
    DiffeolabError::new_err(message.into())
}

/// Frames as the learner takes them, with the domain and whether they
/// were 8-bit.
pub(crate) struct Frames<'py> {
    pub domain: Domain,
    pub values: FrameValues<'py>,
    pub u8: bool,
}

/// The values: borrowed from a C-contiguous float32 array, else converted.
pub(crate) enum FrameValues<'py> {
    Borrowed(PyReadonlyArrayDyn<'py, f32>),
    Owned(Vec<f32>),
}

impl FrameValues<'_> {
    pub fn slice(&self) -> Cow<'_, [f32]> {
        match self {
            FrameValues::Borrowed(a) => match a.as_slice() {
                Ok(s) => Cow::Borrowed(s),
                Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
            },
            FrameValues::Owned(v) => Cow::Borrowed(v),
        }
    }
}

fn dtype_name(a: &Bound<'_, PyAny>) -> PyResult<String> {
    a.getattr("dtype")?.getattr("name")?.extract()
}

fn asarray<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    py.import("numpy")?.call_method1("ascontiguousarray", (x,))
}

fn value_err(what: &str, n: usize, i: usize, x: f64, why: &str) -> PyErr {
    err(format!(
        "{what}: frame {}, cell {}: {x} {why}",
        i / n,
        i % n
    ))
}

/// `frames` ((T, H, W) or (T, N); float32, float64 or uint8) checked as
/// `fit --frames` checks a file.
pub(crate) fn frames<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    wrap: Wrap,
) -> PyResult<Frames<'py>> {
    let a = asarray(py, x)?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    let (t, h, w) = match shape[..] {
        [t, n] => (t, 1, n),
        [t, h, w] => (t, h, w),
        _ => {
            return Err(err(format!(
                "frames: shape {shape:?}: frames must be (T, H, W) or (T, N)"
            )));
        }
    };
    if t < 2 || h == 0 || w == 0 || t.saturating_mul(h).saturating_mul(w) > MAX_VALUES {
        return Err(err(format!(
            "frames: shape {shape:?}: need T ≥ 2 frames of at least one cell, at most {MAX_VALUES} values"
        )));
    }
    let domain = dds::fit::frame_domain(h, w, wrap);
    let n = domain.len();
    let dtype = dtype_name(&a)?;
    let (values, u8) = match dtype.as_str() {
        "float32" => (FrameValues::Borrowed(a.extract()?), false),
        "float64" => {
            let v: PyReadonlyArrayDyn<f64> = a.extract()?;
            let v = v.as_slice()?;
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(value_err("frames", n, i, v[i], "is not a finite value"));
            }
            if let Some(i) = v.iter().position(|x| x.abs() > f32::MAX as f64) {
                let why = "does not fit a float32 (|x| ≤ 3.4e38)";
                return Err(value_err("frames", n, i, v[i], why));
            }
            (
                FrameValues::Owned(v.iter().map(|&x| x as f32).collect()),
                false,
            )
        }
        "uint8" => {
            let v: PyReadonlyArrayDyn<u8> = a.extract()?;
            let v = v.as_slice()?.iter().map(|&x| f32::from(x)).collect();
            (FrameValues::Owned(v), true)
        }
        other => {
            return Err(err(format!(
                "frames: dtype {other}: frames must be float32, float64 or uint8"
            )));
        }
    };
    let f = Frames { domain, values, u8 };
    if let Some(i) = f.values.slice().iter().position(|x| !x.is_finite()) {
        let x = f.values.slice()[i] as f64;
        return Err(value_err("frames", n, i, x, "is not a finite value"));
    }
    Ok(f)
}

/// Command rows: (T, d) (or (T,), one column), finite numbers.
pub(crate) fn commands(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<Vec<Vec<f64>>> {
    let np = py.import("numpy")?;
    let a = np
        .call_method1("ascontiguousarray", (x, "float64"))
        .map_err(|e| err(format!("{what}: not an array of numbers ({e})")))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    let (t, d) = match shape[..] {
        [t] => (t, 1),
        [t, d] => (t, d),
        _ => {
            return Err(err(format!(
                "{what}: shape {shape:?}: give (T, d) rows of d ≥ 1 values"
            )));
        }
    };
    if t == 0 || d == 0 {
        return Err(err(format!(
            "{what}: shape {shape:?}: give (T, d) rows of d ≥ 1 values"
        )));
    }
    let v: PyReadonlyArrayDyn<f64> = a.extract()?;
    let v = v.as_slice()?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(err(format!(
            "{what}: row {}: values must be finite ({} is not)",
            i / d,
            v[i]
        )));
    }
    Ok(v.chunks(d).map(|r| r.to_vec()).collect())
}

/// One observation on `d`: `d.len()` values of any shape (e.g. (H, W)).
pub(crate) fn image(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    d: Domain,
    what: &str,
) -> PyResult<Vec<f32>> {
    let np = py.import("numpy")?;
    let a = np
        .call_method1("ascontiguousarray", (x, "float32"))
        .map_err(|e| err(format!("{what}: not an array of numbers ({e})")))?;
    let v: PyReadonlyArrayDyn<f32> = a.extract()?;
    let v = v.as_slice()?;
    if v.len() != d.len() {
        return Err(err(format!(
            "{what}: {} values, the domain is {}×{} = {} cells",
            v.len(),
            d.rows.len,
            d.cols.len,
            d.len()
        )));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(err(format!(
            "{what}: cell {i}: {} is not a finite value",
            v[i]
        )));
    }
    Ok(v.to_vec())
}

/// One command's value: its numbers, in order, whatever the shape.
pub(crate) fn command_row(py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a = py
        .import("numpy")?
        .call_method1("ascontiguousarray", (x, "float64"))
        .map_err(|e| {
            err(format!(
                "command: not a number or an array of numbers ({e})"
            ))
        })?
        .call_method0("ravel")?;
    let v: PyReadonlyArrayDyn<f64> = a.extract()?;
    Ok(v.as_slice()?.to_vec())
}
