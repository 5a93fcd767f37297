//! Long-term prediction with uncertainty (paper Sections II-C, III, Fig. 3)
//! and its evaluation on held-out data.
//!
//! A command sequence is compressed into one supercommand by composition
//! ([`Diffeo::then`], first command first); applying it to an observation
//! with [`Diffeo::apply_uncertain`] gives the predicted observation and its
//! Γ. A cell is *known* after `h` steps when its predicted Γ is at most
//! `h · known_per_step` (signal units): its uncertainty grew by at most
//! `known_per_step` a step on average. In view, Γ grows by the noise level
//! each step (diffusion); a cell that depends on what the sensor could not
//! see jumps above it. The evaluation reports the error on known cells,
//! the fraction of known cells, and the error of the baseline "the
//! observation does not change" on the same cells.

use crate::diffeo::Diffeo;
use std::collections::VecDeque;

/// The supercommand of a sequence of maps: `maps[0]` first.
///
/// ```
/// use dds::{diffeo::Diffeo, domain::Domain, predict::sequence};
/// let d = Domain::new_1d(5, true);
/// let a = Diffeo::translation(d, 0, 1); // a(i) = i − 1: content moves right
/// let b = Diffeo::from_parts(d, vec![4, 3, 2, 1, 0], vec![0.0; 5]); // a mirror
/// let y = [0.0, 1.0, 2.0, 3.0, 4.0];
/// // a, a, then b: cell i reads y[a(a(b(i)))]
/// let s = sequence(d, &[&a, &a, &b]);
/// assert_eq!(s.map(), &[2, 1, 0, 4, 3]);
/// assert_eq!(s.apply(&y), b.apply(&a.apply(&a.apply(&y))));
/// // the other order is another map
/// assert_eq!(sequence(d, &[&b, &a, &a]).map(), &[1, 0, 4, 3, 2]);
/// ```
pub fn sequence(domain: crate::domain::Domain, maps: &[&Diffeo]) -> Diffeo {
    maps.iter()
        .fold(Diffeo::identity(domain), |acc, m| acc.then(m))
}

/// The maps prediction uses when the commands `nulls` are known to be
/// null (the structure found them to be, [`crate::structure::detect`]):
/// each null command's map becomes the identity, carrying the learned
/// map's Γ (so the same cells are known); the others are cloned.
///
/// A null command's learned map is the identity up to noise: its argmin
/// is free to follow noise wherever the zero displacement is not clearly
/// best (few tuples, a cell that flickers, content that moved while the
/// robot stood), and transporting values by those moves predicts worse
/// than "nothing changes" (on the real logs by 24 % and 41 %). The model
/// has already concluded that the command changes nothing; predicting with
/// the identity uses that conclusion.
///
/// ```
/// use dds::{diffeo::Diffeo, domain::Domain, predict::null_as_identity};
/// let d = Domain::new_1d(4, true);
/// let noisy = Diffeo::from_parts(d, vec![1, 1, 2, 3], vec![0.1, 0.2, 0.3, 0.4]);
/// let moving = Diffeo::translation(d, 0, 1);
/// let p = null_as_identity(&[noisy.clone(), moving.clone()], &[0]);
/// assert_eq!(p[0].map(), &[0, 1, 2, 3]);
/// assert_eq!(p[0].gamma(), noisy.gamma());
/// assert_eq!(p[1], moving);
/// ```
pub fn null_as_identity(maps: &[Diffeo], nulls: &[usize]) -> Vec<Diffeo> {
    maps.iter()
        .enumerate()
        .map(|(j, m)| {
            if nulls.contains(&j) {
                let d = m.domain();
                Diffeo::from_parts(d, (0..d.len() as u32).collect(), m.gamma().to_vec())
            } else {
                m.clone()
            }
        })
        .collect()
}

/// Predict the observation after each prefix of a command sequence:
/// element `h` is the prediction after `h + 1` commands, with its Γ. The
/// starting observation is taken as certain (Γ = 0).
pub fn predict(y: &[f32], maps: &[&Diffeo]) -> Vec<(Vec<f32>, Vec<f32>)> {
    let mut out = Vec::with_capacity(maps.len());
    let mut cur = (y.to_vec(), vec![0.0f32; y.len()]);
    for m in maps {
        cur = m.apply_uncertain(&cur.0, &cur.1);
        out.push(cur.clone());
    }
    out
}

/// The longest command sequence the CLI accepts for `predict`.
/// [`predict_with_flows`] chains every flow of the prefix for every step
/// (exactly: composing the bilinear flows first would not give the same
/// prediction), so its cost grows with the square of the length: about
/// 180 s and 1 GB for 1000 steps of a 90×64 code on 2 cores, about 7 s for
/// 200. Uncertainty has long covered every cell by then (Γ grows with each
/// step), so longer horizons predict nothing useful.
pub const MAX_PREDICT_STEPS: usize = 200;

