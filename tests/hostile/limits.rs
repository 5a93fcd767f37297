//! Configs, resource limits and unbounded work (issue 32, items 14, 15,
//! 20 and the config and shard parts of 26): every case ends at once with
//! exit 2 and a message that names the key or flag, the value and the
//! limit — under a 4 GiB address space, as the probe ran them.

use crate::common::{bin, fixture};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space of a limited case, KiB (4 GiB).
const AS_KB: u64 = 4 << 20;
/// The longest a refusal may take.
const QUICK: Duration = Duration::from_secs(30);

/// The longest any case may run before it is stopped (a hang fails).
const STOP: Duration = Duration::from_secs(60);

/// Run the binary with `args` in `dir` under `ulimit -v` (no
/// DIFFEOLAB_MEMORY_LIMIT), stopped after [`STOP`]: exit status (-1 when
/// killed), stderr and the time taken.
fn limited(dir: &Path, args: &[&str]) -> (i32, String, Duration) {
    use std::io::Read;
    let program = bin().get_program().to_owned();
    let t = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {AS_KB}; exec \"$0\" \"$@\""))
        .arg(program)
        .args(args)
        .current_dir(dir)
        .env_remove("DIFFEOLAB_MEMORY_LIMIT")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut err = String::new();
        let _ = pipe.read_to_string(&mut err);
        err
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s.code().unwrap_or(-1);
        }
        if t.elapsed() > STOP {
            let _ = child.kill();
            let _ = child.wait();
            break -1;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (status, reader.join().unwrap(), t.elapsed())
}

/// `limited`, asserting a quick exit 2 whose message has every `want`.
fn refused(dir: &Path, args: &[&str], want: &[&str]) -> String {
    let (code, err, took) = limited(dir, args);
    assert_eq!(code, 2, "{args:?}: exit {code}: {err}");
    assert!(took < QUICK, "{args:?}: took {took:?}: {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for w in want {
        assert!(err.contains(w), "{args:?}: {err:?} lacks {w:?}");
    }
    err
}

fn small() -> String {
    fixture("small.toml").display().to_string()
}

#[test]
fn memory_estimates_respect_the_address_space_limit() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    // 10 000 cells is inside popcode.cells' range, but its learner does
    // not fit 4 GiB of address space, whatever the machine's RAM.
    let e = refused(
        d.path(),
        &[
            "run",
            &s,
            "--quiet",
            "--out",
            "o",
            "--set",
            "popcode.cells=10000",
        ],
        &["would need", "ulimit -v", "fewer popcode rows or cells"],
    );
    assert!(e.contains("the limit is"), "{e}");
    refused(
        d.path(),
        &[
            "bench", "learn", "--height", "2000", "--width", "2000", "--window", "31",
        ],
        &[
            "--height 2000 --width 2000 --window 31",
            "would need",
            "ulimit -v",
        ],
    );
    assert!(!d.path().join("o").exists());
}

#[test]
fn bench_sizes_are_capped() {
    let d = tempfile::tempdir().unwrap();
    for (args, want) in [
        (
            &["bench", "sim", "--frames", "1000000000000"][..],
            "--frames 1000000000000: at most 1000000",
        ),
        (
            &["bench", "sim", "--rays", "100000000"][..],
            "--rays 100000000: at most 100000",
        ),
        (
            &["bench", "sim", "--rays", "100000", "--frames", "100000"][..],
            "ray casts per repetition; at most 1e9",
        ),
        (
            &["bench", "learn", "--frames", "1000000000000"][..],
            "--frames 1000000000000: give 1 to 1000000",
        ),
        (
            &["bench", "learn", "--repeat", "1000000"][..],
            "--repeat 1000000: give 1 to 100",
        ),
        (
            // within every single cap and the memory, but 9.6e12 pairs of
            // work per repetition
            &[
                "bench", "learn", "--frames", "1000000", "--height", "100", "--width", "100",
                "--window", "31",
            ][..],
            "cell × window-cell pairs per repetition; at most 1e12",
        ),
    ] {
        refused(d.path(), args, &[want]);
    }
}

