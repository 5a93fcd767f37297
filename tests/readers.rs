//! The real-log readers on the logs in `../shared/data/` (beside the
//! checkout): they read whole, and random truncations and corruptions of
//! valid lines never panic and always give an error naming the line.
//! With CI set a missing log is a failure, not a skip (`common::missing`).

mod common;

use common::bag;
use diffeolab::reallog::rosbag2::Topics;
use diffeolab::reallog::{Format, LogReader, LogSource, Odometry, ReadError, Reader, Scan};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

use common::data;

fn head(p: &Path, n: usize) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .take(n)
        .map(String::from)
        .collect()
}

#[test]
fn whole_logs_read_without_error() {
    // the scan counts of ../shared/data/README.md: one per FLASER line,
    // one per line
    for (name, fmt, beams, n) in [
        ("mit-csail.clf", Format::Carmen, 361, 1988),
        ("breezyslam_exp1.dat", Format::BreezySlam, 683, 756),
    ] {
        let Some(p) = data(name) else { continue };
        let scans: Vec<_> = Reader::open(&p, fmt, None, 80.0)
            .unwrap()
            .map(|s| s.unwrap())
            .collect();
        assert_eq!(scans.len(), n, "{name}");
        assert!(scans.iter().all(|s| s.ranges.len() == beams), "{name}");
        let invalid = scans
            .iter()
            .flat_map(|s| &s.ranges)
            .filter(|r| r.is_nan())
            .count();
        assert!(invalid > 0, "{name}: no-return readings are marked invalid");
    }
}

/// Line `which` of `lines` damaged in one of five ways: `0` cut at `cut`
/// (one character kept), `1` `junk` inserted at `cut`, `2` `junk` as a
/// second field, `3` a numeric field inserted at the field boundary nearest
/// `cut`, after the second field (all fields still numbers, the CARMEN beam
/// count intact: only the field count is wrong), `4`
/// `junk` appended as a last field. Modes 3 and 4 reach the reader's "more
/// fields than … has" check, which modes 0–2 cannot. Returns the text and
/// the 1-based line number.
fn corrupt(lines: &[String], which: usize, cut: usize, junk: &str, mode: u8) -> (String, u64) {
    let mut v = lines.to_vec();
    let line = &mut v[which];
    let cut = cut % line.len().max(1);
    match mode {
        0 => line.truncate(cut.max(1)),  // truncated line
        1 => line.insert_str(cut, junk), // junk inside a field
        2 => *line = line.replacen(' ', &format!(" {junk} "), 1), // an extra field
        3 => {
            // after the second field at the earliest: a CARMEN beam count stays
            let second = line.match_indices(' ').nth(1).map_or(0, |(i, _)| i);
            let cut = cut.max(second);
            let at = line[cut..].find(' ').map_or(line.len(), |i| cut + i);
            line.insert_str(at, " 1.5");
        }
        _ => line.push_str(&format!(" {junk}")),
    }
    (v.join("\n") + "\n", which as u64 + 1)
}

/// The corruptions the property reaches only by chance, once each: junk
/// starting with `#` at column 0 turns a CARMEN line into a comment (one
/// scan fewer, no error); an extra numeric field and an extra last field
/// reach the "more fields" check of both formats.
#[test]
fn rare_corruptions_a_comment_and_extra_fields() {
    if let Some(p) = data("mit-csail.clf") {
        let lines = head(&p, 12);
        let (text, _) = corrupt(&lines, 5, 0, "#x", 1);
        let r: Vec<_> = Reader::new(&p, text.as_bytes(), Format::Carmen, Some(361), 80.0).collect();
        assert!(r.iter().all(|s| s.is_ok()));
        assert_eq!(r.len(), 8, "the line became a comment");
        for (mode, cut) in [(3, 0), (3, 100), (3, 3999), (4, 0)] {
            let (text, _) = corrupt(&lines, 5, cut, "x", mode);
            let e = Reader::new(&p, text.as_bytes(), Format::Carmen, Some(361), 80.0)
                .find_map(|s| s.err())
                .unwrap()
                .to_string();
            assert!(
                e.contains(":6: more fields than a FLASER line with 361 beams has"),
                "{e}"
            );
        }
    }
    if let Some(p) = data("breezyslam_exp1.dat") {
        let lines = head(&p, 8);
        for (mode, cut) in [(3, 0), (3, 2000), (4, 0)] {
            let (text, _) = corrupt(&lines, 2, cut, "x", mode);
            let e = Reader::new(&p, text.as_bytes(), Format::BreezySlam, Some(683), 80.0)
                .find_map(|s| s.err())
                .unwrap()
                .to_string();
            assert!(
                e.contains(":3: 708 fields where a scan of 683 beams has 707"),
                "{e}"
            );
        }
    }
}

