//! Tests of the tables (against an independent oracle) and of detection,
//! edge cases included.

use super::*;
use crate::domain::Domain;

/// Unicycle-like toy: rows wrap (rotation), columns bounded (range).
fn toy_maps() -> Vec<Diffeo> {
    let d = Domain::new_2d(24, true, 20, false);
    // commands: still, left, right, forward, backward
    vec![
        Diffeo::identity(d),
        Diffeo::translation(d, 3, 0),
        Diffeo::translation(d, -3, 0),
        Diffeo::translation(d, 0, -2),
        Diffeo::translation(d, 0, 2),
    ]
}

/// The tables straight from the definitions in the module docs, with
/// exact inverses of permutations (`ψ(φ(l)) = l`), per cell: D is the
/// mean geodesic distance between the maps' sources (weighted: cell `i`
/// counts `(wa[i] + wb[i]) / 2`), `a(j,k) = ½ (D(φ_j, φ_k⁻¹) +
/// D(φ_j⁻¹, φ_k))`, both divided by their mean over `j ≠ k`. The weights
/// of a computed inverse are the map's, moved to `φ(l)`.
pub(crate) fn oracle(
    perms: &[Vec<u32>],
    d: Domain,
    w: Option<&[Vec<f32>]>,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let n = perms.len();
    let inv: Vec<Vec<u32>> = perms
        .iter()
        .map(|p| {
            let mut q = vec![0u32; p.len()];
            for (l, &s) in p.iter().enumerate() {
                q[s as usize] = l as u32;
            }
            q
        })
        .collect();
    let ones = vec![1.0f32; d.len()];
    let wm = |j: usize| w.map_or(ones.clone(), |w| w[j].clone());
    let wi = |j: usize| {
        let mut t = vec![0.0f32; d.len()];
        for (l, &s) in perms[j].iter().enumerate() {
            t[s as usize] = wm(j)[l];
        }
        t
    };
    let dd = |a: &[u32], wa: &[f32], b: &[u32], wb: &[f32]| {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..d.len() {
            let (ra, ca) = d.coords(a[i] as usize);
            let (rb, cb) = d.coords(b[i] as usize);
            let axis = |x: usize, y: usize, len: usize, wraps: bool| {
                let t = x.abs_diff(y) as f64;
                if wraps { t.min(len as f64 - t) } else { t }
            };
            let dr = axis(ra, rb, d.rows.len, d.rows.wraps);
            let dc = axis(ca, cb, d.cols.len, d.cols.wraps);
            let wt = 0.5 * (wa[i] as f64 + wb[i] as f64);
            num += wt * (dr * dr + dc * dc).sqrt();
            den += wt;
        }
        num / den
    };
    let mut dist = vec![vec![0.0; n]; n];
    let mut anti = vec![vec![0.0; n]; n];
    for j in 0..n {
        for k in 0..n {
            dist[j][k] = dd(&perms[j], &wm(j), &perms[k], &wm(k));
            anti[j][k] = 0.5
                * (dd(&perms[j], &wm(j), &inv[k], &wi(k)) + dd(&inv[j], &wi(j), &perms[k], &wm(k)));
        }
    }
    let id: Vec<u32> = (0..d.len() as u32).collect();
    let ident: Vec<f64> = (0..n).map(|j| dd(&perms[j], &wm(j), &id, &wm(j))).collect();
    // the paper's normaliser: the mean of all n² entries, diagonal included
    let mean = |m: &Vec<Vec<f64>>| {
        let s: f64 = (0..n)
            .flat_map(|j| (0..n).map(move |k| (j, k)))
            .map(|(j, k)| m[j][k])
            .sum();
        s / (n * n) as f64
    };
    let (nd, na) = (mean(&dist), mean(&anti));
    let norm = |m: Vec<Vec<f64>>, z: f64| -> Vec<Vec<f64>> {
        m.into_iter()
            .map(|r| r.into_iter().map(|v| v / z).collect())
            .collect()
    };
    let ident = ident.into_iter().map(|v| v / nd).collect();
    (norm(dist, nd), norm(anti, na), ident)
}

fn close(a: &[Vec<f64>], b: &[Vec<f64>]) -> bool {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .all(|(x, y)| (x - y).abs() <= 1e-9 * (1.0 + y.abs()))
}

