//! End-to-end tests through the command line.

mod common;
use common::{bin, fixture, ok, read, summary};
use diffeolab::experiment::summary::{Cmd, PredictionFile};
use std::path::Path;
use std::process::Command;

#[test]
fn run_writes_results_and_finds_the_structure() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("small");
    let st = bin()
        .args([
            "run",
            fixture("small.toml").to_str().unwrap(),
            "--quiet",
            "--check",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "distance.csv",
        "anti_distance.csv",
        "report.md",
        "summary.json",
        "plots/distance.png",
        "plots/anti_distance.png",
        "plots/diffeomorphisms.png",
        "plots/scan_popcode.png",
        "plots/world.png",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    // the partial `.small.partial-PID` was renamed and the lock `.small.lock` removed
    assert_eq!(common::names_in(out.path()), ["small"]);
    let s = summary(&dir);
    assert_eq!(s.experiment, "small");
    assert_eq!(s.seed, 3);
    assert!(s.overrides.is_empty());
    assert_eq!(s.commands.len(), 9);
    assert_eq!(s.commands[0], [-1.0, -1.0]);
    assert_eq!(s.structure.null_commands, [Cmd::from([0.0, 0.0])]);
    assert!(s.structure.redundant_groups.is_empty());
    assert_eq!(s.structure.reversible_pairs.len(), 4);
    assert!(s.matches_expected);
    assert_eq!(s.method, "paper");
    let methods: Vec<&str> = s.methods.iter().map(|(m, _)| m.as_str()).collect();
    assert_eq!(
        methods,
        [
            "paper",
            "learned-inverse",
            "weighted",
            "weighted-learned-inverse"
        ]
    );
    assert_eq!(s.method("paper").unwrap().structure, s.structure);
    let still = s.identity_distance_of([0.0, 0.0]).unwrap();
    assert!(s.identity_distance.iter().all(|e| e.value >= still));
    // the file is exactly what the type writes
    let file = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert_eq!(
        s.to_json(),
        diffeolab::experiment::stages::without_timings(&file)
    );
    // overrides are written after the seed, only when there are some
    assert!(!s.to_json().contains("overrides"));
    let mut with = s.clone();
    with.overrides = vec!["seed=4".into(), "learner.contrast=3".into()];
    assert!(with.to_json().contains(
        "\"seed\": 3,\n  \"overrides\": [\n    \"seed=4\",\n    \"learner.contrast=3\"\n  ],\n  \"robot\""
    ));
    let back: diffeolab::experiment::summary::Summary =
        serde_json::from_str(&with.to_json()).unwrap();
    assert_eq!(back, with);
    let csv = std::fs::read_to_string(dir.join("distance.csv")).unwrap();
    assert!(csv.starts_with("command,\"(-1, -1)\""), "{csv}");
    assert_eq!(csv.lines().count(), 10);
}

#[test]
fn simulate_then_learn_equals_run_and_seeds_are_reproducible() {
    let out = tempfile::tempdir().unwrap();
    let p = |name: &str| out.path().join(name).to_str().unwrap().to_string();
    let exp = fixture("small.toml");
    let exp = exp.to_str().unwrap();
    ok([
        "simulate",
        exp,
        "--quiet",
        "--seed",
        "5",
        "--out",
        &p("log.jsonl"),
    ]);
    ok([
        "learn",
        exp,
        "--quiet",
        "--log",
        &p("log.jsonl"),
        "--out",
        &p("learned"),
    ]);
    // three threads against one below: explicit counts, not the default pool
    let st = bin()
        .env("RAYON_NUM_THREADS", "3")
        .args(["run", exp, "--quiet", "--seed", "5", "--out", &p("ran")])
        .output()
        .unwrap();
    assert!(st.status.success());
    let ran = out.path().join("ran");
    let a = common::result_bytes(&out.path().join("learned/summary.json"));
    let b = common::result_bytes(&ran.join("summary.json"));
    assert_eq!(
        a, b,
        "learning from the log must equal learning from the simulator"
    );
    assert_eq!(summary(&ran).seed, 5);
    // same seed, one thread: same bytes
    let st = bin()
        .env("RAYON_NUM_THREADS", "1")
        .args(["run", exp, "--quiet", "--seed", "5", "--out", &p("one")])
        .output()
        .unwrap();
    assert!(st.status.success());
    let one = out.path().join("one");
    assert_eq!(common::result_bytes(&one.join("summary.json")), b);
    for f in ["distance.csv", "anti_distance.csv"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(ran.join(f)).unwrap()
        );
    }
    // another seed gives another world and other numbers
    ok(["run", exp, "--quiet", "--seed", "6", "--out", &p("six")]);
    assert_ne!(
        std::fs::read(out.path().join("six/distance.csv")).unwrap(),
        std::fs::read(ran.join("distance.csv")).unwrap()
    );
}

