//! A learner's sufficient statistics, to save, add and learn on from.
//!
//! For each command `j`, cell `i` and window offset `o`, the learner keeps
//! `Σ |y1[i] − y0[i + o]|` over its tuples and the number of tuples: the
//! statistics of disjoint data add up, so a long log or a long simulation
//! can be learned in parts (shards) and the parts merged. The 8-bit
//! learner sums integers: merging is exact and independent of the order.
//! The f32 learner sums floats: adding states in a different order may
//! change the last bits, so callers that need reproducible results add
//! them in a fixed order ([`LearnerState::add`] adds one state; the order
//! is the caller's).
//!
//! ```
//! use dds::domain::Domain;
//! use dds::diffeo::Diffeo;
//! use dds::learner::{Learner, LearnerParams};
//! use dds::synthetic::pairs;
//!
//! let d = Domain::new_1d(30, true);
//! let truth = Diffeo::translation(d, 0, 1);
//! let params = LearnerParams { search_radius: [0, 3], ..LearnerParams::default() };
//! let checked = params.check(d, 1).unwrap();
//! // two halves of the data, learned apart
//! let mut parts = Vec::new();
//! for seed in [1, 2] {
//!     let mut l = checked.learner();
//!     for (y0, y1) in pairs(&truth, 20, seed) {
//!         l.update(0, &y0, &y1);
//!     }
//!     parts.push(l.state());
//! }
//! let mut merged = parts[0].clone();
//! merged.add(&parts[1]).unwrap();
//! assert_eq!(merged.forward().counts, [40]);
//! let model = merged.learner().finish().unwrap();
//! assert_eq!(model.maps[0].map(), truth.map());
//! ```

use super::{CheckedParams, Images, LearnerParams, ParamError};
use crate::domain::Domain;

/// Sums of absolute differences, laid out (command, cell, offset) with the
/// offsets of a window of radius `(R, C)` in row-major `(dr + R, dc + C)`
/// order ([`crate::estimator::SearchWindow::index`]); 0 where the source
/// cell is outside the domain.
#[derive(Clone, Debug, PartialEq)]
pub enum Sums {
    /// The f32 learner's sums, in signal units.
    F32(Vec<f32>),
    /// The 8-bit learner's sums, in 8-bit units (exact).
    U8(Vec<u64>),
}

impl Sums {
    fn len(&self) -> usize {
        match self {
            Sums::F32(v) => v.len(),
            Sums::U8(v) => v.len(),
        }
    }
}

/// The statistics of one direction (the maps, or the inverses from the
/// reversed tuples).
#[derive(Clone, Debug, PartialEq)]
pub struct Statistics {
    /// The sums.
    pub sums: Sums,
    /// Tuples summed, per command.
    pub counts: Vec<u64>,
}

/// Why a state was refused, or two states could not be added.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StateError {
    /// The parameters are not valid for the domain.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// Arrays of the wrong size.
    #[error("{what}: {found} values, expected {expected}")]
    Size {
        /// Which array.
        what: &'static str,
        /// Its length.
        found: usize,
        /// The length the domain, window and alphabet need.
        expected: usize,
    },
    /// A sum that cannot come from data.
    #[error("{what}: value {value} at index {index}; sums are finite and ≥ 0")]
    Value {
        /// Which array.
        what: &'static str,
        /// Where.
        index: usize,
        /// The value.
        value: f32,
    },
    /// The two states were learned with different settings.
    #[error("the states differ in {what}: {ours} here, {theirs} in the other")]
    Mismatch {
        /// What differs.
        what: &'static str,
        /// This state's value.
        ours: String,
        /// The other's.
        theirs: String,
    },
    /// The 8-bit sums would overflow (more data than 2^64 / 255 tuples).
    #[error("the 8-bit sums overflow: too many tuples in one state")]
    Overflow,
}

/// What a learner has summed: enough to finish it, save it, or add it to
/// the state of another learner with the same settings.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnerState {
    checked: CheckedParams,
    forward: Statistics,
    inverse: Option<Statistics>,
}

impl LearnerState {
    /// A state from its parts, checked: `params` valid on `domain` with
    /// `n_commands`, `forward` (and `inverse`, present exactly when
    /// `params.learn_inverses`) of the sizes the window needs, of the kind
    /// `params.images` says, with finite non-negative sums.
    pub fn new(
        params: LearnerParams,
        domain: Domain,
        n_commands: usize,
        forward: Statistics,
        inverse: Option<Statistics>,
    ) -> Result<Self, StateError> {
        let checked = params.check(domain, n_commands)?;
        let state = LearnerState {
            checked,
            forward,
            inverse,
        };
        state.check_statistics()?;
        Ok(state)
    }

    pub(crate) fn from_checked(
        checked: CheckedParams,
        forward: Statistics,
        inverse: Option<Statistics>,
    ) -> Self {
        LearnerState {
            checked,
            forward,
            inverse,
        }
    }