#[test]
fn holdout_is_checked_against_the_run() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    refused(
        d.path(),
        &[
            "run",
            &s,
            "--quiet",
            "--out",
            "o",
            "--set",
            "duration_s=60",
            "--set",
            "prediction.holdout_s=1e6",
        ],
        &[
            "--set prediction.holdout_s=1e6",
            "prediction.holdout_s = 1000000",
            "duration_s = 60 s",
        ],
    );
}

#[test]
fn keys_without_effect_are_refused_not_listed_as_applied() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    for v in ["nan", "-1", "0", "6.0"] {
        let flag = format!("popcode.max_range={v}");
        refused(
            d.path(),
            &["run", &s, "--quiet", "--out", "o", "--set", &flag],
            &[
                "popcode.max_range",
                "no effect on a simulated experiment",
                "sensor.max_range",
            ],
        );
    }
    // A fixed-length array given longer is refused, not cut to its length.
    refused(
        d.path(),
        &[
            "run",
            &s,
            "--quiet",
            "--out",
            "o",
            "--set",
            "learner.search_radius_cells=[2,2,9]",
        ],
        &[
            "search_radius_cells",
            "3 element(s) where exactly 2 are expected",
        ],
    );
}

#[test]
fn a_sweeps_linear_map_must_match_the_command_dimension() {
    let d = tempfile::tempdir().unwrap();
    std::fs::copy(fixture("small.toml"), d.path().join("small.toml")).unwrap();
    std::fs::copy(
        fixture("small-scenario.toml"),
        d.path().join("small-scenario.toml"),
    )
    .unwrap();
    std::fs::write(
        d.path().join("sw.toml"),
        "name = \"sw\"\nexperiment = \"small.toml\"\n\n[[variant]]\nname = \"mix\"\ncommands = { linear = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }\n",
    )
    .unwrap();
    refused(
        d.path(),
        &["sweep", "sw.toml", "--quiet", "--out", "o"],
        &[
            "variant[0].commands.linear",
            "3×3 map for 2-D commands",
            "2×2",
        ],
    );
}

#[test]
fn the_wrong_kind_of_file_is_named() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    let e = refused(
        d.path(),
        &["sweep", &s, "--quiet", "--out", "o"],
        &[
            "is an experiment file",
            "`sweep` takes a sweep file",
            "diffeolab run",
        ],
    );
    assert!(!e.contains("unknown field"), "{e}");
    let scen = fixture("small-scenario.toml").display().to_string();
    refused(
        d.path(),
        &["run", &scen, "--quiet", "--out", "o"],
        &["is a scenario file", "scenario = \"small-scenario.toml\""],
    );
    let sweep = fixture("small-sweep.toml").display().to_string();
    refused(
        d.path(),
        &["simulate", &sweep, "--quiet", "--out", "l.jsonl"],
        &["is a sweep file", "diffeolab sweep"],
    );
}

#[test]
fn shards_are_checked_against_the_frames_before_simulating() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    refused(
        d.path(),
        &[
            "run",
            &s,
            "--quiet",
            "--out",
            "o",
            "--set",
            "duration_s=60",
            "--shards",
            "1000",
        ],
        &["--shards 1000", "600 training frames", "at most 54 shards"],
    );
    refused(
        d.path(),
        &[
            "simulate",
            &s,
            "--quiet",
            "--out",
            "l.jsonl",
            "--set",
            "duration_s=60",
            "--shard",
            "3/1000",
        ],
        &["--shard 3/1000", "600 training frames", "at most 54 shards"],
    );
}

/// A model of `small` (120 s), learned once in `dir`.
fn small_model(dir: &Path) -> String {
    let s = small();
    let (code, err, _) = limited(
        dir,
        &[
            "run",
            &s,
            "--quiet",
            "--out",
            "m",
            "--set",
            "duration_s=120",
        ],
    );
    assert_eq!(code, 0, "{err}");
    dir.join("m/model.npz").display().to_string()
}

