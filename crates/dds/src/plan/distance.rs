//! The uncertainty-weighted observation distance.
//!
//! `d(a, b) = Σ_i w_i |a_i − b_i| / Σ_i w_i` with
//! `w_i = τ / (τ + Γ_a(i) + Γ_b(i))`: a cell certain in both images counts
//! 1, a cell uncertain in either (Γ ≫ τ) counts little. τ is the scale of Γ
//! (the model's mean one-step change of the signal), so the weight is
//! dimensionless.

use super::Image;

/// The weighted mean absolute difference of two images (module docs).
///
/// ```
/// use dds::plan::{distance, Image};
/// let a = Image::certain(vec![0.0, 1.0]);
/// let b = Image { y: vec![0.0, 0.0], gamma: vec![0.0, 1e9] };
/// // the second cell is uncertain in b: it hardly counts
/// assert!(distance(&a, &b, 1.0) < 1e-6);
/// assert_eq!(distance(&a, &Image::certain(vec![0.0, 0.0]), 1.0), 0.5);
/// ```
pub fn distance(a: &Image, b: &Image, tau: f32) -> f64 {
    assert_eq!(a.y.len(), b.y.len(), "images must share a domain");
    let tau = tau as f64;
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..a.y.len() {
        let w = tau / (tau + a.gamma[i] as f64 + b.gamma[i] as f64);
        num += w * (a.y[i] - b.y[i]).abs() as f64;
        den += w;
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// How much nearer `goal` the prediction `pred` is than the current
/// observation `now`, both measured with the prediction's weights
/// `w_i = τ / (τ + Γ_pred(i) + Γ_goal(i))`, so that a prediction is not
/// favoured merely for being uncertain:
/// `Σ w_i (|now_i − goal_i| − |pred_i − goal_i|) / Σ w_i`. Positive: the
/// command is predicted to help; at most 0 for every command: doing
/// nothing is predicted best.
///
/// ```
/// use dds::plan::{gain, Image};
/// let goal = Image::certain(vec![1.0, 1.0]);
/// let now = Image::certain(vec![0.0, 0.0]);
/// assert_eq!(gain(&now, &Image::certain(vec![1.0, 0.0]), &goal, 1.0), 0.5);
/// assert_eq!(gain(&now, &now, &goal, 1.0), 0.0);
/// ```
pub fn gain(now: &Image, pred: &Image, goal: &Image, tau: f32) -> f64 {
    let tau = tau as f64;
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..goal.y.len() {
        let w = tau / (tau + pred.gamma[i] as f64 + goal.gamma[i] as f64);
        num += w * ((now.y[i] - goal.y[i]).abs() - (pred.y[i] - goal.y[i]).abs()) as f64;
        den += w;
    }
    if den > 0.0 { num / den } else { 0.0 }
}