proptest! {
    // 64 cases from a pinned seed (as tests/properties.rs): every run tries
    // the same corruptions; PROPTEST_RNG_SEED=N explores others
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(20120514),
            fixed => fixed,
        },
        failure_persistence: common::proptest_persistence(),
        .. ProptestConfig::default()
    })]

    #[test]
    fn corrupted_carmen_lines_are_rejected_with_their_line(which in 3usize..12, cut in 0usize..4000, mode in 0u8..5, junk in "[#%@xz]{1,4}") {
        let Some(p) = data("mit-csail.clf") else { return Ok(()) };
        let lines = head(&p, 12);
        let (text, line) = corrupt(&lines, which, cut, &junk, mode);
        let r: Vec<_> = Reader::new(&p, text.as_bytes(), Format::Carmen, Some(361), 80.0).collect();
        let e = r.iter().find_map(|s| s.as_ref().err());
        let corrupted = text.lines().nth(line as usize - 1).unwrap();
        let fields = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();
        let (now, was) = (fields(corrupted), fields(&lines[line as usize - 1]));
        // what the line became, decided from the text alone (never by luck):
        if corrupted.starts_with('#') {
            // `#` at column 0 (junk inserted at cut 0): a comment, skipped
            prop_assert!(e.is_none(), "a comment was rejected: {:?}", e);
            prop_assert_eq!(r.len(), 8);
        } else if now.len() == was.len() && now[..now.len() - 2] == was[..was.len() - 2] {
            // only host or logger_timestamp changed (free text, never
            // parsed): still a valid FLASER line
            prop_assert!(e.is_none(), "a valid line was rejected: {:?}", e);
            prop_assert_eq!(r.len(), 9);
        } else {
            let msg = e.map(|e| e.to_string());
            prop_assert!(msg.as_ref().is_some_and(|m| m.contains(&format!(":{line}:"))), "mode {}: {:?} for {:?}", mode, msg, corrupted);
            if mode >= 3 {
                let m = msg.unwrap();
                prop_assert!(m.contains("more fields than a FLASER line with 361 beams has"), "{}", m);
            }
        }
    }

    #[test]
    fn corrupted_breezyslam_lines_are_rejected_with_their_line(which in 0usize..8, cut in 0usize..4000, mode in 0u8..5, junk in "[#%@xz]{1,4}") {
        let Some(p) = data("breezyslam_exp1.dat") else { return Ok(()) };
        let lines = head(&p, 8);
        let (text, line) = corrupt(&lines, which, cut, &junk, mode);
        let r: Vec<_> = Reader::new(&p, text.as_bytes(), Format::BreezySlam, Some(683), 80.0).collect();
        let e = r.iter().find_map(|s| s.as_ref().err());
        // a cut of only trailing white space leaves the same fields: a valid line
        let fields = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();
        let corrupted = text.lines().nth(line as usize - 1).unwrap_or("");
        if fields(corrupted) == fields(&lines[line as usize - 1]) {
            prop_assert!(e.is_none(), "an intact line was rejected: {:?}", e);
            prop_assert_eq!(r.len(), 8);
            return Ok(());
        }
        prop_assert!(e.is_some(), "a corrupted line must be rejected");
        let msg = e.unwrap().to_string();
        prop_assert!(msg.contains(&format!(":{line}:")), "{msg}");
        if mode >= 3 {
            prop_assert!(msg.contains("708 fields where a scan of 683 beams has 707"), "{}", msg);
        }
    }
}

