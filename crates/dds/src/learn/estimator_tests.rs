//! Tests of the f32 learner, among them the bitwise check of every kernel
//! against the plain algorithm.

use super::*;
use rand::{RngExt, SeedableRng};

fn random_image(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(0.0..1.0f32)).collect()
}

#[test]
fn recovers_known_shift_exactly_on_torus() {
    let d = Domain::new_2d(12, true, 10, true);
    let truth = Diffeo::translation(d, 2, -1);
    let mut est = DdsEstimator::with_batch(d, SearchWindow { rows: 3, cols: 3 }, 1, 4).unwrap();
    for k in 0..10 {
        let y0 = random_image(d.len(), k);
        let y1 = truth.apply(&y0);
        est.update(0, &y0, &y1);
    }
    let phi = est.estimate(0).unwrap();
    assert_eq!(phi.map(), truth.map());
    assert!(phi.gamma().iter().all(|&g| g == 0.0));
}

#[test]
fn bounded_borders_give_large_uncertainty() {
    // Content moves right by 2 columns; the first 2 columns come from
    // outside the domain and cannot be predicted.
    let d = Domain::new_2d(6, true, 12, false);
    let mut est = DdsEstimator::new(d, SearchWindow { rows: 1, cols: 3 }, 1).unwrap();
    for k in 0..20 {
        let wide = random_image(6 * 14, 100 + k);
        let y0: Vec<f32> = (0..6)
            .flat_map(|r| wide[r * 14 + 2..r * 14 + 14].to_vec())
            .collect();
        let y1: Vec<f32> = (0..6)
            .flat_map(|r| wide[r * 14..r * 14 + 12].to_vec())
            .collect();
        est.update(0, &y0, &y1);
    }
    let phi = est.estimate(0).unwrap();
    let max_inside = (0..d.len())
        .filter(|&i| d.coords(i).1 >= 2)
        .map(|i| phi.gamma()[i])
        .fold(0.0f32, f32::max);
    let min_border = (0..d.len())
        .filter(|&i| d.coords(i).1 < 2)
        .map(|i| phi.gamma()[i])
        .fold(f32::INFINITY, f32::min);
    assert_eq!(max_inside, 0.0);
    assert!(min_border > 0.1, "border Γ {min_border}");
    for i in 0..d.len() {
        let (r, c) = d.coords(i);
        if c >= 2 {
            assert_eq!(phi.map()[i] as usize, d.cell(r, c - 2));
        }
    }
}

#[test]
fn empty_cells_map_to_themselves() {
    let d = Domain::new_2d(5, true, 5, false);
    let mut est = DdsEstimator::new(d, SearchWindow { rows: 2, cols: 2 }, 1).unwrap();
    let z = vec![0.0; d.len()];
    est.update(0, &z, &z);
    let phi = est.estimate(0).unwrap();
    assert_eq!(phi.map(), Diffeo::identity(d).map());
}

#[test]
fn batch_size_and_threads_do_not_change_the_result() {
    let d = Domain::new_2d(9, true, 11, false);
    let w = SearchWindow { rows: 2, cols: 3 };
    let truth = Diffeo::translation(d, 1, 1);
    let run = |batch: usize| {
        let mut est = DdsEstimator::with_batch(d, w, 2, batch).unwrap();
        for k in 0..13 {
            let y0 = random_image(d.len(), k);
            let mut y1 = truth.apply(&y0);
            for (j, v) in y1.iter_mut().enumerate() {
                *v += 0.01 * ((j * 31 + k as usize) % 7) as f32;
            }
            est.update((k % 2) as usize, &y0, &y1);
        }
        (est.estimate(0).unwrap(), est.estimate(1).unwrap())
    };
    // explicit thread counts (1 and 3), not "the default pool"
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, three) = (pool(1), pool(3));
    let a = three.install(|| run(1));
    let b = three.install(|| run(5));
    let c = one.install(|| run(64));
    let e = one.install(|| run(1));
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(a, e);
}

