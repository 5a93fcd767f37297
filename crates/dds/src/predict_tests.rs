//! Tests of `predict`: null commands as the identity, sequences, Γ, flows and the evaluator.

use super::*;
use crate::domain::Domain;
use crate::estimator::{DdsEstimator, SearchWindow};

/// A null command whose learned map moved a few cells on noise
/// predicts worse than "nothing changes"; predicted as the identity it
/// makes exactly the baseline's error, on the same known cells, while
/// the moving command is predicted as before.
#[test]
fn null_commands_predicted_as_the_identity_make_the_baseline_error() {
    let d = Domain::new_1d(30, true);
    let mut map: Vec<u32> = (0..30).collect();
    map[3] = 5;
    map[10] = 8;
    map[20] = 21;
    let noisy = Diffeo::from_parts(d, map, vec![0.01; 30]);
    let moving = Diffeo::translation(d, 0, 1);
    let maps = [noisy, moving];
    let run = |maps: &[Diffeo]| {
        let mut ev = Evaluator::new(maps, &[1], 1, 0.05);
        let y = crate::synthetic::random_image(d, 7);
        for k in 0..6u64 {
            // command 0 holds still (noise only), then command 1 moves
            let cmd = usize::from(k >= 3);
            let img: Vec<f32> = if k < 3 {
                y.iter()
                    .enumerate()
                    .map(|(i, v)| v + 1e-3 * ((i as u64 + k) % 3) as f32)
                    .collect()
            } else {
                Diffeo::translation(d, 0, 1).power(k as usize - 3).apply(&y)
            };
            ev.push(img, vec![], cmd, false);
        }
        ev.results()
    };
    let learned = run(&maps);
    let identity = run(&null_as_identity(&maps, &[0]));
    let still = |r: &[PredictionStat]| r.iter().find(|s| s.command == 0).unwrap().clone();
    let (a, b) = (still(&learned), still(&identity));
    assert!(a.error > a.baseline_error, "{a:?}");
    assert_eq!(b.error, b.baseline_error);
    assert_eq!(
        (a.samples, a.certain_fraction),
        (b.samples, b.certain_fraction)
    );
    let mv = |r: &[PredictionStat]| r.iter().find(|s| s.command == 1).unwrap().error;
    assert_eq!(mv(&learned), mv(&identity));
    assert!(mv(&identity) < 1e-6);
}

/// The prediction after a whole sequence, chased cell by cell from the
/// pull-back convention: after `m_1, …, m_k` (first first), cell `i`
/// reads `y[m_1(m_2(… m_k(i)))]`, and its Γ sums the Γ of every map
/// along that chain, `Γ_{m_k}(i) + Γ_{m_{k−1}}(m_k(i)) + …`.
fn chased(y: &[f32], maps: &[&Diffeo]) -> (Vec<f32>, Vec<f32>) {
    (0..y.len())
        .map(|i| {
            let (mut at, mut g) = (i, 0.0f32);
            for m in maps.iter().rev() {
                g += m.gamma()[at];
                at = m.map()[at] as usize;
            }
            (y[at], g)
        })
        .unzip()
}

/// Non-commuting maps (a translation and a smooth warp that is not
/// one) in a non-palindromic order, against the cell-by-cell chase; the
/// reversed order predicts something else, so order errors show.
#[test]
fn composed_sequence_equals_stepwise_application() {
    let d = Domain::new_2d(7, true, 9, false);
    let a = Diffeo::translation(d, 1, 0);
    let w = crate::synthetic::smooth_warp(d, (2, 2), (0, 1), 11);
    let b = Diffeo::from_parts(
        d,
        w.map().to_vec(),
        (0..d.len()).map(|i| (i % 7) as f32 * 0.25).collect(),
    );
    assert_ne!(a.then(&b).map(), b.then(&a).map(), "the maps commute");
    let y = crate::synthetic::random_image(d, 3);
    let seq = [&a, &b, &b, &a, &b];
    let steps = predict(&y, &seq);
    for h in 0..seq.len() {
        assert_eq!(steps[h], chased(&y, &seq[..=h]), "step {h}");
    }
    let sup = sequence(d, &seq);
    let (yy, gg) = sup.apply_uncertain(&y, &vec![0.0; d.len()]);
    let (cy, cg) = chased(&y, &seq);
    assert_eq!(yy, cy);
    for (g, c) in gg.iter().zip(&cg) {
        assert!((g - c).abs() < 1e-5, "{g} vs {c}");
    }
    let rev: Vec<&Diffeo> = seq.iter().rev().copied().collect();
    assert_ne!(sequence(d, &rev).apply(&y), yy, "order must matter");
    assert_eq!(steps[0].0, a.apply(&y));
}