/// The shipped real-log experiments, as run by `diffeolab run`: every
/// moving command with at least `MIN_HELD_OUT` held-out pairs predicts one
/// step at least `MIN_GAIN` (15 %) better than "no change", the still
/// command is detected null and is the nearest to the identity, and it is
/// predicted as the identity
/// (`prediction.null_identity`): exactly the baseline's error (the
/// baseline is the still command's own exact model).
#[test]
fn real_log_experiments_predict_better_than_no_change() {
    const MIN_HELD_OUT: u64 = 20;
    const MIN_GAIN: f64 = 0.15;
    for (exp, log) in [
        ("real-mit-csail.toml", "mit-csail.clf"),
        ("real-breezyslam.toml", "breezyslam_exp1.dat"),
        ("real-mit-csail-rosbag2.toml", "mit-csail-rosbag2"),
    ] {
        let Some(log) = data(log) else { continue };
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("experiments")
            .join(exp);
        let diffeolab::experiment::check::Experiment::Single(e) =
            diffeolab::experiment::check::load_experiment_with(&p, Some(&log))
                .and_then(diffeolab::experiment::real::measure)
                .unwrap()
        else {
            panic!("single")
        };
        let real = e.real.clone().unwrap();
        let frames = diffeolab::experiment::real::frames(&real).unwrap();
        let o = diffeolab::experiment::pipeline::learn(&e, frames, Some(real.holdout_from), |_| {})
            .unwrap();
        // its summary.json, with the log section, reads back as written
        let s = diffeolab::experiment::summary::Summary::new(&e, &o);
        let text = s.to_json();
        let back: diffeolab::experiment::summary::Summary = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s, "{exp}");
        assert_eq!(back.to_json(), text, "{exp}");
        assert_eq!(back.log.as_ref().unwrap().scans, real.stats.scans, "{exp}");
        assert!(back.prediction.is_some(), "{exp}");
        let still = e.alphabet.iter().position(|u| *u == [0.0, 0.0]).unwrap();
        assert_eq!(o.structure.null_commands, vec![still], "{exp}");
        let nearest = (0..e.alphabet.len())
            .min_by(|&a, &b| o.tables.identity_raw[a].total_cmp(&o.tables.identity_raw[b]))
            .unwrap();
        assert_eq!(
            nearest, still,
            "{exp}: the still command is nearest the identity"
        );
        let stats = o.prediction.as_ref().unwrap().stats.clone();
        let mut moving = 0;
        for s in stats
            .iter()
            .filter(|s| s.horizon == 1 && s.samples >= MIN_HELD_OUT)
        {
            if s.command == still {
                assert_eq!(s.error, s.baseline_error, "{exp} still: {s:?}");
            } else {
                moving += 1;
                // issue 15's bar: at least 15 % better than "no change"
                assert!(
                    s.error <= (1.0 - MIN_GAIN) * s.baseline_error,
                    "{exp} {:?}: {s:?}",
                    e.alphabet[s.command]
                );
            }
        }
        assert!(moving >= 1, "{exp}: at least one moving command evaluated");
    }
}

