//! Tests of the real-log experiments: loading, measuring, the pairs'
//! commands and their errors, on small logs written by the tests.

use crate::config::{ConfigError, Experiment};
use std::path::{Path, PathBuf};

/// Load and measure, as a run does.
fn load_experiment(p: &Path) -> Result<Experiment, ConfigError> {
    crate::config::load_experiment(p).and_then(super::measure)
}

/// A CARMEN log of scans at `times`, driving forward.
fn carmen(times: &[f64]) -> String {
    times
        .iter()
        .enumerate()
        .map(|(k, t)| {
            // forward for 10 scans, then still: two commands
            let x = k.min(10) as f64 * 0.1;
            format!("FLASER 3 1.0 2.0 3.0 {x} 0 0 {x} 0 0 {t} host {t}\n")
        })
        .collect()
}

const BASE: &str = "name = \"t\"\n[log]\nformat = \"carmen\"\npath = \"t.clf\"\nfov_deg = 180.0\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = 1\nsettle_pairs = 0\n";

fn error(dir: &Path, toml: &str, log: &str) -> String {
    let p = dir.join("t.toml");
    std::fs::write(&p, toml).unwrap();
    std::fs::write(dir.join("t.clf"), log).unwrap();
    match load_experiment(&p) {
        Err(e) => e.to_string(),
        Ok(_) => "(accepted)".into(),
    }
}

fn times(n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * 0.1).collect()
}

#[test]
fn numeric_keys_are_bounded_and_named() {
    let d = tempfile::tempdir().unwrap();
    let log = carmen(&times(20));
    let cases = [
        ("[popcode]\nmax_range = nan\n", "popcode.max_range = NaN"),
        ("[popcode]\nmax_range = 0.0\n", "popcode.max_range = 0"),
        ("[popcode]\nmax_range = 1e300\n", "at most 10000"),
        (
            "[learner]\ntuple_interval_s = 1e300\n",
            "learner.tuple_interval_s",
        ),
    ];
    for (extra, want) in cases {
        let e = error(d.path(), &format!("{BASE}{extra}"), &log);
        assert!(e.contains("t.toml") && e.contains(want), "{extra}: {e}");
    }
    let swaps = [
        ("fov_deg = 180.0", "fov_deg = nan", "log.fov_deg = NaN"),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\nbeams = 100000000",
            "log.beams = 100000000: must be an integer in [1, 100000]",
        ),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\nmax_gap_factor = inf",
            "log.max_gap_factor = inf",
        ),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\nno_return_at = 1e300",
            "log.no_return_at",
        ),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\nlaser = \"LASER9\"",
            "log.laser = \"LASER9\"",
        ),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\nscan_topic = \"/scan\"",
            "log.scan_topic = (given): applies to ROS 2 bags",
        ),
        (
            "fov_deg = 180.0",
            "fov_deg = 180.0\npose_from = \"GPS\"",
            "log.pose_from = \"GPS\"",
        ),
        (
            "format = \"carmen\"",
            "format = \"rosbag2\"\nodom_motion = \"wheels\"",
            "log.odom_motion = \"wheels\"",
        ),
        (
            "min_pairs = 1",
            "min_pairs = 9223372036854775807",
            "odometry.min_pairs = 9223372036854775807",
        ),
        (
            "min_pairs = 1",
            "min_pairs = 1\ndeadband = [0.1, nan]",
            "odometry.deadband = [0.1, NaN]",
        ),
        (
            "min_pairs = 1",
            "min_pairs = 1\ndeadband = [1e300, 0.1]",
            "in [0, 1000]",
        ),
        (
            "settle_pairs = 0",
            "settle_pairs = -1",
            "odometry.settle_pairs = -1",
        ),
    ];
    for (from, to, want) in swaps {
        let e = error(d.path(), &BASE.replace(from, to), &log);
        assert!(e.contains("t.toml") && e.contains(want), "{to}: {e}");
    }
    let dd = BASE
        .replace("\"unicycle\"", "\"differential-drive\"")
        .replace("\"carmen\"", "\"breezyslam\"");
    let cases = [
        (
            "ticks_per_turn = 0.0\nwheel_radius = 0.1",
            "odometry.ticks_per_turn = 0",
        ),
        (
            "ticks_per_turn = 2000.0\nwheel_radius = -0.1",
            "odometry.wheel_radius = -0.1",
        ),
        (
            "ticks_per_turn = 2000.0\nwheel_radius = inf",
            "odometry.wheel_radius = inf",
        ),
        (
            "ticks_per_turn = 2000.0\nwheel_radius = 0.1\ncommands = \"twist\"\naxle = 1e9",
            "odometry.axle = 1000000000",
        ),
    ];
    for (extra, want) in cases {
        let t = dd.replace("min_pairs = 1", &format!("min_pairs = 1\n{extra}"));
        let e = error(d.path(), &t, &log);
        assert!(e.contains("t.toml") && e.contains(want), "{extra}: {e}");
    }
}