/// As [`predict`], with the values taken through sub-cell flows (one per
/// command of the sequence, refining its map; see [`crate::flow`]): after
/// `k` commands cell `x` reads the start image at
/// `φ_1(φ_2(… φ_k(x)))`, the pull-back of "first command first". Γ is the
/// integer maps' ([`predict`]).
///
/// Quadratic in the sequence length, on purpose: each cell's chain is
/// followed point by point from the cell, newest flow first. Keeping the
/// composition as a displacement field and applying one more flow per step
/// (linear) needs the composed field between cells, and its bilinear
/// interpolation is not the chain: on a population code (bumps narrower
/// than a cell, displacement fields with jumps) it moves values by whole
/// bumps. The cells are chained in parallel; the result does not depend on
/// the thread count.
pub fn predict_with_flows(
    y: &[f32],
    maps: &[&Diffeo],
    flows: &[&crate::flow::Flow],
) -> Vec<(Vec<f32>, Vec<f32>)> {
    assert_eq!(maps.len(), flows.len(), "one flow per map");
    let steps = predict(y, maps);
    let Some(first) = flows.first() else {
        return steps;
    };
    let d = first.domain();
    steps
        .into_iter()
        .enumerate()
        .map(|(k, (_, g))| {
            let positions = chained_positions(d, &flows[..=k]);
            (crate::flow::Flow::sample(d, y, &positions), g)
        })
        .collect()
}

/// The source positions of `φ_1(φ_2(… φ_k(x)))` for every cell, chained
/// point by point (cost `k` per cell), cells in parallel.
fn chained_positions(d: crate::domain::Domain, flows: &[&crate::flow::Flow]) -> Vec<[f32; 2]> {
    use rayon::prelude::*;
    (0..d.len())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| {
            let (r, c) = d.coords(i);
            let mut p = [r as f32, c as f32];
            for f in flows.iter().rev() {
                p = f.step(p);
            }
            p
        })
        .collect()
}

/// Whether a cell whose predicted Γ is `gamma` is known after `steps`
/// steps: `gamma ≤ steps · known_per_step`.
///
/// ```
/// use dds::predict::is_known;
/// assert!(is_known(0.1, 2, 0.05));
/// assert!(!is_known(0.11, 2, 0.05));
/// assert!(!is_known(f32::INFINITY, 200, 0.05));
/// ```
pub fn is_known(gamma: f32, steps: usize, known_per_step: f32) -> bool {
    gamma <= steps as f32 * known_per_step
}

/// The fraction of cells known ([`is_known`]) after `steps` steps, given
/// their predicted Γ.
///
/// ```
/// use dds::predict::certain_fraction;
/// assert_eq!(certain_fraction(&[0.0, 0.04, 0.2, f32::INFINITY], 1, 0.05), 0.5);
/// ```
pub fn certain_fraction(gamma: &[f32], steps: usize, known_per_step: f32) -> f64 {
    gamma
        .iter()
        .filter(|&&g| is_known(g, steps, known_per_step))
        .count() as f64
        / gamma.len() as f64
}

/// Accumulated prediction statistics of one command at one horizon.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PredictionStat {
    /// Command index.
    pub command: usize,
    /// Horizon, in tuple intervals.
    pub horizon: usize,
    /// Mean |prediction − truth| over known cells.
    pub error: f64,
    /// Mean |start − truth| ("nothing changes") over the same cells.
    pub baseline_error: f64,
    /// Mean |prediction − truth| over the same cells when predicting with
    /// the integer maps alone (equal to `error` without sub-cell flows).
    pub error_integer_maps: f64,
    /// Fraction of cells known.
    pub certain_fraction: f64,
    /// Held-out samples evaluated.
    pub samples: u64,
}

#[derive(Clone, Debug, Default)]
struct Acc {
    err: f64,
    err_int: f64,
    base: f64,
    known: u64,
    cells: u64,
    samples: u64,
}

/// One held-out example kept for plots: the start and the truth after the
/// longest horizon, as images and as raw readings.
#[derive(Clone, Debug)]
pub struct Example {
    /// Start image.
    pub start: Vec<f32>,
    /// True image after `horizon` intervals.
    pub truth: Vec<f32>,
    /// Start readings.
    pub start_readings: Vec<f32>,
    /// True readings after `horizon` intervals.
    pub truth_readings: Vec<f32>,
    /// The horizon of `truth`.
    pub horizon: usize,
}

