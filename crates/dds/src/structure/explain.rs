//! Why [`detect`](super::detect) found what it found, as data: the sorted
//! identity distances and the break chosen among them, each moving
//! command's best and runner-up reverser, and each moving command's nearest
//! redundancy candidate. Every number is one the rule compared, so a report
//! can say which comparison decided and by how much.
//!
//! Values are in the units of the tables a reader sees: distances divided
//! by the D_cmd normaliser, anti-distances by the A_cmd normaliser (the
//! raw identity distances, in cells, are given as well).

use super::{Structure, Tables, break_ratio, detect, largest_break, mean_all_entries};

/// One command's distance from the identity.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct IdentityEntry {
    /// The command (index into the alphabet).
    pub command: usize,
    /// D(φ, Id), in cells.
    pub cells: f64,
    /// D(φ, Id) divided by the D_cmd normaliser.
    pub normalised: f64,
    /// D(φ, Id) where φ is known (certainty-weighted, at least its
    /// resolution: [`Tables::rule_identity`]), in cells: the value rule 1
    /// sorts and breaks (equal to `cells` without certainties).
    pub known_cells: f64,
}

/// The largest ratio break in the lower half of the sorted identity
/// distances (rule 1).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct NullBreak {
    /// How many commands lie below the break (`m`).
    pub index: usize,
    /// The ratio `d_(m+1) / d_(m)` (infinite above a zero).
    pub ratio: f64,
    /// The contrast `c` it is compared with.
    pub contrast: f64,
    /// Whether `ratio ≥ c`, i.e. the `m` commands below it are null.
    pub accepted: bool,
}

/// A candidate reverser of a command and its anti-distance.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Reverser {
    /// The command (index), or `None` for "doing nothing" (the identity).
    pub command: Option<usize>,
    /// Its anti-distance a(j, ·) divided by the A_cmd normaliser.
    pub a: f64,
}

/// The best and runner-up reverser of one moving command (rule 3).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ReverserChoice {
    /// The command (index).
    pub command: usize,
    /// Its best reverser.
    pub best: Reverser,
    /// The best among the candidates not redundant with `best`.
    pub runner_up: Option<Reverser>,
    /// `runner_up.a − best.a` (0 without a runner-up): how clearly the
    /// best one wins.
    pub margin: f64,
}

/// A moving command's nearest other moving command (rule 2).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Redundancy {
    /// The command (index).
    pub command: usize,
    /// Its nearest other moving command (index).
    pub nearest: usize,
    /// D between them where either map is known (`distance_known_raw`),
    /// divided by the D_cmd normaliser.
    pub distance: f64,
    /// `min(d_j, d_k) / c` (known identity distances), in the same units: redundant when `distance` is at
    /// most this.
    pub threshold: f64,
    /// Whether `distance ≤ threshold`.
    pub redundant: bool,
}

/// Why the structure came out as it did.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Detection {
    /// The contrast `c`.
    pub contrast: f64,
    /// Every command by increasing distance from the identity.
    pub identity_sorted: Vec<IdentityEntry>,
    /// The break chosen among them (`None` for fewer than two commands).
    pub null_break: Option<NullBreak>,
    /// Per moving command, its reversers.
    pub reversers: Vec<ReverserChoice>,
    /// Per moving command, its nearest redundancy candidate.
    pub redundancy: Vec<Redundancy>,
    /// The structure these comparisons give (that of `detect`).
    pub structure: Structure,
}

/// Explain [`detect`] on tables `t` with contrast `c`.
///
/// ```
/// use dds::diffeo::Diffeo;
/// use dds::domain::Domain;
/// use dds::structure::{explain, tables};
/// let d = Domain::new_1d(40, true);
/// let maps = [3, -3, 0].map(|s| Diffeo::translation(d, 0, s));
/// let e = explain(&tables(&maps), 4.0);
/// // The still command is alone below an infinite break: null.
/// assert_eq!(e.identity_sorted[0].command, 2);
/// assert!(e.null_break.as_ref().unwrap().accepted);
/// // +3 is best reversed by −3, and "doing nothing" is the runner-up.
/// let r = &e.reversers[0];
/// assert_eq!((r.command, r.best.command), (0, Some(1)));
/// assert!(r.margin > 0.0);
/// assert_eq!(e.structure, dds::structure::detect(&tables(&maps), 4.0));
/// ```
pub fn explain(t: &Tables, contrast: f64) -> Detection {
    let structure = detect(t, contrast);
    let n = t.identity_raw.len();
    let nd = normaliser(&t.distance_raw, &t.distance);
    let na = mean_all_entries(&t.anti_distance_raw);
    let rule = t.rule_identity();
    let (order, best) = largest_break(&rule);
    let null_break = best.map(|(ratio, index)| NullBreak {
        index,
        ratio,
        contrast,
        accepted: ratio >= contrast,
    });
    let class = classes(&structure, n);
    let moving: Vec<usize> = (0..n)
        .filter(|j| !structure.null_commands.contains(j))
        .collect();
    Detection {
        contrast,
        identity_sorted: order
            .iter()
            .map(|&j| IdentityEntry {
                command: j,
                cells: t.identity_raw[j],
                normalised: t.identity_raw[j] / nd,
                known_cells: rule[j],
            })
            .collect(),
        null_break,
        reversers: moving
            .iter()
            .map(|&j| reversers_of(t, j, &class, na))
            .collect(),
        redundancy: moving
            .iter()
            .filter_map(|&j| nearest(t, j, &moving, contrast, nd))
            .collect(),
        structure,
    }
}

