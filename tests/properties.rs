//! Property-based tests of the learner, the algebra and the learned
//! structure (issue: invariance sweeps, Section VI). Failures proptest finds
//! are kept in `tests/properties.proptest-regressions` and committed.

#[allow(dead_code)]
mod common;
use diffeolab::diffeo::Diffeo;
use diffeolab::domain::Domain;
use diffeolab::estimator::{DdsEstimator, SearchWindow};
use diffeolab::experiment::{check, pipeline, sweep};
use diffeolab::nuisance::{AxisMap, CommandMap, Relabeling};
use diffeolab::sim::Frame;
use diffeolab::structure::{self, Structure, Weights};
use diffeolab::synthetic;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::path::Path;
use std::sync::OnceLock;

/// The proptest configuration: `cases` cases from a pinned seed, so every
/// run tries the same cases and a failure reproduces with plain `cargo test`
/// (`PROPTEST_RNG_SEED=N` explores other seeds); a failing case is also
/// saved to `tests/properties.proptest-regressions` (not under CI), to be
/// committed, and replayed first on later runs.
fn config(cases: u32) -> ProptestConfig {
    let base = ProptestConfig::default();
    ProptestConfig {
        cases,
        rng_seed: match base.rng_seed {
            RngSeed::Random => RngSeed::Fixed(PINNED_SEED),
            fixed => fixed,
        },
        failure_persistence: common::proptest_persistence(),
        ..base
    }
}

/// The seed of [`config`] unless `PROPTEST_RNG_SEED` is set.
const PINNED_SEED: u64 = 20120514;

/// The fraction of cells on which the learner must recover φ exactly.
const RECOVERED: f64 = 0.99;

fn domain_strategy() -> impl Strategy<Value = Domain> {
    (1usize..=20, any::<bool>(), 7usize..=24, any::<bool>()).prop_map(|(r, rw, c, cw)| {
        // a 1D domain when r = 1 .. 4; otherwise 2D with at least 7 rows
        if r <= 4 {
            Domain::new_1d(c * 2, cw)
        } else {
            Domain::new_2d(r + 3, rw, c, cw)
        }
    })
}

