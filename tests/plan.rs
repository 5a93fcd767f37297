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
    // per case: the poses and every planner's plan
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        assert_eq!(c["start_pose"].as_array().unwrap().len(), 3, "{c}");
        assert_eq!(c["true_plan"].as_array().unwrap().len(), 1, "{c}");
        assert_eq!(c["plans"].as_array().unwrap().len(), 5, "{c}");
    }
    // every clause listed, with its numbers
    let md = std::fs::read_to_string(out.join("plan.md")).unwrap();
    assert!(
        md.contains("- FAILS: no bfs and structure rows at L = 4"),
        "{md}"
    );
    assert!(md.contains("- passes: best true success at L = 1"), "{md}");
    assert!(md.contains("Model: learned by this run"), "{md}");
}

/// Cases of length `len` drawn like the benchmark's (start pose, true
/// plan, goal pose).
fn draw_cases(
    exp: &check::Single,
    l: &Learned,
    len: usize,
    n: usize,
) -> Vec<diffeolab::experiment::plan::cases::Case> {
    let mut sim = pipeline::simulator(exp).unwrap();
    (0..n)
        .map(|k| {
            diffeolab::experiment::plan::cases::draw(exp, &mut sim, &l.encoding, (9, len, k))
                .unwrap()
        })
        .collect()
}

#[test]
fn a_plan_to_a_goal_pose_starts_at_the_start_and_its_prediction_supports_it() {
    use dds::plan::{Image, Planner, Problem};
    use diffeolab::experiment::plan::goal::{GoalSettings, observe_poses, plan_to_goal};
    let exp = load(&["duration_s=300.0"]).unwrap();
    let l = learned(&exp);
    let s = GoalSettings {
        planner: Planner::Structure,
        max_length: 3,
        limits: exp.planning.limits,
    };
    let mut sim = pipeline::simulator(&exp).unwrap();
    let cases = draw_cases(&exp, &l, 1, 4);
    let mut reached = 0;
    for c in &cases {
        let ends = observe_poses(&mut sim, &l, c.start, c.goal_pose);
        let out = plan_to_goal(&exp, &l, &ends, s, Some(&mut sim));
        let g = &out.plan;
        assert!(g.found, "{g:?}");
        assert_eq!(g.start_pose, Some([c.start.x, c.start.y, c.start.theta]));
        // the reported plan is what its own prediction supports
        let p = Problem {
            maps: &l.maps,
            inverses: &l.inverses,
            start: Image::certain(ends.start.clone()),
            goal: Image::certain(ends.goal.clone()),
            eps: g.tolerance,
            tau: l.tau,
        };
        let d = p.to_goal(&p.predict(&g.command_indices));
        assert!(d <= g.tolerance + 1e-6, "{d} > ε {}", g.tolerance);
        let last = g
            .predicted_distance
            .last()
            .copied()
            .unwrap_or(g.start_distance);
        assert!((last - d).abs() < 1e-5, "{last} against {d}");
        assert!(
            g.commands
                .iter()
                .all(|u| exp.alphabet.iter().any(|a| a[..] == u[..]))
        );
        // executed from the start, it lands at the goal (from the goal to
        // the start, it would not)
        reached += g.true_success.unwrap() as usize;
    }
    assert!(reached >= 3, "{reached} of 4 reached the goal pose");
}

/// A float32 C-order .npy of `shape` holding `v`.
fn write_npy(path: &Path, shape: &[usize], v: &[f32]) {
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let tuple = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut h = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {tuple}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(h.len() as u16).to_le_bytes());
    bytes.extend_from_slice(h.as_bytes());
    for x in v {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn plan_to_a_goal_refuses_a_wrong_shape_goal_and_a_pose_outside_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small.toml");
    let bin = env!("CARGO_BIN_EXE_diffeolab");
    let set = ["--set", "duration_s=300.0"];
    let run = std::process::Command::new(bin)
        .arg("run")
        .arg(&fixture)
        .args(["--quiet", "--out"])
        .arg(dir.path().join("run"))
        .args(set)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let model = dir.path().join("run/model.npz");
    let d = load(&["duration_s=300.0"]).unwrap().encoding.domain();
    let (h, w) = (d.rows.len, d.cols.len);
    let start = dir.path().join("start.npy");
    write_npy(&start, &[h, w], &vec![0.5; h * w]);
    let goal = dir.path().join("goal.npy");
    write_npy(&goal, &[h, w + 1], &vec![0.5; h * (w + 1)]);
    let plan = |extra: &[&str], out: &str| {
        std::process::Command::new(bin)
            .arg("plan")
            .arg(&fixture)
            .arg("--model")
            .arg(&model)
            .args(["--quiet", "--out"])
            .arg(dir.path().join(out))
            .args(set)
            .args(extra)
            .output()
            .unwrap()
    };
    let r = plan(
        &[
            "--start",
            start.to_str().unwrap(),
            "--goal",
            goal.to_str().unwrap(),
        ],
        "a",
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--goal") && err.contains("goal.npy") && err.contains(&format!("({h}, {w})")),
        "{err}"
    );
    assert!(!dir.path().join("a/plan.json").exists());
    // the right shape is accepted: a plan (maybe empty) with its fields
    write_npy(&goal, &[h, w], &vec![0.25; h * w]);
    let r = plan(
        &[
            "--start",
            start.to_str().unwrap(),
            "--goal",
            goal.to_str().unwrap(),
        ],
        "b",
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("b/plan.json")).unwrap())
            .unwrap();
    for k in [
        "planner",
        "commands",
        "predicted_distance",
        "uncertainty",
        "nodes",
        "stop",
    ] {
        assert!(json["goal_plan"].get(k).is_some(), "{k}: {json}");
    }
    assert!(dir.path().join("b/plots/goal_plan.png").is_file());
    // the benchmark with --model names the file and its hash
    let r = plan(
        &[
            "--set",
            "planning.lengths=[1]",
            "--set",
            "planning.cases=2",
            "--set",
            "planning.servo_lengths=[1]",
        ],
        "bench",
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("bench/plan.json")).unwrap())
            .unwrap();
    let sha = diffeolab::sha256::hex(&std::fs::read(&model).unwrap());
    assert_eq!(json["model"]["sha256"], sha.as_str());
    let md = std::fs::read_to_string(dir.path().join("bench/plan.md")).unwrap();
    assert!(md.contains(&sha) && md.contains("model.npz"), "{md}");
    let exp = load(&[]).unwrap();
    let free = pipeline::simulator(&exp)
        .unwrap()
        .world()
        .free_point(0.5, 1)
        .unwrap();
    let start_pose = format!("{},{},0", free[0], free[1]);
    let r = plan(&["--start-pose", &start_pose, "--goal-pose", "-3,1,0"], "c");
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--goal-pose -3,1,0") && err.contains("outside the world"),
        "{err}"
    );
}
