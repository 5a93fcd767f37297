//! The command structure of a learned DDS (paper Section IV): the command
//! distance D_cmd, the anti-distance A_cmd, each command's distance from the
//! identity, and the null, redundant and reversible commands found from
//! these tables alone.
//!
//! # Tables
//! With `D` the distance of eq. (3) ([`Diffeo::distance`]):
//! * `D_cmd(j,k) = D(φ_j, φ_k) / mean_{j,k} D(φ_j, φ_k)`, the mean over
//!   all n² entries, the zero diagonal included, as in the paper;
//! * `a(j,k) = ½ (D(φ_j, φ_k⁻¹) + D(φ_j⁻¹, φ_k))`, and
//!   `A_cmd(j,k) = a(j,k) / mean_{j,k} a(j,k)` (all n² entries);
//! * the identity distance `d_j = D(φ_j, Id)`, reported raw (cells) and
//!   divided by the same normaliser as D_cmd.
//!
//! * the commutation table `C(j,k) = D(φ_j then φ_k, φ_k then φ_j)`,
//!   normalised like D_cmd ([`commutation`]; not part of [`Tables`]).
//!
//! # Methods
//! The paper's tables (unweighted D, inverse computed from φ) are sensitive
//! to the noise of the inversion and ignore Γ, as the paper notes about its
//! Table IV. [`Method`] adds two remedies, alone or together: an inverse
//! learned directly from the reversed tuples `(y_{k+1}, y_k)`, and a
//! distance that weights each cell by the certainty of both maps.
//!
//! # Decision rule
//! The paper warns that thresholds on D do not transfer between domains.
//! The rule below therefore never compares a distance with an absolute
//! number. Reversibility uses no parameter at all; nulls and redundancy
//! compare two distances measured on the same domain through one
//! dimensionless contrast `c` (default 4, `structure.contrast` in the
//! experiment file): "a difference smaller than 1/c of the motion is noise".
//!
//! Rules 1 and 2 measure distances *where the maps are known*: `d_j` is
//! D(φ_j, Id) with each cell counted by φ_j's certainty (the learner's
//! argmin margin), and D(φ_j, φ_k) counts cell `i` by `(w_j[i] + w_k[i]) / 2`
//! ([`known`]; without certainties they are the plain distances). Why: at a
//! cell the data leave undetermined (a flat cost over the window) the
//! argmin is a guess, and its displacement is noise of a size set by the
//! window, the same for every command. Counted plainly, those guesses put
//! a floor under every identity distance that rises with the sensor noise,
//! and the null command's distance — which is nothing but that floor —
//! approaches a moving command's, whose motion sits on top of it. Counted
//! by certainty, a null map is the identity wherever it is determined, so
//! its distance falls toward zero with data, while a moving map's is its
//! motion. A known distance is resolved to one cell moved on one of the
//! cells the weights count (`1/N_eff`, the effective number of cells
//! `N_eff = (Σw)²/Σw²`): below that it is "nothing moved", so two still
//! maps at the level of a stray cell (or one at exactly 0) make no break
//! between them ([`Tables::rule_identity`]). The weights only rank cells against each other (their scale
//! cancels), so the rule stays a comparison of two distances on the same
//! domain.
//!
//! 1. **Null commands.** Sort the identity distances `d_(1) ≤ … ≤ d_(n)` and
//!    find the largest ratio between consecutive values `d_(m+1)/d_(m)`
//!    over the lower half (`m ≤ n/2`: a useful alphabet mostly moves). If
//!    that ratio is at least `c`, the `m` smallest are null; otherwise
//!    there is no null command. Sound because a null command's distance
//!    from the identity is estimation noise while a moving command's is its
//!    motion; the break between them is a ratio, invariant to the domain's
//!    size and units.
//! 2. **Redundant groups.** All null commands have the same effect
//!    (nothing), so two or more of them form one group. Two moving commands
//!    are redundant when their maps differ by less than `1/c` of the smaller
//!    of their motions, `c · D(φ_j, φ_k) ≤ min(d_j, d_k)` (both known
//!    distances: noise raises a plain D(φ_j, φ_k) between two equal motions
//!    as it raises the floor, which would split a redundant group); groups are the
//!    connected components of that relation.
//! 3. **Reversible pairs** (moving commands only): `(j, k)` is reversible
//!    when each is the other's best reverser, `a(j,k) < a(j,l)` for every
//!    other candidate `l` not redundant with `k`, and likewise for `k`. The
//!    candidates include the null commands and the identity itself ("doing
//!    nothing"), so a reverser must undo the motion better than standing
//!    still does; a command without a reverse pairs with nothing. No
//!    threshold is involved. Null commands are never paired: each is its
//!    own inverse and reverses nothing.
//! 4. **Commuting pairs** (moving commands only, [`commutation`]):
//!    `c · C(j,k) ≤ min(d_j, d_k)`, the redundancy rule applied to the two
//!    orders of a pair.