/// D_cmd and A_cmd entry by entry against the oracle, unweighted and
/// weighted; and the diagonal of A_cmd is *not* zero:
/// `a(j,j) = D(φ_j, φ_j⁻¹)`, twice the motion for a translation. Only
/// D_cmd has a zero diagonal.
#[test]
fn tables_equal_the_definitions_entry_by_entry() {
    // the toy on a torus (every map a bijection, so its inverse is exact),
    // plus a permutation that is neither a translation nor an involution
    let d = Domain::new_2d(24, true, 20, true);
    let mut m: Vec<Diffeo> = [(0, 0), (3, 0), (-3, 0), (0, -2), (0, 2)]
        .iter()
        .map(|&(dr, dc)| Diffeo::translation(d, dr, dc))
        .collect();
    let mut p: Vec<u32> = Diffeo::translation(d, 1, 0).map().to_vec();
    p.swap(5, 77);
    p.swap(100, 300);
    m.push(Diffeo::from_parts(d, p, vec![0.0; d.len()]));
    let perms: Vec<Vec<u32>> = m.iter().map(|x| x.map().to_vec()).collect();
    let w: Vec<Vec<f32>> = (0..m.len())
        .map(|j| {
            (0..d.len())
                .map(|i| ((i * 7 + j * 3) % 10) as f32 / 10.0)
                .collect()
        })
        .collect();
    for weighted in [false, true] {
        let ws = weighted.then_some(w.as_slice());
        let t = tables_with(
            &m,
            None,
            weighted.then_some(Weights {
                maps: &w,
                inverses: None,
            }),
        );
        let (dist, anti, ident) = oracle(&perms, d, ws);
        assert!(close(&t.distance, &dist), "D_cmd, weighted {weighted}");
        assert!(close(&t.anti_distance, &anti), "A_cmd, weighted {weighted}");
        assert!(
            close(&[t.identity.clone()], &[ident]),
            "weighted {weighted}"
        );
        for j in 0..m.len() {
            assert_eq!(t.distance[j][j], 0.0);
        }
    }
    // the raw diagonal of A: a(j,j) = D(φ_j, φ_j⁻¹), by hand for the
    // toy: rotate by 3 of 24 rows: 6 cells; move by 2 columns of 20
    // (bounded): 4 cells inside, less where the inverse is clamped
    let t = tables(&toy_maps());
    assert_eq!(t.anti_distance_raw[0][0], 0.0);
    assert_eq!(t.anti_distance_raw[1][1], 6.0);
    assert_eq!(t.anti_distance_raw[2][2], 6.0);
    assert!(t.anti_distance_raw[3][3] > 3.0 && t.anti_distance_raw[3][3] < 4.0);
    for j in 0..5 {
        let direct = toy_maps()[j].distance(&toy_maps()[j].inverse());
        assert!((t.anti_distance_raw[j][j] - direct).abs() < 1e-12, "{j}");
        if j > 0 {
            assert!(t.anti_distance[j][j] > 0.5, "A_cmd({j},{j}) is not zero");
        }
    }
}

#[test]
fn detects_toy_structure() {
    let s = detect(&tables(&toy_maps()), 4.0);
    assert_eq!(s.null_commands, vec![0]);
    assert!(s.redundant_groups.is_empty());
    assert_eq!(s.reversible_pairs, vec![(1, 2), (3, 4)]);
}

#[test]
fn detects_redundant_null_commands() {
    let mut m = toy_maps();
    let d = m[0].domain();
    m.push(Diffeo::identity(d));
    let s = detect(&tables(&m), 4.0);
    assert_eq!(s.null_commands, vec![0, 5]);
    assert_eq!(s.redundant_groups, vec![vec![0, 5]]);
    assert_eq!(s.reversible_pairs, vec![(1, 2), (3, 4)]);
}

#[test]
fn no_null_when_every_command_moves() {
    let s = detect(&tables(&toy_maps()[1..]), 4.0);
    assert!(s.null_commands.is_empty());
    assert_eq!(s.reversible_pairs, vec![(0, 1), (2, 3)]);
}

