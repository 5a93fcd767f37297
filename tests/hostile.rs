//! Hostile input: configs, logs and flags mutated from the shipped test
//! fixtures. Every case has the exit codes it may end with: a bad flag or
//! a damaged log exit 2; a config with a NaN or infinite value exit 2; any
//! other config value exit 0 (a valid input and its result: `run` without
//! `--check` never exits 3) or 2. An exit 2 has a one-line message naming
//! the whole key (or the line of the file), or for a flag what would be
//! valid — never a panic, an abort, a hang or a lost file. Each case runs
//! with a time limit and an address-space limit, with sentinel files
//! inside and beside its `--out`.
//!
//! `cargo test --test hostile` runs the CI corpus (every numeric key of the
//! small fixtures × 7 values, truncated and corrupted logs, bad flags);
//! `DIFFEOLAB_HOSTILE=full cargo test --release --test hostile -- --nocapture`
//! adds the shipped scenarios, more values and more log corruptions.

mod common;
#[path = "hostile/files.rs"]
mod files;
#[path = "hostile/limits.rs"]
mod limits;
#[path = "hostile/logs.rs"]
mod logs;
#[path = "hostile/outputs.rs"]
mod outputs;
use common::{bin, fixture};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const TIME_LIMIT: Duration = Duration::from_secs(120);
/// Address space per case, KiB (4 GiB).
const MEMORY_LIMIT_KB: u64 = 4 << 20;

fn full() -> bool {
    std::env::var("DIFFEOLAB_HOSTILE").is_ok_and(|v| v == "full")
}

/// What the message of an exit 2 must name.
#[derive(Clone)]
enum Names {
    /// A config key: whole (`learner.search_radius_cells[0]` names
    /// `learner.search_radius_cells`), the section that is wrong as a
    /// whole (`popcode = …`), or the file's line and column with the key's
    /// last part (a value of the wrong type, which TOML reports by
    /// position) — never a part of the key anywhere in the text.
    Key(String),
    /// A line number of a log.
    Line,
    /// A text on the error line (flags: what would be valid, not the
    /// echoed argument).
    Text(String),
}

struct Case {
    label: String,
    dir: PathBuf,
    args: Vec<String>,
    names: Names,
    /// The exit codes it may end with.
    expect: &'static [i32],
}

/// Bad input, refused.
const REFUSED: &[i32] = &[2];
/// A config value that may be valid (exit 0) or refused.
const VALID_OR_REFUSED: &[i32] = &[0, 2];

/// Run one case; `Err` says what went wrong.
fn run(case: &Case) -> Result<(), String> {
    let work = case.dir.join("work");
    std::fs::write(work.join("sentinel.txt"), "mine").unwrap();
    std::fs::create_dir_all(work.join("out")).unwrap();
    let bin_path = bin().get_program().to_owned();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_LIMIT_KB}; exec \"$0\" \"$@\""))
        .arg(&bin_path)
        .args(&case.args)
        .current_dir(&work)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("no answer within {TIME_LIMIT:?}"));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut err = String::new();
    use std::io::Read;
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    if std::fs::read_to_string(work.join("sentinel.txt"))
        .ok()
        .as_deref()
        != Some("mine")
    {
        return Err("the sentinel file beside --out was lost".into());
    }
    if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
        return Err(format!("panic: {err}"));
    }
    match status.code() {
        Some(c) if !case.expect.contains(&c) => Err(format!(
            "exit {c}, expected one of {:?}: {err}",
            case.expect
        )),
        Some(2) => check_message(&err, &case.names),
        Some(_) => Ok(()),
        None => Err(format!("killed by a signal: {err}")),
    }
}

