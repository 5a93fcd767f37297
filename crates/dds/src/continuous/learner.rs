//! The continuous-command learner: one discrete learner whose commands are
//! the bins of a [`CommandSpace`], plus the exact sums of the commands that
//! fell into each bin.

use super::model::ContinuousModel;
use super::space::{CommandSpace, SpaceError, dequantise, quantise};
use crate::domain::Domain;
use crate::learn::{CheckedParams, Learner, LearnerParams, LearnerState, ParamError, StateError};

/// What a user sets: the discrete learner's parameters (window, images,
/// aggregation, …) and the command space.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousParams {
    /// The learner of each bin.
    pub learner: LearnerParams,
    /// The bins.
    pub space: CommandSpace,
    /// A bin with fewer tuples than this is left out of the model (its map
    /// is noise); at least 1. Default 5.
    pub min_tuples: u64,
    /// The fit's kernel bandwidth, in mean bin widths per axis; > 0.
    /// Default 1.
    pub bandwidth: f64,
}

impl ContinuousParams {
    /// Parameters with the defaults (`min_tuples` 5, `bandwidth` 1).
    pub fn new(learner: LearnerParams, space: CommandSpace) -> Self {
        ContinuousParams {
            learner,
            space,
            min_tuples: 5,
            bandwidth: 1.0,
        }
    }

    /// Check against a domain.
    pub fn check(&self, domain: Domain) -> Result<CheckedContinuous, ContinuousError> {
        let inner = self.learner.check(domain, self.space.len())?;
        if self.min_tuples == 0 {
            return Err(ContinuousError::MinTuples);
        }
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0) {
            return Err(ContinuousError::Bandwidth(self.bandwidth));
        }
        Ok(CheckedContinuous {
            inner,
            space: self.space.clone(),
            min_tuples: self.min_tuples,
            bandwidth: self.bandwidth,
        })
    }
}

/// Why a continuous learner, state or model was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ContinuousError {
    /// The discrete learner's parameters.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A state of the discrete learner.
    #[error(transparent)]
    State(#[from] StateError),
    /// A command.
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// `min_tuples = 0`.
    #[error("min_tuples = 0: give at least 1")]
    MinTuples,
    /// A bandwidth that is not finite and positive.
    #[error("bandwidth = {0}: must be finite and > 0 (in mean bin widths)")]
    Bandwidth(f64),
    /// Two states with different command spaces.
    #[error("the states have different command spaces: {ours} here, {theirs} in the other")]
    SpaceMismatch {
        /// This state's space.
        ours: String,
        /// The other's.
        theirs: String,
    },
    /// Command sums of the wrong length.
    #[error("command sums: {found} values, expected {expected} (bins × command dimension)")]
    Sums {
        /// Their length.
        found: usize,
        /// Bins × dimension.
        expected: usize,
    },
    /// The fixed-point command sums overflow.
    #[error("the command sums overflow: too many tuples in one bin")]
    Overflow,
    /// No bin has `min_tuples` tuples.
    #[error(
        "no command bin has {min} tuples or more ({total} tuples in all): learn from more data"
    )]
    NoBins {
        /// The minimum.
        min: u64,
        /// All tuples.
        total: u64,
    },
}

/// Parameters checked against a domain.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedContinuous {
    inner: CheckedParams,
    space: CommandSpace,
    min_tuples: u64,
    bandwidth: f64,
}

impl CheckedContinuous {
    /// The discrete learner's checked parameters (one command per bin).
    pub fn inner(&self) -> &CheckedParams {
        &self.inner
    }

    /// The command space.
    pub fn space(&self) -> &CommandSpace {
        &self.space
    }

    /// The fewest tuples a bin needs to enter the model.
    pub fn min_tuples(&self) -> u64 {
        self.min_tuples
    }

    /// The fit's bandwidth, in mean bin widths.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// A fresh learner. Its memory is that of the discrete learner with one
    /// command per bin (`bins × cells × window cells` sums, twice with the
    /// inverses), plus `bins × dim` command sums.
    pub fn learner(&self) -> ContinuousLearner {
        ContinuousLearner {
            checked: self.clone(),
            inner: self.inner.learner(),
            u_sums: vec![0; self.space.len() * self.space.dim()],
        }
    }
}

/// The learner: feed it `(u, y0, y1)`, finish it into a [`ContinuousModel`].
pub struct ContinuousLearner {
    checked: CheckedContinuous,
    inner: Box<dyn Learner>,
    u_sums: Vec<i64>,
}

impl ContinuousLearner {
    /// Learn from one tuple: command `u` took `y0` to `y1`. A command
    /// outside the space (or not finite, or of the wrong dimension) is
    /// refused and learns nothing; the caller counts it. Returns the bin.
    pub fn update(&mut self, u: &[f64], y0: &[f32], y1: &[f32]) -> Result<usize, ContinuousError> {
        let b = self.checked.space.bin(u)?;
        let d = self.checked.space.dim();
        let mut sums = self.u_sums[b * d..(b + 1) * d].to_vec();
        for (s, &x) in sums.iter_mut().zip(u) {
            *s = s
                .checked_add(quantise(x))
                .ok_or(ContinuousError::Overflow)?;
        }
        self.u_sums[b * d..(b + 1) * d].copy_from_slice(&sums);
        self.inner.update(b, y0, y1);
        Ok(b)
    }

