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
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::estimator::{DdsEstimator, SearchWindow};

    /// A null command whose learned map moved a few cells on noise
    /// predicts worse than "nothing changes"; predicted as the identity it
    /// makes exactly the baseline's error, on the same known cells, while
    /// the moving command is predicted as before.
    #[test]
    fn null_commands_predicted_as_the_identity_make_the_baseline_error() {
        let d = Domain::new_1d(30, true);
        let mut map: Vec<u32> = (0..30).collect();
        map[3] = 5;
        map[10] = 8;
        map[20] = 21;
        let noisy = Diffeo::from_parts(d, map, vec![0.01; 30]);
        let moving = Diffeo::translation(d, 0, 1);
        let maps = [noisy, moving];
        let run = |maps: &[Diffeo]| {
            let mut ev = Evaluator::new(maps, &[1], 1, 0.05);
            let y = crate::synthetic::random_image(d, 7);
            for k in 0..6u64 {
                // command 0 holds still (noise only), then command 1 moves
                let cmd = usize::from(k >= 3);
                let img: Vec<f32> = if k < 3 {
                    y.iter()
                        .enumerate()
                        .map(|(i, v)| v + 1e-3 * ((i as u64 + k) % 3) as f32)
                        .collect()
                } else {
                    Diffeo::translation(d, 0, 1).power(k as usize - 3).apply(&y)
                };
                ev.push(img, vec![], cmd, false);
            }
            ev.results()
        };
        let learned = run(&maps);
        let identity = run(&null_as_identity(&maps, &[0]));
        let still = |r: &[PredictionStat]| r.iter().find(|s| s.command == 0).unwrap().clone();
        let (a, b) = (still(&learned), still(&identity));
        assert!(a.error > a.baseline_error, "{a:?}");
        assert_eq!(b.error, b.baseline_error);
        assert_eq!(
            (a.samples, a.certain_fraction),
            (b.samples, b.certain_fraction)
        );
        let mv = |r: &[PredictionStat]| r.iter().find(|s| s.command == 1).unwrap().error;
        assert_eq!(mv(&learned), mv(&identity));
        assert!(mv(&identity) < 1e-6);
    }

    /// The prediction after a whole sequence, chased cell by cell from the
    /// pull-back convention: after `m_1, …, m_k` (first first), cell `i`
    /// reads `y[m_1(m_2(… m_k(i)))]`, and its Γ sums the Γ of every map
    /// along that chain, `Γ_{m_k}(i) + Γ_{m_{k−1}}(m_k(i)) + …`.
    fn chased(y: &[f32], maps: &[&Diffeo]) -> (Vec<f32>, Vec<f32>) {
        (0..y.len())
            .map(|i| {
                let (mut at, mut g) = (i, 0.0f32);
                for m in maps.iter().rev() {
                    g += m.gamma()[at];
                    at = m.map()[at] as usize;
                }
                (y[at], g)
            })
            .unzip()
    }

    /// Non-commuting maps (a translation and a smooth warp that is not
    /// one) in a non-palindromic order, against the cell-by-cell chase; the
    /// reversed order predicts something else, so order errors show.
    #[test]
    fn composed_sequence_equals_stepwise_application() {
        let d = Domain::new_2d(7, true, 9, false);
        let a = Diffeo::translation(d, 1, 0);
        let w = crate::synthetic::smooth_warp(d, (2, 2), (0, 1), 11);
        let b = Diffeo::from_parts(
            d,
            w.map().to_vec(),
            (0..d.len()).map(|i| (i % 7) as f32 * 0.25).collect(),
        );
        assert_ne!(a.then(&b).map(), b.then(&a).map(), "the maps commute");
        let y = crate::synthetic::random_image(d, 3);
        let seq = [&a, &b, &b, &a, &b];
        let steps = predict(&y, &seq);
        for h in 0..seq.len() {
            assert_eq!(steps[h], chased(&y, &seq[..=h]), "step {h}");
        }
        let sup = sequence(d, &seq);
        let (yy, gg) = sup.apply_uncertain(&y, &vec![0.0; d.len()]);
        let (cy, cg) = chased(&y, &seq);
        assert_eq!(yy, cy);
        for (g, c) in gg.iter().zip(&cg) {
            assert!((g - c).abs() < 1e-5, "{g} vs {c}");
        }
        let rev: Vec<&Diffeo> = seq.iter().rev().copied().collect();
        assert_ne!(sequence(d, &rev).apply(&y), yy, "order must matter");
        assert_eq!(steps[0].0, a.apply(&y));
    }

    #[test]
    fn gamma_never_decreases_along_a_sequence() {
        let d = Domain::new_2d(6, true, 20, false);
        let a = Diffeo::translation(d, 1, 1);
        let b = Diffeo::from_parts(
            d,
            (0..d.len() as u32).rev().collect(),
            (0..d.len()).map(|i| (i % 5) as f32 * 0.1).collect(),
        );
        let y = crate::synthetic::random_image(d, 9);
        let seq = [&a, &b, &a, &a, &b];
        let steps = predict(&y, &seq);
        // Γ_{h+1}(i) = Γ_φ(i) + Γ_h(φ(i)) ≥ Γ_h(φ(i)): following a cell's
        // content, its uncertainty never decreases.
        for h in 0..steps.len() - 1 {
            let phi = seq[h + 1];
            for i in 0..d.len() {
                let src = phi.map()[i] as usize;
                assert!(steps[h + 1].1[i] >= steps[h].1[src], "step {h}, cell {i}");
            }
        }
    }

    /// A 1D camera-like view of a long random strip: the window slides by
    /// one cell per step (a rotation). Cells whose source is outside the
    /// field of view get a Γ above every in-view cell, and the uncertain
    /// part grows with the horizon.
    #[test]
    fn out_of_view_cells_are_the_uncertain_ones() {
        let fov = 30;
        let d = Domain::new_1d(fov, false);
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 3 }, 1).unwrap();
        let strip = crate::synthetic::random_image(Domain::new_1d(4000, false), 5);
        for k in 0..3000 {
            let y0 = &strip[k..k + fov];
            let y1 = &strip[k + 1..k + 1 + fov];
            // after the rotation, cell i sees what cell i + 1 saw
            est.update(0, y0, y1);
        }
        let phi = est.estimate(0).unwrap();
        let g = phi.gamma();
        let in_view_max = g[..fov - 1].iter().cloned().fold(0.0f32, f32::max);
        assert!(g[fov - 1] > in_view_max, "Γ {:?}", g);
        let mut prev = 0;
        for h in [1, 2, 4, 8] {
            let p = phi.power(h);
            let uncertain = p.gamma().iter().filter(|&&x| x > 0.1).count();
            assert_eq!(uncertain, h, "horizon {h}");
            assert!(uncertain > prev);
            prev = uncertain;
        }
    }

    #[test]
    fn flow_sequences_compose_like_their_powers_and_integer_flows_like_maps() {
        let d = Domain::new_2d(8, true, 12, true);
        let f = crate::flow::Flow::new(
            d,
            (0..d.len())
                .map(|i| [0.3 + (i % 3) as f32 * 0.1, -0.6])
                .collect(),
        );
        let y = crate::synthetic::random_image(d, 2);
        let id = Diffeo::identity(d);
        let steps = predict_with_flows(&y, &[&id, &id, &id], &[&f, &f, &f]);
        let want = crate::flow::Flow::sample(d, &y, &f.positions(3));
        assert_eq!(steps[2].0, want);
        // on a torus, integer flows predict exactly what their maps predict,
        // also for maps that do not commute (a translation and a warp), in
        // a non-palindromic order, and that is the cell-by-cell chase
        let a = Diffeo::translation(d, 1, 0);
        let b = crate::synthetic::smooth_warp(d, (2, 2), (0, -1), 5);
        assert_ne!(a.then(&b).map(), b.then(&a).map(), "the maps commute");
        let (fa, fb) = (
            crate::flow::Flow::from_diffeo(&a),
            crate::flow::Flow::from_diffeo(&b),
        );
        let with = predict_with_flows(&y, &[&a, &b, &b], &[&fa, &fb, &fb]);
        let plain = predict(&y, &[&a, &b, &b]);
        assert_eq!(with, plain);
        assert_eq!(with[2].0, chased(&y, &[&a, &b, &b]).0);
        let reversed = predict_with_flows(&y, &[&b, &b, &a], &[&fb, &fb, &fa]);
        assert_ne!(reversed[2].0, with[2].0, "order must matter");
    }

    /// The algorithm before: every cell chained sequentially.
    fn chained_sequentially(
        y: &[f32],
        maps: &[&Diffeo],
        flows: &[&crate::flow::Flow],
    ) -> Vec<(Vec<f32>, Vec<f32>)> {
        let d = flows[0].domain();
        predict(y, maps)
            .into_iter()
            .enumerate()
            .map(|(k, (_, g))| {
                let p: Vec<[f32; 2]> = (0..d.len())
                    .map(|i| {
                        let (r, c) = d.coords(i);
                        let mut p = [r as f32, c as f32];
                        for f in flows[..=k].iter().rev() {
                            p = f.step(p);
                        }
                        p
                    })
                    .collect();
                (crate::flow::Flow::sample(d, y, &p), g)
            })
            .collect()
    }

    #[test]
    fn parallel_chains_equal_the_sequential_ones_bitwise() {
        let d = Domain::new_2d(30, true, 40, false);
        let f = crate::flow::Flow::new(
            d,
            (0..d.len())
                .map(|i| {
                    let (r, c) = d.coords(i);
                    let s = (r as f32 * std::f32::consts::TAU / 16.0).sin();
                    [0.3 + 0.1 * s, -0.2 + 0.01 * c as f32]
                })
                .collect(),
        );
        let g = crate::flow::Flow::new(d, vec![[-0.45, 0.25]; d.len()]);
        let id = Diffeo::identity(d);
        let y = crate::synthetic::random_image(d, 4);
        let flows: Vec<&crate::flow::Flow> =
            (0..12).map(|k| if k % 3 == 0 { &g } else { &f }).collect();
        let maps = vec![&id; flows.len()];
        assert_eq!(
            predict_with_flows(&y, &maps, &flows),
            chained_sequentially(&y, &maps, &flows)
        );
    }

    #[test]
    fn evaluator_scores_a_perfect_model() {
        let d = Domain::new_1d(20, true);
        let truth = Diffeo::translation(d, 0, 1);
        let mut ev = Evaluator::new(&[truth.clone()], &[1, 2], 1, 0.5);
        let mut y = crate::synthetic::random_image(d, 1);
        for _ in 0..10 {
            ev.push(y.clone(), vec![], 0, false);
            y = truth.apply(&y);
        }
        let r = ev.results();
        assert_eq!(r.len(), 2);
        for s in r {
            assert_eq!(s.error, 0.0);
            assert!(s.baseline_error > 0.1);
            assert_eq!(s.certain_fraction, 1.0);
        }
    }
}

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
