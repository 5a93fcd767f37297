//! `plan` and `servo` to a goal the user gives, through the binary: the
//! start and the goal keep their roles (poses, `.npy` observations, a log's
//! scans), the outputs hold their fields, and scans a log lacks or a log of
//! another sensor are refused (exit 2) naming what is wrong.

mod common;
use common::{bin, fixture};
use diffeolab::experiment::check::{self, Experiment};
use diffeolab::experiment::pipeline;
use diffeolab::experiment::plan::Learned;
use diffeolab::experiment::plan::goal::{Endpoints, GoalSettings, plan_to_goal};
use std::path::Path;
use std::process::Output;

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A float32 C-order .npy of `shape` holding `v`.
fn write_npy(path: &Path, shape: &[usize], v: &[f32]) {
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let mut h = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}), }}",
        dims.join(", ")
    );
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

fn small(set: &[&str]) -> check::Single {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match check::load_experiment_set(&fixture("small.toml"), None, &set)
        .and_then(diffeolab::experiment::real::measure)
        .unwrap()
    {
        Experiment::Single(s) => *s,
        Experiment::Combined { .. } => panic!("a single experiment"),
    }
}

#[test]
fn plan_and_servo_to_poses_and_observations_keep_start_and_goal_apart() {
    let dir = tempfile::tempdir().unwrap();
    let set = ["--set", "duration_s=300.0"];
    let run = bin()
        .arg("run")
        .arg(fixture("small.toml"))
        .args(["--quiet", "--out"])
        .arg(dir.path().join("run"))
        .args(set)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    let model = dir.path().join("run/model.npz");
    let exp = small(&["duration_s=300.0"]);
    let o = pipeline::run(&exp, |_| {}).unwrap();
    let l = Learned {
        encoding: o.encoding,
        maps: o.maps,
        inverses: o.inverses,
        tau: o.tau,
        tables: o.tables,
        structure: o.structure,
    };
    let d = l.encoding.domain();
    let mut sim = pipeline::simulator(&exp).unwrap();
    let cmd = |what: &str, out: &str, extra: &[&str]| {
        bin()
            .arg(what)
            .arg(fixture("small.toml"))
            .arg("--model")
            .arg(&model)
            .args(["--quiet", "--out"])
            .arg(dir.path().join(out))
            .args(set)
            .args(extra)
            .output()
            .unwrap()
    };
    let mut reached = 0;
    let mut swapped_differs = false;
    let settings = GoalSettings {
        planner: dds::plan::Planner::Structure,
        max_length: 4,
        limits: exp.planning.limits,
    };
    for k in 0..4 {
        let c = diffeolab::experiment::plan::cases::draw(&exp, &mut sim, &l.encoding, (9, 1, k))
            .unwrap();
        let pose = |p: &diffeolab::dynamics::Pose| format!("{},{},{}", p.x, p.y, p.theta);
        let (s, g) = (pose(&c.start), pose(&c.goal_pose));
        let ends = ["--start-pose", s.as_str(), "--goal-pose", g.as_str()];
        let r = cmd("plan", &format!("p{k}"), &ends);
        assert!(r.status.success(), "{}", stderr(&r));
        let gp = &json(&dir.path().join(format!("p{k}/plan.json")))["goal_plan"];
        assert_eq!(
            floats(&gp["start_pose"]),
            [c.start.x, c.start.y, c.start.theta]
        );
        assert_eq!(
            floats(&gp["goal_pose"]),
            [c.goal_pose.x, c.goal_pose.y, c.goal_pose.theta]
        );
        reached += (gp["true_success"] == true) as usize;
        // the same two observations as .npy files give the same plan
        let (a, b) = (
            dir.path().join(format!("s{k}.npy")),
            dir.path().join(format!("g{k}.npy")),
        );
        let shape = [d.rows.len, d.cols.len];
        write_npy(&a, &shape, &c.y0);
        write_npy(&b, &shape, &c.y1);
        let files = [
            "--start",
            a.to_str().unwrap(),
            "--goal",
            b.to_str().unwrap(),
        ];
        let r = cmd("plan", &format!("n{k}"), &files);
        assert!(r.status.success(), "{}", stderr(&r));
        let gn = &json(&dir.path().join(format!("n{k}/plan.json")))["goal_plan"];
        // --start is the start and --goal the goal: the library's plan
        // from y0 to y1, not from y1 to y0
        let lib = |start: &[f32], goal: &[f32]| {
            let ends = Endpoints {
                start: start.to_vec(),
                goal: goal.to_vec(),
                poses: None,
                log: None,
            };
            serde_json::to_value(plan_to_goal(&exp, &l, &ends, settings, None).plan.commands)
                .unwrap()
        };
        assert_eq!(gn["commands"], lib(&c.y0, &c.y1), "{k}: --start/--goal");
        swapped_differs |= lib(&c.y1, &c.y0) != lib(&c.y0, &c.y1);
        if k == 0 {
            // servo in closed loop: its fields, one distance per step and one at the end
            let r = cmd("servo", "servo", &ends);
            assert!(r.status.success(), "{}", stderr(&r));
            let sv = &json(&dir.path().join("servo/servo.json"))["servo"];
            assert_eq!(sv["mode"], "simulator");
            let steps = sv["steps"].as_u64().unwrap() as usize;
            assert_eq!(sv["commands"].as_array().unwrap().len(), steps);
            let dist = floats(&sv["distance"]);
            assert_eq!(dist.len(), steps + 1);
            assert_eq!(sv["final_distance"].as_f64(), dist.last().copied());
            assert_eq!(
                floats(&sv["start_pose"]),
                [c.start.x, c.start.y, c.start.theta]
            );
            assert!(sv["executed_pose"].is_array() && sv["final_pose_error"].is_array());
            assert!(sv["converged"].is_boolean() && sv["true_success"].is_boolean());
            assert!(dir.path().join("servo/servo.md").exists());
        }
    }
    assert!(reached >= 3, "{reached} of 4 plans reached the goal pose");
    assert!(swapped_differs, "no case tells start and goal apart");
}