#[test]
fn weights_hide_cells_no_map_determines() {
    // Scramble the maps on the right half of the domain (columns ≥ 10),
    // as estimation noise where nothing is seen; give those cells weight 0.
    let clean = toy_maps();
    let d = clean[0].domain();
    let scramble = |m: &Diffeo, j: usize| {
        let map = (0..d.len())
            .map(|i| {
                if d.coords(i).1 >= 10 {
                    ((i * 37 + j * 11) % d.len()) as u32
                } else {
                    m.map()[i]
                }
            })
            .collect();
        Diffeo::from_parts(d, map, m.gamma().to_vec())
    };
    let noisy: Vec<Diffeo> = clean
        .iter()
        .enumerate()
        .map(|(j, m)| scramble(m, j))
        .collect();
    let noisy_inv: Vec<Diffeo> = clean
        .iter()
        .enumerate()
        .map(|(j, m)| scramble(&m.inverse(), j + 5))
        .collect();
    let w: Vec<f32> = (0..d.len())
        .map(|i| if d.coords(i).1 >= 10 { 0.0 } else { 1.0 })
        .collect();
    let ws = vec![w; noisy.len()];
    let weights = Weights {
        maps: &ws,
        inverses: Some(&ws),
    };
    let s = detect(&tables_with(&noisy, Some(&noisy_inv), Some(weights)), 4.0);
    assert_eq!(s.null_commands, vec![0]);
    assert!(s.redundant_groups.is_empty());
    assert_eq!(s.reversible_pairs, vec![(1, 2), (3, 4)]);
    // the scrambled half wrecks the unweighted tables
    assert_ne!(detect(&tables_with(&noisy, Some(&noisy_inv), None), 4.0), s);
}

#[test]
fn learned_inverses_are_used_as_given() {
    let m = toy_maps();
    let inv: Vec<Diffeo> = m.iter().map(Diffeo::inverse).collect();
    let a = tables_with(&m, Some(&inv), None);
    let b = tables(&m);
    assert_eq!(a.anti_distance, b.anti_distance);
    // swapping two inverses changes A
    let mut sw = inv.clone();
    sw.swap(1, 3);
    assert_ne!(
        tables_with(&m, Some(&sw), None).anti_distance,
        b.anti_distance
    );
}

fn torus() -> Domain {
    Domain::new_2d(24, true, 20, true)
}

fn shifts(v: &[(i32, i32)]) -> Vec<Diffeo> {
    v.iter()
        .map(|&(dr, dc)| Diffeo::translation(torus(), dr, dc))
        .collect()
}

/// Every map the identity: every identity distance is 0, so there is no
/// ratio break (0/0 counts as 1 < c) and no null command; all maps are
/// equal, so all are one redundant group (`c · 0 ≤ 0`); nothing beats
/// doing nothing strictly, so no pair.
#[test]
fn detect_every_map_the_identity() {
    let m = shifts(&[(0, 0); 4]);
    let s = detect(&tables(&m), 4.0);
    assert!(s.null_commands.is_empty());
    assert_eq!(s.redundant_groups, vec![vec![0, 1, 2, 3]]);
    assert!(s.reversible_pairs.is_empty());
}

/// More than n/2 null commands: the break is searched for only among
/// the lower half (`m ≤ n/2`), which holds only nulls, so no null is
/// found; the nulls are still equal, hence one redundant group.
#[test]
fn detect_more_than_half_null() {
    let m = shifts(&[(0, 0), (3, 0), (0, 0), (0, 0), (-3, 0)]);
    let s = detect(&tables(&m), 4.0);
    assert!(s.null_commands.is_empty(), "{s:?}");
    assert_eq!(s.redundant_groups, vec![vec![0, 2, 3]]);
    assert_eq!(s.reversible_pairs, vec![(1, 4)]);
    // exactly n/2 (rounded down) nulls: found
    let m = shifts(&[(0, 0), (3, 0), (0, 0), (0, 2), (-3, 0)]);
    let s = detect(&tables(&m), 4.0);
    assert_eq!(s.null_commands, vec![0, 2]);
    assert_eq!(s.redundant_groups, vec![vec![0, 2]]);
    assert_eq!(s.reversible_pairs, vec![(1, 4)]);
}