use crate::diffeo::Diffeo;

/// The tables computed from a set of learned maps.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Tables {
    /// Raw D(φ_j, φ_k), in cells.
    pub distance_raw: Vec<Vec<f64>>,
    /// Raw a(j, k), in cells.
    pub anti_distance_raw: Vec<Vec<f64>>,
    /// D_cmd, normalised.
    pub distance: Vec<Vec<f64>>,
    /// A_cmd, normalised.
    pub anti_distance: Vec<Vec<f64>>,
    /// Raw D(φ_j, Id), in cells.
    pub identity_raw: Vec<f64>,
    /// D(φ_j, Id) divided by the D_cmd normaliser.
    pub identity: Vec<f64>,
    /// Raw a(j, Id) = ½ (D(φ_j, Id) + D(φ_j⁻¹, Id)): how well "doing
    /// nothing" reverses j.
    pub identity_reverse_raw: Vec<f64>,
    /// D(φ_j, Id) on the cells where φ_j is known: each cell counts by
    /// φ_j's certainty ([`known`]); equal to `identity_raw` when the tables
    /// were computed without certainties. Rules 1 and 2 compare these.
    pub identity_known_raw: Vec<f64>,
    /// D(φ_j, φ_k) on the cells where either map is known, cell `i`
    /// counting `(w_j[i] + w_k[i]) / 2`; equal to `distance_raw` without
    /// certainties. Rule 2 compares these.
    pub distance_known_raw: Vec<Vec<f64>>,
    /// The resolution of `identity_known_raw[j]`: one cell moved on one of
    /// the cells the weights count, `1 / N_eff` with `N_eff = (Σw)² / Σw²`
    /// the effective number of cells (0 without certainties). A known
    /// distance below it is "nothing moved", however small.
    pub identity_known_floor: Vec<f64>,
}

impl Tables {
    /// The identity distances rules 1 and 2 compare: the known distance,
    /// at least its resolution (`identity_known_floor`), so that two
    /// still maps whose known distances are both at the level of one stray
    /// cell do not make a break between them.
    pub fn rule_identity(&self) -> Vec<f64> {
        self.identity_known_raw
            .iter()
            .zip(&self.identity_known_floor)
            .map(|(&d, &f)| d.max(f))
            .collect()
    }
}

/// Detected structure, as indices into the command alphabet.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Structure {
    /// Commands whose effect is indistinguishable from doing nothing.
    pub null_commands: Vec<usize>,
    /// Groups (size ≥ 2) of commands with the same effect, each sorted.
    pub redundant_groups: Vec<Vec<usize>>,
    /// Reversible pairs `(j, k)` with `j < k`.
    pub reversible_pairs: Vec<(usize, usize)>,
}

impl Structure {
    /// A canonical form (sorted everywhere) for comparisons.
    pub fn canonical(mut self) -> Self {
        self.null_commands.sort_unstable();
        self.null_commands.dedup();
        for g in &mut self.redundant_groups {
            g.sort_unstable();
            g.dedup();
        }
        self.redundant_groups.sort();
        for p in &mut self.reversible_pairs {
            if p.0 > p.1 {
                *p = (p.1, p.0);
            }
        }
        self.reversible_pairs.sort_unstable();
        self.reversible_pairs.dedup();
        self
    }
}

