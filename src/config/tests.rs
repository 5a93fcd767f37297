//! Config errors as unit tests of the text entry points.

use super::learner::check_learner_memory;
use super::rules::frames_of;
use super::*;
use crate::estimator::SearchWindow;
use std::path::Path;

const ORIGIN: &str = "scenarios/test.toml";

/// The shipped unicycle scenario with `key = value` set in `[section]`
/// (replacing the key's line if it has one).
fn scenario_with(section: &str, line: &str) -> String {
    let base = std::fs::read_to_string("scenarios/unicycle-360.toml").unwrap();
    let key = line.split('=').next().unwrap().trim();
    let mut current = String::new();
    let mut replaced = false;
    let mut out = Vec::new();
    for l in base.lines() {
        if l.starts_with('[') {
            current = l.trim_matches(['[', ']']).to_string();
        }
        let k = l.split('=').next().unwrap_or("").trim();
        if current == section && !key.is_empty() && k == key {
            out.push(line.to_string());
            replaced = true;
        } else {
            out.push(l.to_string());
        }
    }
    let mut text = out.join("\n") + "\n";
    if !replaced {
        text = text.replace(&format!("[{section}]\n"), &format!("[{section}]\n{line}\n"));
    }
    text
}

fn scenario_err(section: &str, line: &str) -> String {
    load_scenario_str(&scenario_with(section, line), Path::new(ORIGIN))
        .unwrap_err()
        .to_string()
}