/// Evaluates long-term prediction on a stream of held-out frames, online:
/// only the last `max horizon × interval + 1` frames are kept.
pub struct Evaluator {
    horizons: Vec<usize>,
    interval: usize,
    known_per_step: f32,
    /// powers[j][k] = φ_j applied horizons[k] times.
    powers: Vec<Vec<Diffeo>>,
    /// samplers[j][k]: sampling at the sub-cell source positions of
    /// φ_j^horizons[k].
    samplers: Option<Vec<Vec<crate::flow::Sampler>>>,
    window: VecDeque<(Vec<f32>, Vec<f32>, usize, bool)>,
    acc: Vec<Vec<Acc>>,
    examples: Vec<Option<Example>>,
}

impl Evaluator {
    /// An evaluator of `maps` (one per command) at `horizons` (in tuple
    /// intervals of `interval` frames), counting a cell as known after `h`
    /// steps when its Γ is at most `h · known_per_step`.
    pub fn new(maps: &[Diffeo], horizons: &[usize], interval: usize, known_per_step: f32) -> Self {
        let powers = maps
            .iter()
            .map(|m| horizons.iter().map(|&h| m.power(h)).collect())
            .collect();
        Evaluator {
            horizons: horizons.to_vec(),
            interval: interval.max(1),
            known_per_step,
            powers,
            samplers: None,
            window: VecDeque::new(),
            acc: vec![vec![Acc::default(); horizons.len()]; maps.len()],
            examples: vec![None; maps.len()],
        }
    }

    /// Predict with sub-cell flows (one per command, refining the maps):
    /// the predicted values come from the flows' powers, the known cells
    /// and Γ still from the maps' powers. The integer maps' error is kept
    /// beside (`error_integer_maps`).
    pub fn with_flows(mut self, flows: &[crate::flow::Flow]) -> Self {
        assert_eq!(flows.len(), self.powers.len(), "one flow per map");
        self.samplers = Some(
            flows
                .iter()
                .map(|f| {
                    self.horizons
                        .iter()
                        .map(|&h| crate::flow::Sampler::new(f.domain(), &f.positions(h)))
                        .collect()
                })
                .collect(),
        );
        self
    }

    /// Push the next held-out frame: its encoded image, raw readings, the
    /// command held after it, and whether a contact happened on the way to
    /// it. Every horizon whose interval ends here is evaluated.
    pub fn push(&mut self, image: Vec<f32>, readings: Vec<f32>, command: usize, contact: bool) {
        let max_h = self.horizons.iter().copied().max().unwrap_or(0);
        let keep = max_h * self.interval + 1;
        if self.window.len() == keep {
            self.window.pop_front();
        }
        self.window.push_back((image, readings, command, contact));
        let last = self.window.len() - 1;
        for (k, &h) in self.horizons.iter().enumerate() {
            let span = h * self.interval;
            if span > last {
                continue;
            }
            let s = last - span;
            let cmd = self.window[s].2;
            let held = (s..last).all(|f| self.window[f].2 == cmd);
            let free = (s + 1..=last).all(|f| !self.window[f].3);
            if !held || !free {
                continue;
            }
            let (start, truth) = (&self.window[s].0, &self.window[last].0);
            let phi = &self.powers[cmd][k];
            let int = phi.apply(start);
            let flow = self.samplers.as_ref().map(|sm| sm[cmd][k].apply(start));
            let pred = flow.as_ref().unwrap_or(&int);
            let a = &mut self.acc[cmd][k];
            a.samples += 1;
            a.cells += start.len() as u64;
            for i in 0..start.len() {
                if is_known(phi.gamma()[i], h, self.known_per_step) {
                    a.known += 1;
                    a.err += (pred[i] - truth[i]).abs() as f64;
                    a.err_int += (int[i] - truth[i]).abs() as f64;
                    a.base += (start[i] - truth[i]).abs() as f64;
                }
            }
            if h == max_h && self.examples[cmd].is_none() {
                self.examples[cmd] = Some(Example {
                    start: start.clone(),
                    truth: truth.clone(),
                    start_readings: self.window[s].1.clone(),
                    truth_readings: self.window[last].1.clone(),
                    horizon: h,
                });
            }
        }
    }

    /// The statistics, per command and horizon (commands without samples
    /// are left out).
    pub fn results(&self) -> Vec<PredictionStat> {
        let mut out = Vec::new();
        for (j, row) in self.acc.iter().enumerate() {
            for (k, a) in row.iter().enumerate() {
                if a.samples == 0 {
                    continue;
                }
                let known = a.known.max(1) as f64;
                out.push(PredictionStat {
                    command: j,
                    horizon: self.horizons[k],
                    error: a.err / known,
                    baseline_error: a.base / known,
                    error_integer_maps: a.err_int / known,
                    certain_fraction: a.known as f64 / a.cells as f64,
                    samples: a.samples,
                });
            }
        }
        out
    }

