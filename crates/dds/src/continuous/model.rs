//! A continuous-command model: the map φ_u, its uncertainty Γ_u, certainty
//! and sub-cell flow at any command `u` the data cover.

use super::fit::{BinFlow, LocalFit, local_fit};
use super::learner::CheckedContinuous;
use super::space::{CommandSpace, SpaceError};
use crate::diffeo::Diffeo;
use crate::domain::Domain;
use crate::flow::Flow;
use crate::learn::Model;

/// Why a command cannot be evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RangeError {
    /// Outside the command space (or not a command of its dimension).
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// Inside the space, in a bin with too few tuples: the data do not
    /// cover it, and the model does not extrapolate.
    #[error(
        "command {u:?} lies in a bin with {count} training tuple(s) (the model keeps bins with {min} or more): the data do not cover it"
    )]
    Uncovered {
        /// The command.
        u: Vec<f64>,
        /// Tuples in its bin.
        count: u64,
        /// The minimum for a bin to count.
        min: u64,
    },
}

/// The model at one command.
#[derive(Clone, Debug)]
pub struct AtCommand {
    /// The flow (sub-cell pull-back displacements).
    pub flow: Flow,
    /// The integer map (the flow rounded), with Γ.
    pub map: Diffeo,
    /// The certainty per cell (kernel-weighted margin of the bins).
    pub certainty: Vec<f32>,
    /// `∂d/∂u` per cell and axis (see [`super::fit::LocalFit::slope`]).
    pub slope: Vec<Vec<[f32; 2]>>,
}

/// What was learned from `(u, y0, y1)` tuples.
#[derive(Clone, Debug)]
pub struct ContinuousModel {
    checked: CheckedContinuous,
    bins: Vec<usize>,
    /// Training tuples of every bin of the space, kept or not.
    counts: Vec<u64>,
    means: Vec<Vec<f64>>,
    model: Model,
    flows: Vec<Flow>,
}

impl ContinuousModel {
    /// `counts`: the training tuples of every bin of the space.
    pub(super) fn new(
        checked: CheckedContinuous,
        bins: Vec<usize>,
        counts: Vec<u64>,
        means: Vec<Vec<f64>>,
        model: Model,
    ) -> Self {
        let flows = match &model.flows {
            Some(f) => f.clone(),
            None => model.maps.iter().map(Flow::from_diffeo).collect(),
        };
        ContinuousModel {
            checked,
            bins,
            counts,
            means,
            model,
            flows,
        }
    }

    /// The command space.
    pub fn space(&self) -> &CommandSpace {
        self.checked.space()
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        self.model.domain
    }

    /// The bins kept (indices into the space), in model order.
    pub fn bins(&self) -> &[usize] {
        &self.bins
    }

    /// The mean command of each kept bin.
    pub fn bin_commands(&self) -> &[Vec<f64>] {
        &self.means
    }

    /// The discrete model of the kept bins (one map per bin, in order).
    pub fn bin_model(&self) -> &Model {
        &self.model
    }

    /// The sub-cell flow of each kept bin.
    pub fn bin_flows(&self) -> &[Flow] {
        &self.flows
    }

    /// The kernel bandwidth per axis (in command units).
    pub fn bandwidths(&self) -> Vec<f64> {
        self.space()
            .axes()
            .iter()
            .map(|a| self.checked.bandwidth() * a.mean_width())
            .collect()
    }

    /// The fit's bandwidths at `u`: per axis, the bandwidth factor times
    /// the width of the bin `u` falls in (an adaptive kernel: narrow bins,
    /// where the data are dense or where the experiment cut the space —
    /// the still command's deadband — weigh their own bins most). With
    /// uniform bins this is [`Self::bandwidths`].
    pub fn bandwidths_at(&self, u: &[f64]) -> Vec<f64> {
        self.space()
            .axes()
            .iter()
            .zip(u)
            .map(|(a, &x)| {
                let w = a.width_at(x).unwrap_or_else(|| a.mean_width());
                self.checked.bandwidth() * w.max(1e-9 * a.mean_width())
            })
            .collect()
    }

    /// Whether the data cover `u`: inside the space, in a kept bin.
    pub fn covers(&self, u: &[f64]) -> Result<(), RangeError> {
        let b = self.space().bin(u)?;
        if self.bins.binary_search(&b).is_ok() {
            return Ok(());
        }
        Err(RangeError::Uncovered {
            u: u.to_vec(),
            count: self.counts[b],
            min: self.checked.min_tuples(),
        })
    }

    fn fit(&self, u: &[f64]) -> LocalFit {
        let bins: Vec<BinFlow> = (0..self.bins.len())
            .map(|k| BinFlow {
                mean: &self.means[k],
                disp: self.flows[k].displacements(),
                certainty: &self.model.certainty[k],
            })
            .collect();
        local_fit(&bins, u, &self.bandwidths_at(u))
    }

    /// φ_u, Γ_u, the certainty and the flow at `u`; an error when the data
    /// do not cover `u` (never an extrapolation).
    pub fn at(&self, u: &[f64]) -> Result<AtCommand, RangeError> {
        self.covers(u)?;
        let fit = self.fit(u);
        let d = self.domain();
        let certainties: Vec<&[f32]> = self.model.certainty.iter().map(|c| c.as_slice()).collect();
        let gammas: Vec<&[f32]> = self.model.maps.iter().map(|m| m.gamma()).collect();
        let certainty = kernel_mean(&fit.kernel, &certainties);
        let gamma = kernel_mean(&fit.kernel, &gammas);
        let map = (0..d.len())
            .map(|i| {
                let (r, c) = d.coords(i);
                let [dr, dc] = fit.disp[i];
                let to = |x: usize, v: f32, len: usize, wraps: bool| -> usize {
                    let t = x as i64 + v.round() as i64;
                    if wraps {
                        t.rem_euclid(len as i64) as usize
                    } else {
                        t.clamp(0, len as i64 - 1) as usize
                    }
                };
                let rr = to(r, dr, d.rows.len, d.rows.wraps);
                let cc = to(c, dc, d.cols.len, d.cols.wraps);
                d.cell(rr, cc) as u32
            })
            .collect();
        Ok(AtCommand {
            flow: Flow::new(d, fit.disp),
            map: Diffeo::from_parts(d, map, gamma),
            certainty,
            slope: fit.slope,
        })
    }

    /// The generator fields at `u0`: per cell and command axis, the
    /// derivative of the displacement (`[dr, dc]` per unit of the axis).
    /// At the zero command these are the fields of small motions.
    pub fn generators(&self, u0: &[f64]) -> Result<Vec<Vec<[f32; 2]>>, RangeError> {
        self.covers(u0)?;
        Ok(self.fit(u0).slope)
    }
}

/// The kernel-weighted mean over the bins of a per-cell quantity.
fn kernel_mean(kernel: &[f64], per_bin: &[&[f32]]) -> Vec<f32> {
    let total: f64 = kernel.iter().sum();
    (0..per_bin[0].len())
        .map(|i| {
            let s: f64 = kernel
                .iter()
                .zip(per_bin)
                .map(|(w, v)| w * v[i] as f64)
                .sum();
            (s / total) as f32
        })
        .collect()
}
