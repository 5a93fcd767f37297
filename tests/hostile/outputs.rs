//! Hostile output paths (issue 32, data loss): an output never replaces a
//! directory diffeolab did not write, nor one another command wrote, nor
//! an input; nested outputs are carried over; hidden names beside an
//! output that are not diffeolab's are left alone. Every case checks its
//! exit status exactly and that every user file is byte-identical after.

use crate::common::{bin, fixture};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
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

/// A quick run of the small fixture.
const SHORT: &str = "duration_s=60";

/// Every file under `dir` (hidden ones too) with its bytes; symbolic links
/// by their target.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            let t = e.file_type().unwrap();
            if t.is_symlink() {
                let to = std::fs::read_link(&p).unwrap();
                out.insert(rel, to.to_string_lossy().as_bytes().to_vec());
            } else if t.is_dir() {
                out.insert(rel, b"<dir>".to_vec());
                walk(root, &p, out);
            } else {
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut m = BTreeMap::new();
    walk(dir, dir, &mut m);
    m
}

/// Assert exit status `code` and a message containing each of `says`.
fn expect(o: &Output, code: i32, says: &[&str], what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{what}: {e}");
    for s in says {
        assert!(e.contains(s), "{what}: the message does not say `{s}`: {e}");
    }
    assert!(!e.contains("panicked"), "{what}: {e}");
}

fn write(p: &Path, text: &str) {
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

/// Item 1: a non-empty directory without the marker is the user's, for
/// every command with an `--out` directory; an empty one may be used.
#[test]
fn a_directory_without_the_marker_is_refused_by_every_command() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let sweep = fixture("small-sweep.toml").to_str().unwrap().to_string();
    let s = small();
    let commands: Vec<(&str, Vec<&str>)> = vec![
        ("run", vec!["run", &s, "--quiet"]),
        (
            "predict",
            vec!["predict", &s, "--commands", "1,0", "--quiet"],
        ),
        ("sweep", vec!["sweep", &sweep, "--quiet"]),
        ("merge", vec!["merge", "st0.npz", "st1.npz"]),
        ("analyse", vec!["analyse", "model.npz"]),
        (
            "fit",
            vec!["fit", "--frames", "f.npy", "--commands", "c.csv"],
        ),
        ("plan", vec!["plan", &s, "--quiet"]),
        (
            "curve",
            vec![
                "curve",
                &s,
                "--durations",
                "30,60",
                "--seeds",
                "1",
                "--quiet",
            ],
        ),
    ];
    // what a user may have, and the file the message must name
    let contents: [(&[&str], &str); 5] = [
        (&["summary.json", "report.md"], "report.md"),
        (&["plots/distance.png"], "plots/distance.png"),
        (&["sub/notes/a.txt"], "sub/notes/a.txt"),
        (&["prediction.json", "prediction.png"], "prediction.json"),
        (&["sweep.json", "sweep.md"], "sweep.json"),
    ];
    for (k, (files, named)) in contents.iter().enumerate() {
        let out = w.join(format!("out{k}"));
        for f in *files {
            write(&out.join(f), "mine");
        }
        let before = snapshot(w);
        for (cmd, args) in &commands {
            let mut args = args.clone();
            let o = out.to_str().unwrap();
            args.extend(["--out", o]);
            let r = run_in(w, &args);
            expect(
                &r,
                2,
                &[named, ".diffeolab-output.json"],
                &format!("{cmd} into {files:?}"),
            );
            assert_eq!(
                snapshot(w),
                before,
                "{cmd} into {files:?}: a user file changed"
            );
        }
    }
    // an empty directory may be used
    std::fs::create_dir(w.join("empty")).unwrap();
    let r = run_in(
        w,
        &["run", &small(), "--quiet", "--set", SHORT, "--out", "empty"],
    );
    expect(&r, 0, &[], "run into an empty directory");
    assert!(w.join("empty/.diffeolab-output.json").is_file());
}