    /// One example per command, for plots.
    pub fn examples(&self) -> &[Option<Example>] {
        &self.examples
    }

    /// The maps applied `horizons[k]` times, per command.
    pub fn powers(&self) -> &[Vec<Diffeo>] {
        &self.powers
    }

    /// The horizons evaluated.
    pub fn horizons(&self) -> &[usize] {
        &self.horizons
    }
}

#[cfg(test)]
#[path = "predict_tests.rs"]
mod tests;

#[cfg(test)]
mod by_hand {
    use super::*;
    use crate::domain::Domain;

    #[test]
    fn known_cells_and_their_fraction() {
        assert!(is_known(0.1, 2, 0.05) && !is_known(0.11, 2, 0.05));
        assert!(is_known(0.3, 3, 0.1) && !is_known(0.3, 2, 0.1));
        assert!(!is_known(f32::INFINITY, 200, 0.05));
        let g = [0.0, 0.04, 0.2, f32::INFINITY];
        assert_eq!(certain_fraction(&g, 1, 0.05), 0.5);
        assert_eq!(certain_fraction(&g, 4, 0.05), 0.75);
    }

    /// Five frames through an evaluator of a shift with Γ [0, 0, 0.2, ∞]
    /// (command 0) and the identity (command 1), horizons 1 and 2, every
    /// number worked out by hand: a contact on arrival at frame 2 drops the
    /// tuples that end there or span it, a command change drops the
    /// horizon-2 tuple over it, only known cells count.
    #[test]
    fn an_evaluator_counts_known_cells_held_commands_and_contacts() {
        let d = Domain::new_1d(4, true);
        let shift = Diffeo::from_parts(d, vec![3, 0, 1, 2], vec![0.0, 0.0, 0.2, f32::INFINITY]);
        let mut e = Evaluator::new(&[shift, Diffeo::identity(d)], &[1, 2], 1, 0.1);
        assert_eq!(e.horizons(), &[1, 2]);
        let frames: [([f32; 4], usize, bool); 5] = [
            ([1.0, 2.0, 3.0, 4.0], 0, false),
            ([4.0, 1.0, 2.0, 3.5], 0, false),
            ([3.0, 4.0, 1.0, 2.0], 0, true),
            ([2.0, 3.0, 4.0, 1.0], 1, false),
            ([2.0, 3.0, 4.0, 1.5], 1, false),
        ];
        for (y, u, c) in frames {
            e.push(y.to_vec(), y.to_vec(), u, c);
        }
        let r = e.results();
        assert_eq!(r.len(), 2, "{r:?}");
        let (s0, s1) = (&r[0], &r[1]);
        // command 0, horizon 1: frames 0 → 1 and 2 → 3, cells 0 and 1 known
        assert_eq!((s0.command, s0.horizon, s0.samples), (0, 1, 2));
        assert_eq!(
            (s0.error, s0.baseline_error, s0.certain_fraction),
            (0.0, 1.5, 0.5)
        );
        assert_eq!(s0.error_integer_maps, 0.0);
        // command 1, horizon 1: frame 3 → 4, all four cells known
        assert_eq!((s1.command, s1.horizon, s1.samples), (1, 1, 1));
        assert_eq!(
            (s1.error, s1.baseline_error, s1.certain_fraction),
            (0.125, 0.125, 1.0)
        );
        assert_eq!(s1.error_integer_maps, 0.125);
        // no horizon-2 tuple survived, so no example
        assert!(e.examples().iter().all(|x| x.is_none()));
    }

    /// An interval of 2 frames: horizon 1 spans 2 frames, so three frames
    /// give one tuple (0 → 2), kept as the example of the largest horizon.
    #[test]
    fn horizons_count_in_intervals_of_frames() {
        let d = Domain::new_1d(3, true);
        let mut e = Evaluator::new(&[Diffeo::identity(d)], &[1], 2, 0.1);
        for k in 0..3 {
            let y = vec![k as f32; 3];
            e.push(y.clone(), y, 0, false);
        }
        let r = e.results();
        assert_eq!(r.len(), 1);
        assert_eq!((r[0].samples, r[0].baseline_error), (1, 2.0));
        let ex = e.examples()[0].as_ref().unwrap();
        assert_eq!((ex.horizon, ex.start[0], ex.truth[0]), (1, 0.0, 2.0));
    }
}
