//! `diffeolab config keys`: the committed docs/config-keys.md is the
//! command's own output, a section lists its keys with the ranges the
//! checks apply, and an unknown section is refused with the valid ones.

mod common;

use common::bin;
use std::path::Path;

#[test]
fn docs_config_keys_is_the_commands_output() {
    let out = bin()
        .args(["config", "keys", "--format", "markdown"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/config-keys.md");
    let committed = std::fs::read_to_string(&doc).unwrap();
    assert!(
        String::from_utf8_lossy(&out.stdout) == committed,
        "docs/config-keys.md is stale: regenerate it with `diffeolab config keys --format markdown > docs/config-keys.md`"
    );
}

#[test]
fn a_section_lists_the_range_its_check_applies() {
    let out = bin().args(["config", "keys", "sensor"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("sensor.rays  (integer; default"), "{text}");
    assert!(text.contains("valid: integer in [1, 100000]"), "{text}");
    assert!(!text.contains("learner."), "{text}");
    // The same range in the check's error.
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.toml");
    std::fs::write(
        &s,
        "[world]\n[robot]\nkind = \"unicycle\"\n[sensor]\nkind = \"range-finder\"\nrays = 0\n",
    )
    .unwrap();
    let e = dir.path().join("e.toml");
    std::fs::write(&e, "name = \"x\"\nscenario = \"s.toml\"\n").unwrap();
    let run = bin()
        .args(["simulate", e.to_str().unwrap(), "--out"])
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("sensor.rays = 0: must be an integer in [1, 100000]"),
        "{err}"
    );
}

#[test]
fn an_unknown_section_is_refused_naming_the_valid_ones() {
    let out = bin().args(["config", "keys", "sensors"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("unknown section \"sensors\""), "{err}");
    assert!(err.contains("world, robot, sensor,"), "{err}");
}
