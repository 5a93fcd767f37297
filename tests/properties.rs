//! Property-based tests of the learner, the algebra and the learned
//! structure (issue: invariance sweeps, Section VI). Failures proptest finds
//! are kept in `tests/properties.proptest-regressions` and committed.

use diffeolab::diffeo::Diffeo;
use diffeolab::domain::Domain;
use diffeolab::estimator::{DdsEstimator, SearchWindow};
use diffeolab::experiment::{check, pipeline, sweep};
use diffeolab::nuisance::{AxisMap, CommandMap, Relabeling};
use diffeolab::sim::Frame;
use diffeolab::structure::{self, Structure, Weights};
use diffeolab::synthetic;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::path::Path;
use std::sync::OnceLock;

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
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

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

    /// D is symmetric with a zero diagonal, and so are D_cmd and A_cmd,
    /// whichever method computes them.
    #[test]
    fn tables_are_symmetric_with_zero_diagonal(
        d in domain_strategy(),
        n in 2usize..=6,
        seed in any::<u64>(),
    ) {
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
        let maps: Vec<Diffeo> = (0..n)
            .map(|_| {
                let map = (0..d.len()).map(|_| rng.random_range(0..d.len() as u32)).collect();
                let gamma = (0..d.len()).map(|_| rng.random_range(0.0..2.0f32)).collect();
                Diffeo::from_parts(d, map, gamma)
            })
            .collect();
        let w: Vec<Vec<f32>> = (0..n)
            .map(|_| (0..d.len()).map(|_| rng.random_range(0.0..1.0f32)).collect())
            .collect();
        for (j, a) in maps.iter().enumerate() {
            prop_assert_eq!(a.distance(a), 0.0);
            for b in &maps[j + 1..] {
                prop_assert!((a.distance(b) - b.distance(a)).abs() < 1e-9);
            }
        }
        let inverses: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
        for (learned, weighted) in [(false, false), (true, false), (false, true), (true, true)] {
            let weights = Weights { maps: &w, inverses: learned.then_some(w.as_slice()) };
            let t = structure::tables_with(
                &maps,
                learned.then_some(inverses.as_slice()),
                weighted.then_some(weights),
            );
            for j in 0..n {
                prop_assert_eq!(t.distance[j][j], 0.0);
                for k in 0..n {
                    prop_assert_eq!(t.distance[j][k], t.distance[k][j]);
                    prop_assert_eq!(t.anti_distance[j][k], t.anti_distance[k][j]);
                    if j != k && !weighted {
                        // the table holds D itself, whichever way it is computed
                        let direct = maps[k].distance(&maps[j]);
                        prop_assert!((t.distance_raw[j][k] - direct).abs() < 1e-9);
                    }
                }
            }
        }
    }

    /// A bijective map composed with its inverse, either way round, is the
    /// identity.
    #[test]
    fn bijection_then_inverse_is_identity(d in domain_strategy(), seed in any::<u64>()) {
        let p = diffeolab::nuisance::random_permutation(d.len(), seed);
        let phi = Diffeo::from_parts(d, p.iter().map(|&k| k as u32).collect(), vec![0.0; d.len()]);
        let inv = phi.inverse();
        let id = Diffeo::identity(d);
        let (a, b) = (phi.then(&inv), inv.then(&phi));
        prop_assert_eq!(a.map(), id.map());
        prop_assert_eq!(b.map(), id.map());
        // and "a then b" equals applying a, then b
        let y = synthetic::random_image(d, seed);
        prop_assert_eq!(phi.then(&inv).apply(&y), inv.apply(&phi.apply(&y)));
        prop_assert_eq!(phi.then(&inv).apply(&y), y);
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
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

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
