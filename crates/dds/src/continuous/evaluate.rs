//! One-step prediction of held-out tuples by a continuous model, scored
//! beside "nothing changes" and, optionally, another prediction (a
//! discrete model, a geometric reference) on the same cells.
//!
//! A tuple `(u, y0, y1)` is predicted as `y0` sampled at the sources of
//! the model's flow at `u` ([`crate::flow::Flow::sample`]). It is scored on
//! the cells the model knows after one step (`Γ_u ≤ known_per_step`,
//! [`crate::predict::is_known`]) and, when another prediction is given,
//! that the other knows too: every error of one tuple is a mean over the
//! same cells, so the ratios compare like with like.

use super::model::{AtCommand, ContinuousModel, RangeError};
use crate::flow::Flow;
use crate::predict::is_known;

/// Another prediction of the same tuple, scored on the same cells.
pub struct Other<'a> {
    /// The predicted image.
    pub predicted: &'a [f32],
    /// Which cells it knows.
    pub known: &'a [bool],
}

/// The sums of one scored tuple.
#[derive(Clone, Debug, PartialEq)]
pub struct TupleScore {
    /// The command.
    pub u: Vec<f64>,
    /// Cells scored.
    pub known: u64,
    /// All cells.
    pub cells: u64,
    /// Σ |prediction − truth| over the scored cells.
    pub error: f64,
    /// Σ |y0 − truth| ("nothing changes") over the same cells.
    pub baseline: f64,
    /// Σ |other − truth| over the same cells, when another was given.
    pub other: Option<f64>,
}

/// Score one held-out tuple; an error when the data do not cover `u`.
pub fn score(
    model: &ContinuousModel,
    u: &[f64],
    y0: &[f32],
    y1: &[f32],
    known_per_step: f32,
    other: Option<Other<'_>>,
) -> Result<TupleScore, RangeError> {
    let at = model.at(u)?;
    Ok(score_at(&at, u, y0, y1, known_per_step, other))
}

/// As [`score`], with the model already evaluated at `u` (to score one
/// tuple against several others without fitting again).
pub fn score_at(
    at: &AtCommand,
    u: &[f64],
    y0: &[f32],
    y1: &[f32],
    known_per_step: f32,
    other: Option<Other<'_>>,
) -> TupleScore {
    let d = at.flow.domain();
    let predicted = Flow::sample(d, y0, &at.flow.positions(1));
    let gamma = at.map.gamma();
    let mut s = TupleScore {
        u: u.to_vec(),
        known: 0,
        cells: d.len() as u64,
        error: 0.0,
        baseline: 0.0,
        other: other.as_ref().map(|_| 0.0),
    };
    for i in 0..d.len() {
        let both = other.as_ref().is_none_or(|o| o.known[i]);
        if !(both && is_known(gamma[i], 1, known_per_step)) {
            continue;
        }
        s.known += 1;
        s.error += (predicted[i] - y1[i]).abs() as f64;
        s.baseline += (y0[i] - y1[i]).abs() as f64;
        if let (Some(o), Some(acc)) = (&other, &mut s.other) {
            *acc += (o.predicted[i] - y1[i]).abs() as f64;
        }
    }
    s
}

/// Mean errors per scored cell over a set of tuples.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Tuples.
    pub samples: u64,
    /// Cells scored over all tuples.
    pub known: u64,
    /// Mean |prediction − truth|.
    pub error: f64,
    /// Mean |y0 − truth|.
    pub baseline_error: f64,
    /// Mean |other − truth| (when every tuple had another prediction).
    pub other_error: Option<f64>,
}

impl Summary {
    /// The summary of `scores` (errors `NaN` when no cell was scored).
    pub fn of<'a>(scores: impl IntoIterator<Item = &'a TupleScore>) -> Summary {
        let mut s = Summary {
            samples: 0,
            known: 0,
            error: 0.0,
            baseline_error: 0.0,
            other_error: Some(0.0),
        };
        for t in scores {
            s.samples += 1;
            s.known += t.known;
            s.error += t.error;
            s.baseline_error += t.baseline;
            s.other_error = s.other_error.zip(t.other).map(|(a, b)| a + b);
        }
        let n = s.known as f64;
        let mean = |x: f64| if s.known == 0 { f64::NAN } else { x / n };
        Summary {
            error: mean(s.error),
            baseline_error: mean(s.baseline_error),
            other_error: if s.samples == 0 {
                None
            } else {
                s.other_error.map(mean)
            },
            ..s
        }
    }

    /// `1 − error / baseline_error`: the gain over "nothing changes".
    pub fn gain(&self) -> f64 {
        1.0 - self.error / self.baseline_error
    }
}

/// The scores split into quartiles of command component `axis` (1st: the
/// lowest values); ties go to the lower quartile, so each quartile holds
/// a quarter of the tuples within one.
pub fn quartiles(scores: &[TupleScore], axis: usize) -> [Vec<&TupleScore>; 4] {
    let mut sorted: Vec<&TupleScore> = scores.iter().collect();
    sorted.sort_by(|a, b| a.u[axis].total_cmp(&b.u[axis]));
    let n = sorted.len();
    let mut out: [Vec<&TupleScore>; 4] = Default::default();
    for (k, s) in sorted.into_iter().enumerate() {
        out[(k * 4 / n.max(1)).min(3)].push(s);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(u: f64, known: u64, error: f64, baseline: f64, other: Option<f64>) -> TupleScore {
        TupleScore {
            u: vec![u],
            known,
            cells: 10,
            error,
            baseline,
            other,
        }
    }

    #[test]
    fn summaries_average_over_scored_cells() {
        let s = Summary::of(&[
            t(0.1, 2, 1.0, 4.0, Some(2.0)),
            t(0.2, 6, 1.0, 4.0, Some(2.0)),
        ]);
        assert_eq!(s.samples, 2);
        assert_eq!(s.known, 8);
        assert_eq!(s.error, 0.25);
        assert_eq!(s.baseline_error, 1.0);
        assert_eq!(s.other_error, Some(0.5));
        assert_eq!(s.gain(), 0.75);
        let without = Summary::of(&[t(0.1, 2, 1.0, 4.0, None), t(0.2, 6, 1.0, 4.0, Some(2.0))]);
        assert_eq!(without.other_error, None);
        assert!(Summary::of(&[]).error.is_nan());
    }

    #[test]
    fn quartiles_split_by_the_command_value() {
        let scores: Vec<TupleScore> = [0.9, 0.1, 0.5, 0.3, 0.7, 0.2, 0.8, 0.4]
            .iter()
            .map(|&u| t(u, 1, 0.0, 0.0, None))
            .collect();
        let q = quartiles(&scores, 0);
        let values: Vec<Vec<f64>> = q
            .iter()
            .map(|v| v.iter().map(|s| s.u[0]).collect())
            .collect();
        assert_eq!(
            values,
            vec![
                vec![0.1, 0.2],
                vec![0.3, 0.4],
                vec![0.5, 0.7],
                vec![0.8, 0.9]
            ]
        );
    }
}
