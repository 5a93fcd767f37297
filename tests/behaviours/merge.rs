//! What `merge` refuses (issue 30, item 4), each difference on its own:
//! other `--set` overrides, another experiment file text, another search
//! window, another encoding of a quantile code; and the note when shards
//! are missing. (Another alphabet and another encoding kind are in
//! `tests/hostile/files.rs`.) Every refusal is exit 2, one line, nothing
//! written.

use super::{refused, s};
use crate::common::{fixture, ok};
use diffeolab::state_file::StateFile;
use std::path::{Path, PathBuf};

const SHORT: &str = "duration_s=60";

/// `run small.toml --set SHORT` (plus `extra`) with `--state NAME.npz`.
fn state(dir: &Path, exp: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let st = dir.join(format!("{name}.npz"));
    let out = dir.join(name);
    let mut args = vec!["run", s(exp), "--quiet", "--set", SHORT];
    args.extend(extra);
    args.extend(["--state", s(&st), "--out", s(&out)]);
    ok(&args);
    st
}

/// A copy of state `from` changed by `f`.
fn forged(from: &Path, to: &Path, f: impl FnOnce(&mut StateFile)) -> PathBuf {
    let mut st = StateFile::read(from).unwrap();
    f(&mut st);
    st.write(to).unwrap();
    to.to_path_buf()
}

/// `merge STATES… --out m` is refused naming `names`, and writes nothing.
fn merge_refused(dir: &Path, states: &[&Path], names: &[&str]) -> String {
    let out = dir.join("m");
    let mut args = vec!["merge"];
    args.extend(states.iter().map(|p| s(p)));
    args.extend(["--out", s(&out), "--quiet"]);
    let line = refused(&args, names);
    assert!(!out.exists(), "nothing written on refusal");
    line
}

#[test]
fn merge_refuses_other_overrides_texts_and_windows() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let small = fixture("small.toml");
    let a = state(d, &small, "a", &[]);
    // the same experiment and seed, another --set
    let b = state(d, &small, "b", &["--set", "learner.still_preference=0.02"]);
    merge_refused(
        d,
        &[&a, &b],
        &[
            "a.npz",
            "b.npz",
            "differ in --set overrides",
            "learner.still_preference=0.02",
        ],
    );
    // the same settings, another experiment text (a changed description)
    for f in ["small.toml", "small-scenario.toml"] {
        std::fs::copy(fixture(f), d.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(d.join("small.toml")).unwrap();
    std::fs::write(
        d.join("small.toml"),
        text.replace("for the test suite", "for the test suite, edited"),
    )
    .unwrap();
    let c = state(d, &d.join("small.toml"), "c", &[]);
    merge_refused(d, &[&a, &c], &["differ in experiment file text"]);
    // a state whose saved experiment has another window than it learned
    let w = forged(&a, &d.join("w.npz"), |f| {
        let text = f.meta["source"]["experiment_text"].as_str().unwrap();
        assert!(text.contains("search_radius_cells = [4, 4]"), "{text}");
        f.meta["source"]["experiment_text"] = text
            .replace(
                "search_radius_cells = [4, 4]",
                "search_radius_cells = [5, 5]",
            )
            .into();
    });
    merge_refused(
        d,
        &[&w],
        &[
            "w.npz",
            "meta.learner.search_radius_cells is [4, 4]",
            "[5, 5]",
        ],
    );
}

#[test]
fn merge_refuses_another_quantile_calibration_and_notes_missing_shards() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let small = fixture("small.toml");
    // 120 s: each of the two shards sees every command
    let q = [
        "--set",
        "duration_s=120",
        "--set",
        "popcode.centres=\"quantiles\"",
        "--set",
        "popcode.calibration_s=20",
        "--quiet",
    ];
    for i in 0..2 {
        let log = d(&format!("s{i}.jsonl"));
        let mut args = vec!["simulate", s(&small), "--shard"];
        let shard = format!("{i}/2");
        args.extend([shard.as_str(), "--out", s(&log)]);
        ok(args.iter().chain(&q));
        let (st, out) = (d(&format!("s{i}.npz")), d(&format!("l{i}")));
        let args = ["learn", s(&small), "--log", s(&log), "--state", s(&st)];
        ok(args.iter().chain(&["--out", s(&out)]).chain(&q));
    }
    // shard 1 alone: merged, with a note naming the missing shard
    let o = crate::common::bin()
        .args(["merge", s(&d("s1.npz")), "--out", s(&d("one")), "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let note: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("note: merging"))
        .collect();
    assert_eq!(
        note,
        [
            "note: merging 1 of 2 shards (missing 0/2): the result is learned on that part of the data"
        ],
        "{err}"
    );
    // both shards: merged; shard 1 with other quantile knots: refused
    ok([
        "merge",
        s(&d("s0.npz")),
        s(&d("s1.npz")),
        "--out",
        s(&d("both")),
        "--quiet",
    ]);
    let other = forged(&d("s1.npz"), &d("other.npz"), |f| {
        let centres = &mut f.meta["encoding"]["popcode"]["centres"];
        let shown = centres.to_string();
        let knots = centres
            .as_object_mut()
            .and_then(|o| o.values_mut().next())
            .and_then(|k| k.as_array_mut())
            .unwrap_or_else(|| panic!("quantile knots: {shown}"));
        let (a, b) = (knots[0].as_f64().unwrap(), knots[1].as_f64().unwrap());
        assert!(a < b, "{a} {b}");
        knots[1] = ((a + b) / 2.0).into();
    });
    merge_refused(
        t.path(),
        &[&d("s0.npz"), &other],
        &["other.npz", "another encoding"],
    );
}
