//! The shard contract: `simulate --shard I/N` + `learn --state` per shard,
//! then `merge` in any order, gives byte-identical `model.npz`, tables,
//! `summary.json` and state to `run --shards N`; and what `merge` refuses.

mod common;
use common::{bin, fixture, ok};
use std::path::Path;

/// Files whose bytes the contract fixes.
const SAME: [&str; 4] = [
    "model.npz",
    "distance.csv",
    "anti_distance.csv",
    "summary.json",
];

fn same(a: &Path, b: &Path) {
    let (x, y) = (common::result_bytes(a), common::result_bytes(b));
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

/// Check the contract for `experiment` (with `set`) at `seed` in `n` shards.
fn contract(experiment: &str, set: &[&str], seed: u64, n: u64) {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let e = fixture(experiment);
    let seed = seed.to_string();
    let mut common: Vec<String> = vec!["--seed".into(), seed.clone(), "--quiet".into()];
    for s in set {
        common.extend(["--set".to_string(), s.to_string()]);
    }
    let with = |args: &[&str]| {
        let mut v: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        v.extend(common.iter().cloned());
        v
    };
    let whole = d.join("whole.npz");
    let shards = n.to_string();
    ok(with(&[
        "run",
        e.to_str().unwrap(),
        "--shards",
        &shards,
        "--state",
        whole.to_str().unwrap(),
        "--out",
        d.join("run").to_str().unwrap(),
    ]));
    let mut states = Vec::new();
    for i in 0..n {
        let log = d.join(format!("s{i}.jsonl"));
        let st = d.join(format!("st{i}.npz"));
        let shard = format!("{i}/{n}");
        ok(with(&[
            "simulate",
            e.to_str().unwrap(),
            "--shard",
            &shard,
            "--out",
            log.to_str().unwrap(),
        ]));
        let out = d.join(format!("l{i}"));
        let learn = [
            "learn",
            e.to_str().unwrap(),
            "--log",
            log.to_str().unwrap(),
            "--state",
            st.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        let mut args: Vec<String> = learn.iter().map(|s| s.to_string()).collect();
        args.push("--quiet".into());
        for s in set {
            args.extend(["--set".to_string(), s.to_string()]);
        }
        ok(args);
        states.push(st);
    }
    // merge in reverse order, and (for three) in a shuffled one
    let mut orders = vec![states.iter().rev().cloned().collect::<Vec<_>>()];
    if n == 3 {
        orders.push(vec![
            states[1].clone(),
            states[2].clone(),
            states[0].clone(),
        ]);
    }
    for (k, order) in orders.iter().enumerate() {
        let out = d.join(format!("merged{k}"));
        let mut args = vec!["merge".to_string()];
        args.extend(order.iter().map(|p| p.display().to_string()));
        args.extend(["--out".into(), out.display().to_string(), "--quiet".into()]);
        ok(args);
        for f in SAME {
            same(&d.join("run").join(f), &out.join(f));
        }
        same(&whole, &out.join("state.npz"));
    }
    // the merged statistics are the shards' added here, cell by cell, not
    // by `shards::fold` (which `run --shards` and `merge` share)
    added_by_hand(&states, &whole);
    // each shard starts elsewhere (its own start, policy and noise streams)
    let first_frame = |i: u64| {
        let text = std::fs::read_to_string(d.join(format!("s{i}.jsonl"))).unwrap();
        text.lines().nth(1).unwrap().to_string()
    };
    assert_ne!(first_frame(0), first_frame(1));
    // a shard alone is not the whole
    assert_ne!(
        std::fs::read(&states[0]).unwrap(),
        std::fs::read(&whole).unwrap()
    );
}

/// The sums and counts of `whole` equal those of `shards` added in shard
/// order (exactly for the 8-bit learner's integers; for f32 within the
/// rounding of a different order of additions).
fn added_by_hand(shards: &[std::path::PathBuf], whole: &Path) {
    use dds::learn::Sums;
    use diffeolab::state_file::StateFile;
    let read = |p: &Path| StateFile::read(p).unwrap().state;
    let w = read(whole);
    let parts: Vec<_> = shards.iter().map(|p| read(p)).collect();
    let stats = |s: &dds::learn::LearnerState| {
        let mut v = vec![s.forward().clone()];
        v.extend(s.inverse().cloned());
        v
    };
    for (k, total) in stats(&w).iter().enumerate() {
        let part: Vec<_> = parts.iter().map(|p| stats(p)[k].clone()).collect();
        let counts: Vec<u64> = (0..total.counts.len())
            .map(|j| part.iter().map(|p| p.counts[j]).sum())
            .collect();
        assert_eq!(total.counts, counts, "statistics {k}: counts");
        assert!(
            part.iter().all(|p| p.counts != total.counts),
            "a shard is not the whole"
        );
        match &total.sums {
            Sums::U8(t) => {
                for (i, &v) in t.iter().enumerate() {
                    let sum: u64 = part
                        .iter()
                        .map(|p| match &p.sums {
                            Sums::U8(s) => s[i],
                            Sums::F32(_) => panic!("mixed learners"),
                        })
                        .sum();
                    assert_eq!(v, sum, "statistics {k}: sum {i}");
                }
            }
            Sums::F32(t) => {
                for (i, &v) in t.iter().enumerate() {
                    let sum: f64 = part
                        .iter()
                        .map(|p| match &p.sums {
                            Sums::F32(s) => s[i] as f64,
                            Sums::U8(_) => panic!("mixed learners"),
                        })
                        .sum();
                    assert!(
                        (v as f64 - sum).abs() <= 1e-5 * sum.abs().max(1.0),
                        "statistics {k}: sum {i}: {v} vs {sum}"
                    );
                }
            }
        }
    }
}

const SHORT: &str = "duration_s=300";
const U8: &str = "learner.images=\"u8\"";

#[test]
fn unicycle_shards_merge_to_the_whole_run_byte_for_byte() {
    for seed in [5, 6] {
        for n in [2, 3] {
            contract("small.toml", &[SHORT], seed, n);
            contract("small.toml", &[SHORT, U8], seed, n);
        }
    }
}

#[test]
fn differential_drive_shards_merge_to_the_whole_run_byte_for_byte() {
    for seed in [7, 8] {
        for n in [2, 3] {
            contract("small-diff-drive.toml", &[SHORT], seed, n);
            contract("small-diff-drive.toml", &[SHORT, U8], seed, n);
        }
    }
}

/// The car-like pipeline finds its expected structure end to end (`run
/// --check` exits 0): the robot cannot turn in place, so its three
/// steering commands at zero speed are null and one redundant group, and
/// its reversible pairs keep the steering. Two shards merge to the whole
/// run. At the fixture's seed (deterministic; when it was written it also
/// passed at seeds 2, 3, 5, 6, 7 and missed at seed 1). The
/// differential-drive fixture is a shard fixture only: in 600 s it misses
/// its straight and spinning pairs (their best reverser is "nothing").
#[test]
fn car_like_finds_its_structure_and_its_shards_merge() {
    let t = tempfile::tempdir().unwrap();
    let st = bin()
        .args([
            "run",
            fixture("small-car-like.toml").to_str().unwrap(),
            "--quiet",
            "--check",
            "--out",
        ])
        .arg(t.path().join("r"))
        .output()
        .unwrap();
    assert_eq!(
        st.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let s = common::summary(&t.path().join("r"));
    assert_eq!(s.structure.null_commands.len(), 3);
    assert_eq!(s.structure.redundant_groups.len(), 1);
    assert_eq!(s.structure.reversible_pairs.len(), 3);
    contract("small-car-like.toml", &[SHORT], 4, 2);
}

#[test]
fn shards_of_a_quantile_code_share_shard_zeros_calibration() {
    let q = [
        SHORT,
        "popcode.centres=\"quantiles\"",
        "popcode.calibration_s=20",
    ];
    contract("small.toml", &q, 9, 3);
}

fn err(args: &[&str]) -> String {
    let st = bin().args(args).output().unwrap();
    assert_eq!(st.status.code(), Some(2), "{args:?}");
    String::from_utf8_lossy(&st.stderr).to_string()
}

#[test]
fn merge_refuses_states_of_other_experiments_twice_given_shards_and_models() {
    let t = tempfile::tempdir().unwrap();
    let d = |s: &str| t.path().join(s).display().to_string();
    let e = fixture("small.toml").display().to_string();
    let short = ["--set", SHORT, "--quiet"];
    let run = |args: &[&str]| ok(args.iter().chain(&short));
    run(&[
        "run",
        &e,
        "--shards",
        "2",
        "--state",
        &d("a.npz"),
        "--out",
        &d("a"),
    ]);
    run(&[
        "run",
        &e,
        "--seed",
        "11",
        "--state",
        &d("b.npz"),
        "--out",
        &d("b"),
    ]);
    run(&["simulate", &e, "--shard", "0/2", "--out", &d("s0.jsonl")]);
    run(&[
        "learn",
        &e,
        "--log",
        &d("s0.jsonl"),
        "--state",
        &d("s0.npz"),
        "--out",
        &d("l0"),
    ]);
    let m = err(&["merge", &d("a.npz"), &d("b.npz"), "--out", &d("m")]);
    assert!(m.contains("seed"), "{m}");
    let m = err(&["merge", &d("s0.npz"), &d("s0.npz"), "--out", &d("m")]);
    assert!(m.contains("shard 0/2") && m.contains("once"), "{m}");
    let m = err(&["merge", &d("s0.npz"), &d("a/model.npz"), "--out", &d("m")]);
    assert!(m.contains("not a learner state"), "{m}");
    let (log, l8, st8) = (d("s0.jsonl"), d("l8"), d("s8.npz"));
    let args = ["learn", &e, "--log", &log, "--out", &l8, "--state", &st8];
    ok(args.iter().chain(&short).chain(&["--set", U8]));
    let m = err(&["merge", &d("s0.npz"), &st8, "--out", &d("m")]);
    assert!(m.contains("experiment") || m.contains("images"), "{m}");
    assert!(!Path::new(&d("m")).exists(), "nothing written on refusal");
    // --state will not overwrite a file that is not a state
    std::fs::write(d("notes.txt"), "mine").unwrap();
    let m = err(&[
        "run",
        &e,
        "--set",
        SHORT,
        "--state",
        &d("notes.txt"),
        "--out",
        &d("c"),
    ]);
    assert!(
        m.contains("--state") && m.contains("not a diffeolab learner state"),
        "{m}"
    );
    assert_eq!(std::fs::read_to_string(d("notes.txt")).unwrap(), "mine");
}

#[test]
fn bad_shard_flags_are_refused_naming_the_valid_form() {
    let e = fixture("small.toml").display().to_string();
    for bad in ["3/3", "a/b", "0/0", "1/4097", "-1/2", "2"] {
        let m = err(&[
            "simulate",
            &e,
            "--shard",
            bad,
            "--out",
            "/nonexistent/x.jsonl",
        ]);
        assert!(m.contains("I/N") && m.contains(bad), "{bad}: {m}");
    }
    for bad in ["0", "4097", "x"] {
        let m = err(&["run", &e, "--shards", bad, "--out", "/nonexistent/x"]);
        assert!(m.contains("--shards"), "{bad}: {m}");
    }
}