/// The normaliser of a table: the mean of all its n² entries, the
/// diagonal included (the paper's convention); 1 when they are all zero.
fn mean_all_entries(m: &[Vec<f64>]) -> f64 {
    let mut s = 0.0;
    let mut k = 0usize;
    for &v in m.iter().flatten() {
        s += v;
        k += 1;
    }
    // All maps equal (or a single command): nothing to normalise by.
    if k == 0 || s == 0.0 {
        1.0
    } else {
        s / k as f64
    }
}

/// How the tables are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Method {
    /// The paper: unweighted D, inverse computed from φ (Section II-B).
    Paper,
    /// Unweighted D, inverse learned from the reversed tuples.
    LearnedInverse,
    /// Certainty-weighted D, inverse computed from φ.
    Weighted,
    /// Certainty-weighted D, inverse learned from the reversed tuples.
    WeightedLearnedInverse,
}

impl Method {
    /// All methods, for reports.
    pub const ALL: [Method; 4] = [
        Method::Paper,
        Method::LearnedInverse,
        Method::Weighted,
        Method::WeightedLearnedInverse,
    ];

    /// The name used in experiment files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::LearnedInverse => "learned-inverse",
            Method::Weighted => "weighted",
            Method::WeightedLearnedInverse => "weighted-learned-inverse",
        }
    }

    /// The method of a name.
    pub fn from_name(s: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Compute D_cmd, A_cmd and the identity distances of learned maps with
/// the paper's method (unweighted D, computed inverse).
pub fn tables(maps: &[Diffeo]) -> Tables {
    tables_with(maps, None, None)
}

/// Per-cell weights (certainties) of the maps and of their inverses.
#[derive(Clone, Copy, Debug)]
pub struct Weights<'a> {
    /// One weight vector per map.
    pub maps: &'a [Vec<f32>],
    /// One per inverse; `None` transports the maps' weights through the
    /// computed inverse.
    pub inverses: Option<&'a [Vec<f32>]>,
}

/// The weights of a computed inverse: cell `φ(l)` gets the mean weight of
/// the cells `l` that map to it; cells outside the image of φ get 0.
fn transport(map: &Diffeo, w: &[f32]) -> Vec<f32> {
    let n = w.len();
    let mut sum = vec![0.0f32; n];
    let mut k = vec![0u32; n];
    for (l, &src) in map.map().iter().enumerate() {
        sum[src as usize] += w[l];
        k[src as usize] += 1;
    }
    sum.iter()
        .zip(&k)
        .map(|(&s, &c)| if c > 0 { s / c as f32 } else { 0.0 })
        .collect()
}