/// The normaliser of a table: raw / normalised at the first nonzero entry
/// (1 when every entry is zero, as `mean_all_entries` gives then).
fn normaliser(raw: &[Vec<f64>], normalised: &[Vec<f64>]) -> f64 {
    raw.iter()
        .flatten()
        .zip(normalised.iter().flatten())
        .find(|(r, v)| **r > 0.0 && **v > 0.0)
        .map_or(1.0, |(r, v)| r / v)
}

/// Each command's redundancy class (commands of one group share one).
fn classes(s: &Structure, n: usize) -> Vec<usize> {
    let mut class: Vec<usize> = (0..n).collect();
    for g in &s.redundant_groups {
        for &j in g {
            class[j] = g[0];
        }
    }
    class
}

/// The best and runner-up reverser of `j`: every other command and
/// "doing nothing" compete; the runner-up is not redundant with the best.
fn reversers_of(t: &Tables, j: usize, class: &[usize], na: f64) -> ReverserChoice {
    let a = &t.anti_distance_raw[j];
    let mut cands: Vec<(Option<usize>, f64)> = vec![(None, t.identity_reverse_raw[j])];
    cands.extend((0..a.len()).filter(|&l| l != j).map(|l| (Some(l), a[l])));
    cands.sort_by(|x, y| x.1.total_cmp(&y.1));
    let same = |x: Option<usize>, y: Option<usize>| match (x, y) {
        (Some(x), Some(y)) => class[x] == class[y],
        (x, y) => x == y,
    };
    let (bc, ba) = cands[0];
    let runner = cands[1..].iter().find(|(c, _)| !same(*c, bc));
    let rev = |(c, v): (Option<usize>, f64)| Reverser {
        command: c,
        a: v / na,
    };
    ReverserChoice {
        command: j,
        best: rev((bc, ba)),
        runner_up: runner.map(|&r| rev(r)),
        margin: runner.map_or(0.0, |&(_, v)| (v - ba) / na),
    }
}

/// The moving command nearest to `j` in D, with rule 2's comparison.
fn nearest(t: &Tables, j: usize, moving: &[usize], c: f64, nd: f64) -> Option<Redundancy> {
    let d = &t.distance_known_raw[j];
    let k = moving
        .iter()
        .copied()
        .filter(|&k| k != j)
        .min_by(|&x, &y| d[x].total_cmp(&d[y]))?;
    let rule = t.rule_identity();
    let threshold = rule[j].min(rule[k]) / c;
    Some(Redundancy {
        command: j,
        nearest: k,
        distance: d[k] / nd,
        threshold: threshold / nd,
        redundant: d[k] <= threshold,
    })
}

/// The ratio between the largest identity distance of the commands in
/// `lower` and the smallest of the others: the break rule 1 would need to
/// find to call exactly `lower` null (`None` if either side is empty).
pub fn break_between(t: &Tables, lower: &[usize]) -> Option<f64> {
    let d = &t.rule_identity();
    let lo = lower.iter().map(|&j| d[j]).fold(None, max_opt)?;
    let hi = (0..d.len())
        .filter(|j| !lower.contains(j))
        .map(|j| d[j])
        .fold(None, min_opt)?;
    Some(break_ratio(lo, hi))
}

fn max_opt(acc: Option<f64>, v: f64) -> Option<f64> {
    Some(acc.map_or(v, |a| a.max(v)))
}