#[test]
fn gamma_never_decreases_along_a_sequence() {
    let d = Domain::new_2d(6, true, 20, false);
    let a = Diffeo::translation(d, 1, 1);
    let b = Diffeo::from_parts(
        d,
        (0..d.len() as u32).rev().collect(),
        (0..d.len()).map(|i| (i % 5) as f32 * 0.1).collect(),
    );
    let y = crate::synthetic::random_image(d, 9);
    let seq = [&a, &b, &a, &a, &b];
    let steps = predict(&y, &seq);
    // Γ_{h+1}(i) = Γ_φ(i) + Γ_h(φ(i)) ≥ Γ_h(φ(i)): following a cell's
    // content, its uncertainty never decreases.
    for h in 0..steps.len() - 1 {
        let phi = seq[h + 1];
        for i in 0..d.len() {
            let src = phi.map()[i] as usize;
            assert!(steps[h + 1].1[i] >= steps[h].1[src], "step {h}, cell {i}");
        }
    }
}

/// A 1D camera-like view of a long random strip: the window slides by
/// one cell per step (a rotation). Cells whose source is outside the
/// field of view get a Γ above every in-view cell, and the uncertain
/// part grows with the horizon.
#[test]
fn out_of_view_cells_are_the_uncertain_ones() {
    let fov = 30;
    let d = Domain::new_1d(fov, false);
    let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 3 }, 1).unwrap();
    let strip = crate::synthetic::random_image(Domain::new_1d(4000, false), 5);
    for k in 0..3000 {
        let y0 = &strip[k..k + fov];
        let y1 = &strip[k + 1..k + 1 + fov];
        // after the rotation, cell i sees what cell i + 1 saw
        est.update(0, y0, y1);
    }
    let phi = est.estimate(0).unwrap();
    let g = phi.gamma();
    let in_view_max = g[..fov - 1].iter().cloned().fold(0.0f32, f32::max);
    assert!(g[fov - 1] > in_view_max, "Γ {:?}", g);
    let mut prev = 0;
    for h in [1, 2, 4, 8] {
        let p = phi.power(h);
        let uncertain = p.gamma().iter().filter(|&&x| x > 0.1).count();
        assert_eq!(uncertain, h, "horizon {h}");
        assert!(uncertain > prev);
        prev = uncertain;
    }
}

#[test]
fn flow_sequences_compose_like_their_powers_and_integer_flows_like_maps() {
    let d = Domain::new_2d(8, true, 12, true);
    let f = crate::flow::Flow::new(
        d,
        (0..d.len())
            .map(|i| [0.3 + (i % 3) as f32 * 0.1, -0.6])
            .collect(),
    );
    let y = crate::synthetic::random_image(d, 2);
    let id = Diffeo::identity(d);
    let steps = predict_with_flows(&y, &[&id, &id, &id], &[&f, &f, &f]);
    let want = crate::flow::Flow::sample(d, &y, &f.positions(3));
    assert_eq!(steps[2].0, want);
    // on a torus, integer flows predict exactly what their maps predict,
    // also for maps that do not commute (a translation and a warp), in
    // a non-palindromic order, and that is the cell-by-cell chase
    let a = Diffeo::translation(d, 1, 0);
    let b = crate::synthetic::smooth_warp(d, (2, 2), (0, -1), 5);
    assert_ne!(a.then(&b).map(), b.then(&a).map(), "the maps commute");
    let (fa, fb) = (
        crate::flow::Flow::from_diffeo(&a),
        crate::flow::Flow::from_diffeo(&b),
    );
    let with = predict_with_flows(&y, &[&a, &b, &b], &[&fa, &fb, &fb]);
    let plain = predict(&y, &[&a, &b, &b]);
    assert_eq!(with, plain);
    assert_eq!(with[2].0, chased(&y, &[&a, &b, &b]).0);
    let reversed = predict_with_flows(&y, &[&b, &b, &a], &[&fb, &fb, &fa]);
    assert_ne!(reversed[2].0, with[2].0, "order must matter");
}

/// The algorithm before: every cell chained sequentially.
fn chained_sequentially(
    y: &[f32],
    maps: &[&Diffeo],
    flows: &[&crate::flow::Flow],
) -> Vec<(Vec<f32>, Vec<f32>)> {
    let d = flows[0].domain();
    predict(y, maps)
        .into_iter()
        .enumerate()
        .map(|(k, (_, g))| {
            let p: Vec<[f32; 2]> = (0..d.len())
                .map(|i| {
                    let (r, c) = d.coords(i);
                    let mut p = [r as f32, c as f32];
                    for f in flows[..=k].iter().rev() {
                        p = f.step(p);
                    }
                    p
                })
                .collect();
            (crate::flow::Flow::sample(d, y, &p), g)
        })
        .collect()
}