proptest! {
    #![proptest_config(config(128))]

    /// Random images, random smooth maps within the window (shifts, torus
    /// rotations, warps), noisy observations: φ comes back on ≥ 99 % of cells.
    #[test]
    fn learner_recovers_smooth_maps(
        d in domain_strategy(),
        seed in any::<u64>(),
        pairs in 6usize..=12,
        wr in 1i32..=3,
        wc in 1i32..=3,
        shift_frac in (-1.0f64..=1.0, -1.0f64..=1.0),
        warp in any::<bool>(),
    ) {
        let wr = if d.rows.len == 1 { 0 } else { wr.min((d.rows.len as i32 - 1) / 2) };
        let wc = wc.min((d.cols.len as i32 - 1) / 2);
        let shift = (
            (shift_frac.0 * wr as f64).round() as i32,
            (shift_frac.1 * wc as f64).round() as i32,
        );
        // without warp: a pure shift (a rotation on wrapping axes)
        let max = if warp { (wr, wc) } else { (shift.0.abs(), shift.1.abs()) };
        let truth = synthetic::smooth_warp(d, max, shift, seed);
        let window = SearchWindow { rows: wr as usize, cols: wc as usize };
        let mut est = DdsEstimator::new(d, window, 1).unwrap();
        let noise = Normal::new(0.0f32, 0.02).unwrap();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        for (y0, y1) in synthetic::pairs(&truth, pairs, seed) {
            let y1: Vec<f32> = y1.iter().map(|v| v + noise.sample(&mut rng)).collect();
            est.update(0, &y0, &y1);
        }
        let learned = est.estimate(0).unwrap();
        let hits = learned.map().iter().zip(truth.map()).filter(|(a, b)| a == b).count();
        let frac = hits as f64 / d.len() as f64;
        prop_assert!(frac >= RECOVERED, "recovered {hits} of {} cells", d.len());
    }

    /// D_cmd and A_cmd equal their definitions (the module docs of
    /// `structure`), entry by entry, under every table method, computed
    /// here from the maps directly: D the mean geodesic distance between
    /// the sources (weighted: cell `i` counts `(w_a[i] + w_b[i]) / 2`),
    /// `a(j,k) = ½ (D(φ_j, φ_k⁻¹) + D(φ_j⁻¹, φ_k))`, each divided by its
    /// mean over all n² entries. D_cmd is symmetric with a zero diagonal; A_cmd is
    /// symmetric, but its diagonal is `D(φ_j, φ_j⁻¹) / mean`, not zero.
    #[test]
    fn tables_equal_their_definitions(
        d in domain_strategy(),
        n in 2usize..=6,
        seed in any::<u64>(),
    ) {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let random_map = |rng: &mut rand::rngs::ChaCha8Rng| {
            let map = (0..d.len()).map(|_| rng.random_range(0..d.len() as u32)).collect();
            let gamma = (0..d.len()).map(|_| rng.random_range(0.0..2.0f32)).collect();
            Diffeo::from_parts(d, map, gamma)
        };
        let maps: Vec<Diffeo> = (0..n).map(|_| random_map(&mut rng)).collect();
        // "learned" inverses: independent maps, so a mix-up of j and k shows
        let learned_inv: Vec<Diffeo> = (0..n).map(|_| random_map(&mut rng)).collect();
        let weights = |rng: &mut rand::rngs::ChaCha8Rng| -> Vec<Vec<f32>> {
            (0..n)
                .map(|_| (0..d.len()).map(|_| rng.random_range(0.0..1.0f32)).collect())
                .collect()
        };
        let (w, wl) = (weights(&mut rng), weights(&mut rng));
        for (j, a) in maps.iter().enumerate() {
            prop_assert_eq!(a.distance(a), 0.0);
            for b in &maps[j + 1..] {
                prop_assert!((a.distance(b) - b.distance(a)).abs() < 1e-9);
            }
        }
        let computed_inv: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
        // the weights of a computed inverse: the mean weight of the cells
        // that map to each source, 0 outside the image
        let transported: Vec<Vec<f32>> = (0..n)
            .map(|j| {
                (0..d.len())
                    .map(|s| {
                        let hits: Vec<f32> = (0..d.len())
                            .filter(|&l| maps[j].map()[l] as usize == s)
                            .map(|l| w[j][l])
                            .collect();
                        if hits.is_empty() { 0.0 } else { hits.iter().sum::<f32>() / hits.len() as f32 }
                    })
                    .collect()
            })
            .collect();
        let ones = vec![vec![1.0f32; d.len()]; n];
        let id = Diffeo::identity(d);
        for (learned, weighted) in [(false, false), (true, false), (false, true), (true, true)] {
            let weights = Weights { maps: &w, inverses: learned.then_some(wl.as_slice()) };
            let t = structure::tables_with(
                &maps,
                learned.then_some(learned_inv.as_slice()),
                weighted.then_some(weights),
            );
            let inv = if learned { &learned_inv } else { &computed_inv };
            let (wm, wi) = match (weighted, learned) {
                (false, _) => (&ones, &ones),
                (true, true) => (&w, &wl),
                (true, false) => (&w, &transported),
            };
            let dd = |a: &Diffeo, wa: &[f32], b: &Diffeo, wb: &[f32]| {
                let (mut num, mut den, mut plain) = (0.0, 0.0, 0.0);
                for i in 0..d.len() {
                    let (ra, ca) = d.coords(a.map()[i] as usize);
                    let (rb, cb) = d.coords(b.map()[i] as usize);
                    let axis = |x: usize, y: usize, len: usize, wraps: bool| {
                        let t = x.abs_diff(y) as f64;
                        if wraps { t.min(len as f64 - t) } else { t }
                    };
                    let dr = axis(ra, rb, d.rows.len, d.rows.wraps);
                    let dc = axis(ca, cb, d.cols.len, d.cols.wraps);
                    let g = (dr * dr + dc * dc).sqrt();
                    let wt = 0.5 * (wa[i] as f64 + wb[i] as f64);
                    num += wt * g;
                    den += wt;
                    plain += g;
                }
                if den > 0.0 { num / den } else { plain / d.len() as f64 }
            };
            let mut dist = vec![vec![0.0; n]; n];
            let mut anti = vec![vec![0.0; n]; n];
            for j in 0..n {
                for k in 0..n {
                    dist[j][k] = dd(&maps[j], &wm[j], &maps[k], &wm[k]);
                    anti[j][k] = 0.5
                        * (dd(&maps[j], &wm[j], &inv[k], &wi[k])
                            + dd(&inv[j], &wi[j], &maps[k], &wm[k]));
                }
            }
            let mean = |m: &Vec<Vec<f64>>| {
                let s: f64 = (0..n)
                    .flat_map(|j| (0..n).map(move |k| m[j][k]))
                    .sum();
                if s == 0.0 { 1.0 } else { s / (n * n) as f64 }
            };
            let (nd, na) = (mean(&dist), mean(&anti));
            let near = |x: f64, y: f64| (x - y).abs() <= 1e-9 * (1.0 + y.abs());
            let case = (learned, weighted);
            for j in 0..n {
                prop_assert_eq!(t.distance[j][j], 0.0);
                let ident = dd(&maps[j], &wm[j], &id, &wm[j]);
                prop_assert!(near(t.identity_raw[j], ident), "{:?} identity {}", case, j);
                prop_assert!(near(t.identity[j], ident / nd), "{:?} identity {}", case, j);
                let back = 0.5 * (ident + dd(&inv[j], &wi[j], &id, &wi[j]));
                prop_assert!(near(t.identity_reverse_raw[j], back), "{:?} reverse {}", case, j);
                for k in 0..n {
                    prop_assert!(near(t.distance_raw[j][k], dist[j][k]), "{:?} D {} {}", case, j, k);
                    prop_assert!(near(t.distance[j][k], dist[j][k] / nd), "{:?} D_cmd {} {}", case, j, k);
                    prop_assert!(near(t.anti_distance_raw[j][k], anti[j][k]), "{:?} a {} {}", case, j, k);
                    prop_assert!(near(t.anti_distance[j][k], anti[j][k] / na), "{:?} A_cmd {} {}", case, j, k);
                    prop_assert_eq!(t.distance[j][k], t.distance[k][j]);
                    prop_assert_eq!(t.anti_distance[j][k], t.anti_distance[k][j]);
                }
            }
            // the diagonal of A is the distance of each map from its own
            // inverse: not zero for these maps
            if !weighted {
                for j in 0..n {
                    let own = maps[j].distance(&inv[j]);
                    prop_assert!(near(t.anti_distance_raw[j][j], own));
                }
                prop_assert!((0..n).any(|j| t.anti_distance[j][j] > 0.0));
            }
        }
    }

    /// A bijective map composed with its inverse, either way round, is the
    /// identity; and for two independent permutations p, q, "p then q"
    /// applies as p, then q: with pull-backs `p.apply(y)[i] = y[p(i)]`, so
    /// `q.apply(p.apply(y))[i] = y[p(q(i))]`.
    #[test]
    fn bijection_then_inverse_is_identity(d in domain_strategy(), seed in any::<u64>()) {
        let perm = |s: u64| {
            let p = diffeolab::nuisance::random_permutation(d.len(), s);
            Diffeo::from_parts(d, p.iter().map(|&k| k as u32).collect(), vec![0.0; d.len()])
        };
        let phi = perm(seed);
        let inv = phi.inverse();
        let id = Diffeo::identity(d);
        let (a, b) = (phi.then(&inv), inv.then(&phi));
        prop_assert_eq!(a.map(), id.map());
        prop_assert_eq!(b.map(), id.map());
        let y = synthetic::random_image(d, seed);
        prop_assert_eq!(phi.then(&inv).apply(&y), y.clone());
        let (p, q) = (phi, perm(seed ^ 0x9e37_79b9_7f4a_7c15));
        let (pm, qm) = (p.map(), q.map());
        let pq = p.then(&q);
        let want: Vec<f32> = (0..d.len()).map(|i| y[pm[qm[i] as usize] as usize]).collect();
        prop_assert_eq!(pq.apply(&y), want.clone());
        prop_assert_eq!(q.apply(&p.apply(&y)), want);
        let qp: Vec<f32> = (0..d.len()).map(|i| y[qm[pm[i] as usize] as usize]).collect();
        prop_assert_eq!(q.then(&p).apply(&y), qp);
    }

    /// Detection is equivariant: relabelling the commands (any order) and
    /// recomputing the tables finds the relabelled structure.
    #[test]
    fn detection_maps_through_any_relabeling(seed in any::<u64>(), contrast in 2.0f64..6.0) {
        let d = Domain::new_2d(16, true, 12, false);
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let alphabet = check::canonical_commands();
        // a toy robot: command (a, b) shifts by (3b, 2a), with noise
        let maps: Vec<Diffeo> = alphabet
            .iter()
            .map(|u| {
                let t = Diffeo::translation(d, 3 * u[1] as i32, 2 * u[0] as i32);
                let map = t
                    .map()
                    .iter()
                    .map(|&m| if rng.random_range(0.0..1.0) < 0.1 { rng.random_range(0..d.len() as u32) } else { m })
                    .collect();
                Diffeo::from_parts(d, map, vec![0.0; d.len()])
            })
            .collect();
        let base = structure::detect(&structure::tables(&maps), contrast);
        // alphabet[3 (a + 1) + (b + 1)] = (a, b): (a, b) undoes (-a, -b)
        // and no two commands do the same; (0, 0) does nothing, though its
        // noisy map may miss the null test at some contrasts
        let b = base.clone().canonical();
        prop_assert_eq!(&b.reversible_pairs, &vec![(0, 8), (1, 7), (2, 6), (3, 5)]);
        prop_assert!(b.redundant_groups.is_empty(), "{:?}", b);
        prop_assert!(b.null_commands.iter().all(|&j| j == 4), "{:?}", b);
        let p = diffeolab::nuisance::random_permutation(alphabet.len(), seed);
        let r = Relabeling::new(&CommandMap::Permute(p), &alphabet).unwrap();
        let mut relabelled = maps.clone();
        for (j, m) in maps.iter().enumerate() {
            relabelled[r.index[j]] = m.clone();
        }
        let found = structure::detect(&structure::tables(&relabelled), contrast);
        prop_assert_eq!(found, r.structure(&base));
    }
}