fn check_message(err: &str, names: &Names) -> Result<(), String> {
    if let Names::Text(t) = names {
        // Flags: clap prints usage after its message.
        let line = err.lines().find(|l| l.starts_with("error: ")).unwrap_or("");
        return if line.contains(t.as_str()) {
            Ok(())
        } else {
            Err(format!("the error line does not say {t:?}: {err}"))
        };
    }
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    let Some(line) = lines.iter().find(|l| l.starts_with("error: ")) else {
        return Err(format!("exit 2 without an error line: {err}"));
    };
    if lines.iter().filter(|l| l.starts_with("error: ")).count() != 1 || lines.len() > 2 {
        return Err(format!("more than one line of error: {err}"));
    }
    let ok = match names {
        Names::Key(k) => {
            let leaf = k.rsplit('.').next().unwrap_or(k);
            // the key, or the section it is in as the thing that is wrong
            // (`popcode = (given)` where no population code applies)
            let section = k
                .match_indices('.')
                .any(|(i, _)| line.contains(&format!(": {} = ", &k[..i])));
            line.contains(k.as_str())
                || section
                || (line.contains(&format!("{leaf} = ")) && line.contains(", column "))
        }
        Names::Line => line.contains("line ") || has_file_line(line),
        Names::Text(_) => unreachable!(),
    };
    if ok {
        Ok(())
    } else {
        Err(format!("message does not name what is wrong: {line}"))
    }
}

/// `FILE:N:`, the compilers' way of naming a line.
fn has_file_line(s: &str) -> bool {
    s.split(':')
        .collect::<Vec<_>>()
        .windows(3)
        .any(|w| !w[1].is_empty() && w[1].bytes().all(|b| b.is_ascii_digit()) && !w[0].is_empty())
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) if f.is_finite() && f.abs() >= 1e6 => format!("{f:e}"),
        toml::Value::Integer(i) if i.unsigned_abs() >= 1 << 40 => format!("{i:e}"),
        v => v.to_string(),
    }
}

/// Run cases on two threads; panic listing every failure.
fn run_all(cases: Vec<Case>) {
    let n = cases.len();
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let t = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(c) = cases.get(i) else { break };
                    if let Err(e) = run(c) {
                        failures.lock().unwrap().push(format!("{}: {e}", c.label));
                    }
                }
            });
        }
    });
    let f = failures.into_inner().unwrap();
    eprintln!("{n} hostile cases in {:.1} s", t.elapsed().as_secs_f64());
    assert!(
        f.is_empty(),
        "{} of {n} cases failed:\n{}",
        f.len(),
        f.join("\n")
    );
}

/// Numeric leaves of a TOML table: (dotted key, array index).
fn numeric_leaves(t: &toml::Table, prefix: &str, out: &mut Vec<(String, Option<usize>)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Integer(_) | toml::Value::Float(_) => out.push((key, None)),
            toml::Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    if matches!(e, toml::Value::Integer(_) | toml::Value::Float(_)) {
                        out.push((key.clone(), Some(i)));
                    }
                }
            }
            toml::Value::Table(sub) => numeric_leaves(sub, &key, out),
            _ => {}
        }
    }
}

fn set(t: &mut toml::Table, key: &str, index: Option<usize>, v: toml::Value) {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().unwrap();
    let mut cur = t;
    for p in parts {
        cur = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default()))
            .as_table_mut()
            .unwrap();
    }
    match index {
        None => {
            cur.insert(last.to_string(), v);
        }
        Some(i) => {
            cur.get_mut(last).unwrap().as_array_mut().unwrap()[i] = v;
        }
    }
}

fn values() -> Vec<toml::Value> {
    use toml::Value::{Float, Integer};
    let mut v = vec![
        Integer(0),
        Integer(-1),
        Float(f64::NAN),
        Float(f64::INFINITY),
        Float(f64::NEG_INFINITY),
        Float(1e308),
        Integer(i64::MAX),
    ];
    if full() {
        v.extend([Float(-1e308), Float(1e-300), Integer(1 << 40), Float(0.5)]);
    }
    v
}

