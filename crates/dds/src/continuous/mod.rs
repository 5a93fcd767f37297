//! Continuous commands: a model whose map depends on the command value.
//!
//! Real robots send real-valued commands (a speed and a turn rate, two
//! wheel speeds) that vary all the time. A [`ContinuousLearner`] takes
//! tuples `(u, y0, y1)` with `u ∈ R^d` (any `d ≥ 1`) and gives, for any `u`
//! the data cover, the map φ_u (a pull-back, `y1[i] ≈ y0[φ_u(i)]`), its
//! uncertainty Γ_u (larger = less certain), the certainty and the sub-cell
//! flow ([`ContinuousModel::at`]); for a `u` the data do not cover it says
//! so ([`RangeError`]) and never extrapolates.
//!
//! # How
//! 1. The command space is cut into bins ([`CommandSpace`]: per axis,
//!    increasing edges — uniform, or at the quantiles of the data so that
//!    dense parts get narrow bins). Each bin is one command of the
//!    discrete learner of [`crate::learn`] (f32 or exact 8-bit images,
//!    with its cost aggregation), which learns the bin's map, certainty and
//!    sub-cell flow; the commands that fell into each bin are summed in
//!    fixed point ([`space::QUANTUM`]), so each bin's mean command is
//!    exact. Both kinds of sums add: states learned apart (shards) merge
//!    with [`ContinuousState::add`], exactly for the 8-bit learner and for
//!    the command sums (the f32 sums in the caller's fixed order).
//! 2. At a query `u`, per cell, a certainty-weighted local-linear
//!    regression over the bins near `u` ([`fit`]) gives the displacement
//!    and its derivative in `u`. A model linear in `u` could not be right
//!    for a car-like robot (it turns by speed × tan(steering)); the local
//!    fit follows any smooth dependence, and at the zero command its
//!    derivative is the generator field of each command axis
//!    ([`ContinuousModel::generators`]), the infinitesimal model of the
//!    bilinear (BDS/BGDS) learners.
//! 3. The structure of the space — null, reversible and redundant
//!    directions — comes from the discrete rules applied at probe commands
//!    ([`structure`]).
//!
//! # Memory
//! The learner holds the discrete learner's sums for every bin:
//! `bins × cells × window cells × 4` bytes (f32; 8 for the 8-bit learner's
//! `u64` sums), twice with the inverses, plus its batch buffers
//! ([`crate::estimator::memory_bytes`] with `n_commands = bins` gives the
//! whole, before allocating) and `bins × d × 8` bytes of command sums;
//! [`space::MAX_BINS`] bounds the bins. No tuple is held: each goes into
//! the sums as it arrives. [`ContinuousLearner::finish`] finishes the
//! kept bins from the learner's own sums, without copying them, so the
//! peak is the learner's memory plus the model (per kept bin a map, Γ,
//! certainty and flow: about 20 bytes per cell) and one bin's pooled costs
//! while it is finished. [`ContinuousState::finish`] holds the state and
//! one learner built from it (twice the sums). Evaluating the model at a
//! command ([`ContinuousModel::at`]) allocates its result, `O(cells × d)`,
//! and no copy of the bins.
//!
//! ```
//! use dds::continuous::{AxisBins, CommandSpace, ContinuousParams};
//! use dds::domain::Domain;
//! use dds::learner::LearnerParams;
//! use dds::diffeo::Diffeo;
//! use dds::synthetic::random_image;
//!
//! // A ring of 60 cells; command u ∈ [−3, 3] moves the content by u cells,
//! // so its pull-back displacement is −u (y1[i] = y0[i − u]).
//! let d = Domain::new_1d(60, true);
//! let space = CommandSpace::new(vec![AxisBins::uniform(-3.5, 3.5, 7).unwrap()]).unwrap();
//! let learner = LearnerParams { search_radius: [0, 4], ..LearnerParams::default() };
//! let mut l = ContinuousParams::new(learner, space).check(d).unwrap().learner();
//! for k in 0..700u64 {
//!     let u = (k % 7) as f64 - 3.0;
//!     let y0 = random_image(d, k);
//!     let y1 = Diffeo::translation(d, 0, u as i32).apply(&y0);
//!     l.update(&[u], &y0, &y1).unwrap();
//! }
//! let model = l.finish().unwrap();
//! let at = model.at(&[2.0]).unwrap();
//! assert!((at.flow.displacements()[10][1] + 2.0).abs() < 0.2);
//! assert!(model.at(&[3.9]).is_err()); // outside the data: refused
//! ```

pub mod evaluate;
pub mod fit;
mod learner;
mod model;
pub mod space;
pub mod structure;
#[cfg(test)]
mod tests;
pub mod tuples;

pub use learner::{
    CheckedContinuous, ContinuousError, ContinuousLearner, ContinuousParams, ContinuousState,
};
pub use model::{AtCommand, ContinuousModel, RangeError};
pub use space::{AxisBins, CommandSpace, SpaceError};
