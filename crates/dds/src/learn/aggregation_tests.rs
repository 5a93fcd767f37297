//! Cost aggregation inside both learners, by hand: which source wins at a
//! cell, what Γ and the margin are (the README's claims: Γ stays the
//! cell's own mean cost at the chosen source, the margin is the pooled
//! one; f32 and 8-bit learners alike), and what the radius and the kind
//! change.

use super::*;

/// Eight cells on a wrapping line, one tuple of the shift by +1
/// (φ(i) = i − 1) with cell 5 of the second image corrupted to look as if
/// it stayed. Costs |y1[i] − y0[src]| at cells 4, 5, 6 for the sources
/// i − 1, i, i + 1:
///
/// ```text
/// cell 4: 0    0.6  0.4
/// cell 5: 0.2  0    0.6
/// cell 6: 0    0.6  0.4
/// ```
///
/// Alone, cell 5 stays (cost 0 < 0.2). A box of radius 1 pools
/// (0 + 0.2 + 0) / 3 against (0.6 + 0 + 0.6) / 3: it moves. A Gaussian of
/// radius 1 (σ = 0.5, neighbour weight e⁻²) pools 0.2 against 1.2 e⁻²
/// = 0.162: it stays.
fn learn_cell5(aggregation: Aggregation, images: Images) -> (u32, f32, f32) {
    let d = Domain::new_1d(8, true);
    let y0 = [0.0, 0.2, 0.8, 1.0, 0.4, 0.6, 0.0, 1.0];
    let mut y1 = Diffeo::translation(d, 0, 1).apply(&y0);
    assert_eq!(y1[5], 0.4);
    y1[5] = 0.6;
    let p = LearnerParams {
        search_radius: [0, 1],
        images,
        learn_inverses: false,
        flows: false,
        aggregation,
        ..Default::default()
    };
    let mut l = p.check(d, 1).unwrap().learner();
    l.update(0, &y0, &y1);
    let m = l.finish().unwrap();
    (m.maps[0].map()[5], m.maps[0].gamma()[5], m.certainty[0][5])
}

const U8: Images = Images::U8 { range: [0.0, 1.0] };

fn close(a: f32, b: f64) -> bool {
    (a as f64 - b).abs() < 1e-6
}

#[test]
fn without_aggregation_a_cell_decides_alone() {
    for images in [Images::F32, U8] {
        let (src, gamma, margin) = learn_cell5(Aggregation::None, images);
        assert_eq!(src, 5, "{images:?}");
        assert!(close(gamma, 0.0), "{images:?}: Γ {gamma}");
        assert!(close(margin, 0.2), "{images:?}: margin {margin}");
    }
}

#[test]
fn a_box_pools_the_neighbours_and_keeps_the_cells_own_gamma() {
    for images in [Images::F32, U8] {
        let (src, gamma, margin) = learn_cell5(Aggregation::Box { radius: [0, 1] }, images);
        assert_eq!(src, 4, "{images:?}: the pooled argmin moves");
        // Γ: the cell's own cost at the chosen source, not the pooled 0.2 / 3
        assert!(close(gamma, 0.2), "{images:?}: Γ {gamma}");
        // margin: pooled second (1.2 / 3) minus pooled best (0.2 / 3)
        assert!(close(margin, 1.0 / 3.0), "{images:?}: margin {margin}");
    }
}

#[test]
fn the_radius_counts_per_axis() {
    for images in [Images::F32, U8] {
        // rows first: on a one-row domain a row radius pools nothing
        assert_eq!(
            learn_cell5(Aggregation::Box { radius: [3, 0] }, images),
            learn_cell5(Aggregation::None, images),
            "{images:?}"
        );
        // radius 2 over cells 3..=7: sources i − 1: 0.2 / 5; i: 2.4 / 5;
        // i + 1: 1.8 / 5, so the margin is 1.6 / 5
        let (src, gamma, margin) = learn_cell5(Aggregation::Box { radius: [0, 2] }, images);
        assert_eq!(src, 4, "{images:?}");
        assert!(close(gamma, 0.2), "{images:?}: Γ {gamma}");
        assert!(close(margin, 1.6 / 5.0), "{images:?}: margin {margin}");
    }
}

#[test]
fn a_gaussian_weighs_the_cell_itself_most() {
    let e = (-2.0f64).exp();
    for images in [Images::F32, U8] {
        let (src, gamma, margin) = learn_cell5(Aggregation::Gaussian { radius: [0, 1] }, images);
        assert_eq!(src, 5, "{images:?}: the neighbours weigh e⁻² each");
        assert!(close(gamma, 0.0), "{images:?}: Γ {gamma}");
        let want = (0.2 - 1.2 * e) / (1.0 + 2.0 * e);
        assert!(
            close(margin, want),
            "{images:?}: margin {margin}, want {want}"
        );
    }
}

#[test]
fn the_8bit_learner_pools_like_the_f32_one_on_a_real_motion() {
    // values on the 8-bit grid, so both learners see the same costs
    let d = Domain::new_2d(10, true, 12, false);
    let truth = Diffeo::translation(d, 1, -2);
    let q = |v: f32| (v * 255.0).round() / 255.0;
    for agg in [
        Aggregation::Box { radius: [3, 3] },
        Aggregation::Gaussian { radius: [2, 1] },
    ] {
        let learn = |images| {
            let p = LearnerParams {
                search_radius: [3, 3],
                images,
                flows: false,
                aggregation: agg,
                ..Default::default()
            };
            let mut l = p.check(d, 1).unwrap().learner();
            for (y0, _) in crate::synthetic::pairs(&truth, 6, 11) {
                let y0: Vec<f32> = y0.iter().map(|&v| q(v.clamp(0.0, 1.0))).collect();
                l.update(0, &y0, &truth.apply(&y0));
            }
            l.finish().unwrap()
        };
        let (f, u) = (learn(Images::F32), learn(U8));
        assert_eq!(f.maps[0].map(), u.maps[0].map(), "{agg:?}");
        for i in 0..d.len() {
            let (a, b) = (f.maps[0].gamma()[i], u.maps[0].gamma()[i]);
            assert!(
                a == b || (a - b).abs() < 1e-5,
                "{agg:?} Γ at {i}: {a} vs {b}"
            );
        }
    }
}
