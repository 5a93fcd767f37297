//! Continuous-command runs (`learner.commands = "continuous"`) end to end:
//! the shard contract (`simulate --shard` + `learn --state` per shard and
//! `merge` give the bytes of `run --shards N`), what `merge` refuses, and
//! the one-line `timings` of summary.json.

mod common;
use common::{bin, fixture, ok};
use dds_io::npz::{Array, Values};
use diffeolab::state_file::StateFile;
use std::path::{Path, PathBuf};

const EXPERIMENT: &str = "small-continuous.toml";

/// Files whose bytes the contract fixes.
const SAME: [&str; 4] = ["model.npz", "fields.npz", "summary.json", "state.npz"];

fn same(a: &Path, b: &Path) {
    let (x, y) = (common::result_bytes(a), common::result_bytes(b));
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

fn args(v: &[&str], set: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    a.push("--quiet".into());
    for s in set {
        a.extend(["--set".to_string(), s.to_string()]);
    }
    a
}

/// The states of the `n` shards of the experiment (with `set`), each
/// simulated and learned on its own, in `d`.
fn shard_states(d: &Path, n: u64, set: &[&str]) -> Vec<PathBuf> {
    let e = fixture(EXPERIMENT);
    let e = e.to_str().unwrap();
    (0..n)
        .map(|i| {
            let log = d.join(format!("s{i}.jsonl"));
            let st = d.join(format!("st{i}.npz"));
            let shard = format!("{i}/{n}");
            let l = log.to_str().unwrap();
            ok(args(&["simulate", e, "--shard", &shard, "--out", l], set));
            let out = d.join(format!("l{i}"));
            ok(args(
                &[
                    "learn",
                    e,
                    "--log",
                    l,
                    "--state",
                    st.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                ],
                set,
            ));
            st
        })
        .collect()
}

/// `run --shards n --state` against the shards learned apart and merged
/// (in reverse order, on one thread): the same bytes.
fn contract(n: u64, set: &[&str]) {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let e = fixture(EXPERIMENT);
    let run = d.join("run");
    let shards = n.to_string();
    ok(args(
        &[
            "run",
            e.to_str().unwrap(),
            "--shards",
            &shards,
            "--state",
            d.join("run-state.npz").to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ],
        set,
    ));
    let states = shard_states(d, n, set);
    let merged = d.join("merged");
    let mut m = vec!["merge".to_string()];
    m.extend(states.iter().rev().map(|p| p.display().to_string()));
    m.extend([
        "--out".into(),
        merged.display().to_string(),
        "--quiet".into(),
    ]);
    let st = bin()
        .env("RAYON_NUM_THREADS", "1")
        .args(&m)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in SAME {
        let ours = if f == "state.npz" {
            d.join("run-state.npz")
        } else {
            run.join(f)
        };
        same(&ours, &merged.join(f));
    }
    added_by_hand(&states, &merged.join("state.npz"));
}

fn extra(p: &Path, name: &str) -> Array {
    let all = diffeolab::experiment::continuous::state::read_extra(p).unwrap();
    all.into_iter()
        .find(|a| a.name == name)
        .unwrap_or_else(|| panic!("{}: no {name}", p.display()))
}

/// The merged state's counts and fixed-point command sums are exactly the
/// shards' added here (not by the merge's own fold); its sums too (the
/// 8-bit learner's exactly, the f32 sums within their rounding).
fn added_by_hand(shards: &[PathBuf], merged: &Path) {
    use dds::learn::Sums;
    let whole = StateFile::read(merged).unwrap();
    let parts: Vec<StateFile> = shards.iter().map(|p| StateFile::read(p).unwrap()).collect();
    let counts: Vec<u64> = (0..whole.state.forward().counts.len())
        .map(|j| parts.iter().map(|p| p.state.forward().counts[j]).sum())
        .collect();
    assert_eq!(whole.state.forward().counts, counts);
    for name in ["command_sums", "sign_command_sums", "sign_counts"] {
        let add = |a: &Array| match &a.values {
            Values::I64(v) => v.iter().map(|&x| x as i128).collect::<Vec<_>>(),
            Values::U64(v) => v.iter().map(|&x| x as i128).collect(),
            _ => panic!("{name}: dtype"),
        };
        let total = add(&extra(merged, name));
        let mut sum = vec![0i128; total.len()];
        for p in shards {
            for (s, x) in sum.iter_mut().zip(add(&extra(p, name))) {
                *s += x;
            }
        }
        assert_eq!(total, sum, "{name}");
    }
    match &whole.state.forward().sums {
        Sums::U8(t) => {
            for (i, &v) in t.iter().enumerate() {
                let s: u64 = parts
                    .iter()
                    .map(|p| match &p.state.forward().sums {
                        Sums::U8(s) => s[i],
                        Sums::F32(_) => panic!("mixed"),
                    })
                    .sum();
                assert_eq!(v, s, "sum {i}");
            }
        }
        Sums::F32(t) => {
            for (i, &v) in t.iter().enumerate() {
                let s: f64 = parts
                    .iter()
                    .map(|p| match &p.state.forward().sums {
                        Sums::F32(s) => s[i] as f64,
                        Sums::U8(_) => panic!("mixed"),
                    })
                    .sum();
                assert!((v as f64 - s).abs() <= 1e-5 * s.abs().max(1.0), "sum {i}");
            }
        }
    }
}

#[test]
fn continuous_shards_merge_to_the_run_in_shards_byte_for_byte() {
    for n in [1, 2, 3] {
        contract(n, &[]);
    }
    contract(2, &["learner.images=\"u8\""]);
}

fn refused(a: &[String]) -> String {
    let st = bin().args(a).output().unwrap();
    assert_eq!(st.status.code(), Some(2), "{a:?}");
    String::from_utf8_lossy(&st.stderr).to_string()
}

#[test]
fn merge_refuses_a_discrete_state_and_another_command_space() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let states = shard_states(d, 2, &[]);
    let discrete = d.join("discrete.npz");
    ok(args(
        &[
            "run",
            fixture("small.toml").to_str().unwrap(),
            "--set",
            "duration_s=60",
            "--state",
            discrete.to_str().unwrap(),
            "--out",
            d.join("dr").to_str().unwrap(),
        ],
        &[],
    ));
    let merge = |a: &Path, b: &Path| {
        let v: Vec<String> = ["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out"]
            .iter()
            .map(|s| s.to_string())
            .chain([d.join("m").display().to_string()])
            .collect();
        refused(&v)
    };
    let e = merge(&states[0], &discrete);
    assert!(
        e.contains("discrete.npz") && e.contains("continuous") && e.contains("discrete learner"),
        "{e}"
    );
    let other = tempfile::tempdir().unwrap();
    let bins = shard_states(other.path(), 2, &["learner.command_bins=[5, 5]"]);
    let e = merge(&states[0], &bins[1]);
    assert!(
        e.contains("st1.npz") && e.contains("command_bins [3, 3] vs [5, 5]"),
        "{e}"
    );
}

#[test]
fn a_continuous_summary_has_its_timings_on_one_line() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("r");
    ok(args(
        &[
            "run",
            fixture(EXPERIMENT).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    ));
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        text.starts_with("{\n  \"timings\": {\"reproducible\":false,"),
        "{}",
        &text[..80]
    );
    let rest = diffeolab::experiment::stages::without_timings(&text);
    assert!(!rest.contains("timings"), "{rest}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["timings"]["learn_s"].is_number());
    assert_eq!(v["commands_kind"], "continuous");
}