/// Compute the tables with a learned inverse (`learned[j]` estimates
/// φ_j⁻¹ from the reversed tuples `(y_{k+1}, y_k)`; `None`: the paper's
/// computed inverse), and optionally with certainty weights: then every
/// distance counts cell `i` by the mean of both maps' weights there,
/// `(w_a[i] + w_b[i]) / 2` ([`Diffeo::distance_weighted_by`]); against the
/// identity a map's cells count by that map's own weight.
pub fn tables_with(
    maps: &[Diffeo],
    learned: Option<&[Diffeo]>,
    weights: Option<Weights>,
) -> Tables {
    let n = maps.len();
    let inverses: Vec<Diffeo> = match learned {
        Some(l) => {
            assert_eq!(l.len(), n, "one learned inverse per map");
            l.to_vec()
        }
        None => maps.iter().map(Diffeo::inverse).collect(),
    };
    let (wm, wi): (Vec<Vec<f32>>, Vec<Vec<f32>>) = match weights {
        Some(w) => (
            w.maps.to_vec(),
            match w.inverses {
                Some(wi) => wi.to_vec(),
                None => maps
                    .iter()
                    .zip(w.maps)
                    .map(|(m, w)| transport(m, w))
                    .collect(),
            },
        ),
        None => (vec![], vec![]),
    };
    let weighted = weights.is_some();
    let ones = vec![1.0f32; maps.first().map_or(0, |m| m.domain().len())];
    // a: map j (or its inverse), b: map k (or its inverse)
    let dist = |a: &Diffeo, wa: &[f32], b: &Diffeo, wb: &[f32]| {
        if weighted {
            a.distance_weighted_by(b, wa, wb)
        } else {
            a.distance(b)
        }
    };
    let wmap = |j: usize| {
        if weighted {
            wm[j].as_slice()
        } else {
            ones.as_slice()
        }
    };
    let winv = |j: usize| {
        if weighted {
            wi[j].as_slice()
        } else {
            ones.as_slice()
        }
    };
    let mut d = vec![vec![0.0; n]; n];
    let mut a = vec![vec![0.0; n]; n];
    for j in 0..n {
        for k in 0..n {
            if k > j {
                d[j][k] = dist(&maps[j], wmap(j), &maps[k], wmap(k));
                d[k][j] = d[j][k];
            }
            if k >= j {
                let v = 0.5
                    * (dist(&maps[j], wmap(j), &inverses[k], winv(k))
                        + dist(&inverses[j], winv(j), &maps[k], wmap(k)));
                a[j][k] = v;
                a[k][j] = v;
            }
        }
    }
    let nd = mean_all_entries(&d);
    let na = mean_all_entries(&a);
    let id = Diffeo::identity(maps[0].domain());
    // The identity knows nothing of its own: against it, a map's cells count
    // by that map's weight alone.
    let identity_raw: Vec<f64> = (0..n)
        .map(|j| dist(&maps[j], wmap(j), &id, wmap(j)))
        .collect();
    let identity_reverse_raw = (0..n)
        .map(|j| 0.5 * (identity_raw[j] + dist(&inverses[j], winv(j), &id, winv(j))))
        .collect();
    Tables {
        distance: d
            .iter()
            .map(|r| r.iter().map(|v| v / nd).collect())
            .collect(),
        anti_distance: a
            .iter()
            .map(|r| r.iter().map(|v| v / na).collect())
            .collect(),
        identity: identity_raw.iter().map(|v| v / nd).collect(),
        identity_known_raw: identity_raw.clone(),
        identity_known_floor: vec![0.0; n],
        distance_known_raw: d.clone(),
        distance_raw: d,
        anti_distance_raw: a,
        identity_raw,
        identity_reverse_raw,
    }
}

/// Fill the tables' known distances (`identity_known_raw`,
/// `distance_known_raw`) from the maps' certainties — one weight vector
/// per map, larger meaning better determined (the learner's argmin
/// margins). Rules 1 and 2 then measure motion only where the data
/// determine it (see the module docs). The weights' scale cancels.
pub fn known(t: &mut Tables, maps: &[Diffeo], certainty: &[Vec<f32>]) {
    let n = maps.len();
    assert_eq!(certainty.len(), n, "one certainty vector per map");
    let id = maps.first().map(|m| Diffeo::identity(m.domain()));
    let Some(id) = id else { return };
    t.identity_known_raw = (0..n)
        .map(|j| maps[j].distance_weighted_by(&id, &certainty[j], &certainty[j]))
        .collect();
    t.identity_known_floor = certainty.iter().map(|w| resolution(w)).collect();
    let mut d = vec![vec![0.0; n]; n];
    for j in 0..n {
        for k in j + 1..n {
            d[j][k] = maps[j].distance_weighted_by(&maps[k], &certainty[j], &certainty[k]);
            d[k][j] = d[j][k];
        }
    }
    t.distance_known_raw = d;
}

