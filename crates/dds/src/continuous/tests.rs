//! End-to-end tests of the continuous learner on signals moved by known,
//! command-dependent sub-cell shifts.

use super::*;
use crate::domain::Domain;
use crate::learn::{Images, LearnerParams};
use rand::{RngExt, SeedableRng};

const N: usize = 80;

/// A smooth random periodic signal on a ring of `N` cells, shifted by `s`
/// cells as a pull-back: `y[i] = f(i + s)`.
struct Signal {
    parts: Vec<(f64, f64, f64)>,
}

impl Signal {
    fn new(rng: &mut rand::rngs::ChaCha8Rng) -> Self {
        let parts = (1..=10)
            .map(|k| {
                let amp = rng.random_range(0.2..1.0) / (k as f64).sqrt();
                (k as f64, amp, rng.random_range(0.0..std::f64::consts::TAU))
            })
            .collect();
        Signal { parts }
    }

    fn sample(&self, s: f64) -> Vec<f32> {
        (0..N)
            .map(|i| {
                let x = (i as f64 + s) * std::f64::consts::TAU / N as f64;
                let v: f64 = self
                    .parts
                    .iter()
                    .map(|(k, a, p)| a * (k * x + p).sin())
                    .sum();
                v as f32
            })
            .collect()
    }
}

fn domain() -> Domain {
    Domain::new_1d(N, true)
}

/// `n` tuples with commands from `draw`, shifted by `shift(u)` cells.
fn tuples(
    n: usize,
    seed: u64,
    draw: impl Fn(&mut rand::rngs::ChaCha8Rng) -> Vec<f64>,
    shift: impl Fn(&[f64]) -> f64,
) -> Vec<(Vec<f64>, Vec<f32>, Vec<f32>)> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u = draw(&mut rng);
            let sig = Signal::new(&mut rng);
            (u.clone(), sig.sample(0.0), sig.sample(shift(&u)))
        })
        .collect()
}

fn params(space: CommandSpace, images: Images) -> ContinuousParams {
    let learner = LearnerParams {
        search_radius: [0, 4],
        images,
        ..LearnerParams::default()
    };
    ContinuousParams::new(learner, space)
}

fn learn(p: &ContinuousParams, data: &[(Vec<f64>, Vec<f32>, Vec<f32>)]) -> ContinuousLearner {
    let mut l = p.check(domain()).unwrap().learner();
    for (u, y0, y1) in data {
        l.update(u, y0, y1).unwrap();
    }
    l
}

fn mean_abs_error(model: &ContinuousModel, u: &[f64], truth: f64) -> f64 {
    let at = model.at(u).unwrap();
    let d = at.flow.displacements();
    d.iter().map(|v| (v[1] as f64 - truth).abs()).sum::<f64>() / d.len() as f64
}

fn one_axis(lo: f64, hi: f64, bins: usize) -> CommandSpace {
    CommandSpace::new(vec![AxisBins::uniform(lo, hi, bins).unwrap()]).unwrap()
}

#[test]
fn the_flow_follows_the_command_between_bins() {
    let data = tuples(1500, 1, |r| vec![r.random_range(-2.0..2.0)], |u| 1.5 * u[0]);
    let p = params(one_axis(-2.0, 2.0, 8), Images::F32);
    let model = learn(&p, &data).finish().unwrap();
    for u in [-1.7, -0.9, -0.2, 0.35, 1.1, 1.85] {
        let e = mean_abs_error(&model, &[u], 1.5 * u);
        assert!(e < 0.25, "u = {u}: mean error {e} cells");
    }
    // The generator field at 0 is the shift per unit command, 1.5 cells.
    let g = model.generators(&[0.0]).unwrap();
    let mean: f64 = g.iter().map(|c| c[0][1] as f64).sum::<f64>() / g.len() as f64;
    assert!((mean - 1.5).abs() < 0.2, "generator {mean}");
}