fn min_opt(acc: Option<f64>, v: f64) -> Option<f64> {
    Some(acc.map_or(v, |a| a.min(v)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diffeo::Diffeo;
    use crate::domain::Domain;
    use crate::structure::tables;

    fn shift(d: Domain, s: i32) -> Diffeo {
        Diffeo::translation(d, 0, s)
    }

    #[test]
    fn a_noisy_still_map_is_explained_by_a_break_below_the_contrast() {
        let d = Domain::new_1d(40, true);
        // A "still" map that moves 14 of the 40 cells by 1: d = 0.35
        // against motions of 3, a ratio 3 / 0.35 break; then a "still"
        // map that moves everything by 2, a ratio 1.5.
        let map: Vec<u32> = (0..40u32)
            .map(|i| if i % 3 == 0 { (i + 1) % 40 } else { i })
            .collect();
        let noisy = Diffeo::from_parts(d, map, vec![0.0; 40]);
        let e = explain(&tables(&[shift(d, 3), shift(d, -3), noisy]), 4.0);
        let b = e.null_break.clone().unwrap();
        assert!(b.accepted && (b.ratio - 3.0 / 0.35).abs() < 1e-9, "{b:?}");
        let e = explain(&tables(&[shift(d, 3), shift(d, -3), shift(d, 2)]), 4.0);
        let b = e.null_break.unwrap();
        assert!(!b.accepted && (b.ratio - 1.5).abs() < 1e-9, "{b:?}");
        assert!(e.structure.null_commands.is_empty());
    }

    #[test]
    fn explanation_agrees_with_detect_on_pairs_and_redundancy() {
        let d = Domain::new_1d(40, true);
        let maps = [shift(d, 3), shift(d, -3), shift(d, 3), shift(d, 0)];
        let t = tables(&maps);
        let e = explain(&t, 4.0);
        assert_eq!(e.structure, detect(&t, 4.0));
        // 0 and 2 are the same motion: redundant, nearest to each other.
        let r0 = e.redundancy.iter().find(|r| r.command == 0).unwrap();
        assert_eq!((r0.nearest, r0.redundant), (2, true));
        // −3's best reverser is in the class {0, 2}; the runner-up is not.
        let c1 = e.reversers.iter().find(|r| r.command == 1).unwrap();
        assert!(matches!(c1.best.command, Some(0 | 2)));
        assert!(!matches!(
            c1.runner_up.as_ref().unwrap().command,
            Some(0 | 2)
        ));
        assert_eq!(break_between(&t, &[3]), Some(f64::INFINITY));
    }

    /// Every number of the explanation is the table entry a reader sees
    /// (D_cmd and A_cmd units), checked entry by entry against `tables`
    /// (mutation testing found them unchecked: issue 30).
    #[test]
    fn the_explanation_numbers_are_the_tables_entries() {
        let d = Domain::new_1d(40, true);
        let maps = [shift(d, 3), shift(d, -3), shift(d, 0), shift(d, 1)];
        let t = tables(&maps);
        let c = 4.0;
        let e = explain(&t, c);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        // identity distances: raw in cells, and in D_cmd units
        for x in &e.identity_sorted {
            assert!(close(x.cells, t.identity_raw[x.command]), "{x:?}");
            assert!(close(x.normalised, t.identity[x.command]), "{x:?}");
        }
        assert!(
            close(e.identity_sorted[3].cells, 3.0),
            "{:?}",
            e.identity_sorted
        );
        // the tables' normalisers, from an entry that is not zero
        let unit = |raw: &[Vec<f64>], shown: &[Vec<f64>]| {
            let mut pairs = raw.iter().flatten().zip(shown.iter().flatten());
            let (r, v) = pairs.find(|(r, _)| **r > 0.0).unwrap();
            r / v
        };
        let nd = unit(&t.distance_raw, &t.distance);
        let na = unit(&t.anti_distance_raw, &t.anti_distance);
        // reversers: A_cmd entries, "doing nothing" in the same units
        let a_of = |j: usize, r: &Reverser| match r.command {
            Some(k) => t.anti_distance[j][k],
            None => t.identity_reverse_raw[j] / na,
        };
        for r in &e.reversers {
            assert!(close(r.best.a, a_of(r.command, &r.best)), "{r:?}");
            let run = r.runner_up.as_ref().unwrap();
            assert!(close(run.a, a_of(r.command, run)), "{r:?}");
            assert!(close(r.margin, run.a - r.best.a), "{r:?}");
        }
        // +3 is reversed by −3; "doing nothing" is the runner-up (it is
        // not redundant with −3), not +1
        let r0 = e.reversers.iter().find(|r| r.command == 0).unwrap();
        assert_eq!(r0.best.command, Some(1), "{r0:?}");
        assert_eq!(r0.runner_up.as_ref().unwrap().command, None, "{r0:?}");
        assert!(r0.margin > 0.0, "{r0:?}");
        // redundancy: the nearest moving command, its D and rule 2's
        // threshold min(d_j, d_k) / c, in D_cmd units
        let rule = t.rule_identity();
        let r3 = e.redundancy.iter().find(|r| r.command == 3).unwrap();
        assert_eq!(r3.nearest, 0, "{r3:?}");
        assert!(
            close(r3.distance, t.distance_known_raw[3][0] / nd),
            "{r3:?}"
        );
        assert!(close(r3.threshold, rule[3].min(rule[0]) / c / nd), "{r3:?}");
        assert!(!r3.redundant);
        // the break between the lower pair {still, +1} and the rest is
        // max(0, 1) against min(3, 3): 3
        assert_eq!(break_between(&t, &[2, 3]), Some(3.0));
        assert_eq!(break_between(&t, &[]), None);
    }
}