/// Frames of the small test experiment, simulated once.
fn small() -> &'static (check::Single, Vec<Frame>, Structure) {
    static S: OnceLock<(check::Single, Vec<Frame>, Structure)> = OnceLock::new();
    S.get_or_init(|| {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
        let check::Experiment::Single(exp) = check::load_experiment(&p)
            .and_then(diffeolab::experiment::real::measure)
            .unwrap()
        else {
            panic!("single")
        };
        let mut exp = *exp;
        exp.prediction = None;
        let frames: Vec<Frame> = pipeline::simulated_frames(&exp).unwrap().collect();
        let o = pipeline::learn(
            &exp,
            frames.iter().cloned().map(Ok::<_, String>),
            None,
            |_| {},
        )
        .unwrap();
        assert!(
            o.matches_expected,
            "the small experiment finds its structure"
        );
        (exp, frames, o.structure)
    })
}

fn command_map() -> impl Strategy<Value = CommandMap> {
    let axis = prop::sample::select(AxisMap::ALL.to_vec());
    prop_oneof![
        any::<u64>()
            .prop_map(|s| CommandMap::Permute(diffeolab::nuisance::random_permutation(9, s))),
        (axis.clone(), axis).prop_map(|(a, b)| CommandMap::PerAxis([a, b])),
        prop::array::uniform4(-3i32..=3)
            .prop_filter("invertible", |m| m[0] * m[3] - m[1] * m[2] != 0)
            .prop_map(|m| CommandMap::Linear([
                [m[0] as f64, m[1] as f64],
                [m[2] as f64, m[3] as f64]
            ])),
    ]
}

proptest! {
    #![proptest_config(config(16))]

    /// Through the whole pipeline: the learner sees only the relabelled
    /// commands, and the structure it finds is the base's, mapped through f.
    #[test]
    fn learned_structure_maps_through_command_relabelings(f in command_map()) {
        let (exp, frames, base) = small();
        let v = sweep::Variant {
            name: "f".into(),
            kind: diffeolab::nuisance::Kind::Commands,
            description: String::new(),
            nuisance: diffeolab::nuisance::Nuisance::Commands(f),
        };
        let (vexp, relabel, own) = sweep::variant_experiment(exp, &v);
        prop_assert!(!own);
        let fr = frames.iter().map(|f| Ok::<_, String>(sweep::variant_frame(&v.nuisance, &relabel, f)));
        let o = pipeline::learn(&vexp, fr, None, |_| {}).unwrap();
        prop_assert_eq!(&o.structure, &relabel.structure(base));
    }
}