#[test]
fn truncated_log_is_rejected_with_the_line() {
    let out = tempfile::tempdir().unwrap();
    let log = out.path().join("log.jsonl");
    let exp = fixture("small.toml");
    ok([
        "simulate",
        exp.to_str().unwrap(),
        "--quiet",
        "--out",
        log.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&log).unwrap();
    let cut: String = text.lines().take(50).collect::<Vec<_>>().join("\n");
    std::fs::write(&log, &cut[..cut.len() - 7]).unwrap();
    let st = bin()
        .args(["learn", exp.to_str().unwrap(), "--quiet", "--log"])
        .arg(&log)
        .arg("--out")
        .arg(out.path().join("r"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("log.jsonl:50:"), "{err}");
    assert!(
        !out.path().join("r").exists(),
        "no result may look whole after a failure"
    );
}

/// Write an experiment variant next to the fixtures' scenario and return
/// the error the CLI prints.
fn config_error(dir: &Path, experiment: &str, scenario: Option<&str>) -> String {
    let sc = match scenario {
        Some(s) => {
            std::fs::write(dir.join("scenario.toml"), s).unwrap();
            dir.join("scenario.toml")
        }
        None => fixture("small-scenario.toml"),
    };
    let text = experiment.replace("SCENARIO", sc.to_str().unwrap());
    let p = dir.join("bad.toml");
    std::fs::write(&p, text).unwrap();
    let st = bin()
        .args(["run", p.to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2), "bad config must exit 2");
    String::from_utf8_lossy(&st.stderr).to_string()
}

#[test]
fn bad_configs_name_file_key_and_value() {
    let d = tempfile::tempdir().unwrap();
    let base = "name = \"bad\"\nscenario = \"SCENARIO\"\nduration_s = 60.0\n";
    let e = config_error(d.path(), &format!("{base}colour = 3\n"), None);
    assert!(
        e.contains("bad.toml") && e.contains("colour") && e.contains("unknown field"),
        "{e}"
    );
    let e = config_error(
        d.path(),
        &format!("{base}[learner]\ntuple_interval_s = \"one\"\n"),
        None,
    );
    assert!(
        e.contains("bad.toml") && e.contains("tuple_interval_s") && e.contains("line 5"),
        "{e}"
    );
    let e = config_error(
        d.path(),
        &format!("{base}[learner]\nsearch_radius_cells = [7, 40]\n"),
        None,
    );
    assert!(
        e.contains("bad.toml")
            && e.contains("learner.search_radius_cells")
            && e.contains("[7, 40]")
            && e.contains("larger than the domain"),
        "{e}"
    );
    let e = config_error(
        d.path(),
        "name = \"bad\"\nscenario = \"SCENARIO\"\nduration_s = 0.0\n",
        None,
    );
    assert!(
        e.contains("bad.toml") && e.contains("duration_s = 0") && e.contains("positive"),
        "{e}"
    );
    let sc = std::fs::read_to_string(fixture("small-scenario.toml"))
        .unwrap()
        .replace("preset = \"360\"", "fov_deg = 400.0");
    let e = config_error(d.path(), base, Some(&sc));
    assert!(
        e.contains("scenario.toml") && e.contains("sensor.fov_deg = 400") && e.contains("(0, 360]"),
        "{e}"
    );
    let sc = std::fs::read_to_string(fixture("small-scenario.toml"))
        .unwrap()
        .replace("max_angular = 0.4", "max_angular = 0.4\nwheelbase = 0.5");
    let e = config_error(d.path(), base, Some(&sc));
    assert!(
        e.contains("robot.wheelbase") && e.contains("not a parameter of a unicycle"),
        "{e}"
    );
    let e = config_error(
        d.path(),
        &format!("{base}[learner]\nimages = \"u16\"\n"),
        None,
    );
    assert!(
        e.contains("learner.images = \"u16\"") && e.contains("\"u8\""),
        "{e}"
    );
    let e = config_error(
        d.path(),
        &format!("{base}[expected]\nnull_commands = [[2, 0]]\n"),
        None,
    );
    assert!(
        e.contains("expected.null_commands[0] = [2, 0]") && e.contains("alphabet"),
        "{e}"
    );
}

/// The exact 8-bit learner behind `learner.images = "u8"` finds the same
/// structure on the small experiment.
#[test]
fn eight_bit_images_find_the_structure() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixture("small.toml"))
        .unwrap()
        .replace(
            "scenario = \"small-scenario.toml\"",
            &format!(
                "scenario = \"{}\"",
                fixture("small-scenario.toml").display()
            ),
        )
        .replace("[learner]", "[learner]\nimages = \"u8\"");
    let p = d.path().join("small-u8.toml");
    std::fs::write(&p, text).unwrap();
    ok([
        "run",
        p.to_str().unwrap(),
        "--quiet",
        "--check",
        "--out",
        d.path().join("out").to_str().unwrap(),
    ]);
    let s = summary(&d.path().join("out"));
    assert!(s.matches_expected);
    assert_eq!(s.learner_images, "u8");
    // the 8-bit learner really ran: its memory and its (quantised) tables
    // differ from the f32 learner's on the same frames
    let f32_out = d.path().join("f32");
    ok([
        "run",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--out",
        f32_out.to_str().unwrap(),
    ]);
    let f = summary(&f32_out);
    assert_eq!(f.learner_images, "f32");
    assert_ne!(s.estimator_bytes, f.estimator_bytes);
    assert_ne!(s.distance, f.distance);
}