#[test]
fn predict_refuses_a_model_of_another_population_code() {
    let d = tempfile::tempdir().unwrap();
    let model = small_model(d.path());
    let s = small();
    refused(
        d.path(),
        &[
            "predict",
            &s,
            "--model",
            &model,
            "--commands",
            "1,0",
            "--quiet",
            "--out",
            "p",
            "--set",
            "duration_s=120",
            "--set",
            "popcode.cells=32",
        ],
        &["--model", "48 cells where the experiment has 32"],
    );
    // The same settings predict.
    let (code, err, _) = limited(
        d.path(),
        &[
            "predict",
            &s,
            "--model",
            &model,
            "--commands",
            "1,0",
            "--quiet",
            "--out",
            "p",
            "--set",
            "duration_s=120",
        ],
    );
    assert_eq!(code, 0, "{err}");
}

#[test]
fn learn_refuses_scenario_overrides_of_a_recorded_log() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    let (code, err, _) = limited(
        d.path(),
        &[
            "simulate",
            &s,
            "--quiet",
            "--out",
            "l.jsonl",
            "--set",
            "duration_s=30",
        ],
    );
    assert_eq!(code, 0, "{err}");
    refused(
        d.path(),
        &[
            "learn",
            &s,
            "--log",
            "l.jsonl",
            "--quiet",
            "--out",
            "o",
            "--set",
            "duration_s=30",
            "--set",
            "scenario.sensor.noise_std=0.5",
        ],
        &[
            "--set scenario.sensor.noise_std=0.5",
            "l.jsonl",
            "simulated with the scenario it records",
        ],
    );
}

#[test]
fn a_log_larger_than_the_free_disk_is_refused_before_writing() {
    let d = tempfile::tempdir().unwrap();
    let s = small();
    // 10 million frames of 100 000 rays: about 10 TB, more than any disk
    // the tests run on; refused at once, nothing written.
    refused(
        d.path(),
        &[
            "simulate",
            &s,
            "--quiet",
            "--out",
            "l.jsonl",
            "--set",
            "duration_s=1e6",
            "--set",
            "prediction.enabled=false",
            "--set",
            "scenario.sensor.rays=100000",
            "--set",
            "popcode.rows=50",
        ],
        &[
            "l.jsonl: the log of 10000000 frames would take about",
            "bytes a frame",
            "free",
        ],
    );
    assert!(!d.path().join("l.jsonl").exists());
}

#[test]
fn a_long_simulation_states_its_log_size_first() {
    use std::io::BufRead;
    let d = tempfile::tempdir().unwrap();
    let s = small();
    // 1e4 s: 102 400 frames, about 110 MB; the first line says so before
    // the simulation starts (the case stops there).
    let mut child = bin()
        .args([
            "simulate",
            &s,
            "--out",
            "l.jsonl",
            "--set",
            "duration_s=1e4",
        ])
        .current_dir(d.path())
        .stdin(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let first = std::io::BufReader::new(stderr).lines().next();
    let _ = child.kill();
    let _ = child.wait();
    let first = first.unwrap().unwrap();
    assert!(
        first.starts_with(
            "simulating 102400 frames (10000 s of data): the log l.jsonl will take about"
        ) && first.ends_with(" MB"),
        "{first}"
    );
}

#[test]
fn keys_without_effect_on_a_real_log_are_refused() {
    let Some(log) = crate::common::data("breezyslam_exp1.dat") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let exp = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/real-breezyslam.toml");
    let (exp, log) = (exp.display().to_string(), log.display().to_string());
    for (flag, key) in [
        ("prediction.holdout_s=60", "prediction.holdout_s"),
        ("learner.skip_contacts=true", "learner.skip_contacts"),
        ("policy.min_hold_s=2", "policy"),
    ] {
        refused(
            d.path(),
            &[
                "run", &exp, "--log", &log, "--quiet", "--out", "o", "--set", flag,
            ],
            &[&format!("--set {flag}"), key, "has no effect on a real log"],
        );
    }
}