/// An experiment in `experiments/` on the unicycle scenario.
fn experiment_err(body: &str) -> String {
    let text = format!("name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n{body}\n");
    match load_experiment_str(&text, Path::new("experiments/test.toml")) {
        Ok(_) => panic!("accepted: {body}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn sensor_presets_load_and_their_keys_override() {
    let text = scenario_with("sensor", "preset = \"cheap-360\"")
        .replace("min_range = 0.05\n", "")
        .replace("max_range = 8.0\n", "")
        .replace("noise_std = 0.01\n", "");
    let sc = load_scenario_str(&text, Path::new(ORIGIN)).unwrap();
    let rf = sc.sensor.range_finder().unwrap();
    assert_eq!((rf.min_range, rf.max_range), (0.15, 12.0));
    assert_eq!(rf.no_return, crate::sensor::NoReturn::Invalid);
    assert!(rf.dropout > 0.0 && rf.noise_proportional > 0.0);
    let text = text.replace(
        "[sensor]\n",
        "[sensor]\ndropout = 0.0\nno_return = \"max-range\"\n",
    );
    let sc = load_scenario_str(&text, Path::new(ORIGIN)).unwrap();
    let rf = sc.sensor.range_finder().unwrap();
    assert_eq!(rf.dropout, 0.0);
    assert_eq!(rf.no_return, crate::sensor::NoReturn::MaxRange);
}

#[test]
fn shipped_scenario_is_accepted() {
    let text = std::fs::read_to_string("scenarios/unicycle-360.toml").unwrap();
    assert!(load_scenario_str(&text, Path::new(ORIGIN)).is_ok());
}

#[test]
fn non_finite_and_off_world_start_are_refused() {
    let e = scenario_err("robot", "start = [nan, 1, 0]");
    assert!(
        e.starts_with("scenarios/test.toml: robot.start = [NaN, 1, 0]:"),
        "{e}"
    );
    let e = scenario_err("robot", "start = [50, 50, 0]");
    assert!(
        e.contains("robot.start = [50, 50, 0]") && e.contains("x in [0.2, 9.8]"),
        "{e}"
    );
    let e = scenario_err("sensor", "mount = [0, inf, 0]");
    assert!(e.contains("sensor.mount = [0, inf, 0]"), "{e}");
}

#[test]
fn huge_values_are_refused_with_their_bound() {
    let e = scenario_err("sensor", "noise_std = 1e308");
    assert!(
        e.contains("sensor.noise_std = 1e308") && e.contains("[0, 8] m"),
        "{e}"
    );
    let e = scenario_err("robot", "max_linear = 1e308");
    assert!(
        e.contains("robot.max_linear = 1e308") && e.contains("(0, 100] m/s"),
        "{e}"
    );
    let e = scenario_err("robot", "dt = 1e-9");
    assert!(
        e.contains("robot.dt = 1e-9") && e.contains("[0.0001, 1] s"),
        "{e}"
    );
    let e = scenario_err("world", "obstacle_size = [100, 200]");
    assert!(e.contains("world.obstacle_size = [100, 200]"), "{e}");
    let e = scenario_err("world", "min_free_space = 5");
    assert!(
        e.contains("world.min_free_space = 5") && e.contains("[0, 4] m"),
        "{e}"
    );
}

#[test]
fn robot_must_fit_in_the_arena() {
    let e = scenario_err("robot", "radius = 100");
    assert!(
        e.starts_with("scenarios/test.toml: robot.radius = 100:"),
        "{e}"
    );
    assert!(e.contains("must fit in the 10 m × 8 m arena"), "{e}");
}

#[test]
fn huge_durations_are_refused() {
    let e = experiment_err("duration_s = 1e9");
    assert!(
        e.contains("duration_s = 1000000000") && e.contains("at most 1e6"),
        "{e}"
    );
    let e = experiment_err("duration_s = 1e308");
    assert!(e.contains("duration_s = 1e308"), "{e}");
    let e = experiment_err("duration_s = 60.0\n[prediction]\nholdout_s = 1e308");
    assert!(e.contains("prediction.holdout_s = 1e308"), "{e}");
    let e = experiment_err("duration_s = 60.0\n[policy]\nmax_hold_s = 1e308");
    assert!(
        e.contains("policy.max_hold_s = 1e308") && e.contains("at most duration_s"),
        "{e}"
    );
    let e = experiment_err("duration_s = 60.0\n[popcode]\nsigma_fraction = 1e308");
    assert!(
        e.contains("popcode.sigma_fraction = 1e308") && e.contains("(0, 10]"),
        "{e}"
    );
}

#[test]
fn frames_are_counted_without_overflow() {
    // 1e6 s at 1000 Hz is 1e9 frames: above the frame bound.
    let e = frames_of(Path::new("x.toml"), "duration_s", 1e6, 1000.0, MAX_FRAMES)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("duration_s = 1000000") && e.contains("1e9 frames"),
        "{e}"
    );
    assert_eq!(
        frames_of(Path::new("x.toml"), "duration_s", 1200.0, 10.0, MAX_FRAMES).unwrap(),
        12000
    );
}

#[test]
fn oversized_learner_is_refused() {
    let d = crate::domain::Domain::new_2d(90, true, 64, false);
    let w = SearchWindow { rows: 7, cols: 7 };
    let p = Path::new("e.toml");
    let key = "learner.search_radius_cells";
    let limit = |bytes| crate::memory::Limit {
        bytes,
        source: crate::memory::Source::AddressSpace(4 << 30),
    };
    assert!(check_learner_memory(p, key, &d, &w, 9, false, 11, 0, limit(1 << 30)).is_ok());
    let e = check_learner_memory(p, key, &d, &w, 9, false, 11, 0, limit(1 << 20))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("e.toml: learner.search_radius_cells = [7, 7]:"),
        "{e}"
    );
    assert!(
        e.contains("would need")
            && e.contains("the limit is 1.0 MB (the address-space limit `ulimit -v` of 4.3 GB"),
        "{e}"
    );
}

#[test]
fn combined_experiment_that_includes_itself_is_refused() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("a.toml"),
        "name = \"a\"\nruns = [\"b.toml\"]\n",
    )
    .unwrap();
    std::fs::write(
        d.path().join("b.toml"),
        "name = \"b\"\nruns = [\"a.toml\"]\n",
    )
    .unwrap();
    let e = load_experiment(&d.path().join("a.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("runs = \"a.toml\": includes itself:"), "{e}");
    assert!(e.contains("a.toml → ") && e.contains("b.toml → "), "{e}");
    std::fs::write(
        d.path().join("s.toml"),
        "name = \"s\"\nruns = [\"s.toml\"]\n",
    )
    .unwrap();
    let e = load_experiment(&d.path().join("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("runs = \"s.toml\": includes itself"), "{e}");
}

