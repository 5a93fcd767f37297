//! `diffeolab.Learner`: learning tuple by tuple, states that merge.

use crate::arrays::{self, err};
use crate::model::Model;
use crate::options;
use dds::domain::Domain;
use dds::learn::LearnerState;
use dds_io::state_file::StateFile;
use pyo3::prelude::*;
use std::sync::Mutex;

/// An incremental learner: `update(command, y0, y1)` for each tuple
/// "command took y0 to y1", then `finish()`.
#[pyclass(module = "diffeolab", frozen)]
pub struct Learner {
    inner: Mutex<Box<dyn dds::learn::Learner>>,
    commands: Vec<Vec<f64>>,
    domain: Domain,
    settings: serde_json::Value,
}

impl Learner {
    fn index(&self, py: Python<'_>, command: &Bound<'_, PyAny>) -> PyResult<usize> {
        let n = self.commands.len();
        if let Ok(j) = command.extract::<i64>() {
            return usize::try_from(j).ok().filter(|&j| j < n).ok_or_else(|| {
                err(format!(
                    "command {j}: the learner has commands 0 … {}",
                    n - 1
                ))
            });
        }
        let u = arrays::command_row(py, command)?;
        self.commands.iter().position(|c| *c == u).ok_or_else(|| {
            err(format!(
                "command {u:?}: not one of the learner's commands {:?}",
                self.commands
            ))
        })
    }

    fn state_now(&self) -> LearnerState {
        self.inner.lock().expect("not poisoned").state()
    }
}

#[pymethods]
impl Learner {
    /// A learner of one map per row of `commands` ((n, d), distinct) on
    /// observations of `shape` ((H, W), or N for a 1D domain).
    #[new]
    #[pyo3(signature = (shape, commands, *, window=None, wrap="none", aggregation="none", aggregation_radius=(1, 1), images="f32"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        shape: &Bound<'_, PyAny>,
        commands: &Bound<'_, PyAny>,
        window: Option<&Bound<'_, PyAny>>,
        wrap: &str,
        aggregation: &str,
        aggregation_radius: (usize, usize),
        images: &str,
    ) -> PyResult<Self> {
        let (h, w) = match shape.extract::<usize>() {
            Ok(n) => (1, n),
            Err(_) => shape.extract::<(usize, usize)>().map_err(|_| {
                err(format!(
                    "shape {shape}: give (H, W) or N, whole numbers ≥ 1"
                ))
            })?,
        };
        if h == 0 || w == 0 || h.saturating_mul(w) > 1 << 26 {
            return Err(err(format!(
                "shape ({h}, {w}): each side ≥ 1, at most 2^26 cells"
            )));
        }
        let wrap = options::wrap(wrap)?;
        let domain = dds::fit::frame_domain(h, w, wrap);
        let commands = arrays::commands(py, commands, "commands")?;
        if let Some((j, k)) = (0..commands.len())
            .flat_map(|k| (0..k).map(move |j| (j, k)))
            .find(|&(j, k)| commands[j] == commands[k])
        {
            return Err(err(format!(
                "commands: rows {j} and {k} are both {:?}; give each command once",
                commands[j]
            )));
        }
        let radius = options::radius(window, domain)?;
        let images = options::images(Some(images), false)?;
        let aggregation = options::aggregation(aggregation, aggregation_radius)?;
        let params = options::params(radius, images, aggregation);
        let checked = params
            .check(domain, commands.len())
            .map_err(|e| err(format!("learner: {e}")))?;
        let settings = dds_io::fit_file::FitSettings {
            search_radius: radius,
            interval: 1,
            u8: matches!(images, dds::learn::Images::U8 { .. }),
            wrap,
            min_tuples: 1,
            method: "paper".into(),
            contrast: 4.0,
            aggregation,
        }
        .json();
        Ok(Learner {
            inner: Mutex::new(checked.learner()),
            commands,
            domain,
            settings,
        })
    }

    /// Learn from one tuple: `command` (index or value) took `y0` to `y1`.
    fn update(
        &self,
        py: Python<'_>,
        command: &Bound<'_, PyAny>,
        y0: &Bound<'_, PyAny>,
        y1: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let j = self.index(py, command)?;
        let y0 = arrays::image(py, y0, self.domain, "y0")?;
        let y1 = arrays::image(py, y1, self.domain, "y1")?;
        py.detach(|| self.inner.lock().expect("not poisoned").update(j, &y0, &y1));
        Ok(())
    }

    /// (n,) tuples learned so far, per command.
    #[getter]
    fn counts(&self) -> Vec<u64> {
        self.inner.lock().expect("not poisoned").counts()
    }

    /// The sufficient statistics as the bytes of a state file (the format
    /// of `fit --state`; write them to a `.npz` to keep them).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        let file = StateFile {
            state: self.state_now(),
            commands: self.commands.clone(),
            trajectory: Vec::new(),
            sample_readings: Vec::new(),
            meta: serde_json::json!({"source": {"kind": "python", "settings": self.settings}}),
        };
        pyo3::types::PyBytes::new(py, &file.to_bytes())
    }

    /// Add the statistics of `other` (same shape, commands and settings,
    /// learned from other data): as if this learner had seen its tuples too.
    fn merge(&self, other: &Learner) -> PyResult<()> {
        if other.commands != self.commands
            || other.settings != self.settings
            || other.domain != self.domain
        {
            return Err(err(format!(
                "merge: other commands, domain or settings ({:?}, {:?} vs {:?}, {:?}); merge learners of the same",
                self.commands, self.settings, other.commands, other.settings
            )));
        }
        let theirs = other.state_now();
        let mut inner = self.inner.lock().expect("not poisoned");
        let mut mine = inner.state();
        mine.add(&theirs).map_err(|e| err(format!("merge: {e}")))?;
        *inner = mine.learner();
        Ok(())
    }

    /// The model learned so far (the learner can go on learning).
    fn finish(&self, py: Python<'_>) -> PyResult<Model> {
        let state = self.state_now();
        let model = py
            .detach(|| state.learner().finish())
            .map_err(|e| err(e.to_string()))?;
        let source = serde_json::json!({"kind": "python Learner"});
        let mut file =
            dds_io::fit_file::fit_model_file(&self.commands, &model, &self.settings, source);
        file.meta["learner"]["tuple_interval_frames"] = serde_json::Value::Null;
        Ok(Model::new(file))
    }
}
