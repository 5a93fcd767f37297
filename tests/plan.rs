//! The planning benchmark through the library, on the small test world:
//! plans are found and truly reach the goal at L = 1, the results are
//! reproducible, and bad `[planning]` values are refused with the key.

use diffeolab::experiment::check::{self, Experiment};
use diffeolab::experiment::pipeline;
use diffeolab::experiment::plan::{Learned, benchmark};
use std::path::Path;

fn load(set: &[&str]) -> Result<check::Single, String> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match check::load_experiment_set(&p, None, &set)
        .and_then(diffeolab::experiment::real::measure)
        .map_err(|e| e.to_string())?
    {
        Experiment::Single(s) => Ok(*s),
        Experiment::Combined { .. } => panic!("a single experiment"),
    }
}

fn learned(exp: &check::Single) -> Learned {
    let o = pipeline::run(exp, |_| {}).unwrap();
    Learned {
        encoding: o.encoding,
        maps: o.maps,
        inverses: o.inverses,
        tau: o.tau,
        tables: o.tables,
        structure: o.structure,
    }
}

#[test]
fn plans_are_found_graded_and_reproducible_in_a_small_world() {
    let exp = load(&[
        "duration_s=300.0",
        "planning.lengths=[1, 2]",
        "planning.cases=4",
        "planning.servo_lengths=[1]",
        "planning.max_nodes=400",
    ])
    .unwrap();
    let l = learned(&exp);
    let a = benchmark(&exp, &l, |_| {}).unwrap();
    let b = benchmark(&exp, &l, |_| {}).unwrap();
    let rows = &a.file.planners;
    assert_eq!(rows.len(), 2 * 5, "two lengths × five planners");
    for r in rows.iter().filter(|r| r.length == 1) {
        // one step: the true command itself passes the goal test
        assert_eq!(r.success_rate, 1.0, "{}", r.name);
        assert!(r.mean_nodes <= 9.0, "{}: {}", r.name, r.mean_nodes);
    }
    let bfs = a.file.row("bfs", 1).unwrap();
    assert!(bfs.true_success_rate >= 0.75, "{bfs:?}");
    assert_eq!(a.file.servo.len(), 1);
    assert!(a.file.servo[0].oracle_success_rate >= a.file.servo[0].random_success_rate);
    // same seed, same results (but the timing fields)
    let strip = |f: &diffeolab::experiment::plan::report::PlanFile| {
        let mut f = f.clone();
        for r in &mut f.planners {
            r.mean_time_s = 0.0;
        }
        f.to_json()
    };
    assert_eq!(strip(&a.file), strip(&b.file));
}

#[test]
fn bad_planning_values_name_the_key() {
    for (set, key) in [
        ("planning.cases=0", "planning.cases"),
        ("planning.lengths=[2, 1]", "planning.lengths"),
        ("planning.planners=[\"dfs\"]", "planning.planners[0]"),
        ("planning.max_seconds=-1.0", "planning.max_seconds"),
    ] {
        let e = load(&[set]).unwrap_err();
        assert!(e.contains(key) && e.contains("small.toml"), "{set}: {e}");
    }
    let e = load(&["planning.depth=3"]).unwrap_err();
    assert!(e.contains("depth"), "{e}");
}

#[test]
fn the_plan_command_writes_its_outputs_and_check_exits_3_when_acceptance_fails() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_diffeolab"))
        .arg("plan")
        .arg(&fixture)
        .args(["--quiet", "--check", "--out"])
        .arg(&out)
        .args([
            "--set",
            "duration_s=300.0",
            "--set",
            "planning.lengths=[1]",
            "--set",
            "planning.cases=2",
            "--set",
            "planning.servo_lengths=[1]",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    // no L = 4 rows: the pruning clause cannot pass
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(err.contains("L = 4"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(json["experiment"], "small");
    assert_eq!(json["planners"].as_array().unwrap().len(), 5);
    assert!(
        std::fs::read_to_string(out.join("plan.md"))
            .unwrap()
            .contains("## Servoing")
    );
    for p in ["success.png", "nodes.png"] {
        assert!(out.join("plots").join(p).is_file(), "{p}");
    }
}
