//! `--out` never deletes or overwrites what diffeolab did not write, and a
//! second writer of the same output fails at once.

mod common;
use common::{bin, fixture};
use std::path::Path;
use std::process::Output;

fn run_in(cwd: &Path, args: &[&str]) -> Output {
    bin().current_dir(cwd).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn small() -> String {
    fixture("small.toml").to_str().unwrap().to_string()
}

/// A directory with a sentinel file in it and one beside it.
fn sandbox() -> (tempfile::TempDir, std::path::PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let work = d.path().join("work");
    std::fs::create_dir(&work).unwrap();
    std::fs::write(work.join("sentinel.txt"), "mine").unwrap();
    std::fs::write(d.path().join("beside.txt"), "mine too").unwrap();
    (d, work)
}

fn sentinels_survive(d: &Path) {
    assert_eq!(
        std::fs::read_to_string(d.join("work/sentinel.txt")).unwrap(),
        "mine"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("beside.txt")).unwrap(),
        "mine too"
    );
}

#[test]
fn current_directory_its_ancestors_and_user_directories_are_refused_before_work() {
    let (d, work) = sandbox();
    for (out, says) in [
        (".", "is the current directory"),
        ("./", "is the current directory"),
        ("..", "contains the current directory"),
        // `--out /` is refused by its path alone: a unit test of
        // experiment::outdir, never given to the real binary
        (work.to_str().unwrap(), "is the current directory"),
        ("sentinel.txt", "is a file"),
    ] {
        for cmd in ["run", "predict", "sweep"] {
            let mut args = vec![cmd, "--quiet", "--out", out];
            let s = small();
            let sweep = fixture("small-sweep.toml").to_str().unwrap().to_string();
            args.insert(1, if cmd == "sweep" { &sweep } else { &s });
            if cmd == "predict" {
                args.extend(["--commands", "0,1"]);
            }
            let o = run_in(&work, &args);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{cmd} --out {out}: {}",
                stderr(&o)
            );
            assert!(
                stderr(&o).contains(says),
                "{cmd} --out {out}: {}",
                stderr(&o)
            );
            assert!(!stderr(&o).contains("learning"), "refused after work");
            sentinels_survive(d.path());
        }
    }
    // A directory of the user's, beside the current one.
    let o = run_in(&work, &["run", &small(), "--quiet", "--out", ".."]);
    assert_eq!(o.status.code(), Some(2));
    sentinels_survive(d.path());
}

