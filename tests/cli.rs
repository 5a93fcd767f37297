//! End-to-end tests through the command line.

mod common;
use common::{bin, fixture, ok, read_json};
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
    assert!(!out.path().join("small.partial").exists());
    let s = read_json(&dir.join("summary.json"));
    assert_eq!(s["experiment"], "small");
    assert_eq!(s["seed"], 3);
    assert_eq!(s["commands"].as_array().unwrap().len(), 9);
    assert_eq!(s["commands"][0], serde_json::json!([-1, -1]));
    assert_eq!(s["null_commands"], serde_json::json!([[0, 0]]));
    assert_eq!(s["redundant_groups"], serde_json::json!([]));
    assert_eq!(s["reversible_pairs"].as_array().unwrap().len(), 4);
    assert_eq!(s["matches_expected"], true);
    assert_eq!(s["method"], "paper");
    for m in [
        "paper",
        "learned-inverse",
        "weighted",
        "weighted-learned-inverse",
    ] {
        assert!(
            s["methods"][m]["reversible_pairs"].is_array(),
            "method {m} missing"
        );
    }
    let id = s["identity_distance"].as_array().unwrap();
    let still = id
        .iter()
        .find(|e| e["command"] == serde_json::json!([0, 0]))
        .unwrap();
    assert!(
        id.iter()
            .all(|e| e["value"].as_f64().unwrap() >= still["value"].as_f64().unwrap())
    );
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
    ok(["run", exp, "--quiet", "--seed", "5", "--out", &p("ran")]);
    let ran = out.path().join("ran");
    let a = std::fs::read(out.path().join("learned/summary.json")).unwrap();
    let b = std::fs::read(ran.join("summary.json")).unwrap();
    assert_eq!(
        a, b,
        "learning from the log must equal learning from the simulator"
    );
    assert_eq!(read_json(&ran.join("summary.json"))["seed"], 5);
    // same seed, one thread: same bytes
    let st = bin()
        .env("RAYON_NUM_THREADS", "1")
        .args(["run", exp, "--quiet", "--seed", "5", "--out", &p("one")])
        .output()
        .unwrap();
    assert!(st.status.success());
    let one = out.path().join("one");
    assert_eq!(std::fs::read(one.join("summary.json")).unwrap(), b);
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
    let s = read_json(&d.path().join("out/summary.json"));
    assert_eq!(s["matches_expected"], true);
}

#[test]
fn every_command_has_help() {
    for sub in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["simulate", "--help"],
        vec!["learn", "--help"],
    ] {
        let st = bin().args(&sub).output().unwrap();
        assert!(st.status.success());
        assert!(String::from_utf8_lossy(&st.stdout).contains("Usage"));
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
    let have_numpy = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !have_numpy {
        assert!(
            std::env::var("CI").is_err(),
            "CI must provide python3 with numpy (see .ci/run)"
        );
        eprintln!("numpy not installed: baseline not exercised");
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
    ok([
        "predict",
        exp.to_str().unwrap(),
        "--quiet",
        "--commands",
        "0,1 0,1 0,1 0,-1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let p = read_json(&dir.join("prediction.json"));
    let steps = p["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 4);
    let f: Vec<f64> = steps
        .iter()
        .map(|s| s["certain_fraction"].as_f64().unwrap())
        .collect();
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
    let s = read_json(&out.path().join("set").join("summary.json"));
    assert_eq!(s["experiment"], "small");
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