/// A dropped pair (gap, unsettled or rare command) is never learned, with
/// `skip_contacts` at its default (false; a real log refuses the key, as it
/// records no contacts): each command learns from its training pairs only
/// (it once learned every dropped pair as the first command).
#[test]
fn dropped_pairs_are_not_learned_without_skip_contacts() {
    if data("mit-csail.clf").is_none() {
        return;
    }
    let exp = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/real-mit-csail.toml");
    let out = tempfile::tempdir().unwrap();
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_diffeolab"))
        .arg("run")
        .arg(&exp)
        // the still gate would drop a few stationary moving pairs too
        .args(["--set", "learner.still_gate=0"])
        .args(["--quiet", "--out"])
        .arg(out.path().join("r"))
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("r/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["tuple_interval_frames"], 1);
    for t in s["tuples_per_command"].as_array().unwrap() {
        let pairs = s["log"]["pairs_per_command"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["command"] == t["command"])
            .unwrap();
        let (tuples, training) = (
            t["tuples"].as_u64().unwrap(),
            pairs["training"].as_u64().unwrap(),
        );
        assert!(
            tuples <= training,
            "{}: {tuples} tuples from {training} training pairs",
            t["command"]
        );
        assert!(
            tuples + 2 >= training,
            "{}: {tuples} of {training}",
            t["command"]
        );
    }
}

fn source(path: &Path, format: Format, topics: Topics) -> LogSource {
    LogSource {
        path: path.to_path_buf(),
        format,
        laser: None,
        pose_from: None,
        beams: None,
        no_return_at: 80.0,
        topics,
        period_s: None,
        error_codes_below: 0.0,
    }
}

fn read_all(s: &LogSource) -> (Vec<Scan>, diffeolab::reallog::ReadReport) {
    let mut r = LogReader::open(s).unwrap();
    let scans = r.by_ref().map(|s| s.unwrap()).collect();
    (scans, r.report().clone())
}

/// The shipped bag holds the scans and poses of the shipped CARMEN log:
/// the same ranges bit for bit (and the same no-returns), the same poses
/// (the heading through a quaternion: within 1e-12 rad) and times (through
/// integer nanoseconds: within 1 µs).
#[test]
fn the_mit_bag_has_the_scans_and_poses_of_the_clf() {
    let (Some(clf), Some(bag)) = (data("mit-csail.clf"), data("mit-csail-rosbag2")) else {
        return;
    };
    let (a, ra) = read_all(&source(&clf, Format::Carmen, Topics::default()));
    let (b, rb) = read_all(&source(&bag, Format::Rosbag2, Topics::default()));
    assert_eq!(a.len(), 1988);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let bits = |s: &Scan| s.ranges.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "scan at line {}", x.line);
        assert!((x.t - y.t).abs() < 1e-6, "{} {}", x.t, y.t);
        let (Odometry::Pose(p), Odometry::Pose(q)) = (x.odometry, y.odometry) else {
            panic!("poses")
        };
        assert_eq!(p[..2], q[..2]);
        let d = (p[2] - q[2]).rem_euclid(std::f64::consts::TAU);
        assert!(d.min(std::f64::consts::TAU - d) < 1e-12, "{p:?} {q:?}");
    }
    assert_eq!(ra.read.get("FLASER"), Some(&1988));
    assert_eq!(rb.read.get("/scan"), Some(&1988));
    assert_eq!(rb.read.get("/odom"), Some(&1988));
    assert_eq!(rb.topics.len(), 2);
    assert_eq!(rb.topics[0].message_type, "sensor_msgs/msg/LaserScan");
    assert_eq!(rb.fov_deg(), Some(180.0));
    assert_eq!(rb.scans_without_motion, 0);
    assert_eq!(rb.commands_from, "inferred from odometry poses on /odom");
}

/// Run the binary; its summary.json as JSON.
fn run(args: &[&std::ffi::OsStr], out: &Path) -> Result<serde_json::Value, String> {
    let st = common::bin()
        .arg("run")
        .args(args)
        .args(["--quiet".as_ref(), "--out".as_ref(), out.as_os_str()])
        .output()
        .unwrap();
    if !st.status.success() {
        return Err(String::from_utf8_lossy(&st.stderr).into_owned());
    }
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    Ok(serde_json::from_str(&text).unwrap())
}

fn exp(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name)
}

/// The learned part of a summary: everything but the experiment's name and
/// the log section (which names the file and what was read).
fn learned(mut s: serde_json::Value) -> serde_json::Value {
    let o = s.as_object_mut().unwrap();
    o.remove("experiment");
    o.remove("log");
    o.remove("timings");
    s
}