#[test]
fn a_foreign_file_in_an_old_output_is_never_touched() {
    let (d, work) = sandbox();
    let o = run_in(&work, &["run", &small(), "--quiet", "--out", "res"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(work.join("res/.diffeolab-output.json").is_file());
    // Replacing its own output is fine, and leaves nothing beside it.
    let o = run_in(
        &work,
        &["run", &small(), "--quiet", "--out", "res", "--seed", "4"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let names = common::names_in(&work);
    assert_eq!(
        names,
        ["res", "sentinel.txt"],
        "leftovers beside the output"
    );
    for foreign in ["notes.md", "plots/mine.png"] {
        std::fs::write(work.join("res").join(foreign), "user's").unwrap();
        let o = run_in(&work, &["run", &small(), "--quiet", "--out", "res"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(foreign), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(work.join("res").join(foreign)).unwrap(),
            "user's"
        );
        std::fs::remove_file(work.join("res").join(foreign)).unwrap();
    }
    // An output of another command is not replaced by this one.
    let o = run_in(
        &work,
        &[
            "predict",
            &small(),
            "--commands",
            "0,1",
            "--quiet",
            "--out",
            "res",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("diffeolab run"), "{}", stderr(&o));
    // A non-empty directory that is no output at all.
    std::fs::create_dir(work.join("mine")).unwrap();
    std::fs::write(work.join("mine/a.txt"), "x").unwrap();
    let o = run_in(&work, &["run", &small(), "--quiet", "--out", "mine"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(work.join("mine/a.txt").is_file());
    sentinels_survive(d.path());
}

#[test]
fn a_second_writer_fails_at_once_and_the_first_result_is_whole() {
    let (d, work) = sandbox();
    // A finished first result, then a writer that holds its lock (this test,
    // with the record a live diffeolab writer leaves), then a second writer.
    let first = run_in(
        &work,
        &["run", &small(), "--quiet", "--out", "res", "--seed", "1"],
    );
    assert!(first.status.success(), "{}", stderr(&first));
    let lock = work.join(".res.lock");
    assert!(!lock.exists(), "the lock is removed when the writer ends");
    let held = std::fs::File::create(&lock).unwrap();
    std::fs::write(
        &lock,
        format!(
            "{{\"diffeolab_lock\": 1, \"pid\": {}, \"partial\": \".res.partial-{}\"}}\n",
            std::process::id(),
            std::process::id()
        ),
    )
    .unwrap();
    held.lock().unwrap();
    let o = run_in(
        &work,
        &["run", &small(), "--quiet", "--out", "res", "--seed", "2"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("another diffeolab process"), "{e}");
    assert!(e.contains(".res.lock"), "{e}");
    assert_eq!(common::summary(&work.join("res")).seed, 1);
    assert!(
        std::fs::read_to_string(work.join("res/report.md"))
            .unwrap()
            .contains("Seed 1")
    );
    // Released (this process is alive, so its record is not cleaned as a
    // dead writer's): the next writer runs.
    held.unlock().unwrap();
    drop(held);
    let o = run_in(
        &work,
        &["run", &small(), "--quiet", "--out", "res", "--seed", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(common::summary(&work.join("res")).seed, 2);
    sentinels_survive(d.path());
}

#[test]
fn simulate_does_not_overwrite_a_file_it_did_not_write() {
    let (d, work) = sandbox();
    let o = run_in(
        &work,
        &["simulate", &small(), "--quiet", "--out", "sentinel.txt"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a diffeolab log"), "{}", stderr(&o));
    let o = run_in(&work, &["simulate", &small(), "--quiet", "--out", "."]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    for _ in 0..2 {
        let o = run_in(
            &work,
            &["simulate", &small(), "--quiet", "--out", "a.jsonl"],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = run_in(
        &work,
        &[
            "learn",
            &small(),
            "--log",
            "a.jsonl",
            "--quiet",
            "--out",
            ".",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let names = common::names_in(&work);
    assert_eq!(names, ["a.jsonl", "sentinel.txt"]);
    sentinels_survive(d.path());
}

#[test]
fn a_late_error_leaves_no_partial_directory() {
    let (d, work) = sandbox();
    // The held-out frame is checked after the output is prepared.
    let o = run_in(
        &work,
        &[
            "predict",
            &small(),
            "--commands",
            "0,1",
            "--frame",
            "999999999",
            "--quiet",
            "--out",
            "p",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let names = common::names_in(&work);
    assert_eq!(names, ["sentinel.txt"]);
    sentinels_survive(d.path());
}

/// `--check`: a result that misses its expected structure is still written
/// whole, and `run` exits 3 (0 is a match, 2 an error). `sweep --check`
/// exits 3 only for a nuisance that changes the structure, not for a base
/// that misses its expectation (README, Sweeps): the variants are judged
/// against what the base found.
#[test]
fn check_exits_3_on_a_missed_structure_and_writes_the_result() {
    let (d, work) = sandbox();
    // small.toml finds the still command null: expecting none is a miss
    let miss = "expected.null_commands=[]";
    let o = run_in(
        &work,
        &[
            "run",
            &small(),
            "--quiet",
            "--check",
            "--set",
            miss,
            "--out",
            "r",
        ],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let s = common::summary(&work.join("r"));
    assert!(!s.matches_expected);
    // without --check the same run succeeds
    let o = run_in(
        &work,
        &["run", &small(), "--quiet", "--set", miss, "--out", "r"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let sweep_file = fixture("small-sweep.toml").to_str().unwrap().to_string();
    let o = run_in(
        &work,
        &[
            "sweep",
            &sweep_file,
            "--quiet",
            "--check",
            "--set",
            miss,
            "--out",
            "s",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let sw = common::sweep_summary(&work.join("s"));
    assert!(!sw.base.matches_expected && sw.all_nuisances_preserved);
    sentinels_survive(d.path());
}

/// A rerun that fails after its output was prepared leaves the old output
/// exactly as it was; a rerun that succeeds replaces it.
#[test]
fn a_failed_rerun_keeps_the_old_output_and_a_good_one_replaces_it() {
    let (d, work) = sandbox();
    let predict = |frame: &str| {
        run_in(
            &work,
            &[
                "predict",
                &small(),
                "--commands",
                "0,1",
                "--frame",
                frame,
                "--quiet",
                "--out",
                "p",
            ],
        )
    };
    let o = predict("100");
    assert!(o.status.success(), "{}", stderr(&o));
    let files = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v = vec![];
        for name in common::names_in(dir) {
            let p = dir.join(&name);
            if p.is_file() {
                v.push((name, std::fs::read(&p).unwrap()));
            }
        }
        v
    };
    let before = files(&work.join("p"));
    assert!(before.iter().any(|(n, _)| n == "prediction.json"));
    // the held-out frame is checked after the output is prepared
    let o = predict("999999999");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(files(&work.join("p")), before, "the old output is intact");
    assert_eq!(common::names_in(&work), ["p", "sentinel.txt"]);
    // a good rerun with another frame replaces it
    let o = predict("120");
    assert!(o.status.success(), "{}", stderr(&o));
    let after = files(&work.join("p"));
    let json = |v: &[(String, Vec<u8>)]| {
        v.iter()
            .find(|(n, _)| n == "prediction.json")
            .unwrap()
            .1
            .clone()
    };
    assert_ne!(json(&after), json(&before), "replaced");
    assert_eq!(common::names_in(&work), ["p", "sentinel.txt"]);
    sentinels_survive(d.path());
}

/// A `simulate` killed half-way (SIGKILL: nothing can clean up) leaves the
/// log it replaces exactly as it was, and the next `simulate` of the same
/// path succeeds.
#[test]
fn an_interrupted_simulate_leaves_the_old_log() {
    let (d, work) = sandbox();
    let o = run_in(
        &work,
        &["simulate", &small(), "--quiet", "--out", "a.jsonl"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let old = std::fs::read(work.join("a.jsonl")).unwrap();
    let mut child = bin()
        .current_dir(&work)
        .args([
            "simulate",
            &small(),
            "--quiet",
            "--seed",
            "9",
            "--set",
            "duration_s=100000",
            "--out",
            "a.jsonl",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait until it is writing (its hidden partial file appears), then kill it
    let t0 = std::time::Instant::now();
    while common::names_in(&work).len() <= 2 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "still running when killed"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read(work.join("a.jsonl")).unwrap(),
        old,
        "the old log is intact"
    );
    let o = run_in(
        &work,
        &[
            "simulate",
            &small(),
            "--quiet",
            "--seed",
            "4",
            "--out",
            "a.jsonl",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_ne!(std::fs::read(work.join("a.jsonl")).unwrap(), old);
    sentinels_survive(d.path());
}