#[test]
fn parallel_chains_equal_the_sequential_ones_bitwise() {
    let d = Domain::new_2d(30, true, 40, false);
    let f = crate::flow::Flow::new(
        d,
        (0..d.len())
            .map(|i| {
                let (r, c) = d.coords(i);
                let s = (r as f32 * std::f32::consts::TAU / 16.0).sin();
                [0.3 + 0.1 * s, -0.2 + 0.01 * c as f32]
            })
            .collect(),
    );
    let g = crate::flow::Flow::new(d, vec![[-0.45, 0.25]; d.len()]);
    let id = Diffeo::identity(d);
    let y = crate::synthetic::random_image(d, 4);
    let flows: Vec<&crate::flow::Flow> =
        (0..12).map(|k| if k % 3 == 0 { &g } else { &f }).collect();
    let maps = vec![&id; flows.len()];
    let sequential = chained_sequentially(&y, &maps, &flows);
    // explicit pools, never "the default pool": 1 thread and 3
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        assert_eq!(
            pool.install(|| predict_with_flows(&y, &maps, &flows)),
            sequential,
            "{threads} threads"
        );
    }
}

#[test]
fn evaluator_scores_a_perfect_model() {
    let d = Domain::new_1d(20, true);
    let truth = Diffeo::translation(d, 0, 1);
    let mut ev = Evaluator::new(&[truth.clone()], &[1, 2], 1, 0.5);
    let mut y = crate::synthetic::random_image(d, 1);
    for _ in 0..10 {
        ev.push(y.clone(), vec![], 0, false);
        y = truth.apply(&y);
    }
    let r = ev.results();
    assert_eq!(r.len(), 2);
    for s in r {
        assert_eq!(s.error, 0.0);
        assert!(s.baseline_error > 0.1);
        assert_eq!(s.certain_fraction, 1.0);
    }
}

/// Sub-cell evaluation (`Evaluator::with_flows`, what `prediction.subcell`
/// turns on): a motion of half a cell a step, which no integer map
/// predicts, is predicted from the flow exactly; the integer map's error
/// is kept beside, and without flows it is the error.
#[test]
fn subcell_flows_predict_half_a_cell_that_integer_maps_cannot() {
    let d = Domain::new_1d(40, true);
    // truth: y'[i] = (y[i − 1] + y[i]) / 2, the image half a cell on
    let step = |y: &[f32]| -> Vec<f32> {
        (0..y.len())
            .map(|i| 0.5 * (y[(i + y.len() - 1) % y.len()] + y[i]))
            .collect()
    };
    let frames: Vec<Vec<f32>> =
        std::iter::successors(Some(crate::synthetic::random_image(d, 8)), |y| {
            Some(step(y))
        })
        .take(6)
        .collect();
    let map = Diffeo::translation(d, 0, 1);
    let flow = crate::flow::Flow::new(d, vec![[0.0, -0.5]; d.len()]);
    let evaluate = |with_flow: bool| {
        let mut ev = Evaluator::new(std::slice::from_ref(&map), &[1], 1, 0.5);
        if with_flow {
            ev = ev.with_flows(std::slice::from_ref(&flow));
        }
        for y in &frames {
            ev.push(y.clone(), vec![], 0, false);
        }
        let r = ev.results();
        assert_eq!(r.len(), 1);
        r[0].clone()
    };
    // the integer map (one cell on) misses by |y[i − 1] − y[i]| / 2
    let mut miss = 0.0;
    for y in &frames[..5] {
        for i in 0..d.len() {
            miss += (0.5 * (y[(i + d.len() - 1) % d.len()] - y[i])).abs() as f64;
        }
    }
    miss /= 5.0 * d.len() as f64;
    let sub = evaluate(true);
    assert_eq!(sub.samples, 5);
    assert!(sub.error < 1e-6, "{sub:?}");
    assert!(
        (sub.error_integer_maps - miss).abs() < 1e-6,
        "{sub:?} vs {miss}"
    );
    assert!(miss > 0.05, "{miss}");
    let int = evaluate(false);
    assert!((int.error - miss).abs() < 1e-6, "{int:?}");
    assert_eq!(int.error, int.error_integer_maps);
}