#[test]
fn commands_the_data_do_not_cover_are_refused_not_extrapolated() {
    // Commands in [−2, −0.5] ∪ [0.5, 2] only: the bins around 0 are empty.
    let data = tuples(
        800,
        2,
        |r| {
            let m: f64 = r.random_range(0.5..2.0);
            vec![if r.random_range(0..2) == 0 { -m } else { m }]
        },
        |u| u[0],
    );
    let p = params(one_axis(-2.0, 2.0, 8), Images::F32);
    let model = learn(&p, &data).finish().unwrap();
    assert!(model.at(&[1.2]).is_ok());
    assert!(matches!(
        model.at(&[0.1]),
        Err(RangeError::Uncovered { count: 0, .. })
    ));
    assert!(matches!(model.at(&[2.5]), Err(RangeError::Space(_))));
    assert!(matches!(model.at(&[f64::NAN]), Err(RangeError::Space(_))));
    assert!(matches!(model.at(&[1.0, 0.0]), Err(RangeError::Space(_))));
    // and the learner refuses such commands too, learning nothing
    let mut l = p.check(domain()).unwrap().learner();
    let (_, y0, y1) = &data[0];
    assert!(l.update(&[3.0], y0, y1).is_err());
    assert_eq!(l.counts().iter().sum::<u64>(), 0);
}

#[test]
fn a_learner_finishes_as_its_state_does_with_bins_left_out() {
    // bins [0, 0.5) and [1.5, 2) get 2 tuples each, fewer than min_tuples
    let mut data = tuples(300, 8, |r| vec![r.random_range(0.5..1.5)], |u| u[0]);
    data.extend(tuples(2, 9, |_| vec![0.2], |u| u[0]));
    data.extend(tuples(2, 10, |_| vec![1.8], |u| u[0]));
    let p = params(one_axis(0.0, 2.0, 4), Images::F32);
    let mut l = learn(&p, &data);
    let via_state = l.state().finish().unwrap();
    let direct = l.finish().unwrap();
    assert_eq!(direct.bins(), [1, 2]);
    assert_eq!(direct.bins(), via_state.bins());
    assert_eq!(direct.bin_commands(), via_state.bin_commands());
    assert_eq!(direct.bin_model().counts, via_state.bin_model().counts);
    for u in [0.6, 1.0, 1.4] {
        let (a, b) = (direct.at(&[u]).unwrap(), via_state.at(&[u]).unwrap());
        assert_eq!(a.flow, b.flow);
        assert_eq!(a.map, b.map);
        assert_eq!(a.certainty, b.certainty);
    }
}

#[test]
fn a_bin_with_too_few_tuples_is_left_out() {
    let mut data = tuples(400, 3, |r| vec![r.random_range(0.0..1.0)], |u| u[0]);
    data.extend(tuples(2, 4, |_| vec![1.9], |u| u[0]));
    let p = params(one_axis(0.0, 2.0, 4), Images::F32);
    let model = learn(&p, &data).finish().unwrap();
    assert!(model.at(&[0.7]).is_ok());
    assert!(matches!(
        model.at(&[1.9]),
        Err(RangeError::Uncovered {
            count: 2,
            min: 5,
            ..
        })
    ));
}

#[test]
fn states_learned_apart_merge_to_the_bit() {
    let data = tuples(600, 5, |r| vec![r.random_range(-2.0..2.0)], |u| u[0]);
    let p = params(one_axis(-2.0, 2.0, 6), Images::U8 { range: [-3.0, 3.0] });
    let whole = learn(&p, &data).state();
    let mut a = learn(&p, &data[..250]).state();
    let b = learn(&p, &data[250..]).state();
    a.add(&b).unwrap();
    assert_eq!(a, whole);
    let (ma, mw) = (a.finish().unwrap(), whole.finish().unwrap());
    let (fa, fw) = (ma.at(&[0.4]).unwrap(), mw.at(&[0.4]).unwrap());
    assert_eq!(fa.flow, fw.flow);
    assert_eq!(fa.map, fw.map);
    // and in the other order
    let mut b2 = learn(&p, &data[250..]).state();
    b2.add(&learn(&p, &data[..250]).state()).unwrap();
    assert_eq!(b2, whole);
    // a state of another space does not merge
    let other = learn(
        &params(one_axis(-2.0, 2.0, 5), Images::U8 { range: [-3.0, 3.0] }),
        &data[..10],
    )
    .state();
    assert!(matches!(
        a.add(&other),
        Err(ContinuousError::SpaceMismatch { .. })
    ));
}