#[test]
fn file_errors_are_one_line_without_a_repeated_cause() {
    let e = load_scenario(Path::new("/dev/zero")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "/dev/zero: not a regular file (it is a device); give a file"
    );
    let e = load_scenario(Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(std::error::Error::source(&e).is_none());
    let shown = format!("{:#}", anyhow::Error::from(e));
    assert_eq!(shown.matches("No such file").count(), 1, "{shown}");
}

#[test]
fn too_few_obstacles_placed_is_an_error_naming_the_scenario() {
    let text = scenario_with("world", "")
        .replace("obstacle_size = [0.3, 1.2]", "obstacle_size = [3.0, 4.0]");
    let scenario = load_scenario_str(&text, Path::new(ORIGIN)).unwrap();
    let exp = experiment_with(scenario);
    let e = crate::experiment::pipeline::simulator(&exp)
        .err()
        .expect("too few obstacles")
        .to_string();
    assert!(
        e.starts_with("scenarios/test.toml: world.obstacles = 28: placed "),
        "{e}"
    );
    assert!(
        e.contains("of 28 obstacles") && e.contains("world.obstacle_size"),
        "{e}"
    );
}

fn experiment_with(scenario: Scenario) -> Single {
    let text = "name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\nduration_s = 30.0\n[prediction]\nenabled = false\n";
    match load_experiment_str(text, Path::new("experiments/test.toml"))
        .unwrap()
        .ready()
        .unwrap()
    {
        Experiment::Single(mut s) => {
            s.scenario = scenario;
            *s
        }
        _ => unreachable!(),
    }
}

/// The error an experiment on the shipped unicycle scenario gives with
/// `set`, or "(accepted)".
fn experiment_set_err(body: &str, set: &[&str]) -> String {
    let text = format!("name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n{body}\n");
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match load_experiment_str_set(&text, Path::new("experiments/test.toml"), &set) {
        Ok(_) => "(accepted)".into(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_error_family_names_the_origin_key_and_value() {
    let o = "experiments/test.toml";
    let cases = [
        // unknown key
        ("colour = 3", vec![o, "colour", "unknown field"]),
        ("[learner]\nradius = 3", vec![o, "radius", "unknown field"]),
        // malformed TOML
        ("duration_s = = 3", vec![o, "line 3", "duration_s = = 3"]),
        // wrong type
        (
            "[learner]\ntuple_interval_s = \"one\"",
            vec![o, "tuple_interval_s", "\"one\""],
        ),
        (
            "[prediction]\nnull_identity = \"yes\"",
            vec![o, "null_identity", "\"yes\""],
        ),
        // out of range
        (
            "duration_s = 1e9",
            vec![o, "duration_s = 1000000000", "at most 1e6"],
        ),
        (
            "[learner]\nsearch_radius_cells = [500000, 5]",
            vec![o, "learner.search_radius_cells[0] = 500000", "[0, 10000]"],
        ),
        // NaN and infinity
        ("duration_s = nan", vec![o, "duration_s = NaN"]),
        (
            "[structure]\ncontrast = inf",
            vec![o, "structure.contrast = inf"],
        ),
        // a bad name
        (
            "[learner]\nimages = \"u16\"",
            vec![o, "learner.images = \"u16\"", "\"f32\""],
        ),
        // inconsistent keys
        (
            "[policy]\nmin_hold_s = 5.0\nmax_hold_s = 3.0",
            vec![o, "policy.max_hold_s = 3", "≥ policy.min_hold_s (5)"],
        ),
    ];
    for (body, wants) in cases {
        let e = experiment_set_err(body, &[]);
        for w in wants {
            assert!(e.contains(w), "{body}: want {w:?} in {e}");
        }
    }
    // missing key
    let e = match load_experiment_str("scenario = \"x.toml\"\n", Path::new(o)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    };
    assert!(e.contains(o) && e.contains("missing field `name`"), "{e}");
    let e = experiment_set_err("", &[]);
    assert_eq!(e, "(accepted)");
    let e = match load_experiment_str("name = \"t\"\n", Path::new(o)) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    };
    assert!(e.contains("scenario = (missing)"), "{e}");
}

#[test]
fn scenario_error_families_name_the_origin_key_and_value() {
    for (section, line, wants) in [
        (
            "robot",
            "colour = 3",
            vec![ORIGIN, "colour", "unknown field"],
        ),
        (
            "robot",
            "max_linear = \"fast\"",
            vec![ORIGIN, "max_linear", "\"fast\""],
        ),
        (
            "robot",
            "max_linear = nan",
            vec![ORIGIN, "robot.max_linear = NaN"],
        ),
        (
            "robot",
            "max_linear = 1e9",
            vec![ORIGIN, "robot.max_linear = 1000000000", "(0, 100]"],
        ),
        (
            "robot",
            "kind = \"tank\"",
            vec![ORIGIN, "robot.kind = \"tank\"", "valid kinds"],
        ),
        (
            "sensor",
            "rays = -1",
            vec![ORIGIN, "sensor.rays = -1", "[1, 100000]"],
        ),
        (
            "sensor",
            "pixels = 10",
            vec![ORIGIN, "sensor.pixels", "not a parameter of a range-finder"],
        ),
        (
            "sensor",
            "dropout = 1.5",
            vec![ORIGIN, "sensor.dropout = 1.5", "[0, 0.9]"],
        ),
        (
            "sensor",
            "noise_proportional = -0.1",
            vec![ORIGIN, "sensor.noise_proportional = -0.1", "[0, 1]"],
        ),
        (
            "sensor",
            "angular_jitter_deg = 90",
            vec![ORIGIN, "sensor.angular_jitter_deg = 90", "[0, 10]"],
        ),
        (
            "sensor",
            "no_return = \"zero\"",
            vec![ORIGIN, "sensor.no_return = \"zero\"", "\"invalid\""],
        ),
        (
            "sensor",
            "preset = \"lidar\"",
            vec![ORIGIN, "sensor.preset = \"lidar\"", "\"cheap-360\""],
        ),
        (
            "world",
            "obstacles = [1]",
            vec![ORIGIN, "obstacles", "invalid type"],
        ),
    ] {
        let e = scenario_err(section, line);
        for w in wants {
            assert!(e.contains(w), "{line}: want {w:?} in {e}");
        }
    }
    let e = load_scenario_str("[world\n", Path::new(ORIGIN))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with(ORIGIN) && e.contains("line 1"), "{e}");
    let e = load_scenario_str("[world]\n[sensor]\nkind = \"camera\"\n", Path::new(ORIGIN))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(ORIGIN) && e.contains("missing field `robot`"),
        "{e}"
    );
}

#[test]
fn overrides_are_checked_like_the_file_and_name_the_flag() {
    let ok = |set: &[&str]| {
        let text = "name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n";
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let l = load_experiment_str_set(text, Path::new("experiments/test.toml"), &set)
            .unwrap_or_else(|e| panic!("{e}"));
        match l.ready().unwrap() {
            Experiment::Single(s) => *s,
            _ => unreachable!(),
        }
    };
    let s = ok(&[
        "duration_s=300",
        "learner.search_radius_cells=[5,5]",
        "learner.images=u8",
        "scenario.robot.max_linear=0.2",
    ]);
    assert_eq!(s.duration_s, 300.0);
    assert_eq!((s.window.rows, s.window.cols), (5, 5));
    assert!(s.images_u8);
    // prediction.null_identity: on by default, off when set so
    assert!(s.prediction.as_ref().unwrap().null_identity);
    let off = ok(&["prediction.null_identity=false"]);
    assert!(!off.prediction.as_ref().unwrap().null_identity);
    match &s.scenario.robot {
        RobotKind::Unicycle(u) => assert_eq!(u.max_linear, 0.2),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        s.overrides,
        [
            "duration_s=300",
            "learner.search_radius_cells=[5,5]",
            "learner.images=u8",
            "scenario.robot.max_linear=0.2"
        ]
    );
    assert!(ok(&[]).overrides.is_empty());
    // the last of two overrides of a key wins
    assert_eq!(ok(&["seed=4", "seed=5"]).seed, 5);
    for (set, wants) in [
        (
            "learner.search_radius_cells=[500000,5]",
            vec![
                "--set learner.search_radius_cells=[500000,5]: experiments/test.toml: learner.search_radius_cells[0] = 500000",
            ],
        ),
        (
            "colour=3",
            vec!["--set colour=3: experiments/test.toml: unknown field `colour`"],
        ),
        (
            "learner.radius=3",
            vec!["--set learner.radius=3: experiments/test.toml: unknown field `radius`"],
        ),
        (
            "duration_s=nan",
            vec!["--set duration_s=nan: experiments/test.toml: duration_s = NaN"],
        ),
        (
            "duration_s=long",
            vec!["--set duration_s=long: experiments/test.toml: ", "\"long\""],
        ),
        (
            "scenario.robot.max_linear=1e9",
            vec![
                "--set scenario.robot.max_linear=1e9: ",
                "unicycle-360.toml: robot.max_linear = 1000000000",
            ],
        ),
        (
            "scenario.robot.wheels=4",
            vec![
                "--set scenario.robot.wheels=4: ",
                "unicycle-360.toml: unknown field `wheels`",
            ],
        ),
        ("duration_s", vec!["--set duration_s: expected KEY=VALUE"]),
        ("=1", vec!["--set =1: the key is empty"]),
    ] {
        let e = experiment_set_err("", &[set]);
        for w in wants {
            assert!(e.contains(w), "{set}: want {w:?} in {e}");
        }
    }
    // an error of the file itself is not the flag's
    let e = experiment_set_err("duration_s = nan", &["seed=4"]);
    assert!(
        e.starts_with("experiments/test.toml: duration_s = NaN"),
        "{e}"
    );
}

#[test]
fn overrides_apply_to_each_part_of_a_combined_experiment() {
    let d = tempfile::tempdir().unwrap();
    let root = std::fs::canonicalize(".").unwrap();
    let part = format!(
        "name = \"p\"\nscenario = \"{}/scenarios/unicycle-360.toml\"\n",
        root.display()
    );
    std::fs::write(d.path().join("a.toml"), &part).unwrap();
    std::fs::write(d.path().join("b.toml"), part.replace("\"p\"", "\"q\"")).unwrap();
    let all = d.path().join("all.toml");
    std::fs::write(&all, "name = \"all\"\nruns = [\"a.toml\", \"b.toml\"]\n").unwrap();
    let set = vec!["duration_s=300".to_string()];
    let Some(Experiment::Combined { runs, .. }) =
        load_experiment_set(&all, None, &set).unwrap().ready()
    else {
        panic!("combined")
    };
    assert!(
        runs.iter()
            .all(|r| r.duration_s == 300.0 && r.overrides == set)
    );
}

#[test]
fn a_log_experiment_loads_without_reading_its_log() {
    let text = "name = \"t\"\n[log]\nformat = \"carmen\"\npath = \"/nonexistent/t.clf\"\nfov_deg = 180.0\n[odometry]\nmodel = \"unicycle\"\n";
    let l = load_experiment_str(text, Path::new("experiments/t.toml")).unwrap();
    match &l.runs[..] {
        [Run::Log(r)] => {
            assert_eq!(r.spec.path, Path::new("/nonexistent/t.clf"));
            assert_eq!(r.spec.min_pairs, 20);
        }
        other => panic!("{other:?}"),
    }
    assert!(l.ready().is_none());
    // its sections are still checked at load time
    let e = load_experiment_str(
        &text.replace("fov_deg = 180.0", "fov_deg = 400.0"),
        Path::new("experiments/t.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("log.fov_deg = 400"), "{e}");
    let set = vec!["scenario.robot.max_linear=1".to_string()];
    let e = load_experiment_str_set(text, Path::new("experiments/t.toml"), &set)
        .unwrap_err()
        .to_string();
    assert!(e.contains("has no scenario file"), "{e}");
}

#[test]
fn paper_tables_are_checked_at_the_edge() {
    let ok = "[paper]\ntable = \"II\"\nreversible_pairs = [[[1, 0], [-1, 0]]]\nfound = \"f\"\nchosen = \"c\"\n";
    let text = format!("name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n{ok}");
    let l = load_experiment_str(&text, Path::new("experiments/test.toml")).unwrap();
    let Run::Simulated(s) = &l.runs[0] else {
        panic!("simulated")
    };
    let p = s.paper.clone().expect("[paper] kept");
    assert_eq!(
        (p.table.as_str(), p.structure.reversible_pairs.len()),
        ("II", 1)
    );
    let e = experiment_err(&ok.replace("\"II\"", "\"V\""));
    assert!(
        e.contains("paper.table") && e.contains("\"V\"") && e.contains("\"IV\""),
        "{e}"
    );
    let e = experiment_err(&ok.replace("[-1, 0]]]", "[-3, 0]]]"));
    assert!(
        e.contains("paper.reversible_pairs[0][1]") && e.contains("alphabet"),
        "{e}"
    );
    let e = experiment_err(&ok.replace("chosen = \"c\"", "chosen = \" \""));
    assert!(e.contains("paper.chosen"), "{e}");
    let e = experiment_err(&ok.replace("found = \"f\"", "fund = \"f\""));
    assert!(e.contains("fund"), "{e}");
}

/// Every Section V robot carries the paper's structure and says what was
/// chosen (issue 31).
#[test]
fn the_section_v_experiments_carry_the_paper() {
    for (file, table) in [
        ("experiments/unicycle.toml", "II"),
        ("experiments/car-like.toml", "III"),
        ("experiments/differential-drive.toml", "IV"),
    ] {
        let l = load_experiment(Path::new(file)).unwrap();
        let Run::Simulated(s) = &l.runs[0] else {
            panic!("{file}: simulated")
        };
        let p = s
            .paper
            .clone()
            .unwrap_or_else(|| panic!("{file}: no [paper]"));
        assert_eq!(p.table, table, "{file}");
        assert!(!p.structure.reversible_pairs.is_empty(), "{file}");
    }
}

/// `--set scenario.sensor.preset=…` names the scenario's own keys that
/// keep their values over the preset's (issue 31).
#[test]
fn a_preset_set_on_the_command_line_names_the_keys_that_shadow_it() {
    let text = std::fs::read_to_string("scenarios/unicycle-360.toml").unwrap();
    let o = |f: &str| Override::parse(f).unwrap();
    let preset = o("scenario.sensor.preset=cheap-360");
    let keys = preset::preset_shadowed(&text, &[&preset]);
    assert!(
        keys.contains(&"sensor.max_range = 8.0".to_string()),
        "{keys:?}"
    );
    // a key also given with --set is the user's choice: not named
    let max = o("scenario.sensor.max_range=12");
    let keys = preset::preset_shadowed(&text, &[&preset, &max]);
    assert!(
        keys.iter().all(|k| !k.starts_with("sensor.max_range")),
        "{keys:?}"
    );
    // no preset override: nothing to warn about
    assert!(preset::preset_shadowed(&text, &[&max]).is_empty());
}

/// Continuous-command keys are checked at the edge: each refusal names
/// its key, the value and what is valid; a continuous key in a discrete
/// experiment is refused, never ignored.
#[test]
fn continuous_command_keys_are_checked() {
    let base = "duration_s = 600.0\n";
    let cases = [
        ("[policy]\nkind = \"continuous\"\n", "policy.kind"),
        ("[learner]\ncommand_bins = [5, 5]\n", "learner.command_bins"),
        ("[expected]\nnull = [[0, 0]]\n", "expected.null"),
        (
            "[learner]\ncommands = \"continuous\"\ncommand_bins = [0, 5]\n",
            "learner.command_bins[0]",
        ),
        (
            "[learner]\ncommands = \"continuous\"\n[expected]\nnull = [[2, 0]]\n",
            "expected.null[0]",
        ),
        (
            "[learner]\ncommands = \"continuous\"\n[expected]\nnull_commands = [[0, 0]]\n",
            "expected.null_commands",
        ),
        (
            "[learner]\ncommands = \"continuous\"\n[policy]\nkind = \"continuous\"\nstill_fraction = 1.5\n",
            "policy.still_fraction",
        ),
        ("[learner]\ncommands = \"continous\"\n", "continous"),
    ];
    for (body, key) in cases {
        let e = experiment_err(&format!("{base}{body}"));
        assert!(e.contains(key), "{body}: {e}");
    }
    let ok = format!(
        "name = \"t\"\nscenario = \"../scenarios/unicycle-360.toml\"\n{base}[learner]\ncommands = \"continuous\"\ncommand_bins = [4, 6]\n[policy]\nkind = \"continuous\"\nstill_fraction = 0.2\n[expected]\nnull = [[0, 0]]\nreversible = [[[1, 0], [-1, 0]]]\n"
    );
    let s = match load_experiment_str(&ok, Path::new("experiments/test.toml"))
        .unwrap()
        .ready()
        .unwrap()
    {
        Experiment::Single(s) => s,
        _ => unreachable!(),
    };
    let c = s.continuous.expect("continuous");
    assert_eq!((c.bins, c.policy, c.still_fraction), ([4, 6], true, 0.2));
    assert_eq!(c.null, vec![vec![0i8, 0]]);
    assert_eq!(c.reversible, Some(vec![[vec![1i8, 0], vec![-1, 0]]]));
}
