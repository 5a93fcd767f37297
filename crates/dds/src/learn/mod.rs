//! The learner API: parameters → checked parameters → a learner fed with
//! tuples → a [`Model`].
//!
//! [`LearnerParams`] holds what a user sets (its `Default` is the
//! documented defaults); [`LearnerParams::check`] validates it against a
//! domain and a number of commands into [`CheckedParams`], the only thing
//! [`CheckedParams::learner`] accepts. Both learners — the f32 one and the
//! exact 8-bit one — implement [`Learner`], so code that drives them never
//! matches on the kind. A tuple `(j, y0, y1)` says: command `j` was held
//! while the observation went from `y0` to `y1`; the maps learned are
//! pull-backs, `y1[i] ≈ y0[φ_j(i)]`.
//!
//! ```
//! use dds::domain::Domain;
//! use dds::learner::{Learner, LearnerParams};
//! use dds::diffeo::Diffeo;
//! use dds::synthetic::pairs;
//!
//! // Two commands on a 1D ring of 40 cells: one moves the image by 2 cells,
//! // one leaves it alone.
//! let d = Domain::new_1d(40, true);
//! let truth = [Diffeo::translation(d, 0, 2), Diffeo::identity(d)];
//! let params = LearnerParams {
//!     search_radius: [0, 4],
//!     ..LearnerParams::default()
//! };
//! let mut learner = params.check(d, 2).unwrap().learner();
//! for (j, t) in truth.iter().enumerate() {
//!     for (y0, y1) in pairs(t, 30, j as u64) {
//!         learner.update(j, &y0, &y1);
//!     }
//! }
//! let model = learner.finish().unwrap();
//! assert_eq!(model.maps[0].map(), truth[0].map());
//! assert_eq!(model.maps[1].map(), truth[1].map());
//! ```

pub mod aggregate;
pub mod estimator;
pub mod estimator_u8;
pub mod kernel;
pub mod scale;
pub mod state;

use crate::diffeo::Diffeo;
use crate::domain::Domain;
use crate::flow::Flow;
use crate::structure::{self, Method, Structure, Tables};
pub use aggregate::Aggregation;
use estimator::{DdsEstimator, SearchWindow, WindowError};
use estimator_u8::DdsEstimatorU8;
pub use state::{LearnerState, StateError, Statistics, Sums};

/// The images a learner works on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Images {
    /// The observations as they are (f32).
    F32,
    /// Quantised to 8 bits over `[lo, hi]` and learned by the exact 8-bit
    /// learner (faster on large domains and windows, twice the memory).
    U8 {
        /// The values quantised to 0 and 255.
        range: [f32; 2],
    },
}

/// What a user sets. `Default` gives the documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnerParams {
    /// Search window radius in cells (rows, columns): displacements
    /// `|dr| ≤ rows`, `|dc| ≤ cols` are considered. Default 7 × 7.
    pub search_radius: [usize; 2],
    /// Tuples buffered per command before a flush of the f32 learner
    /// (changes speed and memory, never the result). Default 64.
    pub batch: usize,
    /// A cell moves only if its best cost is below `(1 − p)` times the cost
    /// of staying put, `0 ≤ p < 1`. Default 0 (the paper's plain argmin).
    pub still_preference: f32,
    /// f32 or 8-bit images. Default f32.
    pub images: Images,
    /// Also learn the inverse maps, from the reversed tuples. Default true.
    pub learn_inverses: bool,
    /// Also refine each map into a sub-cell [`Flow`]. Default true.
    pub flows: bool,
    /// Pool each candidate's cost over neighbouring cells before the
    /// argmin ([`Aggregation`]). Default none (the paper's argmin).
    pub aggregation: Aggregation,
}

impl Default for LearnerParams {
    fn default() -> Self {
        LearnerParams {
            search_radius: [7, 7],
            batch: estimator::DEFAULT_BATCH,
            still_preference: 0.0,
            images: Images::F32,
            learn_inverses: true,
            flows: true,
            aggregation: Aggregation::None,
        }
    }
}

/// Why parameters were refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The window does not fit the domain.
    #[error("search_radius {radius:?}: {source}")]
    Window {
        /// The radius given.
        radius: [usize; 2],
        /// Why it does not fit.
        source: WindowError,
    },
    /// No commands.
    #[error("n_commands = 0: learn at least one command")]
    NoCommands,
    /// Batch of zero tuples.
    #[error("batch = 0: give at least 1")]
    Batch,
    /// `still_preference` outside `[0, 1)`.
    #[error("still_preference = {0}: must be in [0, 1)")]
    StillPreference(f32),
    /// An aggregation radius above [`Aggregation::MAX_RADIUS`].
    #[error("aggregation radius {0:?}: at most {max} cells an axis", max = Aggregation::MAX_RADIUS)]
    AggregationRadius([usize; 2]),
    /// An 8-bit range that is not finite and increasing.
    #[error("images u8 range {0:?}: must be finite with lo < hi")]
    Range([f32; 2]),
}