/// Keys the fixtures leave to defaults, with a valid value to mutate from.
fn absent_keys() -> Vec<(&'static str, &'static str, toml::Value)> {
    use toml::Value::Float;
    let arr3 = |a: f64, b: f64, c: f64| toml::Value::Array(vec![Float(a), Float(b), Float(c)]);
    vec![
        ("scenario", "robot.start", arr3(3.0, 2.5, 0.0)),
        ("scenario", "sensor.mount", arr3(0.0, 0.0, 0.0)),
        ("scenario", "sensor.noise_std", Float(0.01)),
        ("scenario", "sensor.min_range", Float(0.05)),
        ("scenario", "sensor.fov_deg", Float(360.0)),
        ("scenario", "world.nonconvex_fraction", Float(0.3)),
        ("experiment", "popcode.sigma_fraction", Float(0.05)),
        ("experiment", "popcode.max_range", Float(6.0)),
        ("experiment", "policy.min_hold_s", Float(1.0)),
        ("experiment", "policy.max_hold_s", Float(3.0)),
        ("experiment", "prediction.holdout_s", Float(120.0)),
        ("experiment", "prediction.known_per_step", Float(0.05)),
        ("experiment", "learner.still_preference", Float(0.0)),
        ("experiment", "learner.search_radius_fraction", Float(0.1)),
        ("experiment", "structure.contrast", Float(4.0)),
        ("experiment", "planning.max_seconds", Float(10.0)),
    ]
}

/// A case directory: the experiment and scenario written as tables.
fn write_case(root: &Path, i: usize, exp: &toml::Table, scen: &toml::Table) -> PathBuf {
    let dir = root.join(format!("case{i:04}"));
    std::fs::create_dir_all(dir.join("work")).unwrap();
    std::fs::write(dir.join("exp.toml"), toml::to_string(exp).unwrap()).unwrap();
    std::fs::write(dir.join("scen.toml"), toml::to_string(scen).unwrap()).unwrap();
    dir
}

fn load_table(p: &Path) -> toml::Table {
    std::fs::read_to_string(p).unwrap().parse().unwrap()
}

fn config_cases(root: &Path, exp_file: &Path, scen_file: &Path, tag: &str) -> Vec<Case> {
    let mut exp = load_table(exp_file);
    exp.insert("scenario".into(), "scen.toml".into());
    let scen = load_table(scen_file);
    let mut targets = Vec::new();
    let (mut e_keys, mut s_keys) = (Vec::new(), Vec::new());
    numeric_leaves(&exp, "", &mut e_keys);
    numeric_leaves(&scen, "", &mut s_keys);
    if !full() {
        e_keys.retain(|(k, _)| !k.starts_with("expected"));
    }
    for (k, i) in e_keys {
        targets.push(("experiment", k, i, None));
    }
    for (k, i) in s_keys {
        targets.push(("scenario", k, i, None));
    }
    for (file, key, base) in absent_keys() {
        let n = base.as_array().map_or(1, |a| a.len());
        for i in 0..n {
            let idx = base.as_array().map(|_| i);
            targets.push((file, key.to_string(), idx, Some(base.clone())));
        }
    }
    let mut cases = Vec::new();
    for (file, key, idx, base) in targets {
        for v in values() {
            let (mut e, mut s) = (exp.clone(), scen.clone());
            let t = if file == "experiment" { &mut e } else { &mut s };
            if let Some(b) = &base {
                set(t, &key, None, b.clone());
            }
            set(t, &key, idx, v.clone());
            let dir = write_case(root, CASE.fetch_add(1, Ordering::Relaxed), &e, &s);
            let label = format!(
                "{tag} {file} {key}{} = {}",
                idx.map_or(String::new(), |i| format!("[{i}]")),
                show(&v)
            );
            cases.push(Case {
                label,
                args: vec![
                    "run".into(),
                    "../exp.toml".into(),
                    "--quiet".into(),
                    "--out".into(),
                    "out/res".into(),
                ],
                dir,
                names: Names::Key(key.clone()),
                expect: match v {
                    toml::Value::Float(f) if !f.is_finite() => REFUSED,
                    _ => VALID_OR_REFUSED,
                },
            });
        }
    }
    cases
}

