//! The sweep's observation maps end to end (issue 30, item 3): with a
//! quantile code a monotone map (sqrt, square, a decreasing affine map)
//! leaves the learned structure and the tables' orderings exactly as they
//! were (ρ = 1), the non-monotone controls (fold, sine) break them; with
//! the uniform code `square` breaks the structure and `sweep --check` exits
//! 3; `sweep --merge` refuses shards of a sweep whose files changed since.

use super::{exit, refused, s};
use crate::common::{fixture, ok, sweep_summary};
use std::path::Path;

/// A sweep file `name.toml` in `dir` over the fixture `small.toml` (copied
/// beside it with its scenario) with `head` after the base and `variants`.
fn sweep_file(dir: &Path, head: &str, variants: &[(&str, &str)]) -> std::path::PathBuf {
    for f in ["small.toml", "small-scenario.toml"] {
        std::fs::copy(fixture(f), dir.join(f)).unwrap();
    }
    let mut text = format!(
        "name = \"maps\"\ndescription = \"observation maps\"\nexperiment = \"small.toml\"\n{head}\n"
    );
    for (name, map) in variants {
        text.push_str(&format!(
            "\n[[variant]]\nname = \"{name}\"\nobservations = {{ {map} }}\n"
        ));
    }
    let p = dir.join("maps.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn monotone_maps_keep_the_structure_exactly_and_the_controls_break_it() {
    let t = tempfile::tempdir().unwrap();
    let f = sweep_file(
        t.path(),
        "popcode_centres = \"quantiles\"\ncalibration_s = 60.0",
        &[
            ("sqrt", "map = \"sqrt\""),
            ("square", "map = \"square\""),
            ("affine", "map = \"affine\", scale = -2.0, offset = 20.0"),
            ("fold", "map = \"fold\", at = 2.0"),
            ("sine", "map = \"sine\", period = 0.5"),
        ],
    );
    let out = t.path().join("s");
    // controls that break do not fail --check
    ok(["sweep", s(&f), "--quiet", "--check", "--out", s(&out)]);
    let sw = sweep_summary(&out);
    assert!(sw.base.matches_expected && sw.all_nuisances_preserved);
    let v = |n: &str| sw.variant(n).unwrap();
    for (name, shown) in [
        ("sqrt", "ρ' = √ρ"),
        ("square", "ρ' = ρ²"),
        ("affine", "ρ' = -2·ρ + 20"),
    ] {
        let r = v(name);
        assert_eq!(r.kind, "observations", "{r:?}");
        assert!(r.nuisance.contains(shown), "{name}: {}", r.nuisance);
        assert!(r.preserved && r.same_as_base, "{r:?}");
        assert_eq!(
            (
                r.rank_correlation_distance,
                r.rank_correlation_anti_distance
            ),
            (Some(1.0), Some(1.0)),
            "{name}: the quantile code follows a monotone map"
        );
    }
    for (name, shown) in [("fold", "|ρ − 2|"), ("sine", "sin(2πρ/0.5)")] {
        let r = v(name);
        assert_eq!(r.kind, "control", "{r:?}");
        assert!(r.nuisance.contains(shown), "{name}: {}", r.nuisance);
        assert!(!r.preserved && !r.same_as_base, "{r:?}");
        for rho in [
            r.rank_correlation_distance,
            r.rank_correlation_anti_distance,
        ] {
            let rho = rho.expect("ρ");
            assert!((-1.0..0.99).contains(&rho), "{name}: ρ = {rho}");
        }
    }
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(
        md.contains("| preserved | as expected | 1.00 | 1.00 | yes |"),
        "{md}"
    );
}

#[test]
fn check_exits_3_when_a_nuisance_breaks_the_structure() {
    // the uniform (Section V) code resolves ranges where ρ² puts them
    // differently: the structure is lost, and that is not a control
    let t = tempfile::tempdir().unwrap();
    let f = sweep_file(t.path(), "", &[("square", "map = \"square\"")]);
    let out = t.path().join("s");
    let (code, err) = exit(&["sweep", s(&f), "--quiet", "--check", "--out", s(&out)]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("some nuisance does NOT preserve the structure"),
        "{err}"
    );
    let sw = sweep_summary(&out);
    assert!(sw.base.matches_expected, "the base finds its structure");
    let r = sw.variant("square").unwrap();
    assert!(!r.preserved && r.kind == "observations", "{r:?}");
    assert!(!sw.all_nuisances_preserved);
}

#[test]
fn merge_refuses_shards_of_a_changed_sweep() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    for f in ["small-sweep-two.toml", "small.toml", "small-scenario.toml"] {
        std::fs::copy(fixture(f), d(f)).unwrap();
    }
    let f = d("small-sweep-two.toml");
    for i in 0..2 {
        let (shard, dir) = (format!("{i}/2"), d(&format!("p{i}")));
        ok([
            "sweep",
            s(&f),
            "--shard",
            &shard,
            "--set",
            "duration_s=60",
            "--quiet",
            "--out",
            s(&dir),
        ]);
    }
    let (p0, p1, m) = (d("p0"), d("p1"), d("m"));
    let args = [
        "sweep",
        "--merge",
        s(&p0),
        s(&p1),
        "--quiet",
        "--out",
        s(&m),
    ];
    for changed in ["small-sweep-two.toml", "small-scenario.toml"] {
        let before = std::fs::read_to_string(d(changed)).unwrap();
        std::fs::write(d(changed), format!("{before}\n# edited\n")).unwrap();
        refused(
            &args,
            &["p0", "changed since this shard ran", "run the shards again"],
        );
        assert!(!m.exists());
        std::fs::write(d(changed), before).unwrap();
    }
    // unchanged again: merged
    ok(&args);
    assert!(m.join("sweep.json").is_file());
}
