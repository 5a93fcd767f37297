//! The commutation table `C(j,k) = D(φ_j then φ_k, φ_k then φ_j)` and the
//! commuting pairs found from it.
//!
//! `C` is in cells (raw) and divided by the D_cmd normaliser (the mean
//! of all n² entries `D(φ_j, φ_k)`, the zero diagonal included), like D_cmd. It is symmetric with a zero
//! diagonal by construction.
//!
//! **Rule** (in the spirit of the redundancy rule, with the same
//! dimensionless contrast `c`): two moving commands commute when the two
//! orders differ by less than `1/c` of the smaller of their motions,
//! `c · C(j,k) ≤ min(d_j, d_k)`, with `d_j = D(φ_j, Id)`. No distance is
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
    let d = &t.identity_raw;
    let mut pairs = Vec::new();
    for j in 0..n {
        for k in j + 1..n {
            let moving = !s.null_commands.contains(&j) && !s.null_commands.contains(&k);
            if moving && contrast * raw[j][k] <= d[j].min(d[k]) {
                pairs.push((j, k));
            }
        }
    }
    Commutation {
        raw,
        normalised,
        pairs,
    }
}