    /// Tuples learned per bin.
    pub fn counts(&self) -> Vec<u64> {
        self.inner.counts()
    }

    /// Bytes in use.
    pub fn memory_bytes(&self) -> usize {
        self.inner.memory_bytes() + self.u_sums.len() * 8
    }

    /// The statistics so far.
    pub fn state(&mut self) -> ContinuousState {
        ContinuousState {
            checked: self.checked.clone(),
            inner: self.inner.state(),
            u_sums: self.u_sums.clone(),
        }
    }

    /// The model (bins with at least `min_tuples` tuples), finished from
    /// the learner's own sums: no copy of the statistics (the peak memory
    /// is the learner's, [`Self::memory_bytes`], plus the model).
    pub fn finish(self) -> Result<ContinuousModel, ContinuousError> {
        let counts = self.inner.counts();
        let means = means(&self.u_sums, &counts, self.checked.space.dim());
        finish_bins(self.checked, self.inner, &counts, &means)
    }
}

/// What a continuous learner has summed: the discrete learner's state and
/// the fixed-point command sums, both exact to merge for the 8-bit learner
/// (the command sums are exact for both).
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousState {
    checked: CheckedContinuous,
    inner: LearnerState,
    u_sums: Vec<i64>,
}

impl ContinuousState {
    /// A state from its parts (as saved): `inner` learned with one command
    /// per bin of `params.space`, `u_sums` laid out `(bin, axis)`.
    pub fn new(
        params: &ContinuousParams,
        inner: LearnerState,
        u_sums: Vec<i64>,
    ) -> Result<Self, ContinuousError> {
        let checked = params.check(inner.domain())?;
        let expected = params.space.len() * params.space.dim();
        if u_sums.len() != expected {
            return Err(ContinuousError::Sums {
                found: u_sums.len(),
                expected,
            });
        }
        if inner.n_commands() != params.space.len() {
            return Err(StateError::Mismatch {
                what: "number of commands",
                ours: params.space.len().to_string(),
                theirs: inner.n_commands().to_string(),
            }
            .into());
        }
        Ok(ContinuousState {
            checked,
            inner,
            u_sums,
        })
    }

    /// The checked parameters.
    pub fn checked(&self) -> &CheckedContinuous {
        &self.checked
    }

    /// The discrete learner's state.
    pub fn inner(&self) -> &LearnerState {
        &self.inner
    }

    /// The fixed-point command sums, `(bin, axis)`.
    pub fn command_sums(&self) -> &[i64] {
        &self.u_sums
    }

    /// Add a state learned with the same settings on other data.
    pub fn add(&mut self, other: &ContinuousState) -> Result<(), ContinuousError> {
        if self.checked.space != other.checked.space {
            return Err(ContinuousError::SpaceMismatch {
                ours: self.checked.space.to_string(),
                theirs: other.checked.space.to_string(),
            });
        }
        let mut sums = self.u_sums.clone();
        for (a, b) in sums.iter_mut().zip(&other.u_sums) {
            *a = a.checked_add(*b).ok_or(ContinuousError::Overflow)?;
        }
        self.inner.add(&other.inner)?;
        self.u_sums = sums;
        Ok(())
    }

    /// The mean command of each bin (`None` for an empty bin).
    pub fn means(&self) -> Vec<Option<Vec<f64>>> {
        means(
            &self.u_sums,
            &self.inner.forward().counts,
            self.checked.space.dim(),
        )
    }

    /// The model from the bins with at least `min_tuples` tuples.
    pub fn finish(&self) -> Result<ContinuousModel, ContinuousError> {
        let counts = &self.inner.forward().counts;
        finish_bins(
            self.checked.clone(),
            self.inner.learner(),
            counts,
            &self.means(),
        )
    }
}

/// The mean command of each bin from the fixed-point sums laid out
/// `(bin, axis)` (`None` for an empty bin).
fn means(u_sums: &[i64], counts: &[u64], d: usize) -> Vec<Option<Vec<f64>>> {
    counts
        .iter()
        .enumerate()
        .map(|(b, &n)| {
            (n > 0).then(|| {
                u_sums[b * d..(b + 1) * d]
                    .iter()
                    .map(|&s| dequantise(s) / n as f64)
                    .collect()
            })
        })
        .collect()
}

/// The model of the bins with at least `min_tuples` tuples, finished by
/// `inner` (the discrete learner of every bin).
fn finish_bins(
    checked: CheckedContinuous,
    inner: Box<dyn Learner>,
    counts: &[u64],
    means: &[Option<Vec<f64>>],
) -> Result<ContinuousModel, ContinuousError> {
    let kept: Vec<usize> = (0..counts.len())
        .filter(|&b| counts[b] >= checked.min_tuples)
        .collect();
    if kept.is_empty() {
        return Err(ContinuousError::NoBins {
            min: checked.min_tuples,
            total: counts.iter().sum(),
        });
    }
    let model = inner
        .finish_commands(&kept)
        .expect("every kept bin has tuples");
    let kept_means = kept
        .iter()
        .map(|&b| means[b].clone().expect("kept bins have tuples"))
        .collect();
    Ok(ContinuousModel::new(
        checked,
        kept,
        counts.to_vec(),
        kept_means,
        model,
    ))
}