/// n ≤ 2: with one command there is no break to find (`m ≤ 0`); with
/// two, `m = 1` may be null, and two moving inverses pair.
#[test]
fn detect_one_or_two_commands() {
    for v in [[(0, 0)], [(3, 0)]] {
        let s = detect(&tables(&shifts(&v)), 4.0);
        assert_eq!(s, Structure::default(), "{v:?}");
    }
    let s = detect(&tables(&shifts(&[(3, 0), (0, 0)])), 4.0);
    assert_eq!(s.null_commands, vec![1]);
    assert!(s.reversible_pairs.is_empty() && s.redundant_groups.is_empty());
    let s = detect(&tables(&shifts(&[(3, 0), (-3, 0)])), 4.0);
    assert!(s.null_commands.is_empty() && s.redundant_groups.is_empty());
    assert_eq!(s.reversible_pairs, vec![(0, 1)]);
    // two commands that move the same way: redundant, not a pair
    let s = detect(&tables(&shifts(&[(3, 0), (3, 0)])), 4.0);
    assert_eq!(s.redundant_groups, vec![vec![0, 1]]);
    assert!(s.reversible_pairs.is_empty());
}

/// Redundant moving commands, and the reverser candidates of `j`
/// exclude the rest of `k`'s group: a command whose reverse is done by
/// two redundant commands pairs with both of them.
#[test]
fn detect_redundant_moving_commands_and_their_reverser() {
    let d = torus();
    // 1 and 2 both move back by 3 rows; 2 differs from 1 on a few cells
    // (less than 1/c of the motion): redundant, not equal
    let mut p = Diffeo::translation(d, -3, 0).map().to_vec();
    p.swap(0, 1);
    p.swap(50, 51);
    let m = vec![
        Diffeo::translation(d, 3, 0),
        Diffeo::translation(d, -3, 0),
        Diffeo::from_parts(d, p, vec![0.0; d.len()]),
        Diffeo::translation(d, 0, 2),
        Diffeo::identity(d),
    ];
    let t = tables(&m);
    assert!(t.distance_raw[1][2] > 0.0);
    let s = detect(&t, 4.0);
    assert_eq!(s.null_commands, vec![4]);
    assert_eq!(s.redundant_groups, vec![vec![1, 2]]);
    assert_eq!(s.reversible_pairs, vec![(0, 1), (0, 2)]);
}

/// An exact tie between two reversers that are not redundant: the rule
/// asks for a *strict* best (`a(j,k) < a(j,l)`), so `j` pairs with
/// neither.
#[test]
fn detect_exact_tie_between_reversers_pairs_with_neither() {
    // j = (0, +2); k = (1, -2) and l = (-1, -2) both undo it but for
    // one row: a(j,k) = a(j,l) = 1 exactly. D(k, l) = 2 and c · 2 = 8
    // > d_k = √5: not redundant.
    let m = shifts(&[(0, 2), (1, -2), (-1, -2)]);
    let t = tables(&m);
    assert_eq!(t.anti_distance_raw[0][1], 1.0);
    assert_eq!(t.anti_distance_raw[0][2], 1.0);
    let s = detect(&t, 4.0);
    assert!(s.redundant_groups.is_empty());
    assert!(s.null_commands.is_empty());
    assert!(s.reversible_pairs.is_empty(), "{s:?}");
    // break the tie: k is the strict best and pairs
    let m = shifts(&[(0, 2), (0, -2), (-1, -2)]);
    assert_eq!(detect(&tables(&m), 4.0).reversible_pairs, vec![(0, 1)]);
}

#[test]
fn a_command_without_reverse_pairs_with_nothing() {
    let mut m = toy_maps();
    m.pop(); // no backward
    let s = detect(&tables(&m), 4.0);
    assert_eq!(s.reversible_pairs, vec![(1, 2)]);
}

/// The canonical form sorts and deduplicates everything, and writes every
/// pair low index first.
#[test]
fn canonical_sorts_dedups_and_orders_pairs() {
    let s = Structure {
        null_commands: vec![4, 1, 4],
        redundant_groups: vec![vec![7, 5, 5], vec![3, 2]],
        reversible_pairs: vec![(3, 1), (0, 2), (1, 3), (2, 2)],
    }
    .canonical();
    assert_eq!(s.null_commands, [1, 4]);
    assert_eq!(s.redundant_groups, [vec![2, 3], vec![5, 7]]);
    assert_eq!(s.reversible_pairs, [(0, 2), (1, 3), (2, 2)]);
}

