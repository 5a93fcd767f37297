//! Reports a researcher can read without the source: every link points at
//! a file that exists, no number carries more than 6 significant digits,
//! a real-log report has none of the simulator's words, the tables agree
//! with the CSV and JSON files (diagonal included), and a structure that
//! does not match says which criterion failed, with its numbers. Checked on
//! a fresh small run and on every shipped report in `results/`.

mod common;
use common::{data, fixture, ok, summary};
use diffeolab::experiment::summary::Summary;
use std::path::{Path, PathBuf};

/// Every `](target)` link of a markdown file that is not a web address.
fn links(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        let tail = &rest[i + 2..];
        let Some(j) = tail.find(')') else { break };
        let target = &tail[..j];
        if !target.starts_with("http") && !target.starts_with('#') {
            out.push(target.to_string());
        }
        rest = &tail[j..];
    }
    out
}

/// The decimal numbers of a text with more than 6 significant digits.
fn long_numbers(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
        {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            let num = text[s..i].trim_end_matches('.');
            let digits: String = num.chars().filter(char::is_ascii_digit).collect();
            let significant = digits.trim_start_matches('0').len();
            if num.contains('.') && significant > 6 {
                out.push(num.to_string());
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Words that belong to the simulator and never to a real log's report.
const SIMULATION_WORDS: [&str; 7] = [
    "contact",
    "policy",
    "noise σ",
    "held in turn",
    "scenario:",
    "simulation",
    "simulated",
];

/// The upper triangle (diagonal included) of the report's table titled
/// `title`, row by row.
fn md_table(md: &str, title: &str) -> Vec<Vec<Option<f64>>> {
    let at = md.find(title).unwrap_or_else(|| panic!("no table {title}"));
    md[at..]
        .lines()
        .skip_while(|l| !l.starts_with("| **"))
        .take_while(|l| l.starts_with("| **"))
        .map(|l| {
            l.split('|')
                .skip(2)
                .map(|c| c.trim().parse::<f64>().ok())
                .collect::<Vec<_>>()
        })
        .map(|mut r| {
            r.pop(); // after the last '|'
            r
        })
        .collect()
}

/// A CSV table written by `write_matrix_csv`, without labels.
fn csv_table(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    rd.records()
        .map(|r| {
            r.unwrap()
                .iter()
                .skip(1)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect()
}

/// The report's tables agree with `summary.json` and the CSV files, to
/// the report's 2 decimals, every entry of the upper triangle and the
/// diagonal.
fn check_tables(dir: &Path, md: &str, s: &Summary) {
    let agree = |what: &str, shown: &[Vec<Option<f64>>], full: &[Vec<f64>]| {
        assert_eq!(shown.len(), full.len(), "{}: {what}", dir.display());
        for (j, row) in shown.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                match v {
                    Some(v) => assert!(
                        (v - full[j][k]).abs() <= 0.005 + 1e-9,
                        "{}: {what}[{j}][{k}] = {v} vs {}",
                        dir.display(),
                        full[j][k]
                    ),
                    None => assert!(k < j, "{}: {what}[{j}][{k}] blank", dir.display()),
                }
            }
        }
    };
    let m = &s.method;
    let d = md_table(md, &format!("## Command distance D_cmd (`{m}`)"));
    let a = md_table(md, &format!("## Anti-distance A_cmd (`{m}`)"));
    agree("D_cmd vs summary.json", &d, &s.distance);
    agree("A_cmd vs summary.json", &a, &s.anti_distance);
    agree(
        "D_cmd vs distance.csv",
        &d,
        &csv_table(&dir.join("distance.csv")),
    );
    agree(
        "A_cmd vs anti_distance.csv",
        &a,
        &csv_table(&dir.join("anti_distance.csv")),
    );
}

/// Every check on the report of one run in `dir`.
fn check_run_report(dir: &Path) {
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    check_markdown(&dir.join("report.md"));
    let s = summary(dir);
    check_tables(dir, &md, &s);
    assert!(md.contains("## Why this structure"), "{}", dir.display());
    check_commutation(dir, &md, &s);
    if s.log.is_some() {
        for w in SIMULATION_WORDS {
            assert!(
                !md.contains(w),
                "{}: real-log report says {w:?}",
                dir.display()
            );
        }
    }
}

/// The commutation table: symmetric, zero diagonal, one row per command,
/// pairs of moving commands only, in the report.
fn check_commutation(dir: &Path, md: &str, s: &Summary) {
    let c = s.commutation.as_ref().expect("commutation");
    let n = s.commands.len();
    assert_eq!(c.table.len(), n, "{}", dir.display());
    for (j, row) in c.table.iter().enumerate() {
        assert_eq!(row.len(), n);
        assert_eq!(row[j], 0.0, "{}: diagonal", dir.display());
        for (k, &v) in row.iter().enumerate() {
            assert!(v.is_finite() && v >= 0.0 && v == c.table[k][j], "{v}");
        }
    }
    for (a, b) in &c.commuting_pairs {
        assert!(!s.structure.null_commands.contains(a) && !s.structure.null_commands.contains(b));
    }
    assert!(md.contains("## Commuting commands"), "{}", dir.display());
}

/// Links resolve and numbers are short in a markdown file.
fn check_markdown(path: &Path) {
    let md = std::fs::read_to_string(path).unwrap();
    let dir = path.parent().unwrap();
    for l in links(&md) {
        assert!(
            dir.join(&l).exists(),
            "{}: link to missing {l}",
            path.display()
        );
    }
    let long = long_numbers(&md);
    assert!(long.is_empty(), "{}: numbers {long:?}", path.display());
}

/// Every run directory (with a `report.md` and a `distance.csv`) and
/// every markdown file under `root`.
fn walk(root: &Path, runs: &mut Vec<PathBuf>, mds: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(root).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, runs, mds);
        } else if p.extension().is_some_and(|x| x == "md") {
            mds.push(p.clone());
            if p.parent().unwrap().join("distance.csv").is_file() {
                runs.push(p.parent().unwrap().to_path_buf());
            }
        }
    }
}

