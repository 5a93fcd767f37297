//! The acceptance rule of `plan --check`, clause by clause: a file that
//! meets every clause passes (exit 0), and breaking one clause fails it
//! with that clause's message, its numbers included.

use super::*;

fn row(name: &str, length: usize, success: f64, true_success: f64, nodes: f64) -> PlannerRow {
    PlannerRow {
        name: name.into(),
        length,
        cases: 10,
        success_rate: success,
        true_success_rate: true_success,
        mean_nodes: nodes,
        mean_time_s: 0.0,
        mean_plan_length: length as f64,
        limit_hits: 0,
        time_limit_hits: 0,
        depth_exhausted: 0,
        mean_translation_error_m: None,
        mean_rotation_error_rad: None,
        mean_real_distance: None,
    }
}

fn servo(length: usize, success: f64, random: f64) -> ServoRow {
    ServoRow {
        length,
        cases: 10,
        success_rate: success,
        random_success_rate: random,
        oracle_success_rate: 1.0,
        mean_steps: 3.0,
        budget: 10,
    }
}

/// Passes every clause, each by a small margin: bfs expands 10× the nodes
/// of structure at L = 4, the best true success at L ≤ 3 is 0.9, servo
/// success is 0.8 and above random.
fn passing() -> PlanFile {
    PlanFile {
        experiment: "t".into(),
        seed: 1,
        half_step: [0.1, 0.1],
        commuting_pairs: vec![],
        planners: vec![
            row("bfs", 1, 1.0, 0.9, 10.0),
            row("structure", 1, 1.0, 0.5, 5.0),
            row("bfs", 4, 0.5, 0.5, 1000.0),
            row("structure", 4, 0.5, 0.5, 100.0),
        ],
        servo: vec![servo(1, 0.8, 0.7), servo(3, 0.1, 0.0)],
        model: None,
        cases: vec![],
    }
}

#[test]
fn a_file_meeting_every_clause_passes() {
    assert_eq!(passing().failures(), Vec::<String>::new());
}

#[test]
fn each_clause_fails_alone_with_its_numbers() {
    let fails = |f: &dyn Fn(&mut PlanFile)| {
        let mut p = passing();
        f(&mut p);
        p.failures()
    };
    assert_eq!(
        fails(&|p| p.planners[3].mean_nodes = 100.1),
        [
            "structure expands 9.99× fewer nodes than bfs at L = 4 (100.1 against 1000.0; needs ≥ 10×)"
        ]
    );
    assert_eq!(
        fails(&|p| p.planners[3].success_rate = 0.4),
        ["structure succeeds at least as often as bfs at L = 4 (0.4 against 0.5)"]
    );
    assert_eq!(
        fails(&|p| p.planners.retain(|r| r.length != 4)),
        ["no bfs and structure rows at L = 4"]
    );
    assert_eq!(
        fails(&|p| p.planners[0].true_success_rate = 0.89),
        ["best true success at L = 1 is 0.89 (needs ≥ 0.9)"]
    );
    // L = 4 is not held to the true-success clause
    assert_eq!(
        fails(&|p| p.planners[2].true_success_rate = 0.0),
        [] as [&str; 0]
    );
    assert_eq!(
        fails(&|p| p.servo[0].success_rate = 0.79),
        ["servo success at L = 1 is 0.79 (needs ≥ 0.8)"]
    );
    // beyond L = 2 only "above random" holds
    assert_eq!(
        fails(&|p| p.servo[1].random_success_rate = 0.1),
        ["servo success at L = 3 (0.1) is above the random policy's (0.1)"]
    );
}