/// Parameters checked against a domain and an alphabet size.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedParams {
    params: LearnerParams,
    domain: Domain,
    window: SearchWindow,
    n_commands: usize,
}

impl LearnerParams {
    /// Check against `domain` and `n_commands`.
    pub fn check(&self, domain: Domain, n_commands: usize) -> Result<CheckedParams, ParamError> {
        let window = SearchWindow {
            rows: self.search_radius[0],
            cols: self.search_radius[1],
        };
        estimator::check_window(&domain, &window).map_err(|source| ParamError::Window {
            radius: self.search_radius,
            source,
        })?;
        if n_commands == 0 {
            return Err(ParamError::NoCommands);
        }
        if self.batch == 0 {
            return Err(ParamError::Batch);
        }
        if !(0.0..1.0).contains(&self.still_preference) {
            return Err(ParamError::StillPreference(self.still_preference));
        }
        if let Aggregation::Box { radius } | Aggregation::Gaussian { radius } = self.aggregation
            && radius.iter().any(|&r| r > Aggregation::MAX_RADIUS)
        {
            return Err(ParamError::AggregationRadius(radius));
        }
        if let Images::U8 { range: [lo, hi] } = self.images
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(ParamError::Range([lo, hi]));
        }
        Ok(CheckedParams {
            params: self.clone(),
            domain,
            window,
            n_commands,
        })
    }
}

impl CheckedParams {
    /// The parameters.
    pub fn params(&self) -> &LearnerParams {
        &self.params
    }

    /// The domain.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The search window.
    pub fn window(&self) -> SearchWindow {
        self.window
    }

    /// The number of commands.
    pub fn n_commands(&self) -> usize {
        self.n_commands
    }

    /// A fresh learner.
    pub fn learner(&self) -> Box<dyn Learner> {
        self.learner_with(None)
    }

    /// A learner starting from `state` (learned with these parameters), or
    /// fresh.
    pub(crate) fn learner_with(&self, state: Option<&LearnerState>) -> Box<dyn Learner> {
        let kernel = |stats: Option<&Statistics>| -> Kernel {
            let mut k = match self.params.images {
                Images::F32 => Kernel::F32(
                    DdsEstimator::with_batch(
                        self.domain,
                        self.window,
                        self.n_commands,
                        self.params.batch,
                    )
                    .expect("window checked")
                    .with_still_preference(self.params.still_preference)
                    .with_aggregation(self.params.aggregation),
                ),
                Images::U8 { range } => Kernel::U8 {
                    est: DdsEstimatorU8::new(self.domain, self.window, self.n_commands)
                        .expect("window checked")
                        .with_still_preference(self.params.still_preference)
                        .with_aggregation(self.params.aggregation),
                    range,
                    q: (Vec::new(), Vec::new()),
                },
            };
            if let Some(s) = stats {
                k.set_statistics(s);
            }
            k
        };
        Box::new(Dds {
            checked: self.clone(),
            forward: kernel(state.map(|s| s.forward())),
            inverse: self
                .params
                .learn_inverses
                .then(|| kernel(state.and_then(|s| s.inverse()))),
        })
    }
}

/// Why a model could not be finished.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LearnError {
    /// A command was never seen: its map is unknown.
    #[error("command {command} got no training tuples")]
    NoTuples {
        /// Its index in the alphabet.
        command: usize,
    },
}

/// What was learned, per command `j` (in alphabet order).
#[derive(Clone, Debug)]
pub struct Model {
    /// The domain.
    pub domain: Domain,
    /// φ_j with Γ (pull-backs: `y1[i] ≈ y0[φ_j(i)]`).
    pub maps: Vec<Diffeo>,
    /// The argmin margin of each cell of φ_j (second-best minus best mean
    /// cost; larger = more certain).
    pub certainty: Vec<Vec<f32>>,
    /// φ_j⁻¹ learned from the reversed tuples, with Γ, if learned.
    pub inverses: Option<Vec<Diffeo>>,
    /// The margins of the inverses.
    pub inverse_certainty: Option<Vec<Vec<f32>>>,
    /// Sub-cell refinements of the maps, if asked for.
    pub flows: Option<Vec<Flow>>,
    /// Mean cost of zero displacement per command (the error of "nothing
    /// changes").
    pub still_cost: Vec<f64>,
    /// Tuples learned from.
    pub counts: Vec<u64>,
    /// Bytes the learner used.
    pub learner_bytes: usize,
}

