//! The real-log readers on the logs in `../shared/data/` (beside the
//! checkout): they read whole, and random truncations and corruptions of
//! valid lines never panic and always give an error naming the line.
//! With CI=true a missing log is a failure, not a skip.

use diffeolab::reallog::{Format, Reader};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn data(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(name);
    if p.is_file() {
        Some(p)
    } else {
        assert!(
            std::env::var("CI").is_err(),
            "CI needs the real logs: {} is missing",
            p.display()
        );
        eprintln!("{} missing: test not run", p.display());
        None
    }
}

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
    for (name, fmt, beams) in [
        ("mit-csail.clf", Format::Carmen, 361),
        ("breezyslam_exp1.dat", Format::BreezySlam, 683),
    ] {
        let Some(p) = data(name) else { continue };
        let scans: Vec<_> = Reader::open(&p, fmt, None, 80.0)
            .unwrap()
            .map(|s| s.unwrap())
            .collect();
        assert!(scans.len() > 700, "{name}: {} scans", scans.len());
        assert!(scans.iter().all(|s| s.ranges.len() == beams), "{name}");
        let invalid = scans
            .iter()
            .flat_map(|s| &s.ranges)
            .filter(|r| r.is_nan())
            .count();
        assert!(invalid > 0, "{name}: no-return readings are marked invalid");
    }
}

fn corrupt(lines: &[String], which: usize, cut: usize, junk: &str, mode: u8) -> (String, u64) {
    let mut v = lines.to_vec();
    let line = &mut v[which];
    let cut = cut % line.len().max(1);
    match mode {
        0 => line.truncate(cut.max(1)),  // truncated line
        1 => line.insert_str(cut, junk), // junk inside a field
        _ => *line = line.replacen(' ', &format!(" {junk} "), 1), // an extra field
    }
    (v.join("\n") + "\n", which as u64 + 1)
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
        .. ProptestConfig::default()
    })]

    #[test]
    fn corrupted_carmen_lines_are_rejected_with_their_line(which in 3usize..12, cut in 0usize..4000, mode in 0u8..3, junk in "[#%@xz]{1,4}") {
        let Some(p) = data("mit-csail.clf") else { return Ok(()) };
        let lines = head(&p, 12);
        let (text, line) = corrupt(&lines, which, cut, &junk, mode);
        let r: Vec<_> = Reader::new(&p, text.as_bytes(), Format::Carmen, Some(361), 80.0).collect();
        if let Some(e) = r.iter().find_map(|s| s.as_ref().err()) {
            let msg = e.to_string();
            prop_assert!(msg.contains(&format!(":{line}:")), "{msg}");
        } else {
            // a cut that happens to leave a valid line (e.g. at a field
            // boundary followed by a complete message) must still be whole
            prop_assert_eq!(r.len(), 9);
        }
    }

    #[test]
    fn corrupted_breezyslam_lines_are_rejected_with_their_line(which in 0usize..8, cut in 0usize..4000, mode in 0u8..3, junk in "[#%@xz]{1,4}") {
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
    }
}

/// The shipped real-log experiments, as run by `diffeolab run`: every
/// moving command with at least `MIN_HELD_OUT` held-out pairs predicts one
/// step better than "no change", the still command is detected null and is
/// the nearest to the identity, and its prediction stays within 50 % of the
/// baseline (the baseline is the still command's own exact model).
#[test]
fn real_log_experiments_predict_better_than_no_change() {
    const MIN_HELD_OUT: u64 = 20;
    for (exp, log) in [
        ("real-mit-csail.toml", "mit-csail.clf"),
        ("real-breezyslam.toml", "breezyslam_exp1.dat"),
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
                assert!(s.error <= 1.5 * s.baseline_error, "{exp} still: {s:?}");
            } else {
                moving += 1;
                assert!(
                    s.error < s.baseline_error,
                    "{exp} {:?}: {s:?}",
                    e.alphabet[s.command]
                );
            }
        }
        assert!(moving >= 1, "{exp}: at least one moving command evaluated");
    }
}

/// A dropped pair (gap, unsettled or rare command) is never learned, also
/// with `skip_contacts = false`: each command learns from its training
/// pairs only (it once learned every dropped pair as the first command).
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
        .args(["--set", "learner.skip_contacts=false", "--quiet", "--out"])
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