/// Every check on every report under `root`: the markdown files and the
/// run directories found, as (runs, markdown files).
fn check_tree(root: &Path) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let (mut runs, mut mds) = (Vec::new(), Vec::new());
    walk(root, &mut runs, &mut mds);
    for md in &mds {
        check_markdown(md);
    }
    for r in &runs {
        check_run_report(r);
    }
    (runs, mds)
}

#[test]
fn shipped_reports_link_existing_files_agree_with_their_tables_and_round_numbers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("results");
    let (runs, _) = check_tree(&root);
    assert!(runs.len() >= 7, "{runs:?}");
}

/// A continuous-command experiment on the small world (issue 26's run
/// path), short.
const SMALL_CONTINUOUS: &str = r#"name = "small-continuous"
description = "The small world with continuous commands"
scenario = "small-scenario.toml"
seed = 3
duration_s = 300.0

[policy]
kind = "continuous"

[popcode]
rows = 45
cells = 48

[learner]
commands = "continuous"
command_bins = [3, 3]
tuple_interval_s = 1.0
search_radius_cells = [4, 4]

[prediction]
holdout_s = 100.0
"#;

/// The same checks as on `results/`, on what the code writes now (issue
/// 30): a combined experiment of two runs, a sweep, a curve, a plan and a
/// continuous-command run, each short, on the test fixtures. (A real log's
/// report is checked in `the_carmen_template_describes_the_log_it_ran`.)
#[test]
fn fresh_reports_of_every_kind_pass_the_shipped_reports_checks() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    for f in [
        "small.toml",
        "small-scenario.toml",
        "small-car-like.toml",
        "small-car-like-scenario.toml",
        "small-sweep-two.toml",
    ] {
        std::fs::copy(fixture(f), d(f)).unwrap();
    }
    std::fs::write(
        d("combined.toml"),
        "name = \"combined\"\ndescription = \"two small runs\"\nruns = [\"small.toml\", \"small-car-like.toml\"]\n",
    )
    .unwrap();
    std::fs::write(d("continuous.toml"), SMALL_CONTINUOUS).unwrap();
    let out = d("out");
    let o = |n: &str| out.join(n).display().to_string();
    let short = ["--quiet", "--set", "duration_s=300"];
    let with = |args: &[&str], extra: &[&str]| ok(args.iter().chain(extra));
    let file = |n: &str| d(n).display().to_string();
    with(
        &["run", &file("combined.toml"), "--out", &o("combined")],
        &short,
    );
    with(
        &["sweep", &file("small-sweep-two.toml"), "--out", &o("sweep")],
        &short,
    );
    with(
        &["curve", &file("small.toml"), "--durations", "20,60"],
        &["--seeds", "3", "--quiet", "--out", &o("curve")],
    );
    with(
        &["plan", &file("small.toml"), "--out", &o("plan")],
        &[
            "--quiet",
            "--set",
            "duration_s=300",
            "--set",
            "planning.lengths=[1]",
            "--set",
            "planning.cases=2",
            "--set",
            "planning.servo_lengths=[1]",
        ],
    );
    with(
        &["run", &file("continuous.toml"), "--out", &o("continuous")],
        &["--quiet"],
    );
    let (runs, mds) = check_tree(&out);
    // the combined experiment's two runs
    assert_eq!(runs.len(), 2, "{runs:?}");
    let names: Vec<String> = mds
        .iter()
        .map(|p| p.strip_prefix(&out).unwrap().display().to_string())
        .collect();
    for want in [
        "combined/report.md",
        "combined/small/report.md",
        "combined/small-car-like/report.md",
        "sweep/sweep.md",
        "curve/curve.md",
        "plan/plan.md",
        "continuous/report.md",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
}