/// Item 2: `merge` writes its own kind of output; `run` does not replace
/// it (nor the reverse), and the merged state survives byte for byte.
#[test]
fn a_merged_output_is_not_replaced_by_a_run() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let r = run_in(
        w,
        &[
            "run", &s, "--quiet", "--set", SHORT, "--state", "st0.npz", "--out", "r",
        ],
    );
    expect(&r, 0, &[], "run with a state");
    let r = run_in(w, &["merge", "st0.npz", "--quiet", "--out", "M"]);
    expect(&r, 0, &[], "merge");
    assert!(w.join("M/state.npz").is_file());
    let before = snapshot(w);
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "M"]);
    expect(
        &r,
        2,
        &["M", "written by `diffeolab merge`"],
        "run over a merge",
    );
    assert_eq!(snapshot(w), before);
    let r = run_in(w, &["merge", "st0.npz", "--quiet", "--out", "r"]);
    expect(&r, 2, &["written by `diffeolab run`"], "merge over a run");
    assert_eq!(snapshot(w), before);
    // its own kind replaces it
    let r = run_in(w, &["merge", "st0.npz", "--quiet", "--out", "M"]);
    expect(&r, 0, &[], "merge again");
}

/// Item 3: nested outputs (with a marker of their own) are carried over
/// when the output around them is replaced, byte for byte.
#[test]
fn nested_outputs_survive_a_rerun_of_the_output_around_them() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "R"]);
    expect(&r, 0, &[], "run");
    let r = run_in(
        w,
        &[
            "predict",
            &s,
            "--quiet",
            "--set",
            SHORT,
            "--commands",
            "1,0",
            "--out",
            "R/predict",
        ],
    );
    expect(&r, 0, &[], "predict");
    let r = run_in(w, &["analyse", "R/model.npz"]);
    expect(&r, 0, &[], "analyse (default R/analyse)");
    let r = run_in(w, &["analyse", "R/model.npz", "--out", "R/deep/er/analyse"]);
    expect(&r, 0, &[], "analyse deeper");
    let nested = |w: &Path| {
        let mut m = BTreeMap::new();
        for n in ["predict", "analyse", "deep/er/analyse"] {
            for (k, v) in snapshot(&w.join("R").join(n)) {
                m.insert(Path::new(n).join(k), v);
            }
        }
        m
    };
    let before = nested(w);
    assert!(!before.is_empty());
    let r = run_in(
        w,
        &[
            "run", &s, "--quiet", "--set", SHORT, "--seed", "5", "--out", "R",
        ],
    );
    expect(&r, 0, &[], "rerun");
    assert_eq!(nested(w), before, "a nested output changed");
    assert_eq!(
        crate::common::summary(&w.join("R")).seed,
        5,
        "the rerun is in place"
    );
    // the new marker lists only the run's own files
    let marker = std::fs::read_to_string(w.join("R/.diffeolab-output.json")).unwrap();
    assert!(!marker.contains("prediction.json"), "{marker}");
    assert_eq!(crate::common::names_in(w), ["R"], "leftovers beside R");
}