/// Tables of maps that are all equal: nothing to normalise by (every raw
/// distance is 0), so the normaliser is 1 and the tables are 0, not 0/0.
#[test]
fn equal_maps_give_zero_tables_not_nan() {
    let maps = shifts(&[(1, 0), (1, 0), (1, 0)]);
    let t = tables(&maps);
    for row in t.distance.iter().chain(&t.anti_distance) {
        assert!(
            row.iter().all(|&v| v == 0.0 || (v > 0.0 && v.is_finite())),
            "{row:?}"
        );
    }
    assert!(t.distance.iter().flatten().all(|&v| v == 0.0));
    assert_eq!(t.identity, t.identity_raw, "normaliser 1");
    assert!(t.identity_raw.iter().all(|&v| v > 0.0));
}

#[test]
fn method_names_round_trip() {
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(
        names,
        [
            "paper",
            "learned-inverse",
            "weighted",
            "weighted-learned-inverse"
        ]
    );
    for m in Method::ALL {
        assert_eq!(Method::from_name(m.name()), Some(m));
    }
    assert_eq!(Method::from_name("Paper"), None);
    assert_eq!(Method::from_name(""), None);
}

/// The weights of a computed inverse: cell φ(l) gets the mean weight of
/// the cells l that map to it; a cell no l maps to gets 0.
#[test]
fn transported_weights_are_means_over_the_preimage() {
    let d = Domain::new_1d(4, false);
    // cells 0 and 1 pull from 1, cell 2 from 3, cell 3 from 3: 0 and 2 are holes
    let phi = Diffeo::from_parts(d, vec![1, 1, 3, 3], vec![0.0; 4]);
    let w = super::transport(&phi, &[0.25, 0.75, 2.0, 6.0]);
    assert_eq!(w, [0.0, 0.5, 0.0, 4.0]);
}

/// How well "doing nothing" reverses j: ½ (D(φ_j, Id) + D(φ_j⁻¹, Id)); for
/// a translation on the torus both terms are its motion.
#[test]
fn identity_reverse_is_the_mean_of_both_identity_distances() {
    let maps = shifts(&[(1, 0), (0, 2), (2, 2), (0, 0)]);
    let t = tables(&maps);
    for (j, m) in maps.iter().enumerate() {
        let want = 0.5 * (m.identity_distance() + m.inverse().identity_distance());
        assert_eq!(t.identity_reverse_raw[j], want, "map {j}");
        assert_eq!(t.identity_reverse_raw[j], t.identity_raw[j]);
    }
    assert_eq!(t.identity_reverse_raw[1], 2.0);
    assert_eq!(t.identity_reverse_raw[3], 0.0);
}

/// Tables written by hand: identity distances `d`, every map far from every
/// other (D = 100) and no reverser (a = 100) unless set.
fn hand_tables(d: &[f64]) -> Tables {
    let n = d.len();
    let far = |v: f64| {
        (0..n)
            .map(|j| (0..n).map(|k| if j == k { 0.0 } else { v }).collect())
            .collect::<Vec<Vec<f64>>>()
    };
    Tables {
        distance_raw: far(100.0),
        anti_distance_raw: far(100.0),
        distance: far(1.0),
        anti_distance: far(1.0),
        identity_raw: d.to_vec(),
        identity: d.to_vec(),
        identity_reverse_raw: d.to_vec(),
        identity_known_raw: d.to_vec(),
        distance_known_raw: far(100.0),
        identity_known_floor: vec![0.0; n],
    }
}

/// Equal ratio breaks (5, 5 and 5 after the first, second and third
/// smallest): the first wins, so the fewest commands are called null.
#[test]
fn an_exact_tie_between_null_breaks_takes_the_first() {
    let t = hand_tables(&[25.0, 1.0, 125.0, 5.0, 130.0, 140.0]);
    assert_eq!(detect(&t, 4.0).null_commands, [1]);
    // a larger second break wins
    let t = hand_tables(&[30.0, 1.0, 150.0, 5.0, 155.0, 160.0]);
    assert_eq!(detect(&t, 4.0).null_commands, [1, 3]);
}

