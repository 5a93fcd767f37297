//! The learner parameters an experiment hands the learner: the shipped
//! default of cost aggregation (box, radius [3, 3]) reaches it, and the
//! keys change it.

use super::*;
use crate::config::Experiment;
use dds::learn::Aggregation;
use std::path::Path;

fn singles(path: &Path, set: &[&str]) -> Vec<Single> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let loaded = crate::config::load_experiment_set(path, None, &set).unwrap();
    match crate::experiment::real::measure(loaded).unwrap() {
        Experiment::Single(s) => vec![*s],
        Experiment::Combined { runs, .. } => runs,
    }
}

fn aggregation_of(path: &Path, set: &[&str]) -> Vec<Aggregation> {
    singles(path, set)
        .iter()
        .map(|s| learner_params(s, &s.encoding).aggregation)
        .collect()
}

#[test]
fn every_shipped_experiment_learns_with_a_box_of_radius_3() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let t: toml::Table = text.parse().unwrap();
        let learner = t.get("learner").and_then(|l| l.as_table());
        assert!(
            learner
                .is_none_or(|l| !l.contains_key("aggregation")
                    && !l.contains_key("aggregation_radius_cells")),
            "{}: ships the default aggregation",
            p.display()
        );
        if t.contains_key("variant") {
            continue; // a sweep: its base experiment is checked as itself
        }
        if t.contains_key("log") {
            continue; // a real log: measuring needs the data
        }
        for a in aggregation_of(&p, &[]) {
            assert_eq!(a, Aggregation::Box { radius: [3, 3] }, "{}", p.display());
        }
        n += 1;
    }
    assert!(n >= 10, "{n} simulated experiments");
}

#[test]
fn the_keys_choose_the_kind_and_the_radius() {
    let small = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
    let agg = |set: &[&str]| aggregation_of(&small, set)[0];
    assert_eq!(agg(&[]), Aggregation::Box { radius: [3, 3] });
    assert_eq!(agg(&["learner.aggregation=\"none\""]), Aggregation::None);
    assert_eq!(
        agg(&[
            "learner.aggregation=\"gaussian\"",
            "learner.aggregation_radius_cells=[2, 1]"
        ]),
        Aggregation::Gaussian { radius: [2, 1] }
    );
    assert_eq!(
        agg(&["learner.aggregation_radius_cells=[0, 5]"]),
        Aggregation::Box { radius: [0, 5] }
    );
}
