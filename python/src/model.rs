//! `diffeolab.Model`: a learned model as `model.npz` holds it, its arrays,
//! its structure (as `diffeolab analyse` finds it) and its predictions.

use crate::arrays::{self, err};
use dds::diffeo::Diffeo;
use dds_io::model_file::ModelFile;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A learned model: one map φ_j (a pull-back, `y1[i] ≈ y0[φ_j(i)]`) with
/// its uncertainty Γ (larger = less certain) per command.
#[pyclass(module = "diffeolab", frozen)]
pub struct Model {
    pub(crate) file: ModelFile,
}

impl Model {
    pub(crate) fn new(file: ModelFile) -> Self {
        Model { file }
    }

    fn shape(&self) -> [usize; 2] {
        let d = self.file.domain();
        [d.rows.len, d.cols.len]
    }

    /// An observation's shape: (H, W), or (N,) on a 1D domain.
    fn image_shape(&self) -> Vec<usize> {
        match self.shape() {
            [1, w] => vec![w],
            [h, w] => vec![h, w],
        }
    }

    /// The index of `command`: an int into `commands`, or a command's value.
    fn index(&self, py: Python<'_>, command: &Bound<'_, PyAny>) -> PyResult<usize> {
        let n = self.file.commands.len();
        if let Ok(j) = command.extract::<i64>() {
            return usize::try_from(j)
                .ok()
                .filter(|&j| j < n)
                .ok_or_else(|| err(format!("command {j}: the model has commands 0 … {}", n - 1)));
        }
        let u = arrays::command_row(py, command)?;
        self.file
            .commands
            .iter()
            .position(|c| *c == u)
            .ok_or_else(|| {
                err(format!(
                    "command {u:?}: not one of the model's commands {:?}",
                    self.file.commands
                ))
            })
    }
}

fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: Vec<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape)?.into_any())
}

fn phi_of<'py>(py: Python<'py>, maps: &[Diffeo], shape: [usize; 2]) -> PyResult<Bound<'py, PyAny>> {
    let cols = shape[1] as u32;
    let v: Vec<i32> = maps
        .iter()
        .flat_map(|m| {
            m.map()
                .iter()
                .flat_map(move |&s| [(s / cols) as i32, (s % cols) as i32])
        })
        .collect();
    array(py, v, vec![maps.len(), shape[0], shape[1], 2])
}

fn per_cell<'py>(
    py: Python<'py>,
    rows: Vec<f32>,
    n: usize,
    shape: [usize; 2],
) -> PyResult<Bound<'py, PyAny>> {
    array(py, rows, vec![n, shape[0], shape[1]])
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