/// A reverser must undo the motion strictly better than doing nothing: at
/// an exact tie with "nothing" there is no pair; just below it, a pair.
#[test]
fn a_reverser_that_only_ties_with_doing_nothing_pairs_with_nothing() {
    let mut t = hand_tables(&[3.0, 3.0, 3.0]);
    t.anti_distance_raw[0][1] = 3.0;
    t.anti_distance_raw[1][0] = 3.0;
    assert!(detect(&t, 4.0).reversible_pairs.is_empty());
    t.anti_distance_raw[0][1] = 2.999;
    t.anti_distance_raw[1][0] = 2.999;
    assert_eq!(detect(&t, 4.0).reversible_pairs, [(0, 1)]);
}

/// Rule 1 on known distances: a still map whose uninformative cells (low
/// certainty) took noise displacements is null once its cells count by
/// certainty, though its plain distance from the identity is too close to
/// the moving maps' for the contrast.
#[test]
fn a_still_map_with_noisy_uninformative_cells_is_null_where_it_is_known() {
    let d = Domain::new_1d(40, true);
    let shift = |s: i32| Diffeo::translation(d, 0, s);
    // every third cell (14 of 40) displaced by 3: plain d = 1.05 against 3
    let map: Vec<u32> = (0..40u32)
        .map(|i| if i % 3 == 0 { (i + 3) % 40 } else { i })
        .collect();
    let still = Diffeo::from_parts(d, map, vec![0.0; 40]);
    let maps = [shift(3), shift(-3), still];
    let mut t = tables(&maps);
    assert!(detect(&t, 4.0).null_commands.is_empty());
    let sure = vec![1.0f32; 40];
    let guessed: Vec<f32> = (0..40)
        .map(|i| if i % 3 == 0 { 0.01 } else { 1.0 })
        .collect();
    let weights = [sure.clone(), sure, guessed];
    known(&mut t, &maps, &weights);
    assert!(t.identity_known_raw[2] < 0.05, "{:?}", t.identity_known_raw);
    assert_eq!(t.identity_known_raw[0], 3.0);
    let s = detect(&t, 4.0);
    assert_eq!(s.null_commands, [2]);
    assert_eq!(s.reversible_pairs, [(0, 1)]);
    // the explanation breaks where detect does
    let e = explain(&t, 4.0);
    assert_eq!(e.identity_sorted[0].command, 2);
    assert!(e.null_break.unwrap().accepted);
    // the weights' scale cancels
    let scaled: Vec<Vec<f32>> = weights
        .iter()
        .map(|w| w.iter().map(|v| v * 1000.0).collect())
        .collect();
    let mut t2 = tables(&maps);
    known(&mut t2, &maps, &scaled);
    for j in 0..3 {
        assert!((t2.identity_known_raw[j] - t.identity_known_raw[j]).abs() < 1e-9);
    }
}

/// Two still maps, one exactly the identity and one with a single stray
/// cell: on known distances 0 and 1/40, an infinite ratio, but both lie at
/// the resolution of one cell moved on one of 40 counted cells, so both
/// are null together.
#[test]
fn still_maps_below_the_resolution_of_their_weights_break_together() {
    let d = Domain::new_1d(40, true);
    let shift = |s: i32| Diffeo::translation(d, 0, s);
    let mut stray: Vec<u32> = (0..40u32).collect();
    stray[5] = 6;
    let stray = Diffeo::from_parts(d, stray, vec![0.0; 40]);
    let maps = [shift(3), shift(-3), Diffeo::identity(d), stray];
    let mut t = tables(&maps);
    let w = vec![vec![1.0f32; 40]; 4];
    known(&mut t, &maps, &w);
    assert_eq!(t.identity_known_raw[2], 0.0);
    assert!((t.identity_known_floor[2] - 1.0 / 40.0).abs() < 1e-12);
    assert_eq!(detect(&t, 4.0).null_commands, [2, 3]);
    // without the floor the zero would break alone
    t.identity_known_floor = vec![0.0; 4];
    assert_eq!(detect(&t, 4.0).null_commands, [2]);
}