    fn check_statistics(&self) -> Result<(), StateError> {
        let c = &self.checked;
        let n = c.n_commands();
        let expected = n * c.domain().len() * c.window().cells();
        let u8 = matches!(c.params().images, Images::U8 { .. });
        let dirs = [
            ("sums", Some(&self.forward)),
            ("inverse sums", self.inverse.as_ref()),
        ];
        if c.params().learn_inverses != self.inverse.is_some() {
            return Err(StateError::Mismatch {
                what: "inverse statistics",
                ours: if self.inverse.is_some() {
                    "present"
                } else {
                    "absent"
                }
                .into(),
                theirs: format!("learn_inverses = {}", c.params().learn_inverses),
            });
        }
        for (what, s) in dirs {
            let Some(s) = s else { continue };
            if s.counts.len() != n {
                return Err(StateError::Size {
                    what: "counts",
                    found: s.counts.len(),
                    expected: n,
                });
            }
            if s.sums.len() != expected {
                return Err(StateError::Size {
                    what,
                    found: s.sums.len(),
                    expected,
                });
            }
            match &s.sums {
                Sums::F32(v) if !u8 => {
                    if let Some((index, &value)) = v
                        .iter()
                        .enumerate()
                        .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
                    {
                        return Err(StateError::Value { what, index, value });
                    }
                }
                Sums::U8(_) if u8 => {}
                _ => {
                    return Err(StateError::Mismatch {
                        what: "sum type",
                        ours: if u8 { "8-bit learner" } else { "f32 learner" }.into(),
                        theirs: "the other learner's sums".into(),
                    });
                }
            }
        }
        Ok(())
    }

    /// The parameters (the batch size is the learner's, not the data's).
    pub fn params(&self) -> &LearnerParams {
        self.checked.params()
    }

    /// The checked parameters.
    pub fn checked(&self) -> &CheckedParams {
        &self.checked
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        self.checked.domain()
    }

    /// The number of commands.
    pub fn n_commands(&self) -> usize {
        self.checked.n_commands()
    }

    /// The statistics of the maps.
    pub fn forward(&self) -> &Statistics {
        &self.forward
    }

    /// The statistics of the inverses, when learned.
    pub fn inverse(&self) -> Option<&Statistics> {
        self.inverse.as_ref()
    }

    /// The statistics of the maps and of the inverses, taken out.
    pub fn into_statistics(self) -> (Statistics, Option<Statistics>) {
        (self.forward, self.inverse)
    }

    /// Add the statistics of `other`, learned with the same settings (the
    /// batch size aside) on other data.
    pub fn add(&mut self, other: &LearnerState) -> Result<(), StateError> {
        self.compatible(other)?;
        add_into(&mut self.forward, &other.forward)?;
        if let (Some(a), Some(b)) = (&mut self.inverse, &other.inverse) {
            add_into(a, b)?;
        }
        Ok(())
    }

    fn compatible(&self, other: &LearnerState) -> Result<(), StateError> {
        let (a, b) = (&self.checked, &other.checked);
        let differ =
            |what, ours: String, theirs: String| Err(StateError::Mismatch { what, ours, theirs });
        if a.domain() != b.domain() {
            return differ("domain", a.domain().describe(), b.domain().describe());
        }
        if a.window() != b.window() {
            let r = |c: &CheckedParams| format!("{:?}", c.params().search_radius);
            return differ("search radius (cells)", r(a), r(b));
        }
        if a.n_commands() != b.n_commands() {
            return differ(
                "number of commands",
                a.n_commands().to_string(),
                b.n_commands().to_string(),
            );
        }
        let (pa, pb) = (a.params(), b.params());
        if pa.images != pb.images {
            return differ(
                "images",
                format!("{:?}", pa.images),
                format!("{:?}", pb.images),
            );
        }
        if pa.still_preference != pb.still_preference {
            return differ(
                "still_preference",
                pa.still_preference.to_string(),
                pb.still_preference.to_string(),
            );
        }
        if pa.learn_inverses != pb.learn_inverses {
            return differ(
                "learn_inverses",
                pa.learn_inverses.to_string(),
                pb.learn_inverses.to_string(),
            );
        }
        if pa.flows != pb.flows {
            return differ("flows", pa.flows.to_string(), pb.flows.to_string());
        }
        Ok(())
    }

    /// A learner holding these statistics: finish it for the model, or
    /// feed it more tuples.
    pub fn learner(&self) -> Box<dyn super::Learner> {
        self.checked.learner_with(Some(self))
    }
}