/// Item 3: a nested output that appears while the run around it is still
/// running is carried over when the run commits.
#[test]
fn a_nested_output_written_during_a_rerun_survives_its_commit() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "R"]);
    expect(&r, 0, &[], "run");
    let long = bin()
        .current_dir(w)
        .args([
            "run",
            &s,
            "--quiet",
            "--set",
            "duration_s=1200",
            "--seed",
            "6",
            "--out",
            "R",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait until it writes (its partial directory appears)
    let t = std::time::Instant::now();
    while !crate::common::names_in(w)
        .iter()
        .any(|n| n.starts_with(".R.partial-"))
    {
        assert!(t.elapsed().as_secs() < 60, "the run never started writing");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let r = run_in(w, &["analyse", "R/model.npz", "--out", "R/analyse"]);
    expect(&r, 0, &[], "analyse during the run");
    let running = !crate::common::names_in(w).iter().all(|n| n == "R");
    let before = snapshot(&w.join("R/analyse"));
    let o = long.wait_with_output().unwrap();
    expect(&o, 0, &[], "the long run");
    assert!(
        running,
        "the run finished before analyse: nothing was tested"
    );
    assert_eq!(
        snapshot(&w.join("R/analyse")),
        before,
        "the nested output changed"
    );
    assert_eq!(crate::common::summary(&w.join("R")).seed, 6);
}

/// Item 4: two runs of one name in a combined experiment are refused at
/// the config check, naming both files and the name.
#[test]
fn a_combined_experiment_with_two_runs_of_one_name_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let f = fixture("small.toml");
    let seven = w.join("small7.toml");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("seed = 3", "seed = 7");
    let text = text.replace(
        "small-scenario.toml",
        fixture("small-scenario.toml").to_str().unwrap(),
    );
    std::fs::write(&seven, text).unwrap();
    std::fs::write(
        w.join("both.toml"),
        format!(
            "name = \"both\"\nruns = [\"{}\", \"small7.toml\"]\n",
            f.display()
        ),
    )
    .unwrap();
    let before = snapshot(w);
    let r = run_in(w, &["run", "both.toml", "--quiet", "--out", "o"]);
    expect(
        &r,
        2,
        &["both.toml", "small7.toml", "small.toml", "`small`"],
        "duplicate names",
    );
    assert!(!stderr(&r).contains("learning"), "refused after work");
    assert_eq!(snapshot(w), before);
}

/// Item 5: hidden names beside an output that look like diffeolab's but
/// are the user's are never removed, truncated or written.
#[test]
fn reserved_looking_user_files_beside_an_output_are_kept() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    write(&w.join(".out.partial-backup/keep.txt"), "mine");
    write(&w.join(".out.partial-1"), "mine");
    write(&w.join(".out.partial-4194400/keep.txt"), "mine");
    write(&w.join(".log.jsonl.partial-1"), "mine");
    write(&w.join(".st.npz.partial-7/x"), "mine");
    let before = snapshot(w);
    let r = run_in(
        w,
        &[
            "run", &s, "--quiet", "--set", SHORT, "--out", "out", "--state", "st.npz",
        ],
    );
    expect(&r, 0, &[], "run beside reserved-looking files");
    let r = run_in(
        w,
        &[
            "simulate",
            &s,
            "--quiet",
            "--set",
            SHORT,
            "--out",
            "log.jsonl",
        ],
    );
    expect(&r, 0, &[], "simulate beside reserved-looking files");
    let after = snapshot(w);
    for (k, v) in &before {
        assert_eq!(after.get(k), Some(v), "{} changed", k.display());
    }
    assert!(
        !w.join(".out.lock").exists(),
        "the run's own lock is removed"
    );
    // a lock file of the user's is refused, never truncated or removed
    for (name, args) in [
        (".out.lock", vec!["run", &s, "--quiet", "--out", "out"]),
        (
            ".st.npz.lock",
            vec!["run", &s, "--quiet", "--out", "o2", "--state", "st.npz"],
        ),
        (
            ".log.jsonl.lock",
            vec!["simulate", &s, "--quiet", "--out", "log.jsonl"],
        ),
    ] {
        write(&w.join(name), "mine");
        let before = snapshot(w);
        let r = run_in(w, &args);
        expect(&r, 2, &[name, "not a diffeolab lock"], name);
        assert_eq!(snapshot(w), before, "{name}");
        std::fs::remove_file(w.join(name)).unwrap();
    }
}

/// Item 5: what a dead diffeolab writer left (its lock's record names the
/// partial and the PID) is removed; a live one's is not.
#[test]
fn a_dead_writers_partial_is_removed_and_a_live_ones_is_kept() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let lock = |pid: u32| {
        format!("{{\"diffeolab_lock\":1,\"pid\":{pid},\"partial\":\".out.partial-{pid}\"}}\n")
    };
    // PID 4194400 is above the kernel's limit (4194304): surely dead
    write(&w.join(".out.lock"), &lock(4_194_400));
    write(&w.join(".out.partial-4194400/summary.json"), "half");
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "out"]);
    expect(&r, 0, &[], "run after a dead writer");
    assert_eq!(
        crate::common::names_in(w),
        ["out"],
        "the dead writer's partial stays"
    );
    // a live process (this test) named in an unheld lock: its partial stays
    let me = std::process::id();
    write(&w.join(".out.lock"), &lock(me));
    write(&w.join(&format!(".out.partial-{me}/keep")), "live");
    let before = snapshot(&w.join(format!(".out.partial-{me}")));
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "out"]);
    expect(&r, 0, &[], "run beside a live writer's partial");
    assert_eq!(snapshot(&w.join(format!(".out.partial-{me}"))), before);
}