#[test]
fn every_command_has_help() {
    // each subcommand's help names the flags it takes
    for (sub, flags) in [
        (
            vec!["--help"],
            &[
                "run", "simulate", "learn", "predict", "sweep", "analyse", "fit", "bench",
            ][..],
        ),
        (
            vec!["run"],
            &["--out", "--seed", "--log", "--set", "--quiet", "--check"][..],
        ),
        (
            vec!["simulate"],
            &["--out", "--seed", "--set", "--quiet"][..],
        ),
        (vec!["learn"], &["--log", "--out", "--set", "--check"][..]),
        (
            vec!["predict"],
            &[
                "--commands",
                "--frame",
                "--model",
                "--seed",
                "--set",
                "--out",
            ][..],
        ),
        (vec!["sweep"], &["--out", "--seed", "--set", "--check"][..]),
        (vec!["analyse"], &["--out", "--method", "--contrast"][..]),
        (
            vec!["fit"],
            &[
                "--frames",
                "--commands",
                "--interval",
                "--search-radius",
                "--wrap",
                "--out",
            ][..],
        ),
        (
            vec!["bench", "learn"],
            &[
                "--height",
                "--width",
                "--window",
                "--frames",
                "--threads",
                "--u8",
            ][..],
        ),
        (
            vec!["bench", "sim"],
            &["--rays", "--frames", "--movers", "--repeat", "--threads"][..],
        ),
    ] {
        let mut args = sub.clone();
        if sub != ["--help"] {
            args.push("--help");
        }
        let st = bin().args(&args).output().unwrap();
        assert!(st.status.success(), "{args:?}");
        let out = String::from_utf8_lossy(&st.stdout);
        assert!(out.contains("Usage"), "{args:?}");
        for f in flags {
            assert!(out.contains(f), "{args:?} does not mention {f}:\n{out}");
        }
    }
}

