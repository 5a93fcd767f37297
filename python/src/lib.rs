//! `import diffeolab`: the DDS learner (Censi, ICRA 2012) from NumPy.
//!
//! `fit(frames, commands, …)` learns a [`model::Model`] as `diffeolab fit`
//! does, from the same code (`dds::fit`, `dds_io::fit_file`), so a model
//! saved here has the bytes of the CLI's; `Learner` learns tuple by tuple;
//! `Model` loads, saves and explains `model.npz`. Errors are
//! `diffeolab.DiffeolabError` (a `ValueError`) with the CLI's messages.
//! The GIL is released while learning.

use pyo3::prelude::*;

mod arrays;
mod learner;
mod model;
mod options;

pyo3::create_exception!(
    diffeolab,
    DiffeolabError,
    pyo3::exceptions::PyValueError,
    "Bad input or a damaged file; the message is the CLI's."
);

/// The metadata's `source` for a model learned here: `source` given as a
/// dict (as JSON), else where the data came from.
fn source_json(py: Python<'_>, source: Option<&Bound<'_, PyAny>>) -> PyResult<serde_json::Value> {
    let Some(s) = source else {
        return Ok(serde_json::json!({"frames": "(Python array)", "commands": "(Python array)"}));
    };
    let text: String = py.import("json")?.call_method1("dumps", (s,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| arrays::err(format!("source: {e}")))
}

/// Learn one map per distinct command from `frames` and `commands`, as
/// `diffeolab fit` does. See the `.pyi` for the parameters.
#[pyfunction]
#[pyo3(signature = (frames, commands, *, window=None, interval=1, wrap="none", aggregation="none", aggregation_radius=(1, 1), images=None, min_tuples=10, method="paper", contrast=4.0, source=None))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    frames: &Bound<'_, PyAny>,
    commands: &Bound<'_, PyAny>,
    window: Option<&Bound<'_, PyAny>>,
    interval: usize,
    wrap: &str,
    aggregation: &str,
    aggregation_radius: (usize, usize),
    images: Option<&str>,
    min_tuples: u64,
    method: &str,
    contrast: f64,
    source: Option<&Bound<'_, PyAny>>,
) -> PyResult<model::Model> {
    options::contrast(contrast)?;
    options::method(method)?;
    let wrap = options::wrap(wrap)?;
    let frames = arrays::frames(py, frames, wrap)?;
    let commands = arrays::commands(py, commands, "commands")?;
    let radius = options::radius(window, frames.domain)?;
    let images = options::images(images, frames.u8)?;
    let aggregation = options::aggregation(aggregation, aggregation_radius)?;
    let params = options::params(radius, images, aggregation);
    let settings = dds_io::fit_file::FitSettings {
        search_radius: radius,
        interval,
        u8: matches!(images, dds::learn::Images::U8 { .. }),
        wrap,
        min_tuples,
        method: method.to_string(),
        contrast,
        aggregation,
    }
    .json();
    let source = source_json(py, source)?;
    let domain = frames.domain;
    let values = frames.values.slice();
    let slice = dds::fit::FrameSlice {
        domain,
        values: &values,
        u8: false,
    };
    let fitted = py
        .detach(|| dds::fit::fit(slice, &commands, interval, params, min_tuples, false))
        .map_err(|e| arrays::err(e.0))?;
    let file = dds_io::fit_file::fit_model_file(&fitted.alphabet, &fitted.model, &settings, source);
    Ok(model::Model::new(file))
}

#[pymodule]
fn diffeolab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DiffeolabError", m.py().get_type::<DiffeolabError>())?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_class::<model::Model>()?;
    m.add_class::<learner::Learner>()?;
    Ok(())
}