static CASE: AtomicUsize = AtomicUsize::new(0);

#[test]
fn mutated_configs_are_rejected_by_key_or_run_correctly() {
    let root = tempfile::tempdir().unwrap();
    let mut cases = config_cases(
        root.path(),
        &fixture("small.toml"),
        &fixture("small-scenario.toml"),
        "small",
    );
    cases.extend(config_cases(
        root.path(),
        &fixture("camera-small.toml"),
        &fixture("camera-small-scenario.toml"),
        "camera",
    ));
    if full() {
        let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        for s in [
            "car-like-360.toml",
            "differential-drive-hokuyo.toml",
            "unicycle-field.toml",
        ] {
            cases.extend(config_cases(
                root.path(),
                &fixture("small.toml"),
                &scen.join(s),
                s,
            ));
        }
    }
    run_all(cases);
}

/// A log simulated from the small fixture, as text.
fn small_log(root: &Path) -> String {
    let p = root.join("small.jsonl");
    let st = bin()
        .args([
            "simulate",
            fixture("small.toml").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    std::fs::read_to_string(p).unwrap()
}

/// Truncations and corruptions of a log's bytes, each with its label.
fn corruptions(text: &str) -> Vec<(String, Vec<u8>)> {
    let b = text.as_bytes();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let cuts = if full() { 40 } else { 8 };
    for k in 0..cuts {
        let at = (b.len() as u64 * (2 * k + 1) / (2 * cuts)) as usize;
        out.push((format!("truncated at byte {at}"), b[..at].to_vec()));
    }
    out.push(("empty".into(), Vec::new()));
    out.push(("header only".into(), format!("{}\n", lines[0]).into_bytes()));
    let mid = lines.len() / 2;
    let edit = |f: &dyn Fn(&mut Vec<String>)| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        f(&mut l);
        (l.join("\n") + "\n").into_bytes()
    };
    out.push((
        "a line deleted".into(),
        edit(&|l| {
            l.remove(mid);
        }),
    ));
    out.push((
        "a line repeated".into(),
        edit(&|l| {
            let x = l[mid].clone();
            l.insert(mid, x);
        }),
    ));
    out.push((
        "a line cut in half".into(),
        edit(&|l| {
            let h = l[mid].len() / 2;
            l[mid].truncate(h);
        }),
    ));
    out.push((
        "NaN reading".into(),
        edit(&|l| {
            l[mid] = l[mid].replacen("\"y\":[", "\"y\":[NaN,", 1);
        }),
    ));
    out.push((
        "huge reading".into(),
        edit(&|l| {
            l[mid] = l[mid].replacen("\"y\":[", "\"y\":[1e999,", 1);
        }),
    ));
    out.push((
        "time reversed".into(),
        edit(&|l| {
            l.swap(mid, mid + 1);
        }),
    ));
    out.push((
        "header garbled".into(),
        edit(&|l| {
            l[0] = l[0].replacen("{", "[", 1);
        }),
    ));
    let mut bad = b.to_vec();
    let at = b.len() / 3;
    bad[at] = 0xff;
    out.push(("not UTF-8".into(), bad));
    let mut zeros = b[..b.len() / 2].to_vec();
    zeros.extend(std::iter::repeat_n(0u8, 1 << 16));
    out.push(("zeros at the end".into(), zeros));
    out
}

#[test]
fn truncated_and_corrupted_logs_are_rejected_by_line() {
    let root = tempfile::tempdir().unwrap();
    let text = small_log(root.path());
    let mut cases = Vec::new();
    for (i, (label, bytes)) in corruptions(&text).into_iter().enumerate() {
        let dir = root.path().join(format!("log{i:03}"));
        std::fs::create_dir_all(dir.join("work")).unwrap();
        std::fs::write(dir.join("log.jsonl"), bytes).unwrap();
        cases.push(Case {
            label: format!("log {label}"),
            args: vec![
                "learn".into(),
                fixture("small.toml").to_str().unwrap().into(),
                "--log".into(),
                "../log.jsonl".into(),
                "--quiet".into(),
                "--out".into(),
                "out/res".into(),
            ],
            dir,
            names: Names::Line,
            expect: REFUSED,
        });
    }
    // Not a regular file.
    let dir = root.path().join("devzero");
    std::fs::create_dir_all(dir.join("work")).unwrap();
    let small = fixture("small.toml").to_str().unwrap().to_string();
    cases.push(Case {
        label: "log /dev/zero".into(),
        args: vec![
            "learn".into(),
            small.clone(),
            "--log".into(),
            "/dev/zero".into(),
            "--quiet".into(),
        ],
        dir,
        names: Names::Text("/dev/zero: not a regular file".into()),
        expect: REFUSED,
    });
    run_all(cases);
}

#[test]
fn bad_flags_are_rejected_by_name() {
    let root = tempfile::tempdir().unwrap();
    let small = fixture("small.toml").to_str().unwrap().to_string();
    let sweep = fixture("small-sweep.toml").to_str().unwrap().to_string();
    let long = vec!["0,1"; 20_000].join(" ");
    // each with what its error line must say beyond the echoed argument
    let flag_cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["predict", &small, "--commands", "1 0"],
            "is not a command \"a,b\" of two numbers",
        ),
        (
            vec!["predict", &small, "--commands", &long],
            "20000 commands; at most 200",
        ),
        (
            vec!["predict", &small, "--commands", "9,9"],
            "is not in the command alphabet",
        ),
        (
            vec!["predict", &small, "--commands", "nan,0"],
            "is not a command \"a,b\" of two numbers",
        ),
        (
            vec!["predict", &small, "--commands", ""],
            "give at least one command",
        ),
        (
            vec![
                "predict",
                &small,
                "--commands",
                "0,1",
                "--frame",
                "18446744073709551615",
            ],
            "held-out frames",
        ),
        (vec!["run", &small, "--seed", "-1"], "invalid digit"),
        (vec!["run", &small, "--seed", "1e3"], "invalid digit"),
        (
            vec!["run", &small, "--set", "duration_s"],
            "expected KEY=VALUE",
        ),
        (
            vec!["run", &small, "--set", "colour=3"],
            "unknown field `colour`, expected one of",
        ),
        (
            vec!["sweep", &sweep, "--set", "=3"],
            "the key is empty; expected KEY=VALUE",
        ),
        (
            vec![
                "predict",
                &small,
                "--commands",
                "0,1",
                "--set",
                "duration_s=-1",
            ],
            "duration_s = -1: must be a positive number of seconds",
        ),
        (vec!["run", "/dev/zero"], "not a regular file"),
        (vec!["run", "/nonexistent.toml"], "cannot read"),
        (vec!["run", &sweep], "is a sweep file"),
        (vec!["sweep", &small], "`sweep` takes a sweep file"),
        (
            vec![
                "bench", "learn", "--height", "4000", "--width", "4000", "--window", "31",
            ],
            "would need 71.8 GB; the limit is",
        ),
        (
            vec!["bench", "learn", "--height", "0"],
            "must be at least the window side",
        ),
        (
            vec!["bench", "learn", "--window", "4"],
            "the window side must be odd",
        ),
        (
            vec!["bench", "learn", "--threads", "0"],
            "give at least 1 thread",
        ),
    ];
    let mut cases = Vec::new();
    for (i, (args, names)) in flag_cases.into_iter().enumerate() {
        let dir = root.path().join(format!("flag{i:03}"));
        std::fs::create_dir_all(dir.join("work")).unwrap();
        let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        if a[0] != "bench" {
            a.extend(["--quiet".into(), "--out".into(), "out/res".into()]);
        }
        cases.push(Case {
            label: format!("flags {}", args.join(" ")),
            args: a,
            dir,
            names: Names::Text(names.into()),
            expect: REFUSED,
        });
    }
    run_all(cases);
}
