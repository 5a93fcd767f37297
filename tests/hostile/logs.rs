//! Real and simulated logs as people have them (issue 32 items 10, 12, 17,
//! 21b, 23 and the log parts of 26; issue 26 item 4): byte-order marks,
//! old-Mac line ends, blank lines after the end line, simulation headers
//! out of range, YAML alias bombs, WAL-mode bags in read-only directories,
//! sensor error codes, time that goes back or is not there, sparse logs.
//! Every log is forged here, in a temporary directory.

use crate::common::{bin, fixture, names_in};
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

/// Run the binary with `args` (killed after 60 s: a hang is a failure).
fn run(args: &[&std::ffi::OsStr]) -> Output {
    let mut child = bin()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("{args:?}: still running after 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit status `code`; the stderr.
fn expect(o: &Output, code: i32, what: &str) -> String {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{what}: {e}");
    if code == 2 {
        assert_eq!(e.trim().lines().count(), 1, "{what}: one line: {e}");
    }
    e
}

fn os(p: &Path) -> &std::ffi::OsStr {
    p.as_os_str()
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

// ---------------------------------------------------------------- CARMEN

/// A CARMEN log of `n` FLASER scans of 30 beams at `times(k)`: a robot
/// that drives forward for 25 scans, then stands for 25, and so on, past
/// a wall whose ranges move with it.
fn carmen(n: usize, times: impl Fn(usize) -> f64) -> String {
    let mut out = String::from("# forged\nPARAM robot_front_laser_max 80.0 0.0 host 0.0\n");
    let mut x = 0.0;
    for k in 0..n {
        if (k / 25) % 2 == 0 {
            x += 0.05;
        }
        let t = times(k);
        let r: Vec<String> = (0..30)
            .map(|i| {
                let a = i as f64 * 0.3 + x * 2.0;
                format!("{:.3}", 2.0 + 0.8 * a.sin() + 0.3 * (2.7 * a).cos())
            })
            .collect();
        let pose = format!("{x:.4} 0 0");
        out += &format!("ODOM {pose} 0 0 0 {t} host {t}\n");
        out += &format!("FLASER 30 {} {pose} {pose} {t} host {t}\n", r.join(" "));
    }
    out
}

const CARMEN_EXP: &str = "name = \"forged\"\n[log]\nformat = \"carmen\"\npath = \"t.clf\"\nfov_deg = 180.0\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = 5\nsettle_pairs = 0\n[popcode]\nrows = 10\ncells = 16\nmax_range = 4.0\n[learner]\nsearch_radius_cells = [3, 3]\n";

struct Forged {
    dir: tempfile::TempDir,
}

impl Forged {
    /// An experiment file `t.toml` (`toml`) beside a log `t.clf` (`log`).
    fn new(toml: &str, log: &[u8]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("t.toml"), toml).unwrap();
        std::fs::write(dir.path().join("t.clf"), log).unwrap();
        Forged { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// `run t.toml --out OUT` with `extra` flags.
    fn run(&self, out: &str, extra: &[&str]) -> Output {
        let (exp, out) = (self.path("t.toml"), self.path(out));
        let mut args = vec![os(&exp), "--quiet".as_ref(), "--out".as_ref(), os(&out)];
        args.extend(extra.iter().map(|s| std::ffi::OsStr::new(*s)));
        args.insert(0, "run".as_ref());
        run(&args)
    }
}

fn times_every(dt: f64) -> impl Fn(usize) -> f64 {
    move |k| 100.0 + k as f64 * dt
}

#[test]
fn carmen_bom_and_cr_line_ends_read_as_the_plain_log() {
    let plain = carmen(200, times_every(0.2));
    let f = Forged::new(CARMEN_EXP, plain.as_bytes());
    expect(&f.run("plain", &[]), 0, "plain");
    let want = summary(&f.path("plain"));
    let variants = [
        ("bom", format!("\u{feff}{plain}")),
        ("cr", plain.replace('\n', "\r")),
        ("crlf", plain.replace('\n', "\r\n")),
    ];
    for (name, text) in variants {
        std::fs::write(f.path("t.clf"), text).unwrap();
        expect(&f.run(name, &[]), 0, name);
        let got = summary(&f.path(name));
        for k in ["prediction", "structure", "tuples"] {
            assert_eq!(got[k], want[k], "{name}: {k}");
        }
        assert_eq!(got["log"]["scans"], want["log"]["scans"], "{name}");
    }
    // a byte-order mark inside the log (two files concatenated) is named
    let lines: Vec<&str> = plain.lines().collect();
    let glued = format!(
        "{}\n\u{feff}{}\n",
        lines[..11].join("\n"),
        lines[11..].join("\n")
    );
    std::fs::write(f.path("t.clf"), glued).unwrap();
    let e = expect(&f.run("glued", &[]), 2, "BOM inside");
    assert!(
        e.contains("t.clf") && e.contains("line 12") && e.contains("U+FEFF"),
        "{e}"
    );
}

#[test]
fn a_scan_back_in_time_is_dropped_and_counted() {
    // scan 120 is 0.11 s before scan 119 (as in the Intel log's line 5647)
    let log = carmen(200, |k| {
        100.0 + k as f64 * 0.2 - if k == 120 { 0.31 } else { 0.0 }
    });
    let f = Forged::new(CARMEN_EXP, log.as_bytes());
    expect(&f.run("out", &[]), 0, "one scan back in time");
    let s = summary(&f.path("out"));
    assert_eq!(s["log"]["scans"], 199, "{}", s["log"]);
    assert_eq!(s["log"]["scans_dropped_time_back"], 1, "{}", s["log"]);
    let report = std::fs::read_to_string(f.path("out/report.md")).unwrap();
    // line of scan 120: 2 header lines, then ODOM + FLASER per scan
    assert!(
        report.contains("1 scans dropped: time went back (the first at line 244)"),
        "{report}"
    );
    // odometry with time 0 between the scans (as in the Intel log) is
    // dropped and counted when the poses come from it
    let mut zeroed = 0;
    let zeros: Vec<String> = log
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if l.starts_with("ODOM") && i % 20 == 0 && i > 2 {
                zeroed += 1;
                let f: Vec<&str> = l.split_whitespace().collect();
                format!("{} 0 {} 0", f[..7].join(" "), f[8])
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(zeroed >= 5);
    std::fs::write(f.path("t.clf"), zeros.join("\n") + "\n").unwrap();
    let o = f.run("zeros", &["--set", "log.pose_from=\"ODOM\""]);
    expect(&o, 0, "ODOM at time 0");
    let s = summary(&f.path("zeros"));
    assert_eq!(
        s["log"]["odometry_dropped_time_back"], zeroed,
        "{}",
        s["log"]
    );
    let report = std::fs::read_to_string(f.path("zeros/report.md")).unwrap();
    assert!(report.contains(&format!(
        "{zeroed} odometry messages dropped: time went back"
    )));
}

#[test]
fn a_log_with_no_usable_time_needs_log_period_s() {
    let cases: [(&str, Box<dyn Fn(usize) -> f64>); 3] = [
        ("all zero", Box::new(|_| 0.0)),
        ("backwards", Box::new(|k| 1000.0 - k as f64 * 0.2)),
        // more than half the steps back or equal
        ("mostly not forward", Box::new(|k| (k / 3) as f64 * 0.2)),
    ];
    for (what, times) in cases {
        let f = Forged::new(CARMEN_EXP, carmen(200, times).as_bytes());
        let e = expect(&f.run("out", &[]), 2, what);
        assert!(
            e.contains("log.period_s") && e.contains("no usable time") && e.contains("t.clf"),
            "{what}: {e}"
        );
        assert!(e.contains("of the 199 steps"), "{what}: {e}");
        // with the period the scans are evenly spaced and the log runs
        expect(&f.run("spaced", &["--set", "log.period_s=0.2"]), 0, what);
        let s = summary(&f.path("spaced"));
        assert_eq!(s["log"]["period_s"], 0.2, "{what}");
        assert_eq!(s["log"]["scans"], 200, "{what}");
        assert_eq!(s["log"]["median_period_s"], 0.2, "{what}");
        let report = std::fs::read_to_string(f.path("spaced/report.md")).unwrap();
        assert!(
            report.contains("evenly spaced at log.period_s = 0.2 s"),
            "{report}"
        );
    }
    // the key is checked, and refused where time is needed to pair poses
    let f = Forged::new(CARMEN_EXP, carmen(200, |_| 0.0).as_bytes());
    for (set, want) in [
        ("log.period_s=0", "log.period_s = 0"),
        ("log.period_s=nan", "log.period_s = NaN"),
        ("log.pose_from=\"ODOM\"", "ODOM lines at their times"),
    ] {
        let mut args = vec!["--set", set];
        if set.contains("pose_from") {
            args.extend(["--set", "log.period_s=0.2"]);
        }
        let e = expect(&f.run("bad", &args), 2, set);
        assert!(e.contains(want) && e.contains("period_s"), "{set}: {e}");
    }
}

#[test]
fn a_sparse_log_learns_what_it_can_and_names_the_gaps() {
    // 1.5 s between scans, and 6 gaps of 20 s
    let log = carmen(200, |k| 10.0 + k as f64 * 1.5 + (k / 30) as f64 * 20.0);
    let f = Forged::new(CARMEN_EXP, log.as_bytes());
    expect(&f.run("out", &[]), 0, "sparse");
    let s = summary(&f.path("out"));
    assert_eq!(s["log"]["median_period_s"], 1.5, "{}", s["log"]);
    assert_eq!(s["log"]["dropped_gap"], 6, "{}", s["log"]);
    let report = std::fs::read_to_string(f.path("out/report.md")).unwrap();
    assert!(report.contains("6 for a time gap > 4.5 s"), "{report}");
}

// ------------------------------------------------------------ BreezySLAM

/// A BreezySLAM log of `n` scans of 40 beams (mm) driving forward and
/// standing in turns; beams 0..4 read `code` mm (a URG error code).
fn breezy(n: usize, code: u32) -> String {
    let mut out = String::new();
    let (mut l, mut r) = (0u64, 0u64);
    for k in 0..n {
        if (k / 25) % 2 == 0 {
            l += 40;
            r += 40;
        }
        let t = 1_000_000 + k as u64 * 100_000;
        let zeros = vec!["0"; 20].join(" ");
        let ranges: Vec<String> = (0..40)
            .map(|i| {
                if i < 4 {
                    return code.to_string();
                }
                let a = i as f64 * 0.25 + l as f64 * 0.002;
                format!("{}", (2000.0 + 700.0 * a.sin()) as u32)
            })
            .collect();
        out += &format!("{t} 0 {l} {r} {zeros} {}\n", ranges.join(" "));
    }
    out
}

const BREEZY_EXP: &str = "name = \"forged\"\n[log]\nformat = \"breezyslam\"\npath = \"t.clf\"\nfov_deg = 240.0\n[odometry]\nmodel = \"differential-drive\"\nticks_per_turn = 2000.0\nwheel_radius = 0.077\nmin_pairs = 5\nsettle_pairs = 0\n[popcode]\nrows = 10\ncells = 16\nmax_range = 4.0\n[learner]\nsearch_radius_cells = [3, 3]\n";

#[test]
fn urg_error_codes_are_no_return_and_counted() {
    let f = Forged::new(BREEZY_EXP, breezy(200, 7).as_bytes());
    expect(&f.run("out", &[]), 0, "error codes");
    let s = summary(&f.path("out"));
    // 4 of 40 beams of 200 scans are the code 7 mm: no return
    assert_eq!(s["log"]["error_codes"], 800, "{}", s["log"]);
    assert_eq!(s["log"]["error_codes_below_m"], 0.02, "{}", s["log"]);
    assert_eq!(s["log"]["invalid_fraction"], 0.1, "{}", s["log"]);
    let report = std::fs::read_to_string(f.path("out/report.md")).unwrap();
    assert!(
        report.contains("800 readings in (0, 0.02 m) are the sensor's error codes"),
        "{report}"
    );
    // 0 turns the band off: 7 mm is then a (very short) range
    expect(
        &f.run("off", &["--set", "log.error_codes_below_m=0"]),
        0,
        "off",
    );
    let s = summary(&f.path("off"));
    assert_eq!(s["log"]["invalid_fraction"], 0.0, "{}", s["log"]);
    assert!(s["log"].get("error_codes").is_none(), "{}", s["log"]);
    for v in ["-0.01", "2", "nan"] {
        let e = expect(
            &f.run("bad", &["--set", &format!("log.error_codes_below_m={v}")]),
            2,
            v,
        );
        assert!(
            e.contains("log.error_codes_below_m") && e.contains("[0, 1]"),
            "{v}: {e}"
        );
    }
}

// ------------------------------------------------------- simulation logs

/// A simulated log of the small fixture; its lines.
fn simulated(dir: &Path) -> Vec<String> {
    let log = dir.join("sim.jsonl");
    let o = run(&[
        "simulate".as_ref(),
        os(&fixture("small.toml")),
        "--quiet".as_ref(),
        "--out".as_ref(),
        os(&log),
    ]);
    expect(&o, 0, "simulate");
    std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

fn learn(dir: &Path, text: &[u8], out: &str) -> Output {
    let log = dir.join("x.jsonl");
    std::fs::write(&log, text).unwrap();
    let out = dir.join(out);
    run(&[
        "learn".as_ref(),
        os(&fixture("small.toml")),
        "--quiet".as_ref(),
        "--log".as_ref(),
        os(&log),
        "--out".as_ref(),
        os(&out),
    ])
}

#[test]
fn simulation_log_headers_out_of_range_name_the_field() {
    let d = tempfile::tempdir().unwrap();
    let lines = simulated(d.path());
    let head: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
    let cases: [(&str, serde_json::Value); 9] = [
        ("shard", serde_json::json!([0, 0])),
        ("shard", serde_json::json!([5, 3])),
        ("shard", serde_json::json!([0, 1_000_000])),
        ("frame_period_s", serde_json::json!(0.0)),
        ("frame_period_s", serde_json::json!(-0.1)),
        ("readings", serde_json::json!(0)),
        ("range", serde_json::json!([5.0, 1.0])),
        ("alphabet", serde_json::json!([])),
        ("arena", serde_json::json!([0.0, 5.0])),
    ];
    for (field, v) in cases {
        let mut h = head.clone();
        h[field] = v.clone();
        let mut text = vec![h.to_string()];
        text.extend(lines[1..].iter().cloned());
        let o = learn(d.path(), (text.join("\n") + "\n").as_bytes(), "out");
        let e = expect(&o, 2, &format!("{field} = {v}"));
        assert!(
            e.contains("x.jsonl:1:") && e.contains(&format!("header field `{field}`")),
            "{field} = {v}: {e}"
        );
    }
    // holdout_from past the frames
    let mut h = head.clone();
    h["holdout_from"] = serde_json::json!(1_000_000);
    let mut text = vec![h.to_string()];
    text.extend(lines[1..].iter().cloned());
    let e = expect(
        &learn(d.path(), (text.join("\n") + "\n").as_bytes(), "out"),
        2,
        "holdout",
    );
    assert!(
        e.contains("holdout_from") && e.contains(&format!("x.jsonl:{}:", lines.len())),
        "{e}"
    );
}

#[test]
fn simulation_logs_with_bom_cr_and_trailing_blank_lines_are_read() {
    let d = tempfile::tempdir().unwrap();
    let lines = simulated(d.path());
    let plain = lines.join("\n") + "\n";
    expect(&learn(d.path(), plain.as_bytes(), "plain"), 0, "plain");
    let want = crate::common::result_bytes(&d.path().join("plain/summary.json"));
    let variants = [
        ("bom", format!("\u{feff}{plain}")),
        ("cr", plain.replace('\n', "\r")),
        ("blank", format!("{plain}\n\n  \n")),
    ];
    for (name, text) in variants {
        expect(&learn(d.path(), text.as_bytes(), name), 0, name);
        let got = crate::common::result_bytes(&d.path().join(name).join("summary.json"));
        // the summary names the log file, which is the same path
        assert!(got == want, "{name}: another summary");
    }
    // anything but blank lines after the end line names its line
    let n = lines.len();
    let e = expect(
        &learn(
            d.path(),
            format!("{plain}\n{}\n", lines[1]).as_bytes(),
            "after",
        ),
        2,
        "after the end",
    );
    assert!(
        e.contains(&format!("x.jsonl:{}:", n + 2)) && e.contains("after the end line"),
        "{e}"
    );
}

// ---------------------------------------------------------------- bags

#[test]
fn yaml_aliases_in_bag_metadata_are_refused_at_once() {
    let d = tempfile::tempdir().unwrap();
    let bag = d.path().join("bag");
    std::fs::create_dir(&bag).unwrap();
    // a billion laughs: 9 levels of 9 aliases, 1.7 KB
    let mut y = String::from("a0: &a0 [\"lol\"]\n");
    for i in 1..10 {
        let refs: Vec<String> = (0..9).map(|_| format!("*a{}", i - 1)).collect();
        y += &format!("a{i}: &a{i} [{}]\n", refs.join(", "));
    }
    y += "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  relative_file_paths: [bag_0.db3]\n  topics_with_message_count: *a9\n";
    std::fs::write(bag.join("metadata.yaml"), &y).unwrap();
    let exp = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/real-mit-csail-rosbag2.toml");
    let start = Instant::now();
    let o = run(&[
        "run".as_ref(),
        os(&exp),
        "--quiet".as_ref(),
        "--log".as_ref(),
        os(&bag),
        "--out".as_ref(),
        os(&d.path().join("out")),
    ]);
    let e = expect(&o, 2, "aliases");
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert!(
        e.contains("metadata.yaml") && e.contains("line 1") && e.contains("an anchor (&name)"),
        "{e}"
    );
    // an alias without its anchor's line (anchor on a value) is named too
    let y = "rosbag2_bagfile_information:\n  storage_identifier: &s sqlite3\n  other: *s\n";
    std::fs::write(bag.join("metadata.yaml"), y).unwrap();
    let o = run(&[
        "run".as_ref(),
        os(&exp),
        "--quiet".as_ref(),
        "--log".as_ref(),
        os(&bag),
        "--out".as_ref(),
        os(&d.path().join("out")),
    ]);
    let e = expect(&o, 2, "anchor on a value");
    assert!(e.contains("line 2") && e.contains("anchor"), "{e}");
}

/// A WAL-mode SQLite3 bag of `n` scans and poses, driving and standing.
fn wal_bag(dir: &Path, n: usize) {
    use crate::common::bag;
    let topics = [
        ("/scan", "sensor_msgs/msg/LaserScan"),
        ("/odom", "nav_msgs/msg/Odometry"),
    ];
    let mut msgs = Vec::new();
    let mut x = 0.0;
    for k in 0..n {
        if (k / 25) % 2 == 0 {
            x += 0.05;
        }
        let t = 10.0 + k as f64 * 0.2;
        let ns = (t * 1e9) as i64;
        let r: Vec<f32> = (0..30)
            .map(|i| {
                let a = i as f64 * 0.3 + x * 2.0;
                (2.0 + 0.8 * a.sin() + 0.3 * (2.7 * a).cos()) as f32
            })
            .collect();
        msgs.push((0, ns, bag::laser_scan(t, [-1.5, 1.5], 30.0, &r)));
        msgs.push((1, ns, bag::odometry(t, [x, 0.0, 0.0], [0.0, 0.0])));
    }
    bag::write_sqlite(dir, &topics, &msgs);
    let c = rusqlite::Connection::open(dir.join("bag_0.db3")).unwrap();
    let mode: String = c
        .query_row("PRAGMA journal_mode=WAL", [], |r| r.get(0))
        .unwrap();
    assert_eq!(mode, "wal");
}

#[test]
fn a_wal_bag_in_a_read_only_directory_is_read_and_left_as_it_was() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().unwrap();
    let bag = d.path().join("bag");
    wal_bag(&bag, 200);
    let before = names_in(&bag);
    assert_eq!(before, ["bag_0.db3", "metadata.yaml"]);
    let exp = d.path().join("t.toml");
    std::fs::write(
        &exp,
        "name = \"forged\"\n[log]\nformat = \"rosbag2\"\npath = \"bag\"\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = 5\nsettle_pairs = 0\n[popcode]\nrows = 10\ncells = 16\nmax_range = 4.0\n[learner]\nsearch_radius_cells = [3, 3]\n",
    )
    .unwrap();
    let bytes = std::fs::read(bag.join("bag_0.db3")).unwrap();
    std::fs::set_permissions(&bag, std::fs::Permissions::from_mode(0o555)).unwrap();
    let o = run(&[
        "run".as_ref(),
        os(&exp),
        "--quiet".as_ref(),
        "--out".as_ref(),
        os(&d.path().join("out")),
    ]);
    std::fs::set_permissions(&bag, std::fs::Permissions::from_mode(0o755)).unwrap();
    expect(&o, 0, "read-only WAL bag");
    assert_eq!(names_in(&bag), before, "nothing written into the bag");
    assert!(std::fs::read(bag.join("bag_0.db3")).unwrap() == bytes);
    assert_eq!(summary(&d.path().join("out"))["log"]["scans"], 200);
    // a -wal file left by a recorder that was killed holds messages not
    // in the database: refused, not read short
    std::fs::write(bag.join("bag_0.db3-wal"), b"pending").unwrap();
    let o = run(&[
        "run".as_ref(),
        os(&exp),
        "--quiet".as_ref(),
        "--out".as_ref(),
        os(&d.path().join("out2")),
    ]);
    let e = expect(&o, 2, "pending WAL");
    assert!(
        e.contains("bag_0.db3-wal") && e.contains("checkpoint"),
        "{e}"
    );
}

// ---------------------------------------------------------- fit commands

/// Frames shifted by command: 60 frames of a 12 × 16 image, commands
/// `j,0` changing every 5 frames; the CSV rows.
fn fit_data(dir: &Path) -> (PathBuf, Vec<String>) {
    use dds::diffeo::Diffeo;
    use dds::domain::Domain;
    use npyz::WriterBuilder;
    const SHIFTS: [(i32, i32); 3] = [(0, 0), (0, 2), (1, 0)];
    let d = Domain::new_2d(12, true, 16, true);
    let mut y = dds::synthetic::random_image(d, 3);
    let (mut values, mut rows) = (Vec::new(), Vec::new());
    for k in 0..60 {
        values.extend_from_slice(&y);
        let j = (k / 5) % SHIFTS.len();
        rows.push(format!("{j},0"));
        let (dr, dc) = SHIFTS[j];
        y = Diffeo::translation(d, dr, dc).apply(&y);
    }
    let frames = dir.join("frames.npy");
    let f = std::fs::File::create(&frames).unwrap();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[60, 12, 16])
        .writer(std::io::BufWriter::new(f))
        .begin_nd()
        .unwrap();
    w.extend(values).unwrap();
    w.finish().unwrap();
    (frames, rows)
}

fn fit(dir: &Path, frames: &Path, csv: &str, out: &str) -> Output {
    let c = dir.join(format!("{out}.csv"));
    std::fs::write(&c, csv).unwrap();
    run(&[
        "fit".as_ref(),
        "--frames".as_ref(),
        os(frames),
        "--commands".as_ref(),
        os(&c),
        "--wrap".as_ref(),
        "both".as_ref(),
        "--search-radius".as_ref(),
        "2,3".as_ref(),
        "--out".as_ref(),
        os(&dir.join(out)),
    ])
}

#[test]
fn a_commands_csv_with_a_bom_is_not_shifted_and_a_header_is_said() {
    let d = tempfile::tempdir().unwrap();
    let (frames, rows) = fit_data(d.path());
    let plain = rows.join("\n") + "\n";
    let e = expect(&fit(d.path(), &frames, &plain, "plain"), 0, "plain");
    assert!(!e.contains("header"), "{e}");
    // what was learned: the tables and the tuples per command (the model
    // file and summary also name the commands file)
    let learned = |name: &str| {
        let s = summary(&d.path().join(name));
        let table = std::fs::read(d.path().join(name).join("distance.csv")).unwrap();
        (s["counts"].clone(), s["tuples"].clone(), table)
    };
    let want = learned("plain");
    for (name, csv) in [
        ("bom", format!("\u{feff}{plain}")),
        ("cr", plain.replace('\n', "\r")),
    ] {
        let e = expect(&fit(d.path(), &frames, &csv, name), 0, name);
        assert!(!e.contains("header"), "{name}: {e}");
        assert!(
            learned(name) == want,
            "{name}: learned otherwise (commands shifted?)"
        );
    }
    // a header is said, on stderr and in the report
    let e = expect(
        &fit(d.path(), &frames, &format!("v,w\n{plain}"), "header"),
        0,
        "header",
    );
    assert!(
        e.contains("header.csv")
            && e.contains("line 1 (\"v,w\")")
            && e.contains("read as a header"),
        "{e}"
    );
    let report = std::fs::read_to_string(d.path().join("header/report.md")).unwrap();
    assert!(report.contains("`v,w`, read as a header"), "{report}");
    // a byte-order mark inside is named with its line
    let inside = plain.replacen("\n1,0", "\n\u{feff}1,0", 1);
    let e = expect(&fit(d.path(), &frames, &inside, "inside"), 2, "BOM inside");
    assert!(
        e.contains("inside.csv") && e.contains("line 6") && e.contains("U+FEFF"),
        "{e}"
    );
}