fn add_into(a: &mut Statistics, b: &Statistics) -> Result<(), StateError> {
    match (&mut a.sums, &b.sums) {
        (Sums::F32(x), Sums::F32(y)) => x.iter_mut().zip(y).for_each(|(x, y)| *x += y),
        (Sums::U8(x), Sums::U8(y)) => {
            for (x, y) in x.iter_mut().zip(y) {
                *x = x.checked_add(*y).ok_or(StateError::Overflow)?;
            }
        }
        _ => unreachable!("compatible states have sums of one kind"),
    }
    for (x, y) in a.counts.iter_mut().zip(&b.counts) {
        *x = x.checked_add(*y).ok_or(StateError::Overflow)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diffeo::Diffeo;
    use crate::learner::Learner;
    use crate::synthetic::pairs;

    fn params(images: Images) -> LearnerParams {
        LearnerParams {
            search_radius: [2, 3],
            images,
            ..LearnerParams::default()
        }
    }

    /// Learn `seeds` apart on a shift and the identity, and all together.
    fn parts(images: Images, seeds: &[u64]) -> (Vec<LearnerState>, Box<dyn Learner>) {
        let d = Domain::new_2d(8, false, 10, true);
        let truth = [Diffeo::translation(d, 1, -1), Diffeo::identity(d)];
        let checked = params(images).check(d, 2).unwrap();
        let mut all = checked.learner();
        let mut states = Vec::new();
        for &seed in seeds {
            let mut l = checked.learner();
            for (j, t) in truth.iter().enumerate() {
                for (y0, y1) in pairs(t, 7, seed * 10 + j as u64) {
                    l.update(j, &y0, &y1);
                    all.update(j, &y0, &y1);
                }
            }
            states.push(l.state());
        }
        (states, all)
    }

    fn merged(states: &[LearnerState]) -> LearnerState {
        let mut m = states[0].clone();
        for s in &states[1..] {
            m.add(s).unwrap();
        }
        m
    }

    #[test]
    fn eight_bit_states_add_up_exactly_in_any_order() {
        let (states, mut all) = parts(Images::U8 { range: [0.0, 1.0] }, &[1, 2, 3]);
        let whole = all.state();
        let a = merged(&states);
        let rev: Vec<_> = states.iter().rev().cloned().collect();
        assert_eq!(a, whole);
        assert_eq!(merged(&rev), whole);
        let (m1, m2) = (a.learner().finish().unwrap(), all.finish().unwrap());
        assert_eq!(m1.maps[0].map(), m2.maps[0].map());
        assert_eq!(m1.maps[0].gamma(), m2.maps[0].gamma());
        assert_eq!(m1.counts, [21, 21]);
    }

    #[test]
    fn f32_states_add_up_to_the_whole_within_rounding_and_finish_alike() {
        let (states, mut all) = parts(Images::F32, &[4, 5]);
        let whole = all.state();
        let m = merged(&states);
        let (Sums::F32(a), Sums::F32(b)) = (&m.forward().sums, &whole.forward().sums) else {
            panic!("f32 sums");
        };
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-4 * (1.0 + y.abs()), "{x} vs {y}");
        }
        assert_eq!(m.forward().counts, whole.forward().counts);
        let (m1, m2) = (m.learner().finish().unwrap(), all.finish().unwrap());
        assert_eq!(m1.maps[0].map(), m2.maps[0].map());
    }

    #[test]
    fn a_state_round_trips_through_a_learner_unchanged() {
        for images in [Images::F32, Images::U8 { range: [0.0, 1.0] }] {
            let (states, _) = parts(images, &[6]);
            let s = &states[0];
            assert_eq!(&s.learner().state(), s);
            let rebuilt = LearnerState::new(
                s.params().clone(),
                s.domain(),
                2,
                s.forward().clone(),
                s.inverse().cloned(),
            )
            .unwrap();
            assert_eq!(&rebuilt, s);
        }
    }

    #[test]
    fn states_of_other_settings_or_bad_arrays_are_refused_naming_the_difference() {
        let (f, _) = parts(Images::F32, &[1]);
        let (q, _) = parts(Images::U8 { range: [0.0, 1.0] }, &[1]);
        let mut a = f[0].clone();
        let e = a.add(&q[0]).unwrap_err().to_string();
        assert!(e.contains("images"), "{e}");
        let other = params(Images::F32).check(Domain::new_2d(8, false, 11, true), 2);
        let b = other.unwrap().learner().state();
        let e = a.add(&b).unwrap_err().to_string();
        assert!(e.contains("domain") && e.contains("8×11"), "{e}");
        let s = &f[0];
        let mut bad = s.forward().clone();
        bad.counts.pop();
        let e = LearnerState::new(s.params().clone(), s.domain(), 2, bad, s.inverse().cloned());
        assert!(matches!(e, Err(StateError::Size { what: "counts", .. })));
        let mut bad = s.forward().clone();
        if let Sums::F32(v) = &mut bad.sums {
            v[5] = f32::NAN;
        }
        let e = LearnerState::new(s.params().clone(), s.domain(), 2, bad, s.inverse().cloned());
        assert!(matches!(e, Err(StateError::Value { index: 5, .. })));
        let e = LearnerState::new(s.params().clone(), s.domain(), 2, s.forward().clone(), None);
        assert!(matches!(e, Err(StateError::Mismatch { .. })));
    }
}