/// The plain algorithm, straight from the definition: per tuple, per
/// cell, per offset.
fn plain_estimate(d: Domain, w: SearchWindow, tuples: &[(Vec<f32>, Vec<f32>)]) -> Diffeo {
    // the tie order written out, not taken from SearchWindow
    let mut offs = Vec::new();
    for dr in -(w.rows as i32)..=w.rows as i32 {
        for dc in -(w.cols as i32)..=w.cols as i32 {
            offs.push((dr, dc));
        }
    }
    offs.sort_by_key(|&(dr, dc)| (dr * dr + dc * dc, dr.abs(), dc.abs(), dr, dc));
    let mut acc = vec![vec![0.0f32; offs.len()]; d.len()];
    for (y0, y1) in tuples {
        for i in 0..d.len() {
            let (r, c) = d.coords(i);
            for (o, &(dr, dc)) in offs.iter().enumerate() {
                if let Some(j) = d.offset(r, c, dr, dc) {
                    acc[i][o] += (y1[i] - y0[j]).abs();
                }
            }
        }
    }
    let inv = 1.0 / tuples.len() as f32;
    let mut map = Vec::new();
    let mut gamma = Vec::new();
    for i in 0..d.len() {
        let (r, c) = d.coords(i);
        let mut best = (f32::INFINITY, i);
        for (o, &(dr, dc)) in offs.iter().enumerate() {
            if let Some(j) = d.offset(r, c, dr, dc)
                && acc[i][o] < best.0
            {
                best = (acc[i][o], j);
            }
        }
        map.push(best.1 as u32);
        gamma.push(best.0 * inv);
    }
    Diffeo::from_parts(d, map, gamma)
}

#[test]
fn fast_update_equals_plain_algorithm_bitwise() {
    for (d, w) in [
        (
            Domain::new_2d(13, true, 11, false),
            SearchWindow { rows: 3, cols: 2 },
        ),
        (
            Domain::new_2d(9, false, 17, true),
            SearchWindow { rows: 2, cols: 4 },
        ),
        (Domain::new_1d(40, true), SearchWindow { rows: 0, cols: 6 }),
        (
            Domain::new_2d(5, true, 40, false),
            SearchWindow { rows: 1, cols: 12 },
        ),
    ] {
        // a warp that is not a pure shift, plus noise, so costs differ
        let truth = Diffeo::translation(d, 1, -1);
        let mut tuples = crate::synthetic::pairs(&truth, 21, 7);
        for (k, (_, y1)) in tuples.iter_mut().enumerate() {
            for (i, v) in y1.iter_mut().enumerate() {
                *v += 0.05 * (((i * 13 + k * 7) % 11) as f32 / 11.0 - 0.5);
            }
        }
        let plain = plain_estimate(d, w, &tuples);
        let bits = |g: &[f32]| g.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let kernels = crate::learn::kernel::tested_paths(&format!(
            "f32 kernels compared with the plain algorithm ({}x{})",
            d.rows.len, d.cols.len
        ));
        assert!(
            kernels.len() > 1
                || !cfg!(target_arch = "x86_64")
                || !std::is_x86_feature_detected!("avx2")
        );
        for k in kernels {
            let mut est = DdsEstimator::with_batch(d, w, 1, 8).unwrap();
            est.geom.kernel = k;
            for (y0, y1) in &tuples {
                est.update(0, y0, y1);
            }
            let fast = est.estimate(0).unwrap();
            assert_eq!(fast.map(), plain.map(), "kernel {k:?}");
            assert_eq!(bits(fast.gamma()), bits(plain.gamma()), "kernel {k:?}");
        }
    }
}

#[test]
fn reversed_tuples_learn_the_inverse_and_margins_mark_empty_cells() {
    let d = Domain::new_2d(10, true, 12, true);
    let truth = Diffeo::translation(d, 1, 2);
    let mut inv = DdsEstimator::new(d, SearchWindow { rows: 3, cols: 3 }, 1).unwrap();
    for (y0, y1) in crate::synthetic::pairs(&truth, 12, 4) {
        inv.update(0, &y1, &y0);
    }
    let (psi, margin) = inv.estimate_with_margin(0).unwrap();
    assert_eq!(truth.then(&psi).map(), Diffeo::identity(d).map());
    assert!(margin.iter().all(|&m| m > 0.0));
    let mut empty = DdsEstimator::new(d, SearchWindow { rows: 1, cols: 1 }, 1).unwrap();
    empty.update(0, &vec![0.0; d.len()], &vec![0.0; d.len()]);
    let (_, margin) = empty.estimate_with_margin(0).unwrap();
    assert!(margin.iter().all(|&m| m == 0.0));
    assert_eq!(empty.still_cost(0), Some(0.0));
}

#[test]
fn window_larger_than_domain_is_an_error() {
    let d = Domain::new_2d(10, true, 5, false);
    let e = DdsEstimator::new(d, SearchWindow { rows: 2, cols: 3 }, 1).unwrap_err();
    assert!(e.to_string().contains("columns"), "{e}");
}

