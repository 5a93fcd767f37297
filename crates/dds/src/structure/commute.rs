//! The commutation table `C(j,k) = D(φ_j then φ_k, φ_k then φ_j)` and the
//! commuting pairs found from it.
//!
//! `C` is in cells (raw) and divided by the D_cmd normaliser (the mean
//! of all n² entries `D(φ_j, φ_k)`, the zero diagonal included), like D_cmd. It is symmetric with a zero
//! diagonal by construction.
//!
//! **Rule** (in the spirit of the redundancy and null rules, with the same
//! dimensionless contrast `c`): two moving commands commute when the two
//! orders differ by less than `1/c` of the smaller of their motions,
//! `c · C(j,k) ≤ min(d_j, d_k)`, with `d_j = D(φ_j, Id)`, and — unless
//! every moving pair passes that — when `C(j,k)` also lies below the
//! largest ratio break of the sorted `C` of all moving pairs, a break of
//! ratio at least `c` (as the null rule breaks the sorted identity
//! distances): commuting pairs must stand apart from the rest, not merely
//! differ little at the model's resolution, because a planner that
//! reorders them relies on the two orders predicting alike. No distance is
//! compared with an absolute number. Null commands are left out (they are
//! pruned before commutation matters).

use super::{Structure, Tables};
use crate::diffeo::Diffeo;

/// The commutation table and the commuting pairs.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Commutation {
    /// Raw `C(j,k)`, in cells.
    pub raw: Vec<Vec<f64>>,
    /// `C(j,k)` divided by the D_cmd normaliser.
    pub normalised: Vec<Vec<f64>>,
    /// Commuting pairs `(j, k)`, `j < k`, moving commands only.
    pub pairs: Vec<(usize, usize)>,
}

/// The raw commutation table of `maps`, in cells: symmetric, zero diagonal.
pub fn commutation_table(maps: &[Diffeo]) -> Vec<Vec<f64>> {
    let n = maps.len();
    let mut c = vec![vec![0.0; n]; n];
    for j in 0..n {
        for k in j + 1..n {
            let v = maps[j].then(&maps[k]).distance(&maps[k].then(&maps[j]));
            c[j][k] = v;
            c[k][j] = v;
        }
    }
    c
}

/// The commutation table normalised like D_cmd and the commuting pairs of
/// the rule in the module docs (`contrast` is `c`).
pub fn commutation(maps: &[Diffeo], t: &Tables, s: &Structure, contrast: f64) -> Commutation {
    let raw = commutation_table(maps);
    let n = maps.len();
    let norm = super::mean_all_entries(&t.distance_raw);
    let normalised = raw
        .iter()
        .map(|r| r.iter().map(|v| v / norm).collect())
        .collect();
    let moving: Vec<(usize, usize)> = (0..n)
        .flat_map(|j| (j + 1..n).map(move |k| (j, k)))
        .filter(|&(j, k)| !s.null_commands.contains(&j) && !s.null_commands.contains(&k))
        .collect();
    let d = &t.identity_raw;
    let small = |&(j, k): &(usize, usize)| contrast * raw[j][k] <= d[j].min(d[k]);
    let pairs = if moving.iter().all(small) {
        moving
    } else {
        let below = separated(
            &moving.iter().map(|&(j, k)| raw[j][k]).collect::<Vec<_>>(),
            contrast,
        );
        moving
            .into_iter()
            .filter(|&(j, k)| below.is_some_and(|b| raw[j][k] <= b))
            .filter(small)
            .collect()
    };
    Commutation {
        raw,
        normalised,
        pairs,
    }
}

/// The largest value below the largest ratio break of `values` sorted, when
/// that break's ratio is at least `contrast` (a break from 0 to a positive
/// value is infinite); `None` when no break is that clear.
fn separated(values: &[f64], contrast: f64) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let ratio = |lo: f64, hi: f64| {
        if hi <= lo {
            1.0
        } else if lo <= 0.0 {
            f64::INFINITY
        } else {
            hi / lo
        }
    };
    let (at, r) = v
        .windows(2)
        .enumerate()
        .map(|(i, w)| (i, ratio(w[0], w[1])))
        .fold((0, 1.0), |best, x| if x.1 > best.1 { x } else { best });
    (r >= contrast).then(|| v[at])
}

#[cfg(test)]
mod tests {
    use super::separated;

    #[test]
    fn exact_zeros_stand_apart_from_small_values() {
        // the unicycle's rotations commute exactly, the rest differ a little
        assert_eq!(separated(&[0.0, 0.16, 0.18, 0.2, 0.3], 4.0), Some(0.0));
        // a clear break between two groups
        assert_eq!(separated(&[0.01, 0.012, 0.2, 0.25], 4.0), Some(0.012));
    }

    #[test]
    fn no_clear_break_means_no_separated_group() {
        assert_eq!(separated(&[0.1, 0.16, 0.2, 0.3], 4.0), None);
        assert_eq!(separated(&[0.0, 0.0, 0.0], 4.0), None);
        assert_eq!(separated(&[], 4.0), None);
    }
}