impl Model {
    /// D_cmd and A_cmd (paper Section IV) by `method`; `None` when the
    /// method needs learned inverses and none were learned.
    pub fn tables(&self, method: Method) -> Option<Tables> {
        let learned = matches!(
            method,
            Method::LearnedInverse | Method::WeightedLearnedInverse
        );
        let weighted = matches!(method, Method::Weighted | Method::WeightedLearnedInverse);
        let inverses = match (learned, &self.inverses) {
            (true, None) => return None,
            (true, Some(inv)) => Some(inv.as_slice()),
            (false, _) => None,
        };
        let inverse_certainty = if learned {
            self.inverse_certainty.as_deref()
        } else {
            None
        };
        let weights = weighted.then_some(structure::Weights {
            maps: &self.certainty,
            inverses: inverse_certainty,
        });
        let mut t = structure::tables_with(&self.maps, inverses, weights);
        structure::known(&mut t, &self.maps, &self.certainty);
        Some(t)
    }

    /// The command structure — null, redundant and reversible commands —
    /// from the tables of `method`, with the dimensionless `contrast`
    /// (4 in the paper's experiments).
    pub fn structure(&self, method: Method, contrast: f64) -> Option<Structure> {
        self.tables(method).map(|t| structure::detect(&t, contrast))
    }

    /// The scale of Γ: the mean one-step change of the signal over the
    /// commands.
    pub fn tau(&self) -> f32 {
        (self.still_cost.iter().sum::<f64>() / self.still_cost.len() as f64).max(1e-12) as f32
    }
}

/// An online learner of one map (and its inverse) per command.
pub trait Learner: Send {
    /// Learn from one tuple: command `command` took `y0` to `y1`.
    fn update(&mut self, command: usize, y0: &[f32], y1: &[f32]);
    /// Tuples learned per command so far.
    fn counts(&self) -> Vec<u64>;
    /// Bytes in use.
    fn memory_bytes(&self) -> usize;
    /// The statistics summed so far (see [`state`]).
    fn state(&mut self) -> LearnerState;
    /// The model.
    fn finish(self: Box<Self>) -> Result<Model, LearnError> {
        let all: Vec<usize> = (0..self.counts().len()).collect();
        self.finish_commands(&all)
    }
    /// The model of the commands `keep` only, in that order (indices below
    /// the number of commands): the maps, certainties, flows and counts
    /// that finishing a learner of those commands alone would give, without
    /// copying any statistics.
    fn finish_commands(self: Box<Self>, keep: &[usize]) -> Result<Model, LearnError>;
}

/// The f32 or the 8-bit estimator (with its quantisation buffers).
#[derive(Clone)]
enum Kernel {
    F32(DdsEstimator),
    U8 {
        est: DdsEstimatorU8,
        range: [f32; 2],
        q: (Vec<u8>, Vec<u8>),
    },
}

impl Kernel {
    fn update(&mut self, u: usize, y0: &[f32], y1: &[f32]) {
        match self {
            Kernel::F32(e) => e.update(u, y0, y1),
            Kernel::U8 {
                est,
                range: [lo, hi],
                q: (q0, q1),
            } => {
                q0.clear();
                q0.extend(y0.iter().map(|&v| estimator_u8::quantise(v, *lo, *hi)));
                q1.clear();
                q1.extend(y1.iter().map(|&v| estimator_u8::quantise(v, *lo, *hi)));
                est.update(u, q0, q1);
            }
        }
    }
    fn estimate_with_margin(&mut self, j: usize) -> Option<(Diffeo, Vec<f32>)> {
        match self {
            Kernel::F32(e) => e.estimate_with_margin(j),
            Kernel::U8 { est, .. } => est.estimate_with_margin(j),
        }
    }
    fn flow(&mut self, j: usize, map: &Diffeo) -> Option<Flow> {
        match self {
            Kernel::F32(e) => e.flow(j, map),
            Kernel::U8 { est, .. } => est.flow(j, map),
        }
    }
    fn still_cost(&mut self, j: usize) -> Option<f64> {
        match self {
            Kernel::F32(e) => e.still_cost(j),
            Kernel::U8 { est, .. } => est.still_cost(j),
        }
    }
    fn counts(&self) -> Vec<u64> {
        match self {
            Kernel::F32(e) => e.counts(),
            Kernel::U8 { est, .. } => est.counts(),
        }
    }
    fn memory_bytes(&self) -> usize {
        match self {
            Kernel::F32(e) => e.memory_bytes(),
            Kernel::U8 { est, .. } => est.memory_bytes(),
        }
    }
    fn statistics(&mut self) -> Statistics {
        let (sums, counts) = match self {
            Kernel::F32(e) => {
                let (s, c) = e.sums();
                (Sums::F32(s), c)
            }
            Kernel::U8 { est, .. } => {
                let (s, c) = est.sums();
                (Sums::U8(s), c)
            }
        };
        Statistics { sums, counts }
    }
    fn set_statistics(&mut self, s: &Statistics) {
        match (self, &s.sums) {
            (Kernel::F32(e), Sums::F32(v)) => e.set_sums(v, &s.counts),
            (Kernel::U8 { est, .. }, Sums::U8(v)) => est.set_sums(v, &s.counts),
            _ => unreachable!("a checked state has the sums of its images"),
        }
    }
}