#[test]
fn one_dimensional_domain() {
    let d = Domain::new_1d(30, false);
    let truth = Diffeo::translation(d, 0, -2);
    let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 4 }, 1).unwrap();
    for k in 0..8 {
        let y0 = random_image(30, k);
        est.update(0, &y0, &truth.apply(&y0));
    }
    let phi = est.estimate(0).unwrap();
    for i in 0..28 {
        assert_eq!(phi.map()[i], truth.map()[i]);
    }
}

/// `still_preference = p`: a cell moves only if its best cost is *below*
/// `(1 − p)` times the cost of staying put; at equality it stays, with Γ
/// the cost of staying and margin 0. One tuple, exact values: at cell 0
/// staying costs 0.5, the best move (from cell 1) 0.25, the other 0.75.
#[test]
fn still_preference_moves_a_cell_only_below_the_threshold() {
    let d = Domain::new_1d(5, true);
    let y0 = [0.25, 0.5, 0.0, 0.0, 0.0];
    let y1 = [0.75, 0.0, 0.0, 0.0, 0.0];
    let run = |p: f32| {
        let mut est = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 1 }, 1)
            .unwrap()
            .with_still_preference(p);
        est.update(0, &y0, &y1);
        let (m, margin) = est.estimate_with_margin(0).unwrap();
        (m.map()[0], m.gamma()[0], margin[0])
    };
    // the plain argmin, and a preference too weak to hold the cell
    assert_eq!(run(0.0), (1, 0.25, 0.25));
    assert_eq!(run(0.49), (1, 0.25, 0.25));
    // 0.25 ≥ (1 − 0.5) · 0.5: stays
    assert_eq!(run(0.5), (0, 0.5, 0.0));
    assert_eq!(run(0.9), (0, 0.5, 0.0));
}

/// The Learner API hands `still_preference` to both learners.
#[test]
fn still_preference_reaches_both_learners() {
    use crate::learner::{Images, LearnerParams};
    let d = Domain::new_1d(5, true);
    let y0 = [0.25, 0.5, 0.0, 0.0, 0.0];
    let y1 = [0.75, 0.0, 0.0, 0.0, 0.0];
    for images in [Images::F32, Images::U8 { range: [0.0, 1.0] }] {
        let cell0 = |p: f32| {
            let params = LearnerParams {
                search_radius: [0, 1],
                still_preference: p,
                images,
                learn_inverses: false,
                flows: false,
                ..LearnerParams::default()
            };
            let mut l = params.check(d, 1).unwrap().learner();
            l.update(0, &y0, &y1);
            let m = l.finish().unwrap();
            (m.maps[0].map()[0], m.certainty[0][0] == 0.0)
        };
        assert_eq!(cell0(0.0), (1, false), "{images:?}");
        assert_eq!(cell0(0.9), (0, true), "{images:?}");
    }
}

/// The window's offsets: membership on each axis, storage index and its
/// inverse, and the tie order (smallest displacement, then rows before
/// columns moved, then negative first).
#[test]
fn window_offsets_index_and_order() {
    let w = SearchWindow { rows: 1, cols: 2 };
    assert_eq!(w.cells(), 15);
    assert!(w.contains(1, 2) && w.contains(-1, -2) && w.contains(0, 0));
    assert!(!w.contains(2, 0) && !w.contains(0, 3) && !w.contains(-2, -3));
    for o in 0..w.cells() {
        let (dr, dc) = w.offset_of(o);
        assert_eq!(w.index(dr, dc), o);
    }
    assert_eq!(
        (w.offset_of(0), w.offset_of(14), w.offset_of(7)),
        ((-1, -2), (1, 2), (0, 0))
    );
    assert_eq!(w.offset_of(6), (0, -1));
    let w = SearchWindow { rows: 1, cols: 1 };
    let order: Vec<(i32, i32)> = w
        .by_displacement()
        .iter()
        .map(|&(r, c, _)| (r, c))
        .collect();
    assert_eq!(
        order,
        [
            (0, 0),
            (0, -1),
            (0, 1),
            (-1, 0),
            (1, 0),
            (-1, -1),
            (-1, 1),
            (1, -1),
            (1, 1)
        ]
    );
    assert!(
        w.by_displacement()
            .iter()
            .all(|&(r, c, o)| w.index(r, c) == o)
    );
    let w = SearchWindow { rows: 2, cols: 2 };
    let order: Vec<(i32, i32)> = w
        .by_displacement()
        .iter()
        .map(|&(r, c, _)| (r, c))
        .collect();
    assert_eq!(
        &order[9..13],
        [(0, -2), (0, 2), (-2, 0), (2, 0)],
        "|d| = 2 after every |d| = √2"
    );
}

