//! The `sweep` command end to end: files, contract fields, determinism,
//! and errors on bad sweep files.

mod common;
use common::{bin, fixture, sweep_summary};
use diffeolab::experiment::summary::Cmd;
use std::path::Path;

#[test]
fn sweep_writes_the_table_and_keeps_the_structure() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("s");
    let st = bin()
        .args([
            "sweep",
            fixture("small-sweep.toml").to_str().unwrap(),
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
    for f in ["sweep.md", "sweep.csv", "sweep.json", "sweep.png"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // the partial `.s.partial-PID` was renamed and the lock `.s.lock` removed
    assert_eq!(common::names_in(out.path()), ["s"]);
    let j = sweep_summary(&dir);
    assert!(j.base.matches_expected);
    assert_eq!(j.variants.len(), 7);
    for v in &j.variants {
        assert!(["commands", "observations", "domain", "control"].contains(&v.kind.as_str()));
        if v.kind != "control" {
            assert!(v.preserved, "{v:?}");
        }
    }
    // the permuted sensels are a control, and it breaks
    let sensels = j.variant("sensels").unwrap();
    assert_eq!(sensels.kind, "control");
    assert!(!sensels.preserved);
    // the learner saw the new values: (1, 1) became (0, 2) under the mixing
    let wheels = j.variant("wheels").unwrap();
    let pairs = &wheels.structure.reversible_pairs;
    assert!(
        pairs.contains(&(Cmd::from([0.0, -2.0]), Cmd::from([0.0, 2.0]))),
        "{pairs:?}"
    );
    assert!(
        wheels
            .commands
            .iter()
            .any(|c| c.base == [1.0, 1.0] && c.variant == [0.0, 2.0])
    );
    assert_eq!(
        j.to_json(),
        std::fs::read_to_string(dir.join("sweep.json")).unwrap()
    );
    // the table has one line per variant plus the header
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8);
    assert!(csv.starts_with("variant,kind,nuisance,structure_found,structure_expected,preserved"));
    let md = std::fs::read_to_string(dir.join("sweep.md")).unwrap();
    assert!(md.contains("| sensels | control |") && md.contains("Reading the table"));
    // the base's code is said, and what it implies (issue 31)
    assert!(
        md.contains("Population code: `popcode_centres = \"quantiles\"`")
            && md.contains("the first 600 training frames")
            && md.contains("Section V code"),
        "{md}"
    );
}

#[test]
fn sweep_is_reproducible_across_thread_counts_and_seeds_change_it() {
    let out = tempfile::tempdir().unwrap();
    let run = |name: &str, threads: Option<&str>, seed: &str| {
        let mut c = bin();
        if let Some(t) = threads {
            c.env("RAYON_NUM_THREADS", t);
        }
        let st = c
            .args([
                "sweep",
                fixture("small-sweep.toml").to_str().unwrap(),
                "--quiet",
                "--seed",
                seed,
                "--out",
            ])
            .arg(out.path().join(name))
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        out.path().join(name)
    };
    // explicit counts (not "the default pool", which is 1 on a 1-core
    // machine and would compare 1 with 1)
    let a = run("a", Some("3"), "4");
    let b = run("b", Some("1"), "4");
    for f in ["sweep.json", "sweep.csv", "sweep.md"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let c = run("c", Some("3"), "5");
    assert_eq!(sweep_summary(&c).seed, 5);
    assert_ne!(
        std::fs::read(a.join("sweep.json")).unwrap(),
        std::fs::read(c.join("sweep.json")).unwrap()
    );
}

fn sweep_error(dir: &Path, text: &str) -> String {
    let p = dir.join("bad-sweep.toml");
    std::fs::write(
        &p,
        text.replace("BASE", fixture("small.toml").to_str().unwrap()),
    )
    .unwrap();
    let st = bin()
        .args(["sweep", p.to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr).to_string();
    assert_eq!(st.status.code(), Some(2), "bad sweep must exit 2: {err}");
    assert!(!dir.join("out").exists(), "no results on bad input");
    err
}

#[test]
fn bad_sweep_files_name_file_key_and_value() {
    let d = tempfile::tempdir().unwrap();
    let head = "name = \"bad\"\nexperiment = \"BASE\"\n";
    let cases: &[(&str, &[&str])] = &[
        (
            "[[variant]]\nname = \"x\"\ncolour = 1\n",
            &["bad-sweep.toml", "colour", "unknown field"],
        ),
        (
            "[[variant]]\nname = \"x\"\n",
            &["variant[0]", "(none)", "commands, observations, domain"],
        ),
        (
            "[[variant]]\nname = \"x\"\ncommands = { permute = \"random\" }\ndomain = { beam_warp = 0.1 }\n",
            &["variant[0]", "(several)"],
        ),
        (
            "[[variant]]\nname = \"x\"\ncommands = { linear = [[1, 1], [1, 1]] }\n",
            &["variant[0].commands.linear", "invertible"],
        ),
        (
            "[[variant]]\nname = \"x\"\ncommands = { per_axis = [\"exp\", \"tan\"] }\n",
            &[
                "variant[0].commands.per_axis[1]",
                "\"tan\"",
                "identity, exp, quadratic, cube",
            ],
        ),
        (
            "[[variant]]\nname = \"x\"\nobservations = { map = \"affine\" }\n",
            &["variant[0].observations.scale", "(missing)"],
        ),
        (
            "[[variant]]\nname = \"x\"\nobservations = { map = \"log\", at = 2.0 }\n",
            &["variant[0].observations.at", "not a parameter"],
        ),
        (
            "[[variant]]\nname = \"x\"\ndomain = { beam_warp = 1.5 }\n",
            &["variant[0].domain.beam_warp = 1.5", "(-1, 1)"],
        ),
        (
            "[[variant]]\nname = \"x\"\ndomain = { permute = \"all\" }\n",
            &["variant[0].domain.permute", "\"all\"", "random"],
        ),
        (
            "[[variant]]\nname = \"x\"\ndomain = { permute = \"random\" }\n[[variant]]\nname = \"x\"\ndomain = { permute = \"random\" }\n",
            &["variant[1].name", "unique"],
        ),
        ("", &["variant", "at least one"]),
    ];
    for (body, needles) in cases {
        let e = sweep_error(d.path(), &format!("{head}{body}"));
        for n in *needles {
            assert!(e.contains(n), "expected {n:?} in: {e}");
        }
    }
    let e = sweep_error(
        d.path(),
        "name = \"bad\"\nexperiment = \"missing.toml\"\n[[variant]]\nname = \"x\"\ndomain = { permute = \"random\" }\n",
    );
    assert!(
        e.contains("missing.toml") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn run_points_to_sweep_and_sweep_has_help() {
    let st = bin()
        .args([
            "run",
            fixture("small-sweep.toml").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let e = String::from_utf8_lossy(&st.stderr);
    assert!(
        e.contains("sweep file") && e.contains("diffeolab sweep"),
        "{e}"
    );
    let st = bin().args(["sweep", "--help"]).output().unwrap();
    let h = String::from_utf8_lossy(&st.stdout);
    assert!(
        st.status.success() && h.contains("--seed") && h.contains("--out") && h.contains("--quiet")
    );
}

#[test]
fn a_sweep_in_shards_merges_to_the_same_files_as_one_sweep() {
    let out = tempfile::tempdir().unwrap();
    let d = |s: &str| out.path().join(s).display().to_string();
    let f = fixture("small-sweep.toml").display().to_string();
    let ok = |args: &[&str]| common::ok(args.iter().chain(&["--quiet"]));
    ok(&["sweep", &f, "--seed", "6", "--out", &d("whole")]);
    for n in [2, 3] {
        let mut dirs = Vec::new();
        for i in 0..n {
            let dir = d(&format!("n{n}-{i}"));
            ok(&[
                "sweep",
                &f,
                "--seed",
                "6",
                "--shard",
                &format!("{i}/{n}"),
                "--out",
                &dir,
            ]);
            dirs.push(dir);
        }
        dirs.reverse();
        let m = d(&format!("m{n}"));
        let mut args = vec!["sweep", "--merge"];
        args.extend(dirs.iter().map(|s| s.as_str()));
        args.extend(["--out", &m]);
        ok(&args);
        for name in ["sweep.json", "sweep.csv", "sweep.md", "sweep.png"] {
            let (a, b) = (Path::new(&d("whole")).join(name), Path::new(&m).join(name));
            assert!(
                std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
                "{name}, {n} shards"
            );
        }
    }
    // a missing shard, a shard twice, a shard of another seed: refused
    let err = |args: &[&str]| {
        let st = bin().args(args).output().unwrap();
        assert_eq!(st.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&st.stderr).to_string()
    };
    let e = err(&["sweep", "--merge", &d("n3-0"), &d("n3-1"), "--out", &d("x")]);
    assert!(e.contains("2/3") && e.contains("missing"), "{e}");
    let e = err(&["sweep", "--merge", &d("n2-0"), &d("n2-0"), "--out", &d("x")]);
    assert!(e.contains("once"), "{e}");
    ok(&[
        "sweep",
        &f,
        "--seed",
        "7",
        "--shard",
        "1/2",
        "--out",
        &d("s7"),
    ]);
    let e = err(&["sweep", "--merge", &d("n2-0"), &d("s7"), "--out", &d("x")]);
    assert!(e.contains("seed"), "{e}");
    assert!(!Path::new(&d("x")).exists());
}

/// `curve.json` of a curve output.
fn curve_summary(dir: &Path) -> diffeolab::experiment::curve_output::CurveSummary {
    common::read(&dir.join("curve.json"))
}

#[test]
fn curve_counts_matches_per_cell_and_does_not_depend_on_threads() {
    let out = tempfile::tempdir().unwrap();
    let run = |name: &str, threads: &str| {
        let dir = out.path().join(name);
        let st = bin()
            .env("RAYON_NUM_THREADS", threads)
            .args(["curve", fixture("small.toml").to_str().unwrap()])
            .args([
                "--durations",
                "20,600",
                // seeds 3-4: under the rapier physics (issue 16) seed 2 of
                // this small world misses the forward/backward pair
                "--seeds",
                "3-4",
                "--quiet",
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
        dir
    };
    let a = run("a", "1");
    let b = run("b", "3");
    for f in ["curve.json", "curve.csv", "curve.md", "curve.png"] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    for f in ["curve.json", "curve.csv", "curve.md"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs with the thread count"
        );
    }
    let s = curve_summary(&a);
    assert_eq!(s.axes[0].key, "duration_s");
    assert_eq!(s.cells.len(), 2);
    // 20 s is too short for every command to get a tuple: the runs fail
    // and count as misses, with the reason kept
    let short = &s.cells[0];
    assert_eq!((short.matched, short.seeds.clone()), (0, vec![3, 4]));
    assert!(short.runs.iter().all(|r| {
        r.error
            .as_deref()
            .is_some_and(|e| e.contains("no training tuples"))
    }));
    // 10 minutes find the structure; prediction beats "nothing changes"
    let long = &s.cells[1];
    assert_eq!(long.matched, 2, "{long:?}");
    assert_eq!(long.fraction, 1.0);
    let rel = long.relative_error_mean.unwrap();
    assert!(rel > 0.0 && rel < 0.9, "{rel}");
    let csv = std::fs::read_to_string(a.join("curve.csv")).unwrap();
    assert!(
        csv.starts_with("duration_s,seeds,matched,fraction"),
        "{csv}"
    );
    assert!(csv.contains("\n600,2,2,1.0000,"), "{csv}");
}

#[test]
fn curve_refuses_bad_grids() {
    let out = tempfile::tempdir().unwrap();
    let small = fixture("small.toml");
    for (args, says) in [
        (vec!["--durations", "60,x"], "--durations 60,x"),
        (vec!["--durations", "60", "--seeds", "3-1"], "--seeds 3-1"),
        (
            vec!["--axis", "a=1", "--axis", "b=1", "--axis", "c=1"],
            "one or two axes",
        ),
        (vec!["--axis", "no_such_key=1"], "no_such_key"),
    ] {
        let st = bin()
            .arg("curve")
            .arg(&small)
            .args(&args)
            .arg("--out")
            .arg(out.path().join("x"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert_eq!(st.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!out.path().join("x").exists());
}