/// `1 / N_eff` of weights `w`, `N_eff = (Σw)² / Σw²` (0 for no weight).
fn resolution(w: &[f32]) -> f64 {
    let (s, s2) = w.iter().fold((0.0f64, 0.0f64), |(s, s2), &v| {
        let v = v.max(0.0) as f64;
        (s + v, s2 + v * v)
    });
    if s > 0.0 { s2 / (s * s) } else { 0.0 }
}

/// The commands in order of their identity distances `d` (ties by index),
/// and the largest ratio `d_(m+1)/d_(m)` over the lower half with its `m`
/// (`None` for fewer than two commands). Rule 1 of the module docs.
fn largest_break(d: &[f64]) -> (Vec<usize>, Option<(f64, usize)>) {
    let n = d.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| d[x].total_cmp(&d[y]).then(x.cmp(&y)));
    let mut best: Option<(f64, usize)> = None;
    for m in 1..=n / 2 {
        if m >= n {
            break;
        }
        let ratio = break_ratio(d[order[m - 1]], d[order[m]]);
        if best.is_none_or(|(r, _)| ratio > r) {
            best = Some((ratio, m));
        }
    }
    (order, best)
}

/// `hi / lo`, infinite above a zero and 1 between two zeros.
fn break_ratio(lo: f64, hi: f64) -> f64 {
    if lo > 0.0 {
        hi / lo
    } else if hi > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// Detect null, redundant and reversible commands from the tables alone,
/// with the dimensionless contrast `c` (see the module docs).
pub fn detect(t: &Tables, contrast: f64) -> Structure {
    let n = t.identity_known_raw.len();
    let d = &t.rule_identity();
    // 1. null commands: largest ratio break in the lower half.
    let (order, best) = largest_break(d);
    let mut null = vec![false; n];
    if let Some((ratio, m)) = best
        && ratio >= contrast
    {
        for &j in &order[..m] {
            null[j] = true;
        }
    }
    let null_commands: Vec<usize> = (0..n).filter(|&j| null[j]).collect();

    // 2. redundant groups.
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut x = x;
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let union = |p: &mut Vec<usize>, x: usize, y: usize| {
        let (a, b) = (find(p, x), find(p, y));
        if a != b {
            p[a.max(b)] = a.min(b);
        }
    };
    for w in null_commands.windows(2) {
        union(&mut parent, w[0], w[1]);
    }
    for j in 0..n {
        for k in j + 1..n {
            if !null[j] && !null[k] && contrast * t.distance_known_raw[j][k] <= d[j].min(d[k]) {
                union(&mut parent, j, k);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let class: Vec<usize> = (0..n).map(|j| find(&mut parent, j)).collect();
    for root in 0..n {
        let g: Vec<usize> = (0..n).filter(|&j| class[j] == root).collect();
        if g.len() >= 2 {
            groups.push(g);
        }
    }

    // 3. reversible pairs among moving commands, mutual best reversers;
    // "doing nothing" (the identity, and every null command) competes.
    let a = &t.anti_distance_raw;
    let moving: Vec<usize> = (0..n).filter(|&j| !null[j]).collect();
    let best_for = |j: usize, k: usize| {
        let nothing = t.identity_reverse_raw[j];
        a[j][k] < nothing
            && (0..n)
                .filter(|&l| l != j && l != k && class[l] != class[k])
                .all(|l| a[j][k] < a[j][l])
    };
    let mut pairs = Vec::new();
    for (x, &j) in moving.iter().enumerate() {
        for &k in &moving[x + 1..] {
            if class[j] != class[k] && best_for(j, k) && best_for(k, j) {
                pairs.push((j, k));
            }
        }
    }
    Structure {
        null_commands,
        redundant_groups: groups,
        reversible_pairs: pairs,
    }
    .canonical()
}

mod commute;
mod explain;
pub use commute::{Commutation, commutation, commutation_table};
pub use explain::{
    Detection, IdentityEntry, NullBreak, Redundancy, Reverser, ReverserChoice, break_between,
    explain,
};

#[cfg(test)]
#[path = "structure_tests.rs"]
mod tests;