/// The measured log of a CARMEN log at `times` with these keys.
fn measured(
    dir: &Path,
    (hold, settle, min): (f64, usize, u64),
    times: &[f64],
) -> Result<crate::config::RealLog, String> {
    let p = dir.join("t.toml");
    let toml = format!(
        "name = \"t\"\n[log]\nformat = \"carmen\"\npath = \"t.clf\"\nfov_deg = 180.0\nholdout_fraction = {hold}\nmax_gap_factor = 3.0\n[odometry]\nmodel = \"unicycle\"\nmin_pairs = {min}\nsettle_pairs = {settle}\n[learner]\nsearch_radius_cells = [1, 1]\n"
    );
    std::fs::write(&p, toml).unwrap();
    std::fs::write(dir.join("t.clf"), carmen(times)).unwrap();
    match load_experiment(&p) {
        Ok(Experiment::Single(e)) => Ok(e.real.clone().unwrap()),
        Ok(_) => panic!("single"),
        Err(e) => Err(e.to_string()),
    }
}

/// `prepare`: 30 scans 0.1 s apart, forward over pairs 0..9 and still
/// over 10..28 (see `carmen`). The hold-out split is by time; settling
/// drops the pairs within `settle_pairs` of a command change or of an
/// end; a gap longer than `max_gap_factor` median periods drops its
/// pair; a command needs `min_pairs` training pairs, exactly.
#[test]
fn settle_min_pairs_hold_out_and_gaps_count_as_documented() {
    let d = tempfile::tempdir().unwrap();
    let t = times(30);
    // split at 0 + 0.5 · 2.9 = 1.45 s: the first held-out scan is 15
    let r = measured(d.path(), (0.5, 0, 1), &t).unwrap();
    assert_eq!(r.holdout_from, 15);
    let per = |r: &crate::config::RealLog, u: [f64; 2]| {
        let (_, a, b) = r.stats.pairs_per_command.iter().find(|p| p.0 == u).unwrap();
        (*a, *b)
    };
    let (fwd, still) = ([1.0, 0.0], [0.0, 0.0]);
    assert_eq!((per(&r, fwd), per(&r, still)), ((10, 0), (5, 14)));
    assert_eq!((r.stats.dropped_unsettled, r.stats.dropped_gap), (0, 0));
    assert!(r.alphabet.contains(&fwd) && r.alphabet.contains(&still));
    // settle_pairs = 1: pairs 0, 9, 10 and 28 are unsettled
    let r = measured(d.path(), (0.5, 1, 1), &t).unwrap();
    assert_eq!(r.stats.dropped_unsettled, 4);
    assert_eq!((per(&r, fwd), per(&r, still)), ((8, 0), (4, 13)));
    let unsettled: Vec<usize> = (0..29).filter(|&k| r.pair_commands[k].is_none()).collect();
    assert_eq!(unsettled, [0, 9, 10, 28]);
    // min_pairs: the still command has 5 training pairs; 5 keeps it, 6 does not
    assert!(measured(d.path(), (0.5, 0, 5), &t).is_ok());
    let e = measured(d.path(), (0.5, 0, 6), &t).unwrap_err();
    assert!(
        e.contains("odometry.min_pairs") && e.contains("fewer than 2 commands"),
        "{e}"
    );
    // a 5 s gap before scan 20: that pair is dropped, the others kept
    let mut g = t.clone();
    for x in &mut g[20..] {
        *x += 5.0;
    }
    let r = measured(d.path(), (0.5, 0, 1), &g).unwrap();
    assert_eq!(r.stats.dropped_gap, 1);
    assert!(r.pair_commands[19].is_none() && r.pair_commands[18].is_some());
    assert!((r.stats.median_period_s - 0.1).abs() < 1e-9);
}

#[test]
fn a_log_with_no_usable_time_asks_for_log_period_s() {
    let d = tempfile::tempdir().unwrap();
    let e = error(d.path(), BASE, &carmen(&[5.0; 12]));
    assert!(
        e.contains("log.period_s")
            && e.contains("t.clf: no usable time: 11 of the 11 steps between consecutive scans do not go forward"),
        "{e}"
    );
    let mut t = times(12);
    t.reverse();
    let e = error(d.path(), BASE, &carmen(&t));
    assert!(
        e.contains("log.period_s") && e.contains("11 of the 11 steps"),
        "{e}"
    );
    // a repeated stamp inside an increasing log is valid (that pair is dropped)
    let mut t = times(30);
    t[5] = t[4];
    let p = d.path().join("t.toml");
    // a window that fits the log's 3 × 64 domain: the experiment is whole
    std::fs::write(
        &p,
        format!("{BASE}[learner]\nsearch_radius_cells = [1, 4]\n"),
    )
    .unwrap();
    std::fs::write(d.path().join("t.clf"), carmen(&t)).unwrap();
    if let Err(e) = load_experiment(&p) {
        panic!("a repeated stamp is a dropped pair, not an error: {e}");
    }
}

#[test]
fn unreadable_logs_name_the_file_once() {
    let d = tempfile::tempdir().unwrap();
    let e = error(d.path(), &BASE.replace("t.clf", "/dev/zero"), "");
    assert!(
        e.contains("/dev/zero: cannot read: not a regular file (it is a device)"),
        "{e}"
    );
    let p: PathBuf = d.path().join("t.toml");
    std::fs::write(&p, BASE.replace("t.clf", "missing.clf")).unwrap();
    let e = load_experiment(&p).err().unwrap();
    assert!(std::error::Error::source(&e).is_none(), "{e}");
    assert_eq!(e.to_string().matches("No such file").count(), 1, "{e}");
}