/// Item 5 (and `tests/output_safety.rs`): a lock held by another process
/// refuses a second writer at once, naming the lock.
#[test]
fn a_held_lock_refuses_a_second_writer() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let p = w.join(".out.lock");
    write(
        &p,
        "{\"diffeolab_lock\":1,\"pid\":1,\"partial\":\".out.partial-1\"}\n",
    );
    let f = std::fs::File::open(&p).unwrap();
    f.lock().unwrap();
    let before = snapshot(w);
    let r = run_in(w, &["run", &small(), "--quiet", "--out", "out"]);
    expect(
        &r,
        2,
        &["another diffeolab process", ".out.lock"],
        "second writer",
    );
    assert_eq!(snapshot(w), before);
    drop(f);
}

/// Item 6 and 24: an output that is, contains or lies inside an input (or
/// the command's other output) is refused before any work.
#[test]
fn an_output_that_overlaps_an_input_or_the_other_output_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let sweep = fixture("small-sweep.toml").to_str().unwrap().to_string();
    for k in 0..2 {
        let r = run_in(
            w,
            &[
                "sweep",
                &sweep,
                "--quiet",
                "--set",
                SHORT,
                "--shard",
                &format!("{k}/2"),
                "--out",
                &format!("sh{k}"),
            ],
        );
        expect(&r, 0, &[], "sweep shard");
    }
    let r = run_in(
        w,
        &[
            "run", &s, "--quiet", "--set", SHORT, "--state", "st.npz", "--out", "R",
        ],
    );
    expect(&r, 0, &[], "run");
    std::fs::create_dir(w.join("data")).unwrap();
    write(&w.join("data/f.npy"), "frames");
    write(&w.join("data/c.csv"), "1,0\n");
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["sweep", "--merge", "sh0", "sh1", "--out", "sh0"],
            &["--out sh0", "is --merge sh0"],
        ),
        (
            vec!["sweep", "--merge", "sh0", "sh1", "--out", "sh1/x"],
            &["lies inside --merge sh1"],
        ),
        (
            vec!["merge", "st.npz", "--out", "st.npz"],
            &["is the state st.npz"],
        ),
        (
            vec!["analyse", "R/model.npz", "--out", "R"],
            &["contains the model R/model.npz"],
        ),
        (
            vec![
                "fit",
                "--frames",
                "data/f.npy",
                "--commands",
                "data/c.csv",
                "--out",
                "data",
            ],
            &["contains --frames data/f.npy"],
        ),
        (
            vec![
                "predict",
                &s,
                "--commands",
                "1,0",
                "--model",
                "R/model.npz",
                "--out",
                "R/model.npz/p",
            ],
            &["lies inside --model R/model.npz"],
        ),
        (
            vec![
                "run",
                &s,
                "--quiet",
                "--out",
                "R2",
                "--state",
                "R2/state.npz",
            ],
            &["--state R2/state.npz", "lies inside --out R2"],
        ),
        (
            vec!["run", &s, "--quiet", "--out", "R2", "--state", "R2"],
            &["--state R2", "is --out R2"],
        ),
        (
            vec![
                "fit",
                "--frames",
                "data/f.npy",
                "--commands",
                "data/c.csv",
                "--out",
                "F",
                "--state",
                "F/st.npz",
            ],
            &["lies inside --out F"],
        ),
    ];
    for (args, says) in cases {
        let before = snapshot(w);
        let r = run_in(w, &args);
        expect(&r, 2, says, &args.join(" "));
        assert!(
            !stderr(&r).contains("another diffeolab process"),
            "{}",
            stderr(&r)
        );
        assert_eq!(snapshot(w), before, "{}", args.join(" "));
    }
}