#[test]
fn plans_between_scans_of_a_log_keep_their_roles_and_refuse_what_the_log_lacks() {
    let Some(log) = common::data("mit-csail.clf") else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = root.join("results/real-mit-csail/model.npz");
    let dir = tempfile::tempdir().unwrap();
    let cmd = |what: &str, out: &str, extra: &[&str]| {
        bin()
            .arg(what)
            .arg(root.join("experiments/real-mit-csail.toml"))
            .arg("--model")
            .arg(&model)
            .arg("--log")
            .arg(&log)
            .args(["--quiet", "--out"])
            .arg(dir.path().join(out))
            .args(extra)
            .output()
            .unwrap()
    };
    let scans = |i: &str, j: &str| {
        [
            "--start-scan".to_string(),
            i.into(),
            "--goal-scan".into(),
            j.into(),
        ]
    };
    let plan = |out: &str, i: &str, j: &str| {
        let a = scans(i, j);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let r = cmd("plan", out, &a);
        assert!(r.status.success(), "{}", stderr(&r));
        json(&dir.path().join(out).join("plan.json"))["goal_plan"].clone()
    };
    // the robot drives forward from scan 1600 to 1602: the goal lies ahead
    let fwd = plan("f", "1600", "1602");
    let back = plan("b", "1602", "1600");
    assert_eq!(
        (fwd["start_scan"].as_u64(), fwd["goal_scan"].as_u64()),
        (Some(1600), Some(1602))
    );
    let (f, b) = (
        floats(&fwd["log_relative_pose"]),
        floats(&back["log_relative_pose"]),
    );
    assert!(f[0] > 0.5 && b[0] < -0.5, "{f:?} {b:?}");
    assert!((f[2] + b[2]).abs() < 1e-5, "{f:?} {b:?}");
    for k in ["plan_motion", "motion_error", "half_step", "motion_agrees"] {
        assert!(!fwd[k].is_null(), "{k}: {fwd}");
    }
    // a scan the log lacks, named with the log's scan count
    let r = cmd(
        "plan",
        "x",
        &["--start-scan", "1600", "--goal-scan", "5000"],
    );
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--goal-scan 5000") && e.contains(" scans; give a scan index from 0 to "),
        "{e}"
    );
    // a log of another field of view than the model's, naming both
    let r = cmd(
        "plan",
        "y",
        &[
            "--start-scan",
            "1600",
            "--goal-scan",
            "1601",
            "--set",
            "log.fov_deg=270",
        ],
    );
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{e}");
    assert!(
        e.contains("another sensor") && e.contains("270.00°") && e.contains("180.00°"),
        "{e}"
    );
    assert!(!dir.path().join("y/plan.json").exists());
    // servo along the recorded scans: it ends at the goal scan
    let r = cmd(
        "servo",
        "s",
        &["--start-scan", "1600", "--goal-scan", "1604"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let sv = &json(&dir.path().join("s/servo.json"))["servo"];
    assert_eq!(sv["mode"], "log");
    assert_eq!(
        sv["scans"],
        serde_json::json!([1600, 1601, 1602, 1603, 1604])
    );
    assert_eq!(sv["steps"], 4);
    assert_eq!(floats(&sv["distance"]).len(), 5);
    assert_eq!(sv["final_distance"].as_f64(), Some(0.0));
    assert_eq!(sv["recorded_commands"].as_array().unwrap().len(), 4);
}

#[test]
fn a_log_of_another_beam_count_is_refused_naming_both() {
    let (Some(mit), Some(intel)) = (
        common::data("mit-csail.clf"),
        common::data("carmen-intel.log"),
    ) else {
        return;
    };
    let _ = mit;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let r = bin()
        .arg("plan")
        .arg(root.join("experiments/real-mit-csail.toml"))
        .arg("--model")
        .arg(root.join("results/real-mit-csail/model.npz"))
        .arg("--log")
        .arg(&intel)
        .args([
            "--start-scan",
            "10",
            "--goal-scan",
            "12",
            "--quiet",
            "--out",
        ])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{e}");
    assert!(
        e.contains("180 beams") && e.contains("361 beams") && e.contains("carmen-intel.log"),
        "{e}"
    );
}
