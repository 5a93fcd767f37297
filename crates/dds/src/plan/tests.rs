use super::*;
use crate::domain::Domain;
use crate::structure::{commutation, detect, tables};

/// A 1D ring with shifts 0, +1, −1, +3, −3 (pull-backs).
fn shifts() -> (Domain, Vec<Diffeo>) {
    let d = Domain::new_1d(40, true);
    let maps = [0, 1, -1, 3, -3]
        .iter()
        .map(|&s| Diffeo::translation(d, 0, s))
        .collect();
    (d, maps)
}

/// A smooth image without symmetries.
fn image(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| {
            let x = i as f32 / n as f32 * std::f32::consts::TAU;
            x.sin() + 0.5 * (2.0 * x).cos() + 0.2 * (3.0 * x + 1.0).sin()
        })
        .collect()
}

fn limits() -> Limits {
    Limits {
        max_depth: 6,
        max_nodes: 100_000,
        max_seconds: 60.0,
    }
}

fn problem<'a>(maps: &'a [Diffeo], inverses: &'a [Diffeo], truth: &[usize]) -> Problem<'a> {
    let y0 = image(maps[0].domain().len());
    let mut p = Problem {
        maps,
        inverses,
        start: Image::certain(y0),
        goal: Image::certain(vec![]),
        eps: 0.0,
        tau: 1.0,
    };
    p.goal = Image::certain(p.predict(truth).y);
    p.eps = 1.01 * p.to_goal(&p.predict(truth)) + 1e-9;
    p
}

fn canon(maps: &[Diffeo]) -> Canon {
    let t = tables(maps);
    let s = detect(&t, 4.0);
    let c = commutation(maps, &t, &s, 4.0);
    Canon::new(maps.len(), &s, &c.pairs)
}

#[test]
fn every_planner_finds_a_plan_for_a_known_shift() {
    let (_, maps) = shifts();
    let inv: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
    let truth = [3, 1, 3, 1]; // +8 cells
    let p = problem(&maps, &inv, &truth);
    let c = canon(&maps);
    for planner in Planner::ALL {
        let s = plan(planner, &p, &c, limits());
        assert_eq!(s.stop, Stop::Found, "{}", planner.name());
        let found = s.plan.unwrap();
        assert!(p.reaches(&found), "{}: {found:?}", planner.name());
        // the net shift is +8 cells
        let net: i32 = found.iter().map(|&j| [0, 1, -1, 3, -3][j]).sum();
        assert_eq!(net.rem_euclid(40), 8, "{}: {found:?}", planner.name());
    }
}

#[test]
fn structure_expands_fewer_nodes_than_bfs() {
    let (_, maps) = shifts();
    let inv: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
    let p = problem(&maps, &inv, &[3, 3, 1, 3]);
    let c = canon(&maps);
    let b = plan(Planner::Bfs, &p, &c, limits());
    let s = plan(Planner::Structure, &p, &c, limits());
    assert_eq!(s.stop, Stop::Found);
    assert!(
        s.nodes * 10 <= b.nodes,
        "structure {} bfs {}",
        s.nodes,
        b.nodes
    );
}

#[test]
fn the_shift_structure_is_found_and_prunes() {
    let (_, maps) = shifts();
    let t = tables(&maps);
    let s = detect(&t, 4.0);
    assert_eq!(s.null_commands, vec![0]);
    assert_eq!(s.reversible_pairs, vec![(1, 2), (3, 4)]);
    let c = commutation(&maps, &t, &s, 4.0);
    // shifts commute: every moving pair
    assert_eq!(c.pairs.len(), 6);
    let canon = Canon::new(maps.len(), &s, &c.pairs);
    assert_eq!(canon.moves(), vec![1, 2, 3, 4]);
    assert!(!canon.is_canonical(&[1, 2]));
    assert!(!canon.is_canonical(&[3, 1]));
    assert!(canon.is_canonical(&[1, 3, 3]));
    assert!(!canon.is_canonical(&[0, 1]));
}

#[test]
fn structure_never_prunes_the_true_plans_canonical_form() {
    let (_, maps) = shifts();
    let inv: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
    let c = canon(&maps);
    let mut state = 12345u64;
    for _ in 0..30 {
        let len = 1 + (state % 5) as usize;
        let truth: Vec<usize> = (0..len)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                1 + ((state >> 33) % 4) as usize
            })
            .collect();
        let form = c.form(&truth);
        assert!(c.is_canonical(&form), "{truth:?} -> {form:?}");
        let p = problem(&maps, &inv, &truth);
        // shifts are exact: the canonical form reaches the goal too
        assert!(p.reaches(&form), "{truth:?} -> {form:?}");
        // and both structure planners find a canonical plan no longer
        // than it
        for planner in [Planner::Structure, Planner::StructureBfs] {
            let s = plan(planner, &p, &c, limits());
            let found = s
                .plan
                .unwrap_or_else(|| panic!("{}: {truth:?}", planner.name()));
            assert!(found.len() <= form.len(), "{}: {truth:?}", planner.name());
            assert!(c.is_canonical(&found), "{}: {found:?}", planner.name());
        }
    }
}

#[test]
fn commutation_table_is_symmetric_with_zero_diagonal() {
    let d = Domain::new_2d(6, true, 7, true);
    let shift = Diffeo::translation(d, 1, 0);
    let down = Diffeo::translation(d, 0, 1);
    // a reflection of the rows does not commute with a row shift
    let flip_map: Vec<u32> = (0..d.len())
        .map(|i| {
            let (r, c) = d.coords(i);
            ((5 - r) * 7 + c) as u32
        })
        .collect();
    let flip = Diffeo::from_parts(d, flip_map, vec![0.0; d.len()]);
    let maps = [Diffeo::identity(d), shift, down, flip];
    let c = crate::structure::commutation_table(&maps);
    for (j, row) in c.iter().enumerate() {
        assert_eq!(row[j], 0.0);
        for (k, &v) in row.iter().enumerate() {
            assert_eq!(v, c[k][j]);
        }
    }
    assert_eq!(c[1][2], 0.0, "shifts commute");
    assert!(c[1][3] > 0.5, "a shift and a flip do not: {}", c[1][3]);
}

#[test]
fn a_node_limit_is_reported() {
    let (_, maps) = shifts();
    let inv: Vec<Diffeo> = maps.iter().map(Diffeo::inverse).collect();
    let p = problem(&maps, &inv, &[3, 3, 3, 3, 3]);
    let small = Limits {
        max_nodes: 50,
        ..limits()
    };
    for planner in Planner::ALL {
        let s = plan(planner, &p, &Canon::free(maps.len()), small);
        assert!(s.nodes <= 50, "{}", planner.name());
        if s.plan.is_none() {
            assert!(s.stop.limit_hit(), "{}: {:?}", planner.name(), s.stop);
        }
    }
    let s = plan(Planner::Bfs, &p, &Canon::free(maps.len()), small);
    assert_eq!((s.plan, s.stop), (None, Stop::Nodes));
}

#[test]
fn the_distance_discounts_uncertain_cells() {
    let a = Image::certain(vec![0.0, 0.0, 1.0]);
    let b = Image {
        y: vec![0.0, 0.0, 0.0],
        gamma: vec![0.0, 0.0, 3.0],
    };
    // weights 1, 1, 1/4
    assert!((distance(&a, &b, 1.0) - 0.25 / 2.25).abs() < 1e-12);
}