/// The same log as a CARMEN file and as a ROS 2 bag learns the same
/// structure and the same held-out prediction table.
#[test]
fn the_mit_bag_and_the_clf_learn_the_same() {
    let (Some(_), Some(_)) = (data("mit-csail.clf"), data("mit-csail-rosbag2")) else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let a = run(
        &[exp("real-mit-csail.toml").as_os_str()],
        &d.path().join("a"),
    )
    .unwrap();
    let b = run(
        &[exp("real-mit-csail-rosbag2.toml").as_os_str()],
        &d.path().join("b"),
    )
    .unwrap();
    assert!(
        a["prediction"].is_array() || a["prediction"].is_object(),
        "{a}"
    );
    assert_eq!(learned(a.clone()), learned(b.clone()));
    let (la, lb) = (&a["log"], &b["log"]);
    for k in [
        "scans",
        "beams",
        "pairs_per_command",
        "deadband",
        "invalid_fraction",
        "fov_deg",
    ] {
        assert_eq!(la[k], lb[k], "{k}");
    }
    assert_eq!(lb["angles_deg"], serde_json::json!([-90.0, 90.0]));
    assert_eq!(lb["topics"][1]["topic"], "/odom");
    assert_eq!(la["messages_read"]["FLASER"], 1988);
}

/// A CARMEN log with the lines real logs carry (PARAM, SYNC, ODOM, NEFF,
/// TRUEPOS) and another beam count: the MIT log resampled to `beams`.
fn other_carmen(clf: &Path, beams: usize) -> String {
    let mut out = String::from(
        "# a log with more message types\nPARAM robot_front_laser_max 80.0 0.0 host 0.0\n",
    );
    for (k, (t, r, p)) in bag::carmen_scans(clf).into_iter().enumerate() {
        // 361 beams over 180°: every other beam (181 → 180), or all but one
        let r: Vec<String> = match beams {
            180 => r
                .iter()
                .step_by(2)
                .take(180)
                .map(|x| x.to_string())
                .collect(),
            _ => r.iter().take(beams).map(|x| x.to_string()).collect(),
        };
        let pose = format!("{} {} {}", p[0], p[1], p[2]);
        out += &format!("ODOM {pose} 0 0 0 {t} host {t}\n");
        if k % 10 == 0 {
            out += &format!(
                "NEFF 120.5 {t} host {t}\nSYNC 1 host {t}\nTRUEPOS {pose} {pose} {t} host {t}\n"
            );
        }
        out += &format!(
            "FLASER {beams} {} {pose} {pose} {t} host {t}\n",
            r.join(" ")
        );
    }
    out
}

#[test]
fn carmen_logs_with_other_messages_and_beam_counts_run_unedited() {
    let Some(clf) = data("mit-csail.clf") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    for beams in [180usize, 360] {
        let log = d.path().join(format!("other-{beams}.clf"));
        std::fs::write(&log, other_carmen(&clf, beams)).unwrap();
        let out = d.path().join(format!("r{beams}"));
        let s = run(
            &[
                exp("real-mit-csail.toml").as_os_str(),
                "--log".as_ref(),
                log.as_os_str(),
            ],
            &out,
        )
        .unwrap_or_else(|e| panic!("{beams} beams: {e}"));
        let l = &s["log"];
        assert_eq!(l["beams"], beams, "{l}");
        assert_eq!(l["scans"], 1988);
        assert_eq!(l["messages_read"]["FLASER"], 1988);
        for (k, n) in [
            ("ODOM", 1988),
            ("NEFF", 199),
            ("SYNC", 199),
            ("TRUEPOS", 199),
            ("PARAM", 1),
        ] {
            assert_eq!(l["messages_skipped"][k], n, "{k}: {l}");
        }
        assert_eq!(s["null_commands"], serde_json::json!([[0, 0]]), "{s}");
    }
    // a given beam count that disagrees names both
    let e = run(
        &[
            exp("real-mit-csail.toml").as_os_str(),
            "--log".as_ref(),
            d.path().join("other-180.clf").as_os_str(),
            "--set".as_ref(),
            "log.beams=361".as_ref(),
        ],
        &d.path().join("bad"),
    )
    .unwrap_err();
    assert!(
        e.contains("the log's scans have 180 beams; log.beams = 361"),
        "{e}"
    );
}