/// The DDS learner: the maps from the tuples, the inverses from the
/// reversed tuples.
struct Dds {
    checked: CheckedParams,
    forward: Kernel,
    inverse: Option<Kernel>,
}

impl Learner for Dds {
    fn update(&mut self, command: usize, y0: &[f32], y1: &[f32]) {
        self.forward.update(command, y0, y1);
        if let Some(inv) = &mut self.inverse {
            inv.update(command, y1, y0);
        }
    }

    fn counts(&self) -> Vec<u64> {
        self.forward.counts()
    }

    fn memory_bytes(&self) -> usize {
        self.forward.memory_bytes() + self.inverse.as_ref().map_or(0, |k| k.memory_bytes())
    }

    fn state(&mut self) -> LearnerState {
        LearnerState::from_checked(
            self.checked.clone(),
            self.forward.statistics(),
            self.inverse.as_mut().map(|k| k.statistics()),
        )
    }

    fn finish_commands(mut self: Box<Self>, keep: &[usize]) -> Result<Model, LearnError> {
        let learner_bytes = self.memory_bytes();
        let all = self.forward.counts();
        let counts: Vec<u64> = keep.iter().map(|&j| all[j]).collect();
        let (mut maps, mut certainty, mut still_cost) = (Vec::new(), Vec::new(), Vec::new());
        let mut inverses = self.inverse.as_ref().map(|_| (Vec::new(), Vec::new()));
        for &j in keep {
            let (m, c) = self
                .forward
                .estimate_with_margin(j)
                .ok_or(LearnError::NoTuples { command: j })?;
            if let (Some(inv), Some((maps, margins))) = (&mut self.inverse, &mut inverses) {
                let (m, c) = inv
                    .estimate_with_margin(j)
                    .ok_or(LearnError::NoTuples { command: j })?;
                maps.push(m);
                margins.push(c);
            }
            maps.push(m);
            certainty.push(c);
            still_cost.push(self.forward.still_cost(j).unwrap_or(0.0));
        }
        let flows = self.checked.params.flows.then(|| {
            keep.iter()
                .zip(&maps)
                .map(|(&j, map)| self.forward.flow(j, map).expect("every command has tuples"))
                .collect()
        });
        let (inverses, inverse_certainty) = inverses.unzip();
        Ok(Model {
            domain: self.checked.domain,
            maps,
            certainty,
            inverses,
            inverse_certainty,
            flows,
            still_cost,
            counts,
            learner_bytes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::pairs;
    fn shift(d: Domain, dr: i32, dc: i32) -> Diffeo {
        Diffeo::translation(d, dr, dc)
    }

    #[test]
    fn both_learners_recover_a_shift_and_its_inverse() {
        let d = Domain::new_2d(12, true, 14, false);
        let truth = [shift(d, 1, -2), shift(d, 0, 0)];
        for images in [Images::F32, Images::U8 { range: [0.0, 1.0] }] {
            let p = LearnerParams {
                search_radius: [3, 3],
                images,
                ..Default::default()
            };
            let mut l = p.check(d, 2).unwrap().learner();
            for (j, t) in truth.iter().enumerate() {
                for (y0, y1) in pairs(t, 25, j as u64 + 3) {
                    l.update(j, &y0, &y1);
                }
            }
            assert_eq!(l.counts(), [25, 25]);
            let m = l.finish().unwrap();
            let inv = m.inverses.as_ref().unwrap();
            // noiseless random images: every cell whose source is in the
            // domain is found exactly; backward too, except where y1 kept
            // y0's own value (nothing moved in), so staying fits as well
            let wrong = |a: &Diffeo, b: &Diffeo, t: &Diffeo| {
                (0..d.len())
                    .filter(|&i| b.gamma()[i].is_finite() && t.gamma()[i].is_finite())
                    .filter(|&i| a.map()[i] != b.map()[i])
                    .collect::<Vec<_>>()
            };
            let back = [shift(d, -1, 2), shift(d, 0, 0)];
            for j in 0..2 {
                let t = &truth[j];
                assert_eq!(
                    wrong(&m.maps[j], t, t),
                    Vec::<usize>::new(),
                    "{images:?} map {j}"
                );
                assert_eq!(
                    wrong(&inv[j], &back[j], t),
                    Vec::<usize>::new(),
                    "{images:?} inverse {j}"
                );
            }
            assert_eq!(m.flows.as_ref().unwrap().len(), 2);
            assert!(m.still_cost[0] > m.still_cost[1]);
        }
    }

    #[test]
    fn finishing_some_commands_gives_their_part_of_the_whole_model() {
        let d = Domain::new_2d(10, true, 12, false);
        let truth = [shift(d, 1, -2), shift(d, 0, 0), shift(d, -1, 1)];
        let p = LearnerParams {
            search_radius: [2, 2],
            flows: true,
            ..Default::default()
        };
        // command 2 moves by half a cell more along the columns: its flow
        // is its own, not its map
        let half = shift(d, -1, 2);
        let learner = || {
            let mut l = p.check(d, 3).unwrap().learner();
            for (j, t) in truth.iter().enumerate() {
                for (y0, y1) in pairs(t, 10 + j, j as u64 + 7) {
                    let y1: Vec<f32> = if j == 2 {
                        let y2 = half.apply(&y0);
                        y1.iter().zip(&y2).map(|(a, b)| 0.5 * (a + b)).collect()
                    } else {
                        y1
                    };
                    l.update(j, &y0, &y1);
                }
            }
            l
        };
        let whole = learner().finish().unwrap();
        let part = learner().finish_commands(&[0, 2]).unwrap();
        let inv = |m: &Model| m.inverses.clone().unwrap();
        for (k, j) in [(0, 0), (1, 2)] {
            assert_eq!(part.maps[k], whole.maps[j]);
            assert_eq!(part.certainty[k], whole.certainty[j]);
            assert_eq!(
                part.flows.as_ref().unwrap()[k],
                whole.flows.as_ref().unwrap()[j]
            );
            assert_eq!(inv(&part)[k], inv(&whole)[j]);
            assert_eq!(part.still_cost[k], whole.still_cost[j]);
        }
        assert_eq!(part.counts, [10, 12]);
        // and command 2's flow is that of a learner of command 2 alone
        let mut alone = p.check(d, 1).unwrap().learner();
        for (y0, y1) in pairs(&truth[2], 12, 9) {
            let y2 = half.apply(&y0);
            let y1: Vec<f32> = y1.iter().zip(&y2).map(|(a, b)| 0.5 * (a + b)).collect();
            alone.update(0, &y0, &y1);
        }
        let alone = alone.finish().unwrap();
        assert_eq!(part.flows.as_ref().unwrap()[1], alone.flows.unwrap()[0]);
        assert_eq!(part.maps[1], alone.maps[0]);
    }

    #[test]
    fn a_command_never_seen_is_an_error_and_bad_params_are_refused() {
        let d = Domain::new_1d(20, true);
        let p = LearnerParams {
            search_radius: [0, 3],
            ..Default::default()
        };
        let mut l = p.check(d, 2).unwrap().learner();
        for (y0, y1) in pairs(&shift(d, 0, 1), 5, 1) {
            l.update(0, &y0, &y1);
        }
        assert_eq!(l.finish().unwrap_err(), LearnError::NoTuples { command: 1 });
        assert!(matches!(
            LearnerParams::default().check(Domain::new_1d(5, false), 2),
            Err(ParamError::Window { .. })
        ));
        assert_eq!(p.check(d, 0), Err(ParamError::NoCommands));
        let bad = LearnerParams {
            still_preference: 1.0,
            ..p.clone()
        };
        assert_eq!(bad.check(d, 1), Err(ParamError::StillPreference(1.0)));
        let bad = LearnerParams {
            images: Images::U8 {
                range: [1.0, f32::NAN],
            },
            ..p.clone()
        };
        assert!(matches!(bad.check(d, 1), Err(ParamError::Range(_))));
    }
}

#[cfg(test)]
#[path = "aggregation_tests.rs"]
mod aggregation_tests;