/// A window fits a domain when its side 2r + 1 does, on each axis; the
/// error names the axis, the side and the largest radius that fits.
#[test]
fn windows_larger_than_the_domain_are_refused_with_the_largest_radius() {
    let d = Domain::new_2d(5, true, 6, false);
    assert_eq!(check_window(&d, &SearchWindow { rows: 2, cols: 2 }), Ok(()));
    assert_eq!(
        check_window(&d, &SearchWindow { rows: 3, cols: 0 }),
        Err(WindowError::TooLarge {
            axis: "rows",
            side: 7,
            len: 5,
            max: 2
        })
    );
    assert_eq!(
        check_window(&d, &SearchWindow { rows: 0, cols: 3 }),
        Err(WindowError::TooLarge {
            axis: "columns",
            side: 7,
            len: 6,
            max: 2
        })
    );
}

/// Columns are padded to whole 16-lane chunks, or 8 for a remainder of at
/// most 8.
#[test]
fn columns_pad_to_whole_chunks() {
    let p: Vec<usize> = [0, 1, 8, 9, 16, 17, 24, 25, 100]
        .into_iter()
        .map(super::padded_cols)
        .collect();
    assert_eq!(p, [0, 8, 8, 16, 16, 24, 24, 32, 104]);
}

/// The memory estimate made before building a learner, by hand: 3 × 20
/// cells (columns padded to 24), window 1 × 3 (21 offsets, source rows of
/// 24 + 6), two commands: accumulators 3·21·24·4 B, buffers 64·3·(30 +
/// 24)·4 B, per command; it saturates instead of overflowing.
#[test]
fn memory_estimate_by_hand_and_saturating() {
    let d = Domain::new_2d(3, true, 20, false);
    let w = SearchWindow { rows: 1, cols: 3 };
    let per = 3 * 21 * 24 * 4 + 64 * 3 * (30 + 24) * 4;
    assert_eq!(memory_bytes(&d, &w, 2), 2 * per);
    let est = DdsEstimator::new(d, w, 2).unwrap();
    assert_eq!(est.n_commands(), 2);
    assert_eq!(est.memory_bytes() as u64, memory_bytes(&d, &w, 2));
    let huge = Domain::new_2d(1 << 40, false, 1 << 20, false);
    assert_eq!(memory_bytes(&huge, &w, 3), u64::MAX);
}

/// `still_cost` by hand: two tuples with changes 1 and 0.2 over 3 cells
/// give 1.2 / (2 · 3) = 0.2.
#[test]
fn still_cost_by_hand() {
    let d = Domain::new_1d(3, false);
    let mut e = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 1 }, 1).unwrap();
    assert_eq!(e.still_cost(0), None);
    e.update(0, &[0.0, 1.0, 0.0], &[1.0, 1.0, 0.0]);
    e.update(0, &[0.25, 0.25, 0.25], &[0.25, 0.45, 0.25]);
    assert!((e.still_cost(0).unwrap() - 0.2).abs() < 1e-6);
}

/// `still_preference = p` keeps a cell in place when its best cost is at
/// least `(1 − p)` times the cost of staying: best 1.2, staying 2.0 (not
/// 1, so a product and a quotient differ), so p = 0.5 keeps it (1.2 ≥ 1.0)
/// and p = 0.3 moves it (1.2 < 1.4).
#[test]
fn still_preference_threshold_is_one_minus_p_times_staying() {
    let d = Domain::new_1d(4, true);
    let learn = |p: f32| {
        let mut e = DdsEstimator::new(d, SearchWindow { rows: 0, cols: 1 }, 1)
            .unwrap()
            .with_still_preference(p);
        // cell 0: staying costs |2 − 0| = 2, the source at +1 costs |2 − 0.8|;
        // the tuple twice, so sums and means differ
        for _ in 0..2 {
            e.update(0, &[0.0, 0.8, 10.0, 0.0], &[2.0, 10.0, 18.0, 6.0]);
        }
        let phi = e.estimate(0).unwrap();
        (phi.map()[0], phi.gamma()[0])
    };
    assert_eq!(learn(0.0).0, 1);
    assert_eq!(learn(0.3).0, 1);
    // kept in place: Γ is the mean cost of staying, 2
    assert_eq!(learn(0.5), (0, 2.0));
}

#[test]
fn kernel_name_is_the_path_chosen() {
    // the peak rate is a speed: `diffeolab bench learn` measures it
    assert_eq!(
        Some(KernelPath::from_env().unwrap_or_else(|_| KernelPath::best())),
        KernelPath::from_name(kernel_path()),
        "{}",
        kernel_path()
    );
}