/// The MIT log as an SQLite3 bag with other topic names, +inf for no
/// return, no /cmd_vel.
fn sqlite_bag(clf: &Path, dir: &Path) {
    let mut msgs = Vec::new();
    for (t, r, p) in bag::carmen_scans(clf) {
        let r: Vec<f32> = r
            .iter()
            .map(|&x| if x > 80.0 { f32::INFINITY } else { x })
            .collect();
        let ns = (t * 1e9).round() as i64;
        let half = std::f32::consts::FRAC_PI_2;
        msgs.push((0, ns, bag::laser_scan(t, [-half, half], 80.0, &r)));
        msgs.push((1, ns, bag::odometry(t, p, [0.0, 0.0])));
    }
    let topics = [
        ("/robot/front_scan", "sensor_msgs/msg/LaserScan"),
        ("/robot/wheel_odom", "nav_msgs/msg/Odometry"),
    ];
    bag::write_sqlite(dir, &topics, &msgs);
}

#[test]
fn a_sqlite_bag_with_other_topics_and_inf_runs_by_setting_the_topics() {
    let Some(clf) = data("mit-csail.clf") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let bagdir = d.path().join("bag");
    sqlite_bag(&clf, &bagdir);
    let text = std::fs::read_to_string(exp("real-mit-csail-rosbag2.toml")).unwrap();
    let without = d.path().join("without.toml");
    std::fs::write(&without, &text).unwrap();
    let e = run(
        &[without.as_os_str(), "--log".as_ref(), bagdir.as_os_str()],
        &d.path().join("e"),
    )
    .unwrap_err();
    assert!(
        e.contains("log.scan_topic = \"/scan\" (the default): the bag has no such topic; its topics: /robot/front_scan (sensor_msgs/msg/LaserScan), /robot/wheel_odom (nav_msgs/msg/Odometry)"),
        "{e}"
    );
    let with = d.path().join("with.toml");
    let text = text.replace(
        "[log]\n",
        "[log]\nscan_topic = \"/robot/front_scan\"\nodom_topic = \"/robot/wheel_odom\"\n",
    );
    std::fs::write(&with, text).unwrap();
    let b = run(
        &[with.as_os_str(), "--log".as_ref(), bagdir.as_os_str()],
        &d.path().join("b"),
    )
    .unwrap();
    let a = run(
        &[exp("real-mit-csail.toml").as_os_str()],
        &d.path().join("a"),
    )
    .unwrap();
    assert_eq!(learned(a.clone()), learned(b.clone()));
    assert_eq!(a["log"]["invalid_fraction"], b["log"]["invalid_fraction"]);
    assert_eq!(b["log"]["topics"][0]["topic"], "/robot/front_scan");
}

/// Commands as sent: each scan takes the last command recorded before it,
/// and scans before the first command are skipped and counted.
#[test]
fn commands_as_sent_are_the_scans_velocities() {
    let d = tempfile::tempdir().unwrap();
    let mut msgs = Vec::new();
    for k in 0..12i64 {
        let t = 1.0 + k as f64 * 0.1;
        let ns = (t * 1e9).round() as i64;
        if k == 2 {
            msgs.push((1, ns - 1, bag::twist(0.5, -0.25)));
        }
        let r = [1.0f32, f32::NAN, f32::NEG_INFINITY, 2.0];
        msgs.push((0, ns, bag::laser_scan(t, [-1.0, 1.0], 30.0, &r)));
    }
    let topics = [
        ("/scan", "sensor_msgs/msg/LaserScan"),
        ("/cmd_vel", "geometry_msgs/msg/Twist"),
        ("/camera", "sensor_msgs/msg/Image"),
    ];
    msgs.push((2, 3_000_000_000, vec![0, 1, 0, 0]));
    bag::write_sqlite(d.path(), &topics, &msgs);
    let (scans, rep) = read_all(&source(d.path(), Format::Rosbag2, Topics::default()));
    assert_eq!(scans.len(), 10);
    assert_eq!(rep.scans_without_motion, 2);
    assert!(scans.iter().all(|s| s.velocity == Some([0.5, -0.25])));
    assert!(scans.iter().all(|s| s.odometry == Odometry::None));
    assert!(scans[0].ranges[1].is_nan() && scans[0].ranges[2].is_nan());
    assert_eq!(scans[0].ranges[3], 2.0);
    assert_eq!(rep.skipped.get("/camera"), Some(&1));
    assert_eq!(
        rep.commands_from,
        "as sent on /cmd_vel (geometry_msgs/msg/Twist)"
    );
    // a named topic of the wrong type lists the bag's topics
    let t = Topics {
        cmd: Some("/camera".into()),
        ..Topics::default()
    };
    let e = LogReader::open(&source(d.path(), Format::Rosbag2, t))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("topics: log.cmd_topic = \"/camera\" has type sensor_msgs/msg/Image, not geometry_msgs/msg/Twist or geometry_msgs/msg/TwistStamped; the bag's topics: /scan"), "{e}");
}