#[test]
fn shipped_experiments_load() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments");
    for e in std::fs::read_dir(root).unwrap() {
        let p = e.unwrap().path();
        if !p.extension().is_some_and(|x| x == "toml") {
            continue;
        }
        if diffeolab::experiment::sweep::is_sweep_file(&p) {
            diffeolab::experiment::sweep::load_sweep(&p, None).unwrap_or_else(|e| panic!("{e}"));
        } else {
            diffeolab::experiment::check::load_experiment(&p).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn bench_learn_prints_a_checked_rate() {
    let st = bin()
        .args([
            "bench", "learn", "--height", "24", "--width", "20", "--window", "7", "--frames", "40",
            "--repeat", "1",
        ])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let line = String::from_utf8_lossy(&st.stdout).to_string();
    assert_eq!(line.lines().count(), 1, "{line}");
    for key in [
        "frames_per_s=",
        "pairs_per_s=",
        "memory_bytes=",
        "bytes_per_cell_per_window_cell=4",
        "check=ok",
    ] {
        assert!(line.contains(key), "missing {key}: {line}");
    }
    // the exact 8-bit learner: same contract, 8 bytes per pair
    let st = bin()
        .args([
            "bench", "learn", "--height", "24", "--width", "20", "--window", "7", "--frames",
            "300", "--repeat", "1", "--u8",
        ])
        .output()
        .unwrap();
    assert!(st.status.success());
    let line = String::from_utf8_lossy(&st.stdout).to_string();
    for key in [
        "frames_per_s=",
        "images=u8",
        "bytes_per_cell_per_window_cell=8",
        "check=ok",
    ] {
        assert!(line.contains(key), "missing {key}: {line}");
    }
    let st = bin()
        .args(["bench", "learn", "--window", "6"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("--window 6"));
}

/// The NumPy baseline stays runnable. CI installs NumPy (.ci/run); on a
/// developer machine without it the test says so and passes.
#[test]
fn numpy_baseline_runs_and_checks_its_result() {
    if !common::have_numpy("baseline") {
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baseline/learn_numpy.py");
    let st = Command::new("python3")
        .arg(script)
        .args([
            "--height", "24", "--width", "20", "--window", "7", "--frames", "4", "--repeat", "1",
        ])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let line = String::from_utf8_lossy(&st.stdout);
    assert!(
        line.contains("frames_per_s=") && line.contains("check=ok"),
        "{line}"
    );
}

#[test]
fn predict_writes_a_sequence_with_uncertainty() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("p");
    let exp = fixture("camera-small.toml");
    let err = ok([
        "predict",
        exp.to_str().unwrap(),
        "--quiet",
        "--commands",
        "0,1 0,1 0,1 0,-1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let p: PredictionFile = read(&dir.join("prediction.json"));
    // The held-out data holds (0, 1) on, not (0, -1) after it: warned.
    let strayed = p
        .steps
        .iter()
        .find(|s| s.truth_frame.is_some() && !s.truth_follows_sequence);
    let strayed = strayed.expect("the last step's truth does not follow the sequence");
    assert!(
        err.contains(&format!(
            "warning: from step {} on, the held-out data did not hold",
            strayed.step
        )) && err.contains("truth_follows_sequence"),
        "{err}"
    );
    assert_eq!(p.steps.len(), 4);
    assert_eq!(p.predicted.len(), 4);
    assert_eq!(p.steps[3].command.values(), [0.0, -1.0]);
    let f: Vec<f64> = p.steps.iter().map(|s| s.certain_fraction).collect();
    assert!(f[0] > f[2], "rotating on, less is known: {f:?}");
    assert!(dir.join("prediction.png").is_file());
    let st = bin()
        .args([
            "predict",
            exp.to_str().unwrap(),
            "--quiet",
            "--commands",
            "1,1",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("not in the command alphabet"));
}

#[test]
fn an_unknown_kernel_path_is_refused_before_any_subcommand_starts() {
    let out = tempfile::tempdir().unwrap();
    let small = fixture("small.toml");
    let small = small.to_str().unwrap();
    let res = out.path().join("res");
    let res = res.to_str().unwrap();
    for args in [
        vec!["run", small, "--quiet", "--out", res],
        vec!["simulate", small, "--quiet", "--out", res],
        vec!["learn", small, "--log", "no-such.jsonl", "--out", res],
        vec!["predict", small, "--commands", "0,1", "--out", res],
        vec!["sweep", "no-such-sweep.toml", "--out", res],
        vec!["bench", "learn", "--frames", "2"],
    ] {
        let st = bin()
            .env("DIFFEOLAB_KERNEL", "avx512f")
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.starts_with(
                "error: DIFFEOLAB_KERNEL = \"avx512f\": must be exactly scalar, avx2 or avx512"
            ),
            "{args:?}: {err}"
        );
        assert!(st.stdout.is_empty(), "{args:?}");
        assert!(!Path::new(res).exists(), "{args:?} wrote results");
    }
    // `scalar` is on every CPU; an empty value means "unset"
    for k in ["scalar", ""] {
        let st = bin()
            .env("DIFFEOLAB_KERNEL", k)
            .args([
                "bench", "learn", "--height", "8", "--width", "8", "--window", "3", "--frames",
                "4", "--repeat", "1",
            ])
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{k:?}: {}",
            String::from_utf8_lossy(&st.stderr)
        );
    }
}

#[test]
fn a_combined_run_summarises_each_run_as_its_own_summary() {
    use diffeolab::experiment::summary::CombinedSummary;
    let d = tempfile::tempdir().unwrap();
    let combined = d.path().join("both.toml");
    std::fs::write(
        &combined,
        format!(
            "name = \"both\"\ndescription = \"two\"\nruns = [\"{}\", \"{}\"]\n",
            fixture("small.toml").display(),
            fixture("camera-small.toml").display()
        ),
    )
    .unwrap();
    let dir = d.path().join("out");
    ok([
        "run",
        combined.to_str().unwrap(),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let c: CombinedSummary = serde_json::from_str(&text).unwrap();
    assert!(
        text.starts_with("{\n  \"timings\": {\"reproducible\":false,"),
        "{text}"
    );
    let text = diffeolab::experiment::stages::without_timings(&text);
    assert_eq!(
        c.to_json(),
        text,
        "the type writes exactly the file, but for its timings"
    );
    assert_eq!(c.experiment, "both");
    // (camera-small is a prediction fixture; its structure is not graded here)
    assert_eq!(
        c.matches_expected,
        c.runs.iter().all(|r| r.matches_expected)
    );
    let names: Vec<&str> = c.runs.iter().map(|r| r.experiment.as_str()).collect();
    assert_eq!(names, ["small", "camera-small"]);
    for r in &c.runs {
        assert_eq!(r, &summary(&dir.join(&r.experiment)), "{}", r.experiment);
        assert!(r.log.is_none());
    }
    // the camera experiment predicts on held-out frames
    let p = c.runs[1]
        .prediction
        .as_ref()
        .expect("camera-small predicts");
    assert_eq!(p.prediction_known_per_step, Some(0.025f32 as f64));
    assert!(p.prediction.iter().all(|row| row.horizon >= 1));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("| [small](small/report.md) | 3 | yes | [[0,0]] | 4 |"),
        "{md}"
    );
}

#[test]
fn set_overrides_change_the_run_and_bad_ones_name_the_flag() {
    let out = tempfile::tempdir().unwrap();
    let run = |dir: &str, set: &[&str]| {
        let mut c = bin();
        c.args([
            "run",
            fixture("small.toml").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(out.path().join(dir));
        for s in set {
            c.args(["--set", s]);
        }
        c.output().unwrap()
    };
    let st = run("plain", &[]);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let set = ["duration_s=300", "scenario.robot.max_linear=0.25"];
    let st = run("set", &set);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let read =
        |dir: &str| std::fs::read_to_string(out.path().join(dir).join("distance.csv")).unwrap();
    assert_ne!(
        read("plain"),
        read("set"),
        "the overrides must change the result"
    );
    let s = summary(&out.path().join("set"));
    assert_eq!(s.experiment, "small");
    assert_eq!(
        s.overrides,
        ["duration_s=300", "scenario.robot.max_linear=0.25"],
        "the overrides are recorded"
    );
    let md = std::fs::read_to_string(out.path().join("set/report.md")).unwrap();
    assert!(md.contains("Overrides: `--set duration_s=300`"), "{md}");
    for (flag, want) in [
        ("colour=3", "unknown field `colour`"),
        (
            "learner.search_radius_cells=[500,5]",
            "learner.search_radius_cells",
        ),
        ("scenario.robot.max_linear=-1", "robot.max_linear = -1"),
        ("duration_s", "expected KEY=VALUE"),
    ] {
        let st = run("bad", &[flag]);
        let e = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{flag}: {e}");
        assert!(
            e.contains(&format!("--set {flag}: ")) && e.contains(want),
            "{flag}: {e}"
        );
        assert!(!out.path().join("bad").exists(), "{flag}");
    }
}
