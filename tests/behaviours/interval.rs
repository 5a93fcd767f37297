//! Interval adaptation per command (README, "Robot speed and sensor
//! noise"): on `tests/fixtures/small-fast.toml` the rotations leave the
//! small window at the configured 10 frames a tuple (seen with
//! `learner.adapt_interval = false`). `run` and `curve` adapt and find the
//! structure; `run --shards`, `run --state`, `learn`, `sweep` and `plan`
//! learn at the configured interval.

use super::s;
use crate::common::{fixture, ok, read, summary};
use serde_json::Value;
use std::path::{Path, PathBuf};

const FAST: &str = "small-fast.toml";

fn run(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let f = fixture(FAST);
    let mut args = vec!["run", s(&f), "--quiet", "--out", s(&out)];
    args.extend(extra);
    ok(&args);
    out
}

/// The intervals a run tried and the one it learned at.
fn tried(dir: &Path) -> (Vec<usize>, usize, bool) {
    let sm = summary(dir);
    let w = sm.search_window.expect("search_window");
    (
        w.tuple_interval_frames_tried,
        sm.tuple_interval_frames,
        sm.matches_expected,
    )
}

#[test]
fn run_adapts_the_interval_but_never_with_shards_or_a_state() {
    let t = tempfile::tempdir().unwrap();
    // the fixture's motion does leave the window at 10 frames
    let fixed = run(
        t.path(),
        "fixed",
        &["--set", "learner.adapt_interval=false"],
    );
    let sm = summary(&fixed);
    let w = sm.search_window.clone().unwrap();
    assert!(!w.leaving.is_empty() && !sm.matches_expected, "{w:?}");

    let (v, k, matched) = tried(&run(t.path(), "adapted", &[]));
    assert!(
        v.len() > 1 && v[0] == 10 && k < 10 && k == *v.last().unwrap(),
        "{v:?} {k}"
    );
    assert!(matched, "adapted, the structure is found");

    let st = t.path().join("st.npz");
    for (name, extra) in [
        ("shards", vec!["--shards", "2"]),
        ("state", vec!["--state", s(&st)]),
    ] {
        let dir = run(t.path(), name, &extra);
        let (v, k, _) = tried(&dir);
        assert_eq!((v, k), (vec![10], 10), "run --{name} must not adapt");
        let advice = summary(&dir).search_window.unwrap().advice.expect("advice");
        assert!(advice.contains("never adapts"), "{advice}");
    }
}

#[test]
fn curve_adapts_like_run() {
    let t = tempfile::tempdir().unwrap();
    let f = fixture(FAST);
    let curve = |name: &str, adapt: &str| -> Value {
        let out = t.path().join(name);
        ok([
            "curve",
            s(&f),
            "--durations",
            "300",
            "--seeds",
            "3",
            "--quiet",
            "--set",
            &format!("learner.adapt_interval={adapt}"),
            "--out",
            s(&out),
        ]);
        read(&out.join("curve.json"))
    };
    // with adaptation the structure is found, without it not: so the
    // curve's run adapted (the curve records no interval of its own)
    assert_eq!(curve("on", "true")["cells"][0]["matched"], 1);
    assert_eq!(curve("off", "false")["cells"][0]["matched"], 0);
}

#[test]
fn learn_sweep_and_plan_learn_at_the_configured_interval() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let f = fixture(FAST);
    // learn, from the fixture's own simulated log
    ok(["simulate", s(&f), "--quiet", "--out", s(&d("log.jsonl"))]);
    ok([
        "learn",
        s(&f),
        "--log",
        s(&d("log.jsonl")),
        "--quiet",
        "--out",
        s(&d("learned")),
    ]);
    let (v, k, matched) = tried(&d("learned"));
    assert_eq!((v, k, matched), (vec![10], 10, false));

    // sweep: its base run is learned at 10 frames, and misses
    let sweep = d("fast-sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"fast-sweep\"\ndescription = \"x\"\nexperiment = {:?}\n\n[[variant]]\nname = \"permuted\"\ncommands = {{ permute = \"random\" }}\n",
            f.display().to_string()
        ),
    )
    .unwrap();
    ok(["sweep", s(&sweep), "--quiet", "--out", s(&d("sweep"))]);
    let sw = crate::common::sweep_summary(&d("sweep"));
    assert!(!sw.base.matches_expected, "a sweep's base never adapts");

    // plan: the same plans whether adaptation is on or off (an adapted
    // model, learned at 2 frames, would plan and grade otherwise), and the
    // half step (half the fastest command's motion over one tuple
    // interval: 10 frames of 0.1 s at 0.6 m/s and 1 rad/s) is that of the
    // configured interval (at 2 frames it would be 5× smaller)
    let plan = |name: &str, adapt: &str| -> Value {
        let out = d(name);
        ok([
            "plan",
            s(&f),
            "--quiet",
            "--set",
            "planning.lengths=[1]",
            "--set",
            "planning.cases=2",
            "--set",
            "planning.servo_lengths=[1]",
            "--set",
            &format!("learner.adapt_interval={adapt}"),
            "--out",
            s(&out),
        ]);
        without_times(read(&out.join("plan.json")))
    };
    let on = plan("plan-on", "true");
    assert_eq!(
        on["half_step"],
        serde_json::json!([0.3, 0.5]),
        "{}",
        on["half_step"]
    );
    assert_eq!(on, plan("plan-off", "false"), "plan adapted its interval");
}

/// `v` without its wall times (keys ending in `time_s`).
fn without_times(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| !k.ends_with("time_s"))
                .map(|(k, v)| (k, without_times(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(without_times).collect()),
        v => v,
    }
}