/// Whether `e` names a message by number ("message 17", "after message 3").
fn names_a_message(e: &str) -> bool {
    e.match_indices("message ")
        .any(|(i, m)| e[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()))
}

/// The scans of the shipped MCAP file, read once.
fn mcap_scans(file: &Path) -> usize {
    static N: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *N.get_or_init(|| {
        read_all(&source(file, Format::Rosbag2, Topics::default()))
            .0
            .len()
    })
}

fn first_error(s: &LogSource) -> Option<String> {
    match LogReader::open(s) {
        Err(e) => Some(e.to_string()),
        Ok(r) => r
            .filter_map(|x: Result<Scan, ReadError>| x.err())
            .map(|e| e.to_string())
            .next(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(20120514),
            fixed => fixed,
        },
        failure_persistence: common::proptest_persistence(),
        .. ProptestConfig::default()
    })]

    /// A truncated or corrupted MCAP file is an error naming the file, never a panic.
    #[test]
    fn damaged_mcap_files_are_errors(cut in 0usize..4_622_793, at in 0usize..4_622_793, byte in any::<u8>(), truncate in any::<bool>()) {
        let Some(dir) = data("mit-csail-rosbag2") else { return Ok(()) };
        let mut b = std::fs::read(dir.join("mit-csail-rosbag2.mcap")).unwrap();
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("x.mcap");
        if truncate {
            b.truncate(cut % b.len());
        } else {
            let i = at % b.len();
            b[i] = b[i].wrapping_add(byte.max(1));
        }
        std::fs::write(&f, &b).unwrap();
        let s = source(&f, Format::Rosbag2, Topics::default());
        match first_error(&s) {
            // the file and the place in it
            Some(e) => prop_assert!(e.contains("x.mcap: ") && names_a_message(&e), "{e}"),
            None => {
                prop_assert!(!truncate, "a truncated file is an error");
                // a changed byte that still reads (a value, an index the
                // reader does not use) loses no scan
                prop_assert_eq!(read_all(&s).0.len(), mcap_scans(&dir.join("mit-csail-rosbag2.mcap")));
            }
        }
    }

    /// Corrupt messages of an SQLite3 bag: an error naming the message, or
    /// a valid message, never a panic.
    #[test]
    fn corrupt_bag_messages_are_errors_naming_the_message(which in 0usize..6, cut in 0usize..200, junk in any::<u8>()) {
        let d = tempfile::tempdir().unwrap();
        let mut msgs = Vec::new();
        for k in 0..3i64 {
            let t = 1.0 + k as f64;
            msgs.push((0, k, bag::laser_scan(t, [-1.0, 1.0], 30.0, &[1.0, 2.0, 3.0])));
            msgs.push((1, k, bag::odometry(t, [k as f64, 0.0, 0.1], [0.0, 0.0])));
        }
        let m = &mut msgs[which].2;
        if cut % 2 == 0 {
            m.truncate(cut % m.len());
        } else {
            let i = 4 + cut % (m.len() - 4);
            m[i] ^= junk.max(1);
        }
        bag::write_sqlite(d.path(), &[("/scan", "sensor_msgs/msg/LaserScan"), ("/odom", "nav_msgs/msg/Odometry")], &msgs);
        let s = source(d.path(), Format::Rosbag2, Topics::default());
        match first_error(&s) {
            Some(e) => prop_assert!(
                e.contains(&d.path().display().to_string()) && e.contains(&format!("message {} on /", which + 1)),
                "{e}"
            ),
            // a cut message always lacks a field; a changed byte may be a value
            None => {
                prop_assert!(cut % 2 != 0, "a cut message is an error");
                prop_assert_eq!(read_all(&s).0.len(), 3);
            }
        }
    }
}