#[test]
fn a_product_of_commands_is_followed_where_a_linear_model_is_wrong() {
    // Like a car-like robot: the shift is speed × steering, nothing when
    // either is zero. A model linear in u would predict 0 everywhere.
    let space = CommandSpace::new(vec![
        AxisBins::uniform(-1.0, 1.0, 5).unwrap(),
        AxisBins::uniform(-1.0, 1.0, 5).unwrap(),
    ])
    .unwrap();
    let data = tuples(
        3000,
        6,
        |r| vec![r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)],
        |u| 3.0 * u[0] * u[1],
    );
    let model = learn(&params(space, Images::F32), &data).finish().unwrap();
    for u in [[0.8, 0.7], [-0.7, 0.8], [0.75, -0.75], [0.0, 0.8]] {
        let truth = 3.0 * u[0] * u[1];
        let e = mean_abs_error(&model, &u, truth);
        assert!(e < 0.4, "u = {u:?}: mean error {e} cells (truth {truth})");
    }
}

#[test]
fn the_structure_finds_the_null_axis_and_the_reversible_direction() {
    // Two command axes; only the first moves the signal.
    let space = CommandSpace::new(vec![
        AxisBins::uniform(-1.0, 1.0, 5).unwrap(),
        AxisBins::uniform(-1.0, 1.0, 3).unwrap(),
    ])
    .unwrap();
    let data = tuples(
        2000,
        7,
        |r| vec![r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)],
        |u| 3.0 * u[0],
    );
    let model = learn(&params(space, Images::F32), &data).finish().unwrap();
    let s = structure::structure(&model, &structure::probe_scale(&model), 4.0).unwrap();
    assert_eq!(s.directions.len(), 9, "skipped: {:?}", s.skipped);
    let mut nulls = s.null_directions();
    nulls.sort();
    assert_eq!(nulls, vec![vec![0, -1], vec![0, 0], vec![0, 1]]);
    let groups = s.redundant_directions();
    assert!(
        groups.contains(&vec![vec![1, -1], vec![1, 0], vec![1, 1]]),
        "{groups:?}"
    );
    assert!(
        s.reversible_directions()
            .iter()
            .all(|[a, b]| a[0] == -b[0] && a[0] != 0),
        "{:?}",
        s.reversible_directions()
    );
    assert!(!s.reversible_directions().is_empty());
}

#[test]
fn quantile_axes_give_a_still_robot_its_own_bin() {
    let mut v = vec![0.0; 30];
    v.extend((0..70).map(|k| 0.1 + k as f64 / 70.0));
    let a = AxisBins::quantiles(&v, 5).unwrap();
    assert_eq!(a.bin(0.0), Some(0));
    assert_eq!(a.edges()[1], v[30], "{:?}", a.edges());
    assert_eq!(a.bin(v[30]), Some(1));
    assert_eq!(a.range(), [0.0, v[99]]);
    assert!(AxisBins::quantiles(&[f64::NAN], 3).is_none());
    let one = AxisBins::quantiles(&[2.0, 2.0], 3).unwrap();
    assert_eq!(one.len(), 1);
    assert_eq!(one.bin(2.0), Some(0));
}