/// Item 25: an old output that cannot be removed (an immutable file) does
/// not turn a committed result into an error: exit 0, and a warning names
/// where the old copy was left.
#[test]
fn an_old_output_that_cannot_be_removed_leaves_a_warning_not_an_error() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    let r = run_in(w, &["run", &s, "--quiet", "--set", SHORT, "--out", "R"]);
    expect(&r, 0, &[], "run");
    let stuck = w.join("R/report.md");
    let ok = std::process::Command::new("chattr")
        .arg("+i")
        .arg(&stuck)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        eprintln!("chattr +i is not available here: the immutable old output is not exercised");
        return;
    }
    let r = run_in(
        w,
        &[
            "run", &s, "--quiet", "--set", SHORT, "--seed", "4", "--out", "R",
        ],
    );
    let left: Vec<String> = crate::common::names_in(w)
        .into_iter()
        .filter(|n| n.starts_with(".R.partial-"))
        .collect();
    for n in &left {
        let _ = std::process::Command::new("chattr")
            .arg("-i")
            .arg(w.join(n).join("report.md"))
            .status();
    }
    let _ = std::process::Command::new("chattr")
        .arg("-i")
        .arg(&stuck)
        .status();
    expect(
        &r,
        0,
        &["warning", "old copy", ".R.partial-"],
        "rerun over an immutable file",
    );
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(stderr(&r).contains(&left[0]), "{}", stderr(&r));
    assert_eq!(
        crate::common::summary(&w.join("R")).seed,
        4,
        "the new output is in place"
    );
}

/// Item 26: a dangling symbolic link and a name too long for the hidden
/// names beside it are refused with what they are.
#[test]
fn a_dangling_link_and_a_too_long_name_are_refused_clearly() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    let s = small();
    std::os::unix::fs::symlink("nowhere", w.join("link")).unwrap();
    let long = "a".repeat(246);
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            vec!["run", &s, "--quiet", "--out", "link"],
            &["link", "dangling symbolic link", "nowhere"],
        ),
        (
            vec!["run", &s, "--quiet", "--out", "link/sub"],
            &["dangling symbolic link"],
        ),
        (
            vec!["simulate", &s, "--quiet", "--out", "link"],
            &["dangling symbolic link"],
        ),
        (
            vec!["run", &s, "--quiet", "--out", &long],
            &["246 bytes long", "255"],
        ),
        (
            vec!["run", &s, "--quiet", "--out", "o", "--state", &long],
            &["--state", "246 bytes long"],
        ),
    ];
    for (args, says) in cases {
        let before = snapshot(w);
        let r = run_in(w, &args);
        expect(&r, 2, says, &args.join(" "));
        assert!(!stderr(&r).contains("No such file"), "{}", stderr(&r));
        assert_eq!(snapshot(w), before, "{}", args.join(" "));
    }
}

/// Item 26: a full disk while a state file is written says so, naming the
/// file, with no stray message from the zip writer's drop.
#[test]
fn a_full_disk_is_reported_without_stray_output() {
    let d = tempfile::tempdir().unwrap();
    let mnt = d.path().join("small-disk");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("cannot mount a small tmpfs here: the full disk is not exercised");
        return;
    }
    let st = mnt.join("st.npz");
    let r = run_in(
        d.path(),
        &[
            "run",
            &small(),
            "--quiet",
            "--set",
            SHORT,
            "--out",
            "o",
            "--state",
            st.to_str().unwrap(),
        ],
    );
    let names = crate::common::names_in(&mnt);
    let _ = std::process::Command::new("umount").arg(&mnt).status();
    expect(&r, 2, &["st.npz", "No space left on device"], "full disk");
    assert!(!stderr(&r).contains("ZipWriter"), "{}", stderr(&r));
    assert!(
        stderr(&r).lines().any(|l| l.starts_with("error:")),
        "{}",
        stderr(&r)
    );
    assert!(names.is_empty(), "left on the full disk: {names:?}");
}