#[test]
fn a_mismatch_names_the_failed_criterion_with_its_numbers() {
    // 10 cm of range noise: the still command stays null (rule 1 measures
    // where the maps are known), the reversible pairs are lost.
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("noisy");
    ok([
        "run",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--set",
        "scenario.sensor.noise_std=0.1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    check_run_report(&dir);
    let s = summary(&dir);
    assert!(!s.matches_expected);
    let d = s.detection.expect("detection");
    let b = d.null_break.as_ref().unwrap();
    assert!(
        b.accepted && b.ratio.unwrap() >= 4.0 && b.index == 1,
        "{b:?}"
    );
    assert_eq!(d.identity_sorted.len(), 9);
    assert!(
        d.identity_sorted
            .windows(2)
            .all(|w| w[0].known_cells <= w[1].known_cells)
    );
    // The still map's plain distance is the noise floor; where it is
    // known, it is far below.
    let still = &d.identity_sorted[0];
    assert!(still.cells > 4.0 * still.known_cells, "{still:?}");
    assert!(d.mismatches.iter().all(|m| m.criterion != "null"));
    let pair = d
        .mismatches
        .iter()
        .find(|m| m.criterion == "reversible")
        .unwrap();
    // The message quotes the best reverser's A_cmd as `detection` has it.
    let quoted = d
        .reversers
        .iter()
        .any(|r| pair.message.contains(&format!("(A = {:.3})", r.best.a)));
    assert!(quoted, "{pair:?}");
    assert!(pair.hint.is_some(), "{pair:?}");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("What differs from the expected structure"));
    assert!(
        md.contains(&pair.message),
        "the report says what the JSON says"
    );
    // Every moving command has its reversers, with a margin.
    assert_eq!(d.reversers.len(), 8);
    assert!(d.reversers.iter().all(|r| r.margin >= 0.0));
}

/// A robot too fast for the window: with `learner.adapt_interval = false`
/// the summary and the report say the motion leaves the window and name
/// the keys; by default the interval is halved until it fits.
#[test]
fn motion_past_the_window_is_reported_or_adapted() {
    let out = tempfile::tempdir().unwrap();
    let run = |name: &str, adapt: &str| {
        let dir = out.path().join(name);
        ok([
            "run",
            fixture("small.toml").to_str().unwrap(),
            "--quiet",
            "--set",
            "scenario.robot.max_linear=0.6",
            "--set",
            "scenario.robot.max_angular=1.0",
            "--set",
            &format!("learner.adapt_interval={adapt}"),
            "--out",
            dir.to_str().unwrap(),
        ]);
        dir
    };
    let dir = run("fixed", "false");
    let w = summary(&dir).search_window.expect("search_window");
    assert!(!w.adapt_interval && w.tuple_interval_frames_tried == [10]);
    // the rotations move 10° = 2.5 rows a frame: far past 4 rows a tuple
    assert!(w.leaving.iter().any(|c| c.values() == [0.0, 1.0]), "{w:?}");
    assert!(w.leaving.iter().all(|c| c.values() != [0.0, 0.0]), "{w:?}");
    let advice = w.advice.expect("advice");
    for key in [
        "learner.adapt_interval = true",
        "learner.tuple_interval_s",
        "learner.search_radius_cells",
    ] {
        assert!(advice.contains(key), "{advice}");
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Search window") && md.contains("`learner.adapt_interval = true`"));

    let dir = run("adapted", "true");
    let s = summary(&dir);
    let w = s.search_window.expect("search_window");
    assert!(w.tuple_interval_frames_tried.len() > 1, "{w:?}");
    assert_eq!(
        s.tuple_interval_frames,
        *w.tuple_interval_frames_tried.last().unwrap()
    );
    assert!(w.leaving.is_empty(), "{w:?}");
    assert!(s.matches_expected, "adapted, the structure is found");
}

/// Noise is not motion (issue 31): under heavy sensor noise every map,
/// the still command's included, has much of its certainty on the window's
/// edge. Read against the still command's share, no motion leaves the
/// window, the interval is not halved, and no hint advises
/// `learner.adapt_interval = true`, which is already in force.
#[test]
fn noise_on_the_window_edge_is_not_motion() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("noisy");
    ok([
        "run",
        fixture("small.toml").to_str().unwrap(),
        "--quiet",
        "--set",
        "scenario.sensor.noise_std=1.0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let s = summary(&dir);
    let w = s.search_window.expect("search_window");
    let still = w
        .edge_fraction
        .iter()
        .find(|e| e.command.values() == [0.0, 0.0])
        .expect("the still command's edge fraction");
    assert!(
        still.value > 0.5,
        "noise puts the still map on the edge: {w:?}"
    );
    assert!(
        w.adapt_interval && w.tuple_interval_frames_tried == [10],
        "{w:?}"
    );
    assert!(w.leaving.is_empty() && w.advice.is_none(), "{w:?}");
    let d = s.detection.expect("detection");
    assert!(!d.mismatches.is_empty(), "σ = 1 breaks the structure");
    for m in &d.mismatches {
        let h = m.hint.clone().unwrap_or_default();
        assert!(!h.contains("adapt_interval = true"), "{h}");
    }
}

/// The paper beside our numbers (issue 31): an experiment with `[paper]`
/// writes `summary.json` → `paper` (the paper's structure, what differs,
/// the settings chosen) and the report's "Against the paper" section.
#[test]
fn the_paper_stands_beside_the_result() {
    let out = tempfile::tempdir().unwrap();
    for f in ["small.toml", "small-scenario.toml"] {
        std::fs::copy(fixture(f), out.path().join(f)).unwrap();
    }
    let exp = out.path().join("small.toml");
    let mut text = std::fs::read_to_string(&exp).unwrap();
    text.push_str(
        "\n[paper]\ntable = \"IV\"\nreversible_pairs = [[[1, 0], [-1, 0]], [[1, 1], [-1, -1]]]\nfound = \"two pairs\"\nchosen = \"the usual settings\"\n",
    );
    std::fs::write(&exp, text).unwrap();
    let dir = out.path().join("out");
    ok([
        "run",
        exp.to_str().unwrap(),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let s = summary(&dir);
    let p = s.paper.expect("summary.json paper");
    assert_eq!(p.table, "IV");
    assert_eq!(p.structure.reversible_pairs.len(), 2);
    assert_eq!(p.chosen_settings, "the usual settings");
    // Ours has the null command and (when found) four pairs; the paper two.
    assert!(!p.matches_ours);
    assert!(
        p.differences
            .iter()
            .any(|d| d.starts_with("null (0, 0): found here")),
        "{p:?}"
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Against the paper") && md.contains("The paper (Table IV)"));
    assert!(md.contains("the usual settings") && md.contains(&p.differences[0]));
}

/// The generic templates (issue 31): the report's description comes from
/// the log itself (file name, beams, field of view), and an expected
/// command dropped for too few pairs is said, with the keys that keep it.
#[test]
fn the_carmen_template_describes_the_log_it_ran() {
    let Some(log) = data("carmen-intel.log") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let template = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("experiments")
            .join(name)
    };
    ok([
        "run".as_ref(),
        template("real-carmen.toml").as_os_str(),
        "--log".as_ref(),
        log.as_os_str(),
        "--quiet".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(summary(&out).experiment, "real-carmen");
    // a fresh real-log report passes the shipped reports' checks
    check_run_report(&out);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.starts_with("# real-carmen\n\nReal CARMEN log carmen-intel.log: 180 beams over 180°"),
        "{}",
        &md[..200.min(md.len())]
    );
    assert!(
        !md.contains("MIT") && !md.contains("361"),
        "nothing of the MIT log"
    );
    assert!(
        md.contains("**Expected commands dropped for too few pairs.**")
            && md.contains("`odometry.min_pairs`")
            && md.contains("`odometry.settle_pairs`"),
        "{md}"
    );
    // The bag template loads as well.
    diffeolab::experiment::check::load_experiment(&template("real-rosbag2.toml")).unwrap();
}

#[test]
fn the_number_checks_catch_what_they_should() {
    assert_eq!(
        long_numbers("313.1473824977875 s at 4.761336301479495 Hz, 0.000123, 12000 frames, 1.5"),
        ["313.1473824977875", "4.761336301479495"]
    );
    assert_eq!(
        links("![a](plots/a.png) [b](../b/report.md) [c](https://x)"),
        ["plots/a.png", "../b/report.md"]
    );
}

#[test]
fn predict_writes_shapes_truth_and_metres_and_refuses_a_malformed_sequence() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("p");
    let exp = fixture("small.toml");
    ok([
        "predict",
        exp.to_str().unwrap(),
        "--quiet",
        "--commands",
        "0,1 0,1 1,0",
        "--frame",
        "5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let p: diffeolab::experiment::summary::PredictionFile =
        common::read(&dir.join("prediction.json"));
    let d = p.domain.clone().unwrap();
    assert_eq!((d.rows, d.cols), (45, 48));
    assert_eq!(p.shapes.start, [45, 48]);
    assert_eq!(p.shapes.predicted, [3, 45, 48]);
    assert_eq!(p.shapes.truth, [3, 45, 48]);
    assert_eq!(p.predicted.concat().len(), 3 * 45 * 48);
    assert_eq!(p.truth.concat().len(), 3 * 45 * 48);
    assert_eq!((p.step_frames, p.step_s), (10, 1.0));
    let frames: Vec<Option<u64>> = p.steps.iter().map(|s| s.truth_frame).collect();
    let s0 = p.start_frame;
    assert_eq!(frames, [Some(s0 + 10), Some(s0 + 20), Some(s0 + 30)]);
    assert!(p.steps.iter().all(|s| s.error.is_some()));
    let r = p.ranges.as_ref().expect("a range-finder's scans in metres");
    assert_eq!(r.angles_rad.len(), 45);
    assert_eq!((r.predicted_m.len(), r.truth_m.len()), (3, 3));
    let within = |v: &[Option<f64>]| v.iter().flatten().all(|&m| (0.0..=6.0).contains(&m));
    assert!(within(&r.start_m) && r.truth_m.iter().all(|t| within(t)));
    for bad in ["1 0", "1,0,1", "a,b", "1;0"] {
        let st = common::bin()
            .args([
                "predict",
                exp.to_str().unwrap(),
                "--quiet",
                "--commands",
                bad,
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("is not a command \"a,b\" of two numbers"),
            "{bad}: {err}"
        );
    }
}

#[test]
fn a_sweep_whose_base_misses_its_expectation_judges_variants_against_the_base() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("s");
    // 90 rows of one beam each on this small world: the base run loses
    // pairs (checked below), so "expected" cannot grade the variants.
    let st = common::bin()
        .args([
            "sweep",
            fixture("small-sweep-two.toml").to_str().unwrap(),
            "--quiet",
        ])
        .args(["--set", "popcode.rows=90", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let s = common::sweep_summary(&dir);
    assert!(
        !s.base.matches_expected,
        "the base must miss its expectation here"
    );
    let permuted = s.variant("permuted").unwrap();
    assert_eq!(permuted.judged_against, "base");
    assert!(permuted.same_as_base && permuted.preserved, "{permuted:?}");
    let md = std::fs::read_to_string(dir.join("sweep.md")).unwrap();
    assert!(md.contains("**The base run does not find its expected structure**"));
    assert!(!md.contains("BROKEN"), "{md}");
    check_markdown(&dir.join("sweep.md"));
}