#[pymethods]
impl Model {
    /// Read `model.npz` (as written by `diffeolab` or `Model.save`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        let file = py
            .detach(|| ModelFile::read(&path))
            .map_err(|e| err(e.to_string()))?;
        Ok(Model { file })
    }

    /// Write `model.npz` to `path` (the bytes `diffeolab` writes).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.file.write(&path))
            .map_err(|e| err(e.to_string()))
    }

    /// (n, d) float64: the command values, in alphabet order.
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = self.file.commands.first().map_or(0, |c| c.len());
        let v = self.file.commands.iter().flatten().copied().collect();
        array(py, v, vec![self.file.commands.len(), d])
    }

    /// (H, W): the domain's shape (H = 1 for a 1D domain).
    #[getter]
    fn domain_shape(&self) -> (usize, usize) {
        let [h, w] = self.shape();
        (h, w)
    }

    /// (n, H, W, 2) int32: the source cell (row, column) of each cell.
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        phi_of(py, &self.file.maps, self.shape())
    }

    /// (n, H, W) float32: Γ, larger = less certain.
    #[getter]
    fn gamma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self
            .file
            .maps
            .iter()
            .flat_map(|m| m.gamma().iter().copied())
            .collect();
        per_cell(py, v, self.file.maps.len(), self.shape())
    }

    /// (n, H, W) float32: the argmin margin (larger = more certain).
    #[getter]
    fn certainty<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.file.certainty.iter().flatten().copied().collect();
        per_cell(py, v, self.file.certainty.len(), self.shape())
    }

    /// The inverses learned from the reversed tuples, as a dict of `phi`,
    /// `gamma` and `certainty` arrays (shapes as above), or None.
    #[getter]
    fn inverse<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some((maps, cert)) = &self.file.inverses else {
            return Ok(None);
        };
        let d = pyo3::types::PyDict::new(py);
        d.set_item("phi", phi_of(py, maps, self.shape())?)?;
        let g = maps
            .iter()
            .flat_map(|m| m.gamma().iter().copied())
            .collect();
        d.set_item("gamma", per_cell(py, g, maps.len(), self.shape())?)?;
        let c = cert.iter().flatten().copied().collect();
        d.set_item("certainty", per_cell(py, c, cert.len(), self.shape())?)?;
        Ok(Some(d.into_any()))
    }

    /// (n, H, W, 2) float32: the sub-cell pull-back displacement (rows,
    /// columns), or None when not computed.
    #[getter]
    fn flow<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(flows) = &self.file.flows else {
            return Ok(None);
        };
        let [h, w] = self.shape();
        let v = flows
            .iter()
            .flat_map(|f| f.displacements().iter().flatten().copied())
            .collect();
        array(py, v, vec![flows.len(), h, w, 2]).map(Some)
    }

    /// (n,) uint64: tuples learned from, per command.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        array(py, self.file.counts.clone(), vec![self.file.counts.len()])
    }

    /// The metadata (a dict).
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.file.meta)
    }

    /// The command structure as `diffeolab analyse` finds it: a dict of
    /// `null_commands`, `redundant_groups`, `reversible_pairs` (command
    /// values), the same as indices (`*_indices`), the `tables` and the
    /// `detection` (each rule's numbers and decision).
    #[pyo3(signature = (method="paper", contrast=4.0))]
    fn structure<'py>(
        &self,
        py: Python<'py>,
        method: &str,
        contrast: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = crate::options::method(method)?;
        let contrast = crate::options::contrast(contrast)?;
        let model = self.file.model();
        let (tables, detection) = py
            .detach(|| {
                let t = model.tables(method)?;
                let d = dds::structure::explain(&t, contrast);
                Some((t, d))
            })
            .ok_or_else(|| {
                err(format!(
                    "method {}: the model has no learned inverses; use paper or weighted",
                    method.name()
                ))
            })?;
        let s = &detection.structure;
        let a = &self.file.commands;
        let v = serde_json::json!({
            "method": method.name(),
            "contrast": contrast,
            "null_commands": s.null_commands.iter().map(|&j| &a[j]).collect::<Vec<_>>(),
            "redundant_groups": s.redundant_groups.iter().map(|g| g.iter().map(|&j| &a[j]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "reversible_pairs": s.reversible_pairs.iter().map(|&(j, k)| [&a[j], &a[k]]).collect::<Vec<_>>(),
            "null_command_indices": s.null_commands,
            "redundant_group_indices": s.redundant_groups,
            "reversible_pair_indices": s.reversible_pairs,
            "tables": tables,
            "detection": detection,
        });
        json_to_py(py, &v)
    }

    /// Predict the observation after each prefix of `sequence` (commands as
    /// indices or values) from `y`: `(values, gamma)`, each (k, …) with the
    /// observation's shape; Γ starts at 0 and grows with each step.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
        sequence: Vec<Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let y = arrays::image(py, y, self.file.domain(), "y")?;
        if sequence.len() > dds::predict::MAX_PREDICT_STEPS {
            return Err(err(format!(
                "sequence of {} commands: at most {} steps are predicted",
                sequence.len(),
                dds::predict::MAX_PREDICT_STEPS
            )));
        }
        let idx: Vec<usize> = sequence
            .iter()
            .map(|c| self.index(py, c))
            .collect::<PyResult<_>>()?;
        let maps: Vec<&Diffeo> = idx.iter().map(|&j| &self.file.maps[j]).collect();
        let steps = py.detach(|| dds::predict::predict(&y, &maps));
        let mut shape = vec![steps.len()];
        shape.extend(self.image_shape());
        let (v, g): (Vec<Vec<f32>>, Vec<Vec<f32>>) = steps.into_iter().unzip();
        Ok((
            array(py, v.concat(), shape.clone())?,
            array(py, g.concat(), shape)?,
        ))
    }

    /// The observation after `command` (index or value) from `y`:
    /// `y1[i] = y[φ(i)]`.
    fn apply<'py>(
        &self,
        py: Python<'py>,
        y: &Bound<'py, PyAny>,
        command: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let y = arrays::image(py, y, self.file.domain(), "y")?;
        let j = self.index(py, command)?;
        array(py, self.file.maps[j].apply(&y), self.image_shape())
    }

    fn __repr__(&self) -> String {
        let [h, w] = self.shape();
        format!(
            "<diffeolab.Model: {} commands on {h}×{w}>",
            self.file.commands.len()
        )
    }
}