#[test]
fn held_out_tuples_are_predicted_better_than_nothing_changes() {
    let data = tuples(1200, 8, |r| vec![r.random_range(-2.0..2.0)], |u| 1.3 * u[0]);
    let p = params(one_axis(-2.0, 2.0, 8), Images::F32);
    let model = learn(&p, &data).finish().unwrap();
    let held = tuples(60, 9, |r| vec![r.random_range(-2.0..2.0)], |u| 1.3 * u[0]);
    let scores: Vec<evaluate::TupleScore> = held
        .iter()
        .map(|(u, y0, y1)| evaluate::score(&model, u, y0, y1, f32::INFINITY, None).unwrap())
        .collect();
    let s = evaluate::Summary::of(&scores);
    assert_eq!(s.samples, 60);
    assert!(s.gain() > 0.8, "gain {}", s.gain());
    // another prediction that knows no cell leaves nothing to score
    let (u, y0, y1) = &held[0];
    let none = vec![false; N];
    let o = evaluate::Other {
        predicted: y0,
        known: &none,
    };
    let t = evaluate::score(&model, u, y0, y1, f32::INFINITY, Some(o)).unwrap();
    assert_eq!((t.known, t.other), (0, Some(0.0)));
    // the predicted y0 as "other" scores as the baseline
    let all = vec![true; N];
    let o = evaluate::Other {
        predicted: y0,
        known: &all,
    };
    let t = evaluate::score(&model, u, y0, y1, f32::INFINITY, Some(o)).unwrap();
    assert_eq!(t.other, Some(t.baseline));
    assert!(evaluate::score(&model, &[2.5], y0, y1, 1.0, None).is_err());
}

/// A bin whose cell is uncertain (margin 0: its cost did not pick a
/// displacement) must not pull the fit: with the certainty weights the fit
/// follows the certain bins' line; fitted without them, the garbage bin
/// would drag it far off.
#[test]
fn the_fit_is_weighted_by_certainty() {
    use super::fit::{BinFlow, local_fit};
    let means = [[-1.0], [0.0], [1.0], [0.5]];
    let disp = [[[0.0, -1.0f32]], [[0.0, 0.0]], [[0.0, 1.0]], [[0.0, 10.0]]];
    let certain = [[1.0f32], [1.0], [1.0], [0.0]];
    let bins: Vec<BinFlow> = (0..4)
        .map(|k| BinFlow {
            mean: &means[k],
            disp: &disp[k],
            certainty: &certain[k],
        })
        .collect();
    let fit = local_fit(&bins, &[0.5], &[1.0]);
    let d = fit.disp[0][1];
    assert!(
        (d - 0.5).abs() < 1e-3,
        "fitted {d}, the certain bins say 0.5"
    );
    assert!(
        (fit.slope[0][0][1] - 1.0).abs() < 1e-3,
        "{:?}",
        fit.slope[0]
    );
}

#[test]
fn alphabet_data_are_probed_where_they_are() {
    // a discrete policy's values: −1, 0 and 1 only; the half-way probe
    // (±0.5) falls into bins without data, so the probes sit at ±1
    let data = tuples(
        900,
        7,
        |r| vec![r.random_range(-1i32..=1) as f64],
        |u| 2.0 * u[0],
    );
    let p = params(one_axis(-1.5, 1.5, 6), Images::F32);
    let model = learn(&p, &data).finish().unwrap();
    assert!(
        model.at(&[0.5]).is_err(),
        "the half-way probe is not covered"
    );
    assert_eq!(structure::probe_scale(&model), vec![1.0]);
    let st = structure::structure(&model, &structure::probe_scale(&model), 4.0).expect("probes");
    assert_eq!(st.directions.len(), 3, "{:?}", st.skipped);
    // values spread over the axis keep the half-way probe
    let data = tuples(900, 8, |r| vec![r.random_range(-1.0..1.0)], |u| 2.0 * u[0]);
    let model = learn(&p, &data).finish().unwrap();
    let s = structure::probe_scale(&model)[0];
    let m = model
        .bin_commands()
        .iter()
        .map(|u| u[0].abs())
        .fold(0.0, f64::max);
    assert_eq!(s, 0.5 * m);
}
